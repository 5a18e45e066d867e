// Reading run folders for the comparison: results.json, particles.csv, and the CSV reader.
#include "sortsim/core/io.hpp"
#include "sortsim/analysis/report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace sortsim::analysis::report {

namespace fs = std::filesystem;
using nlohmann::json;

Counts& Counts::operator+=(const Counts& o) {
  tp += o.tp;
  fn += o.fn;
  tn += o.tn;
  fp += o.fp;
  lost += o.lost;
  return *this;
}

bool Counts::operator==(const Counts& o) const {
  return tp == o.tp && fn == o.fn && tn == o.tn && fp == o.fp && lost == o.lost;
}

// ---- CSV ---------------------------------------------------------------------------------------
CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

CsvTable CsvTable::parse(const std::string& text, const std::string& name) {
  CsvTable t;
  t.name_ = name;
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, field_started = false;
  int line = 1, record_line = 1;
  auto end_record = [&] {
    fields.push_back(field);
    field.clear();
    const bool blank = fields.size() == 1 && fields[0].empty();
    if (!blank) {
      if (t.header_.empty()) {
        t.header_ = fields;
        for (auto& h : t.header_) {  // tolerate "id " and a UTF-8 byte-order mark
          if (h.rfind("\xEF\xBB\xBF", 0) == 0) h.erase(0, 3);
          while (!h.empty() && std::isspace(static_cast<unsigned char>(h.back()))) h.pop_back();
          while (!h.empty() && std::isspace(static_cast<unsigned char>(h.front()))) h.erase(0, 1);
        }
      } else {
        if (fields.size() != t.header_.size())
          throw std::runtime_error(name + ":" + std::to_string(record_line) + ": expected " +
                                   std::to_string(t.header_.size()) + " fields (as the header), found " +
                                   std::to_string(fields.size()));
        t.rows_.push_back(fields);
        t.lines_.push_back(record_line);
      }
    }
    fields.clear();
    field_started = false;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (ch == '\n') ++line;
        field += ch;
      }
      continue;
    }
    if (ch == '"' && !field_started) {
      quoted = true;
      field_started = true;
    } else if (ch == ',') {
      fields.push_back(field);
      field.clear();
      field_started = false;
    } else if (ch == '\n') {
      end_record();
      ++line;
      record_line = line;
    } else if (ch != '\r') {
      field += ch;
      field_started = true;
    }
  }
  if (quoted) throw std::runtime_error(name + ":" + std::to_string(record_line) + ": unterminated quote");
  if (!field.empty() || !fields.empty()) end_record();
  if (t.header_.empty()) throw std::runtime_error(name + ": empty file (expected a header line)");
  return t;
}

int CsvTable::column(std::initializer_list<const char*> names) const {
  for (const char* n : names)
    for (size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == n) return static_cast<int>(i);
  return -1;
}

namespace {
std::string trimmed(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}
std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

double CsvTable::number(size_t row, int col) const {
  const std::string f = trimmed(rows_.at(row).at(static_cast<size_t>(col)));
  double v = 0;
  const char* b = f.data();
  const char* e = f.data() + f.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  if (f.empty() || r.ec != std::errc() || r.ptr != e) {
    const std::string lf = lower(f);
    if (lf == "nan") return std::nan("");
    throw std::runtime_error(name_ + ":" + std::to_string(lines_[row]) + ": column '" +
                             header_[static_cast<size_t>(col)] + "': expected a number, found '" + f + "'");
  }
  return v;
}

long long CsvTable::integer(size_t row, int col) const {
  const std::string f = trimmed(rows_.at(row).at(static_cast<size_t>(col)));
  long long v = 0;
  auto r = std::from_chars(f.data(), f.data() + f.size(), v);
  if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size())
    throw std::runtime_error(name_ + ":" + std::to_string(lines_[row]) + ": column '" +
                             header_[static_cast<size_t>(col)] + "': expected an integer, found '" + f + "'");
  return v;
}

// ---- particles ---------------------------------------------------------------------------------
namespace {

Fate parse_fate(const std::string& text) {
  const std::string f = lower(trimmed(text));
  // run.hpp leaves the spelling open ("accept", "accept_hopper", ...): match by word.
  if (f.find("reject") != std::string::npos) return Fate::Reject;
  if (f.find("accept") != std::string::npos) return Fate::Accept;
  if (f.find("lost") != std::string::npos) return Fate::Lost;
  return Fate::Unsettled;
}

bool parse_bool(const CsvTable& t, size_t row, int col) {
  const std::string f = lower(trimmed(t.rows()[row][static_cast<size_t>(col)]));
  if (f == "1" || f == "true" || f == "yes") return true;
  if (f == "0" || f == "false" || f == "no") return false;
  throw std::runtime_error(t.name() + ":" + std::to_string(t.line_of(row)) + ": column '" +
                           t.header()[static_cast<size_t>(col)] + "': expected 0/1 or true/false, found '" +
                           f + "'");
}

long long json_count(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) return 0;
  const json& v = j.at(key);
  if (!v.is_number()) throw std::runtime_error(file + ": '" + key + "' is not a number");
  return v.get<long long>();
}

}  // namespace

Counts counts_from_particles(const std::vector<ParticleOutcome>& particles) {
  Counts c;
  for (const auto& p : particles) {
    // results.json's "lost" is every particle in neither hopper: lost or still in flight.
    if (p.fate == Fate::Accept) {
      ++(p.eject ? c.fp : c.tp);
    } else if (p.fate == Fate::Reject) {
      ++(p.eject ? c.tn : c.fn);
    } else {
      ++c.lost;
    }
  }
  return c;
}

RunData load_run(const RunRef& ref) {
  RunData r;
  r.ref = ref;
  const std::string results_path = (fs::path(ref.dir) / "results.json").string();
  json j;
  try {
    j = json::parse(io::read_file(results_path));
  } catch (const json::exception& e) {
    throw std::runtime_error(results_path + ": not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("counts") || !j["counts"].is_object())
    throw std::runtime_error(results_path + ": expected an object with \"counts\" (see run.hpp)");
  auto counts_of = [&](const json& c) {
    Counts n;
    n.tp = json_count(c, "tp", results_path);
    n.fn = json_count(c, "fn", results_path);
    n.tn = json_count(c, "tn", results_path);
    n.fp = json_count(c, "fp", results_path);
    n.lost = json_count(c, "lost", results_path);
    return n;
  };
  r.counts = counts_of(j["counts"]);
  if (j.contains("steady") && j["steady"].is_object() && j["steady"].contains("counts")) {
    r.steady_counts = counts_of(j["steady"]["counts"]);
    const json& w = j["steady"].value("window_s", json::array());
    if (w.is_array() && w.size() == 2 && w[0].is_number() && w[1].is_number())
      r.steady_window_s = {w[0].get<double>(), w[1].get<double>()};
  }
  if (j.contains("simulated_s") && j["simulated_s"].is_number()) r.simulated_s = j["simulated_s"];
  if (j.contains("wall_s") && j["wall_s"].is_object() && j["wall_s"].contains("total") &&
      j["wall_s"]["total"].is_number())
    r.wall_total_s = j["wall_s"]["total"];
  if (j.contains("activations") && j["activations"].is_object()) {
    r.activations_issued = json_count(j["activations"], "issued", results_path);
    r.activations_executed = json_count(j["activations"], "executed", results_path);
    r.activations_blocked = json_count(j["activations"], "blocked", results_path);
  }
  if (j.contains("algorithm_statistics") && j["algorithm_statistics"].is_object())
    for (const auto& [k, v] : j["algorithm_statistics"].items())
      if (v.is_number()) r.algorithm_statistics.emplace_back(k, v.get<double>());
  if (j.contains("algorithm") && j["algorithm"].is_string() && j["algorithm"] != ref.algorithm)
    r.notes.push_back(results_path + " says algorithm '" + j["algorithm"].get<std::string>() +
                      "', its folder says '" + ref.algorithm + "'");
  if (j.contains("seed") && j["seed"].is_number_unsigned() &&
      j["seed"].get<std::uint64_t>() != ref.seed)
    r.notes.push_back(results_path + " says seed " + std::to_string(j["seed"].get<std::uint64_t>()) +
                      ", its folder says " + std::to_string(ref.seed));

  const std::string particles_path = (fs::path(ref.dir) / "particles.csv").string();
  if (!fs::exists(particles_path)) {
    r.notes.push_back(particles_path + " is missing: no paired test for this run");
    return r;
  }
  const CsvTable t = CsvTable::read(particles_path);
  const int c_id = t.column({"id", "particle_id"});
  const int c_eject = t.column({"eject", "should_eject"});
  const int c_fate = t.column({"fate"});
  const int c_class = t.column({"class", "class_name"});
  if (c_id < 0 || c_eject < 0 || c_fate < 0)
    throw std::runtime_error(particles_path + ":1: expected columns id, eject and fate in the header");
  r.particles.reserve(t.rows().size());
  for (size_t i = 0; i < t.rows().size(); ++i) {
    ParticleOutcome p;
    p.id = t.integer(i, c_id);
    p.eject = parse_bool(t, i, c_eject);
    p.fate = parse_fate(t.rows()[i][static_cast<size_t>(c_fate)]);
    if (c_class >= 0) p.class_name = trimmed(t.rows()[i][static_cast<size_t>(c_class)]);
    r.particles.push_back(std::move(p));
  }
  std::sort(r.particles.begin(), r.particles.end(),
            [](const ParticleOutcome& a, const ParticleOutcome& b) { return a.id < b.id; });
  for (size_t i = 1; i < r.particles.size(); ++i)
    if (r.particles[i].id == r.particles[i - 1].id)
      throw std::runtime_error(particles_path + ": particle id " + std::to_string(r.particles[i].id) +
                               " appears twice");
  r.particle_counts = counts_from_particles(r.particles);
  if (!(r.particle_counts == r.counts))
    r.notes.push_back(ref.dir + ": counts in particles.csv (tp " + std::to_string(r.particle_counts.tp) +
                      ", fn " + std::to_string(r.particle_counts.fn) + ", tn " +
                      std::to_string(r.particle_counts.tn) + ", fp " +
                      std::to_string(r.particle_counts.fp) + ", lost " +
                      std::to_string(r.particle_counts.lost) + ") differ from results.json");
  return r;
}

std::vector<RunRef> discover_runs(const std::string& dir) {
  std::vector<RunRef> runs;
  if (!fs::is_directory(dir)) throw std::invalid_argument("'" + dir + "' is not a folder");
  for (const auto& s : fs::directory_iterator(dir)) {
    if (!s.is_directory()) continue;
    for (const auto& a : fs::directory_iterator(s.path())) {
      if (!a.is_directory()) continue;
      for (const auto& k : fs::directory_iterator(a.path())) {
        const std::string name = k.path().filename().string();
        if (!k.is_directory() || name.rfind("seed", 0) != 0) continue;
        if (!fs::exists(k.path() / "results.json")) continue;
        const std::string digits = name.substr(4);
        if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
        runs.push_back({s.path().filename().string(), a.path().filename().string(),
                        std::stoull(digits), k.path().string()});
      }
    }
  }
  std::sort(runs.begin(), runs.end(), [](const RunRef& x, const RunRef& y) {
    return std::tie(x.scenario, x.algorithm, x.seed) < std::tie(y.scenario, y.algorithm, y.seed);
  });
  return runs;
}

}  // namespace sortsim::analysis::report
