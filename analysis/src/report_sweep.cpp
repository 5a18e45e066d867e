// Sweeps: the grid of cases, its plan file, and the gathered table and plot.
#include "sortsim/core/config.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/analysis/report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

namespace sortsim::analysis::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool to_number(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  return !s.empty() && r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

// "start:stop:step" -> the values, inclusive of stop where the step lands on it.
std::vector<std::string> expand_range(const std::string& text, const std::string& key) {
  const auto a = text.find(':'), b = text.find(':', a + 1);
  double lo, hi, step;
  if (b == std::string::npos || text.find(':', b + 1) != std::string::npos ||
      !to_number(trim(text.substr(0, a)), lo) || !to_number(trim(text.substr(a + 1, b - a - 1)), hi) ||
      !to_number(trim(text.substr(b + 1)), step))
    throw std::invalid_argument("--grid " + key + "=" + text +
                                ": expected a list v1,v2,... or a range start:stop:step");
  if (!(step > 0) || hi < lo)
    throw std::invalid_argument("--grid " + key + "=" + text + ": expected step > 0 and stop >= start");
  const double n = std::floor((hi - lo) / step + 1e-9);
  if (n > 10000) throw std::invalid_argument("--grid " + key + "=" + text + ": more than 10000 values");
  std::vector<std::string> out;
  for (int i = 0; i <= static_cast<int>(n); ++i) {
    // Round to 12 significant digits so 0.1 + 2*0.1 is written 0.3, not 0.30000000000000004.
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", lo + i * step);
    out.push_back(buf);
  }
  return out;
}

std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == '=' ||
            c == '_')
               ? c
               : '_';
  return out;
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& text) {
  const auto eq = text.find('=');
  SweepAxis axis;
  axis.key = trim(eq == std::string::npos ? text : text.substr(0, eq));
  if (eq == std::string::npos || axis.key.empty())
    throw std::invalid_argument("--grid '" + text + "': expected key.path=v1,v2,... (e.g. "
                                "feeder.mass_flow=0.1,0.3,0.5)");
  for (char c : axis.key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      throw std::invalid_argument("--grid '" + text + "': the key '" + axis.key +
                                  "' may hold only letters, digits, '_', '-' and '.'");
  const std::string rest = text.substr(eq + 1);
  // Commas inside [..], {..} or quotes belong to one YAML value.
  int depth = 0;
  char quote = 0;
  std::string cur;
  std::vector<std::string> parts;
  for (char c : rest) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  parts.push_back(trim(cur));
  if (depth != 0 || quote)
    throw std::invalid_argument("--grid '" + text + "': unbalanced brackets or quotes");
  for (const auto& p : parts) {
    if (p.empty()) throw std::invalid_argument("--grid '" + text + "': an empty value");
    if (parts.size() == 1 && p.find(':') != std::string::npos && p.front() != '[' && p.front() != '"') {
      axis.values = expand_range(p, axis.key);
      return axis;
    }
    axis.values.push_back(p);
  }
  return axis;
}

SweepPlan make_sweep_plan(const std::string& scenario_path, const std::vector<SweepAxis>& axes,
                          const std::vector<std::string>& common_overrides,
                          const std::vector<std::string>& algorithms,
                          const std::vector<std::uint64_t>& seeds, std::optional<double> duration) {
  if (axes.empty()) throw std::invalid_argument("sweep: give at least one --grid key=v1,v2,...");
  if (algorithms.empty()) throw std::invalid_argument("sweep: no algorithms");
  if (seeds.empty()) throw std::invalid_argument("sweep: no seeds");
  for (size_t i = 0; i < axes.size(); ++i)
    for (size_t j = i + 1; j < axes.size(); ++j)
      if (axes[i].key == axes[j].key)
        throw std::invalid_argument("sweep: --grid " + axes[i].key + " given twice");
  SweepPlan plan;
  plan.scenario_path = fs::absolute(scenario_path).lexically_normal().string();
  plan.axes = axes;
  plan.common_overrides = common_overrides;
  plan.algorithms = algorithms;
  plan.seeds = seeds;
  plan.duration = duration;
  size_t points = 1;
  for (const auto& a : axes) points *= a.values.size();
  if (points * seeds.size() * algorithms.size() > 100000)
    throw std::invalid_argument("sweep: more than 100000 cases; narrow the grid");
  for (size_t p = 0; p < points; ++p) {
    // First axis slowest: point p's index along axis k.
    std::vector<std::string> point;
    size_t rem = p, stride = points;
    for (const auto& a : axes) {
      stride /= a.values.size();
      point.push_back(a.values[rem / stride]);
      rem %= stride;
    }
    std::string label;
    for (size_t k = 0; k < axes.size(); ++k)
      label += (k ? "," : "") + axes[k].key + "=" + point[k];
    char idx[32];
    std::snprintf(idx, sizeof idx, "p%03zu_", p);
    for (auto seed : seeds)
      for (const auto& alg : algorithms) {
        SweepCase c;
        c.index = static_cast<int>(plan.cases.size());
        c.overrides = common_overrides;
        for (size_t k = 0; k < axes.size(); ++k) c.overrides.push_back(axes[k].key + "=" + point[k]);
        c.point = point;
        c.algorithm = alg;
        c.seed = seed;
        c.dir = (fs::path("runs") / (idx + sanitize(label)) / sanitize(alg) / ("seed" + std::to_string(seed)))
                    .string();
        plan.cases.push_back(std::move(c));
      }
  }
  return plan;
}

std::string sweep_plan_json(const SweepPlan& plan) {
  json j;
  j["format"] = "sortsim-sweep-plan-1";
  j["scenario"] = plan.scenario_path;
  json axes = json::array();
  for (const auto& a : plan.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  j["axes"] = axes;
  j["set"] = plan.common_overrides;
  j["algorithms"] = plan.algorithms;
  j["seeds"] = plan.seeds;
  j["duration"] = plan.duration ? json(*plan.duration) : json(nullptr);
  json cases = json::array();
  for (const auto& c : plan.cases)
    cases.push_back({{"index", c.index}, {"overrides", c.overrides}, {"point", c.point},
                     {"algorithm", c.algorithm}, {"seed", c.seed}, {"dir", c.dir}});
  j["cases"] = cases;
  return j.dump(1) + "\n";
}

SweepPlan sweep_plan_from_json(const std::string& text, const std::string& file) {
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "sortsim-sweep-plan-1")
      throw std::runtime_error("not a sweep plan (format is not sortsim-sweep-plan-1)");
    SweepPlan p;
    p.scenario_path = j.at("scenario").get<std::string>();
    for (const auto& a : j.at("axes"))
      p.axes.push_back({a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    p.common_overrides = j.at("set").get<std::vector<std::string>>();
    p.algorithms = j.at("algorithms").get<std::vector<std::string>>();
    p.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    if (!j.at("duration").is_null()) p.duration = j.at("duration").get<double>();
    for (const auto& c : j.at("cases")) {
      SweepCase sc;
      sc.index = c.at("index").get<int>();
      sc.overrides = c.at("overrides").get<std::vector<std::string>>();
      sc.point = c.at("point").get<std::vector<std::string>>();
      sc.algorithm = c.at("algorithm").get<std::string>();
      sc.seed = c.at("seed").get<std::uint64_t>();
      sc.dir = c.at("dir").get<std::string>();
      if (sc.index != static_cast<int>(p.cases.size()))
        throw std::runtime_error("case indices are not 0, 1, 2, ...");
      p.cases.push_back(std::move(sc));
    }
    return p;
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": not a valid sweep plan: " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

SweepResult gather_sweep(const std::string& dir, const SweepPlan& plan) {
  SweepResult res;
  res.plan = plan;
  int steady_cases = 0, whole_cases = 0;
  std::map<std::pair<std::vector<std::string>, std::string>, size_t> row_of;
  for (const auto& c : plan.cases) {
    auto key = std::make_pair(c.point, c.algorithm);
    auto it = row_of.find(key);
    if (it == row_of.end()) {
      it = row_of.emplace(key, res.rows.size()).first;
      SweepRow r;
      r.point = c.point;
      r.algorithm = c.algorithm;
      res.rows.push_back(r);
    }
    SweepRow& row = res.rows[it->second];
    const fs::path run = fs::path(dir) / c.dir;
    if (!fs::exists(run / "results.json")) {
      std::string why = "no results.json";
      if (fs::exists(run / "error.txt")) why = trim(io::read_file((run / "error.txt").string()));
      res.failed_cases.push_back(c.dir + ": " + why);
      ++row.seeds_failed;
      continue;
    }
    try {
      const RunData d = load_run({"", c.algorithm, c.seed, run.string()});
      // The steady part when the run counted one (output.steady_window), else the whole run.
      if (d.steady_counts) {
        row.counts += *d.steady_counts;
        const std::string text = "[" + config::format_double(d.steady_window_s[0]) + ", " +
                                 config::format_double(d.steady_window_s[1]) + "] s";
        if (std::find(res.steady_windows.begin(), res.steady_windows.end(), text) == res.steady_windows.end())
          res.steady_windows.push_back(text);
        steady_cases++;
      } else {
        row.counts += d.counts;
        whole_cases++;
      }
      ++row.seeds_done;
    } catch (const std::exception& e) {
      res.failed_cases.push_back(c.dir + ": " + e.what());
      ++row.seeds_failed;
    }
  }
  res.mixed_counting = steady_cases > 0 && whole_cases > 0;
  for (auto& r : res.rows) {
    r.tnr = wilson_interval(r.counts.tn, r.counts.tn + r.counts.fp);
    r.tpr = wilson_interval(r.counts.tp, r.counts.tp + r.counts.fn);
  }
  return res;
}

namespace {
std::string num(double v) { return std::isfinite(v) ? config::format_double(v) : ""; }
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

void write_sweep_outputs(const std::string& dir, const SweepResult& r) {
  std::ostringstream csv;
  for (const auto& a : r.plan.axes) csv << csv_field(a.key) << ",";
  csv << "algorithm,seeds_done,seeds_failed,tp,fn,tn,fp,lost,tnr,tnr_lo,tnr_hi,tpr,tpr_lo,tpr_hi\n";
  json rows = json::array();
  for (const auto& row : r.rows) {
    for (const auto& v : row.point) csv << csv_field(v) << ",";
    const Counts& c = row.counts;
    csv << csv_field(row.algorithm) << "," << row.seeds_done << "," << row.seeds_failed << "," << c.tp << ","
        << c.fn << "," << c.tn << "," << c.fp << "," << c.lost << "," << num(row.tnr.rate) << ","
        << num(row.tnr.lo) << "," << num(row.tnr.hi) << "," << num(row.tpr.rate) << "," << num(row.tpr.lo)
        << "," << num(row.tpr.hi) << "\n";
    json point = json::object();
    for (size_t k = 0; k < r.plan.axes.size(); ++k) point[r.plan.axes[k].key] = row.point[k];
    rows.push_back({{"point", point},
                    {"algorithm", row.algorithm},
                    {"seeds_done", row.seeds_done},
                    {"seeds_failed", row.seeds_failed},
                    {"counts", {{"tp", c.tp}, {"fn", c.fn}, {"tn", c.tn}, {"fp", c.fp}, {"lost", c.lost}}},
                    {"tnr", row.tnr.rate},
                    {"tnr_ci95", {row.tnr.lo, row.tnr.hi}},
                    {"tpr", row.tpr.rate},
                    {"tpr_ci95", {row.tpr.lo, row.tpr.hi}}});
  }
  json j;
  j["format"] = "sortsim-sweep-1";
  j["scenario"] = r.plan.scenario_path;
  json axes = json::array();
  for (const auto& a : r.plan.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  j["axes"] = axes;
  j["seeds"] = r.plan.seeds;
  j["rows"] = rows;
  j["failed_cases"] = r.failed_cases;
  j["method"] = "TNR/TPR pooled over seeds per grid point and algorithm, 95 % Wilson intervals" +
                std::string(r.steady_windows.empty() ? "; whole runs counted"
                                                     : "; only the particles fed in the steady window counted");
  j["steady_windows"] = r.steady_windows;
  io::write_file_atomic((fs::path(dir) / "sweep.csv").string(), csv.str());
  io::write_file_atomic((fs::path(dir) / "sweep.json").string(), j.dump(2) + "\n");
  io::write_file_atomic((fs::path(dir) / "sweep.html").string(), sweep_html(r));
  if (is_characteristic_sweep(r.plan))
    io::write_file_atomic((fs::path(dir) / "characteristic-curves.svg").string(), characteristic_svg(r));
  if (is_trade_off_sweep(r.plan))
    io::write_file_atomic((fs::path(dir) / "trade-off.svg").string(), standalone_svg({trade_off_plot(r)}));
}

std::string sweep_html(const SweepResult& r) {
  const auto& axes = r.plan.axes;
  // x: the first axis, numeric when every value is a number, else categorical.
  bool numeric = true;
  std::vector<double> xs;
  for (const auto& v : axes.front().values) {
    double x;
    numeric = numeric && to_number(v, x);
    xs.push_back(numeric ? x : 0.0);
  }
  auto x_of = [&](const std::string& v) {
    const auto it = std::find(axes.front().values.begin(), axes.front().values.end(), v);
    const size_t i = static_cast<size_t>(it - axes.front().values.begin());
    return numeric ? xs[i] : static_cast<double>(i);
  };
  // One series per algorithm and combination of the other axes' values.
  std::map<std::string, PlotSeries> tnr, tpr;
  std::vector<std::string> order;
  for (const auto& row : r.rows) {
    std::string name = row.algorithm;
    for (size_t k = 1; k < axes.size(); ++k) name += ", " + axes[k].key + "=" + row.point[k];
    if (!tnr.count(name)) {
      order.push_back(name);
      const size_t ai = static_cast<size_t>(
          std::find(r.plan.algorithms.begin(), r.plan.algorithms.end(), row.algorithm) - r.plan.algorithms.begin());
      const std::string colour = algorithm_colour(row.algorithm, ai);
      const bool dashed = (order.size() - 1) / std::max<size_t>(1, r.plan.algorithms.size()) % 2 == 1;
      tnr[name] = PlotSeries::named(name, colour, dashed);
      tpr[name] = PlotSeries::named(name, colour, dashed);
    }
    for (auto* m : {&tnr, &tpr}) {
      const RateInterval& ri = m == &tnr ? row.tnr : row.tpr;
      PlotSeries& s = (*m)[name];
      s.x.push_back(x_of(row.point.front()));
      s.y.push_back(ri.rate);
      s.lo.push_back(ri.lo);
      s.hi.push_back(ri.hi);
    }
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sortsim sweep</title>\n"
       "<style>body{font-family:system-ui,sans-serif;margin:24px;color:#1d2430;background:#f6f7f9}"
       "table{border-collapse:collapse;background:#fff}th,td{border:1px solid #d6dae1;padding:3px 8px;"
       "text-align:right}th{background:#eef1f5}svg.plot{background:#fff;border:1px solid #d6dae1;"
       "margin:6px 0}"
    << svg_plot_style()
    << ".note{background:#fff3f0;border-left:4px solid #d55e00;padding:6px 10px}</style></head><body>\n"
    << "<h1>Sweep of " << html_escape(fs::path(r.plan.scenario_path).filename().string()) << "</h1>\n<p>Axes: ";
  for (size_t k = 0; k < axes.size(); ++k) {
    h << (k ? "; " : "") << "<b>" << html_escape(axes[k].key) << "</b> = ";
    for (size_t i = 0; i < axes[k].values.size(); ++i) h << (i ? ", " : "") << html_escape(axes[k].values[i]);
  }
  h << ". Seeds: " << r.plan.seeds.size() << ". TNR/TPR pooled over seeds with 95 % Wilson intervals "
    << "(positive = particle that should not be ejected).</p>\n";
  for (const auto& f : r.failed_cases) h << "<p class=\"note\">failed: " << html_escape(f) << "</p>\n";
  if (!r.steady_windows.empty()) {
    h << "<p>Counted: only the particles fed in the steady window";
    for (const auto& w : r.steady_windows) h << " " << html_escape(w);
    h << " (output.steady_window)" << (r.mixed_counting ? "; <b>some cases counted whole runs</b>" : "")
      << ".</p>\n";
  }
  if (is_characteristic_sweep(r.plan)) {
    h << "<h2>Characteristic curves</h2>\n<p>Grey: the published fit of the KIT sorter (quadratic in the "
         "accept and reject mass flows, fitted to 10&ndash;410 g/s and 10&ndash;50 % reject over the steady "
         "part of each run; public KIT-ISAS ControlledRecirculation code), drawn over its own range. Its "
         "machine and algorithm differ from this one: compare the shapes. Bands: 95 % Wilson intervals.</p>\n";
    for (const auto& p : characteristic_plots(r)) h << svg_line_plot(p);
  }
  if (is_trade_off_sweep(r.plan)) {
    h << "<h2>Trade-off</h2>\n<p>Each line runs through the values of " << html_escape(axes.front().key)
      << " in order (labels); up and to the right is better. Error bars: the TNR's 95 % interval.</p>\n"
      << svg_line_plot(trade_off_plot(r));
  }
  for (auto* m : {&tnr, &tpr}) {
    LinePlot p;
    p.title = (m == &tnr ? "TNR" : "TPR") + std::string(" against ") + axes.front().key;
    p.x_label = axes.front().key;
    p.y_label = m == &tnr ? "TNR = TN/(TN+FP)" : "TPR = TP/(TP+FN)";
    p.y_max = 1.0;
    if (!numeric) p.x_tick_labels = axes.front().values;
    p.width_px = 760;
    for (const auto& n : order) p.series.push_back((*m)[n]);
    h << svg_line_plot(p);
  }
  h << "<table id=\"sweep-table\"><thead><tr>";
  for (const auto& a : axes) h << "<th>" << html_escape(a.key) << "</th>";
  h << "<th>algorithm</th><th>seeds</th><th>TN</th><th>FP</th><th>TP</th><th>FN</th><th>lost</th>"
       "<th>TNR [95 %]</th><th>TPR [95 %]</th></tr></thead><tbody>\n";
  auto cell = [](const RateInterval& x) {
    if (!x.trials) return std::string("n/a");
    char b[96];
    std::snprintf(b, sizeof b, "%.3f [%.3f, %.3f]", x.rate, x.lo, x.hi);
    return std::string(b);
  };
  for (const auto& row : r.rows) {
    h << "<tr>";
    for (const auto& v : row.point) h << "<td>" << html_escape(v) << "</td>";
    h << "<td>" << html_escape(row.algorithm) << "</td><td>" << row.seeds_done
      << (row.seeds_failed ? " (+" + std::to_string(row.seeds_failed) + " failed)" : "") << "</td><td>"
      << row.counts.tn << "</td><td>" << row.counts.fp << "</td><td>" << row.counts.tp << "</td><td>"
      << row.counts.fn << "</td><td>" << row.counts.lost << "</td><td>" << cell(row.tnr) << "</td><td>"
      << cell(row.tpr) << "</td></tr>\n";
  }
  h << "</tbody></table>\n</body></html>\n";
  return h.str();
}

}  // namespace sortsim::analysis::report
