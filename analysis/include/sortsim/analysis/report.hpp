// Comparing sorting algorithms on identical particle streams, and the report a person reads.
//
// `sortsim compare` runs every algorithm for each scenario and seed into
//   DIR/<scenario>/<algorithm>/seed<k>/      (a run folder, see run.hpp)
// and then writes, from those folders alone (so `sortsim compare --report DIR` can redo it):
//   DIR/comparison.json   pooled TNR/TPR with Wilson intervals, per-seed figures, paired tests
//   DIR/report.html       one self-contained page (inline CSS and SVG, no scripts, no network)
// `sortsim sweep` runs a scenario over a grid of overrides and gathers one table and plot.
//
// What is read from a run folder (columns are found by name in the header, so extra columns are
// fine and order does not matter):
//   results.json        counts, tnr/tpr, activations, wall_s, simulated_s
//   particles.csv       id, class, eject, fate (accept*/reject*/lost; anything else is "not
//                       settled" and left out of the evaluation), decision
//   activations.csv     nozzle, start_s, duration_s, status
//   trajectories.csv    id (or particle_id), t (t_s/time/time_s), x, y, z (or x_m ...)
//   scenario.resolved.yaml   the machine (splitter, nozzle line) for the side view, through the
//                            reader that sorter/ sets (set_side_view_reader)
//   camera/samples/*.png      camera frames shown in the report
//   **/*forecast*.png         GridSort's forecast; its truth is the same name with "forecast"
//                             replaced by "truth" (or "target")
#pragma once

#include "sortsim/analysis/paired_statistics.hpp"

#include <cstdint>
#include <initializer_list>
#include <map>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sortsim::analysis::report {

// One run of one algorithm on one scenario and seed.
struct RunRef {
  std::string scenario;  // short name (file stem): "s1", "demo"
  std::string algorithm;
  std::uint64_t seed = 0;
  std::string dir;       // the run folder
};

struct Counts {
  long long tp = 0, fn = 0, tn = 0, fp = 0;
  long long lost = 0;  // in neither hopper at the end: lost from the domain or still in flight
  Counts& operator+=(const Counts& o);
  bool operator==(const Counts& o) const;
};

// Fate of a particle as the evaluation sees it.
enum class Fate { Accept, Reject, Lost, Unsettled };

struct ParticleOutcome {
  long long id = 0;
  std::string class_name;
  bool eject = false;  // of a class to be ejected (a "negative" in the paper's terms)
  Fate fate = Fate::Unsettled;
  bool evaluated() const { return fate == Fate::Accept || fate == Fate::Reject; }
  bool correct() const { return eject ? fate == Fate::Reject : fate == Fate::Accept; }
};

// results.json of a run, and what particles.csv says.
struct RunData {
  RunRef ref;
  Counts counts;                 // from results.json
  // results.json's `steady` part (output.steady_window), if the run counted one.
  std::optional<Counts> steady_counts;
  std::array<double, 2> steady_window_s{0.0, 0.0};
  double simulated_s = 0.0;
  double wall_total_s = 0.0;
  long long activations_issued = 0, activations_executed = 0, activations_blocked = 0;
  std::vector<std::pair<std::string, double>> algorithm_statistics;  // results.json, if any
  std::vector<ParticleOutcome> particles;  // sorted by id
  Counts particle_counts;        // recounted from particles.csv
  std::vector<std::string> notes;  // inconsistencies found while reading
};

// Reads results.json and particles.csv of a run folder. Throws std::runtime_error naming the file,
// line and column for unreadable input.
RunData load_run(const RunRef& ref);
Counts counts_from_particles(const std::vector<ParticleOutcome>& particles);

// Finds DIR/<scenario>/<algorithm>/seed<k>/results.json (what `sortsim compare` writes).
std::vector<RunRef> discover_runs(const std::string& dir);

struct SeedResult {
  std::uint64_t seed = 0;
  Counts counts;
  RateInterval tnr, tpr;
  double simulated_s = 0.0, wall_total_s = 0.0;
  long long activations_executed = 0, activations_blocked = 0;
  std::string dir;
};

struct AlgorithmSummary {
  std::string algorithm;
  std::vector<SeedResult> seeds;
  Counts pooled;                 // summed over seeds
  RateInterval tnr, tpr;         // Wilson 95 % on the pooled counts
  std::optional<double> paper_tnr, paper_tpr;  // Table 2 of the GridSort paper, where it has them
  long long activations_issued = 0, activations_executed = 0, activations_blocked = 0;
  std::vector<std::pair<std::string, double>> statistics;  // the algorithm's own, first seed
};

// Paired comparison of two algorithms over the particles that both evaluated, pooled over seeds.
struct PairedResult {
  std::string a, b;
  std::string metric;   // "tnr" (reject-class particles), "tpr" (accept-class), "accuracy" (all)
  PairedComparison stats;
  long long unmatched = 0;  // particles evaluated by only one of the two (lost/unsettled in the other)
};

struct ScenarioComparison {
  std::string name;
  std::vector<std::uint64_t> seeds;
  std::vector<AlgorithmSummary> algorithms;  // in the order given
  std::vector<PairedResult> paired;          // every pair (i < j), metrics tnr, tpr, accuracy
  std::vector<std::string> notes;
};

struct Comparison {
  std::vector<ScenarioComparison> scenarios;
  std::vector<RunRef> runs;
  std::string method;
};

// The paper's Table 2 values for (algorithm, scenario), if it has them.
std::optional<std::pair<double, double>> paper_table2(const std::string& algorithm,
                                                      const std::string& scenario);

// Loads every run and computes the table and the paired tests. Runs of one scenario and seed must
// have the same particle ids (identical streams); where they do not, a note says so.
Comparison build_comparison(const std::vector<RunRef>& runs);
std::string comparison_json(const Comparison& c);  // pretty-printed JSON
std::string report_html(const Comparison& c);      // self-contained page
// Writes DIR/comparison.json and DIR/report.html (atomically).
Comparison write_comparison(const std::string& dir, const std::vector<RunRef>& runs);

// ---- sweeps ----------------------------------------------------------------------------------
struct SweepAxis {
  std::string key;                  // scenario key path, e.g. "feeder.mass_flow"
  std::vector<std::string> values;  // YAML values as given
};
// Parses "key=v1,v2,..." (a value may be a YAML flow sequence "[0,0,1]": commas inside brackets
// do not split). Throws std::invalid_argument with what was expected.
SweepAxis parse_sweep_axis(const std::string& text);

struct SweepCase {
  int index = 0;
  std::vector<std::string> overrides;  // "key=value" for every axis (plus the common --set ones)
  std::vector<std::string> point;      // the axis values of this case, one per axis
  std::string algorithm;
  std::uint64_t seed = 0;
  std::string dir;                     // relative to the sweep folder
};

struct SweepPlan {
  std::string scenario_path;
  std::vector<SweepAxis> axes;
  std::vector<std::string> common_overrides;
  std::vector<std::string> algorithms;
  std::vector<std::uint64_t> seeds;
  std::optional<double> duration;
  std::vector<SweepCase> cases;  // grid (first axis slowest) x seeds x algorithms
};

SweepPlan make_sweep_plan(const std::string& scenario_path, const std::vector<SweepAxis>& axes,
                          const std::vector<std::string>& common_overrides,
                          const std::vector<std::string>& algorithms,
                          const std::vector<std::uint64_t>& seeds, std::optional<double> duration);
std::string sweep_plan_json(const SweepPlan& plan);
SweepPlan sweep_plan_from_json(const std::string& text, const std::string& file);

// One row per (grid point, algorithm), pooled over seeds. Cases without results.json count as
// failed and are listed.
struct SweepRow {
  std::vector<std::string> point;
  std::string algorithm;
  Counts counts;
  RateInterval tnr, tpr;
  int seeds_done = 0, seeds_failed = 0;
};
struct SweepResult {
  SweepPlan plan;
  std::vector<SweepRow> rows;
  std::vector<std::string> failed_cases;  // "case dir: reason"
  // The steady windows the counts come from (results.json's `steady`, output.steady_window), as
  // "[a, b] s", one per distinct window; empty: whole runs were counted.
  std::vector<std::string> steady_windows;
  bool mixed_counting = false;  // some cases counted steady, others whole
};
SweepResult gather_sweep(const std::string& dir, const SweepPlan& plan);
// DIR/sweep.csv, DIR/sweep.json, DIR/sweep.html (TNR/TPR against the first axis per algorithm).
void write_sweep_outputs(const std::string& dir, const SweepResult& result);
std::string sweep_html(const SweepResult& result);


// ---- building blocks shared by the report and the sweep page --------------------------------
// A CSV file read whole; fields may be quoted ("a,b" and "" escapes). Columns are looked up by
// name, with aliases, so writers may add columns or reorder them.
class CsvTable {
 public:
  static CsvTable read(const std::string& path);  // throws naming file and line
  static CsvTable parse(const std::string& text, const std::string& name);
  // Index of the first header name in `names` that exists; -1 if none.
  int column(std::initializer_list<const char*> names) const;
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<std::vector<std::string>>& rows() const { return rows_; }
  const std::string& name() const { return name_; }
  // Field (row, col) as a number; throws "file:line: column 'x': expected a number, found '...'".
  double number(size_t row, int col) const;
  long long integer(size_t row, int col) const;
  int line_of(size_t row) const { return lines_[row]; }

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

std::string html_escape(const std::string& text);

// A plot of y against x with one series per name and vertical interval bars (an SVG element).
struct PlotSeries {
  static PlotSeries named(std::string name, std::string colour, bool dashed = false) {
    PlotSeries s;
    s.name = std::move(name);
    s.colour = std::move(colour);
    s.dashed = dashed;
    return s;
  }
  std::string name;
  std::string colour;  // CSS colour
  std::vector<double> x, y, lo, hi;  // lo/hi may be empty
  bool dashed = false;
  std::string dash;      // stroke-dasharray, overrides `dashed` when not empty ("2,3": dotted)
  bool band = false;     // lo/hi as a shaded band instead of error bars
  bool markers = true;   // a dot at each point (off for dense reference curves)
  std::vector<std::string> point_labels;  // written beside each dot when not empty
};
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::optional<double> y_min, y_max;  // fixed axis range (default: from the data)
  std::vector<std::string> x_tick_labels;  // categorical x (x = 0, 1, ...) when not empty
  int width_px = 640, height_px = 360;
  int legend_px = 170;  // room on the right for the legend
};
std::string svg_line_plot(const LinePlot& plot);
// The CSS the plots' classes need (plot area, grid, axes, ticks, legend), for a page or an SVG file.
std::string svg_plot_style();
// Plots stacked in one self-contained SVG file (white background, its own style).
std::string standalone_svg(const std::vector<LinePlot>& plots);

// Characteristic curves: a sweep whose first axis is feeder.mass_flow (and, optionally, an axis
// feeder.reject_fraction). TPR and TNR against mass flow in g/s, a line and 95 % band per algorithm
// and fraction, and the KIT sorter's published fit per fraction (kit_characteristic_*: qp, qn the
// accept and reject mass flows in g/s). write_sweep_outputs also writes DIR/characteristic-curves.svg.
bool is_characteristic_sweep(const SweepPlan& plan);
std::vector<LinePlot> characteristic_plots(const SweepResult& result);
std::string characteristic_svg(const SweepResult& result);
double kit_characteristic_tpr(double qp, double qn);
// A setting swept on its own (the first axis, numeric, not the mass flow): TNR against TPR, one
// line per algorithm (and the other axes' values) through the setting's values in order, each point
// labelled with its value and drawn with its 95 % intervals: the trade-off a setting moves along.
// write_sweep_outputs writes it as DIR/trade-off.svg.
bool is_trade_off_sweep(const SweepPlan& plan);
LinePlot trade_off_plot(const SweepResult& result);
double kit_characteristic_tnr(double qp, double qn);

// A colour per algorithm, the same in every figure.
std::string algorithm_colour(const std::string& algorithm, size_t index);

// Grouped bars (one group per metric, one bar per algorithm) with interval whiskers, and the
// paper's value as a marker where known.
struct RateBarGroup {
  std::string label;                         // "TNR"
  std::vector<RateInterval> rates;           // one per algorithm
  std::vector<std::optional<double>> paper;  // one per algorithm
};
std::string svg_rate_bars(const std::string& title, const std::vector<std::string>& algorithms,
                          const std::vector<RateBarGroup>& groups);

struct ActivationRecord {
  int nozzle = 0;
  double start_s = 0.0, duration_s = 0.0;
  std::string status;  // executed | merged | blocked
};
std::vector<ActivationRecord> read_activations(const std::string& path);
// Nozzle against time: one mark per valve opening (a density map when there are very many).
std::string svg_activation_raster(const std::string& title, const std::vector<ActivationRecord>& acts,
                                  int nozzle_count, double t_end_s);

// The machine seen from the side (x along the belt, z up), as far as the side view needs it.
struct SideViewGeometry {
  int nozzle_count = 36;
  double drum_radius = 0.03;
  double nozzle_x = 0.015, nozzle_z = -0.012, jet_dx = 0.5, jet_dz = 0.866;
  double splitter_x = 0.12, splitter_tip_z = -0.03, splitter_bottom_z = -0.25;
  double hopper_top_z = -0.2, accept_from_x = -0.1, reject_to_x = 0.45;
};
// A run folder's machine as the side view needs it. The part that owns the machine description
// (sorter/) sets the reader, so that this part reads run folders without the machine's code; with
// no reader set, or no scenario.resolved.yaml in the folder, the defaults above are drawn.
using SideViewReader = SideViewGeometry (*)(const std::string& run_dir);
bool set_side_view_reader(SideViewReader reader);
SideViewGeometry side_view_geometry(const std::string& run_dir);
struct Trajectory {
  long long id = 0;
  bool eject = false;
  bool correct = false;
  std::vector<std::pair<double, double>> xz;  // in time order
};
// At most `max_particles` particles (those met first in the file), classes from `particles`.
std::vector<Trajectory> read_trajectories(const std::string& path,
                                          const std::vector<ParticleOutcome>& particles,
                                          size_t max_particles);
std::string svg_side_view(const std::string& title, const std::vector<Trajectory>& trajectories,
                          const SideViewGeometry& g);

}  // namespace sortsim::analysis::report
