// sortsim compare SCENARIO... : every algorithm on identical particle streams, then the report.
//
// The runs go through sorter::run_scenario in this process, one after the other. Each run already
// uses both cores (OpenMP), so running two at once would not finish sooner, and results are
// bit-identical only for a fixed thread count. In-process runs also share one set of loaded
// libraries and need no second copy of the option parsing; a failed run raises an exception that
// is reported, and the runs finished before it still get their report. (For many cases in
// parallel processes or under MPI/Slurm, use `sortsim sweep`.)
#include "checks.hpp"
#include "command.hpp"

#include "sortsim/core/io.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/analysis/report.hpp"
#include "sortsim/sorter/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

namespace sortsim::app {

// Shared with cmd_sweep.cpp (declared there too): "K" -> 1..K, "a,b,c" -> those seeds.
std::vector<std::uint64_t> parse_seed_list(const std::string& text);
std::vector<std::string> parse_algorithm_list(const std::string& text);

std::vector<std::uint64_t> parse_seed_list(const std::string& text) {
  auto number = [&](const std::string& s) -> std::uint64_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
      throw std::invalid_argument("--seeds '" + text +
                                  "': expected a count K (seeds 1..K) or a list of seeds 1,5,9");
    return std::stoull(s);
  };
  std::vector<std::uint64_t> seeds;
  if (text.find(',') == std::string::npos) {
    const std::uint64_t k = number(text);
    if (k == 0 || k > 10000) throw std::invalid_argument("--seeds " + text + ": expected 1 to 10000");
    for (std::uint64_t s = 1; s <= k; ++s) seeds.push_back(s);
    return seeds;
  }
  std::set<std::uint64_t> seen;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::uint64_t s = number(text.substr(start, end - start));
    if (!seen.insert(s).second) throw std::invalid_argument("--seeds " + text + ": seed " + text.substr(start, end - start) + " twice");
    seeds.push_back(s);
    start = end + 1;
  }
  return seeds;
}

std::vector<std::string> parse_algorithm_list(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return sorter::AlgorithmRegistry::names();
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string name = canonical_name(text.substr(start, end - start));
    sorter::AlgorithmRegistry::get(name);  // throws listing the valid names
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw std::invalid_argument("--algorithms " + text + ": '" + name + "' twice");
    out.push_back(name);
    start = end + 1;
  }
  return out;
}

namespace {

namespace fs = std::filesystem;

struct Options {
  std::vector<std::string> scenarios;
  std::string algorithms, seeds = "1", out, report_dir;
  std::vector<std::string> overrides;
  double duration = -1;
  bool force = false;
};

void print_summary(const analysis::report::Comparison& c) {
  for (const auto& sc : c.scenarios)
    for (const auto& a : sc.algorithms) {
      auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
      std::printf("{\"scenario\": \"%s\", \"algorithm\": \"%s\", \"seeds\": %zu, \"tnr\": %s, "
                  "\"tnr_ci95\": [%s, %s], \"tpr\": %s, \"tpr_ci95\": [%s, %s]}\n",
                  sc.name.c_str(), a.algorithm.c_str(), a.seeds.size(), num(a.tnr.rate).c_str(),
                  num(a.tnr.lo).c_str(), num(a.tnr.hi).c_str(), num(a.tpr.rate).c_str(),
                  num(a.tpr.lo).c_str(), num(a.tpr.hi).c_str());
    }
}

void run_compare(const Options& o) {
  using analysis::report::RunRef;
  if (!o.report_dir.empty()) {
    if (!o.scenarios.empty() || !o.out.empty())
      throw std::invalid_argument("--report DIR rebuilds the report from the runs in DIR; give no "
                                  "scenarios and no --out with it");
    const auto runs = analysis::report::discover_runs(o.report_dir);
    if (runs.empty())
      throw std::invalid_argument("no runs in '" + o.report_dir +
                                  "' (expected <scenario>/<algorithm>/seed<k>/results.json)");
    const auto c = analysis::report::write_comparison(o.report_dir, runs);
    print_summary(c);
    info("report: " + (fs::path(o.report_dir) / "report.html").string());
    return;
  }
  if (o.scenarios.empty()) throw std::invalid_argument("give at least one scenario file");
  if (o.out.empty()) throw std::invalid_argument("--out DIR is required");
  const auto algorithms = parse_algorithm_list(o.algorithms);
  const auto seeds = parse_seed_list(o.seeds);
  std::set<std::string> names;
  for (const auto& s : o.scenarios) {
    if (!fs::is_regular_file(s)) throw std::invalid_argument("scenario file '" + s + "' not found");
    const std::string name = fs::path(s).stem().string();
    if (!names.insert(name).second)
      throw std::invalid_argument("two scenarios named '" + name + "': their run folders would clash");
  }
  io::prepare_output_dir(o.out, o.force);

  std::vector<RunRef> done;
  const size_t total = o.scenarios.size() * algorithms.size() * seeds.size();
  const auto t0 = std::chrono::steady_clock::now();
  std::string failure;
  for (const auto& scenario : o.scenarios) {
    const std::string name = fs::path(scenario).stem().string();
    // Seeds outermost within a scenario, algorithms inner: a partial comparison then still has
    // every algorithm on the same streams.
    for (auto seed : seeds)
      for (const auto& alg : algorithms) {
        if (!failure.empty()) break;
        RunRef ref{name, alg, seed, (fs::path(o.out) / name / alg / ("seed" + std::to_string(seed))).string()};
        const double elapsed = wall_seconds_since(t0);
        std::string eta;
        if (!done.empty()) {
          const double left = elapsed / done.size() * (total - done.size());
          eta = ", about " + std::to_string(static_cast<long>(left / 60 + 0.5)) + " min left";
        }
        info("compare: run " + std::to_string(done.size() + 1) + "/" + std::to_string(total) + ": " +
             name + " " + alg + " seed " + std::to_string(seed) + eta);
        sorter::RunOptions ro;
        ro.scenario_path = scenario;
        ro.overrides = o.overrides;
        ro.algorithm = alg;
        if (o.duration > 0) ro.duration = o.duration;
        ro.seed = seed;
        ro.out_dir = ref.dir;
        ro.force = o.force;
        try {
          if (sorter::run_scenario(ro).interrupted)
            throw std::runtime_error("stopped on request (continue it with sortsim run --resume " +
                                     ref.dir + ")");
          done.push_back(ref);
        } catch (const std::exception& e) {
          failure = name + " " + alg + " seed " + std::to_string(seed) + ": " + e.what();
        }
      }
  }
  if (!done.empty()) {
    const auto c = analysis::report::write_comparison(o.out, done);
    print_summary(c);
    info("report: " + (fs::path(o.out) / "report.html").string());
  }
  if (!failure.empty())
    throw std::runtime_error("run failed, comparison stopped (report of the " + std::to_string(done.size()) +
                             " finished runs written): " + failure);
}

void setup(CLI::App& sub) {
  static Options o;
  sub.add_option("scenarios", o.scenarios, "Scenario files (each gets its own folder, named by stem)");
  sub.add_option("--algorithms", o.algorithms,
                 "Comma-separated algorithms (default: all registered: " +
                     check::joined(sorter::AlgorithmRegistry::names()) + ")");
  sub.add_option("--seeds", o.seeds, "K for seeds 1..K, or a list 1,5,9 (default 1)");
  sub.add_option("--duration", o.duration, "Simulated seconds of feeding for every run")
      ->check(check::positive());
  sub.add_option("--set", o.overrides, "Override a scenario value in every run (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub.add_option("--out", o.out, "Output folder: <scenario>/<algorithm>/seed<k>/, comparison.json, report.html");
  sub.add_flag("--force", o.force, "Write into an existing, non-empty output folder");
  sub.add_option("--report", o.report_dir,
                 "Only rebuild comparison.json and report.html from the runs already in this folder");
  sub.callback([] {
    run_guarded("compare", [] {
      stop_on_sigterm();
      run_compare(o);
    });
  });
}

const bool registered = register_command(
    {"compare",
     "Run every algorithm on identical particle streams (same scenario and seed) and write "
     "comparison.json and report.html: TNR/TPR with intervals beside the paper's Table 2, paired "
     "tests, activations, flight paths, camera frames",
     setup, 30});

}  // namespace
}  // namespace sortsim::app
