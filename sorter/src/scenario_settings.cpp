#include "sortsim/sorter/scenario_settings.hpp"
#include "sortsim/core/registry.hpp"

#include "sortsim/sorter/algorithm.hpp"

#include <filesystem>

namespace sortsim::sorter {

using config::Doc;
using config::Range;

namespace {

void read_top_level(config::Section root, ScenarioSettings& s, const std::string& default_name) {
  s.name = root.get("name", default_name,
                    {"", "Short name of the scenario (results and reports show it)."});
  s.seed = static_cast<std::uint64_t>(root.get_int64(
      "seed", 1, {"", "Seed of every random draw (feed, shapes, camera noise): the same seed gives "
                      "the same particle stream for every algorithm.",
                  Range::non_negative()}));
  s.duration = root.get("duration", s.duration,
                        {"s", "Simulated time during which the feeder runs (paper: 30 s).",
                         Range::positive()});
  s.drain_time = root.get("drain_time", s.drain_time,
                          {"s", "Simulated time after the feed stops, so that the particles still "
                                "on the belt reach a hopper (belt length / speed + fall ~ 0.9 s).",
                           Range::non_negative()});
  auto out = root.section("output", "What a run writes besides results.json and particles.csv.");
  auto& o = s.output;
  o.vtk_interval = out.get("vtk_interval", o.vtk_interval,
                           {"s", "Simulated time between VTK frames of the particles (0: none).",
                            Range::non_negative()});
  o.checkpoint_interval = out.get(
      "checkpoint_interval", o.checkpoint_interval,
      {"s", "Simulated time between checkpoints that `sortsim run --resume` continues from (0: none).",
       Range::non_negative()});
  o.trajectory_interval = out.get("trajectory_interval", o.trajectory_interval,
                                  {"s", "Time between samples of trajectories past the belt end.",
                                   Range::positive()});
  o.trajectory_every = out.get("trajectory_every", o.trajectory_every,
                               {"", "Sample the trajectory of every n-th particle.",
                                Range::at_least(1)});
  auto sf = root.section("safety", "Blow-up detection: a run stops with a state dump when a value leaves "
                                   "these bounds or is not finite.");
  s.safety.check_interval = sf.get("check_interval", s.safety.check_interval,
                                   {"s", "Simulated time between checks of every particle and the air.",
                                    Range::positive()});
  s.safety.max_particle_speed = sf.get(
      "max_particle_speed", s.safety.max_particle_speed,
      {"m/s", "Fastest believable particle: the belt moves at ~1 m/s, blown particles at a few m/s; "
              "a particle beyond this has been shot out of an overlap (time step, insertion).",
       Range::positive()});
  s.safety.max_air_speed = sf.get(
      "max_air_speed", s.safety.max_air_speed,
      {"m/s", "Fastest believable air velocity (the jets' effective exit velocity is ~100 m/s).",
       Range::positive()});
  o.steady_window = out.get(
      "steady_window", o.steady_window,
      {"s", "[start, end]: results.json also counts (under `steady`) only the particles fed in this "
            "window of simulated time, away from the feed's first and last particles, which meet "
            "fewer neighbours than in steady operation (a characteristic curve counts the steady "
            "part only). `sortsim sweep` uses these counts when present. Empty: none."});
  out.check(o.steady_window.empty() ||
                (o.steady_window.size() == 2 && o.steady_window[0] >= 0.0 &&
                 o.steady_window[1] > o.steady_window[0]),
            "steady_window", "[start, end] with 0 <= start < end (s), or []",
            std::to_string(o.steady_window.size()) + " values");
  o.camera_samples = out.get("camera_samples", o.camera_samples,
                             {"", "Camera frames kept in camera/samples/ for the report.",
                              Range::non_negative()});
}

void read_classes(config::Section root, ScenarioSettings& s) {
  for (auto& [name, c] : root.named_sections(
           "particle_classes", "The particle classes, in order (class index 0, 1 ...).",
           "One class: each part reads its own keys here (DEM: material, shape, feed_fraction; "
           "camera: appearance; sorter: eject).",
           true)) {
    s.class_names.push_back(name);
    s.class_eject.push_back(c.get("eject", false,
                                  {"", "Particles of this class are to be ejected (the paper's "
                                       "negatives: brick)."}));
  }
}

std::string read_algorithm_choice(config::Section root, double* latency = nullptr,
                                  bool* plan_blocking = nullptr) {
  auto alg = root.section("algorithm", "The sorting algorithm in the loop and its settings.");
  const std::string name = alg.choice(
      "name", "predictive_tracking", AlgorithmRegistry::names(),
      {"", "Sorting algorithm (`sortsim run --algorithm` overrides it). Its own keys are under "
           "algorithm.<name>."});
  // Simulated, not measured: a run stays deterministic whatever the host's speed. 0 is the
  // paper's set-up (its GPU returns the commands before the particle reaches the nozzles).
  const double lat = alg.get(
      "latency", 0.0,
      {"s", "Processing latency of the algorithm, any algorithm: the commands made from a frame reach "
            "the valves this long after the frame (at the next camera sample). A command whose "
            "opening falls before then starts late or, if it should already have ended, is counted "
            "late. Fixed, so that runs stay deterministic; the measured wall time per frame is in "
            "results.json (algorithm_statistics.frame_ms_mean, frame_ms_p99, late_frames).",
       config::Range::between(0.0, 1.0)});
  if (latency) *latency = lat;
  const bool plan = alg.get(
      "plan_blocking", false,
      {"", "Any algorithm: a command that would open a nozzle again within the valves' blocking "
           "time after the previous command the algorithm made for it is moved to start inside "
           "that one, so that the valve controller joins the two (the valve stays open across the "
           "gap) instead of dropping it under the paper's rule (Reith-Braun et al. 2023, Sec. 6.2: "
           "no activation within 3.5 ms of another). No effect under command_rule drop. false: "
           "commands reach the valves as made, as in the paper; `ideal` plans this way always."});
  if (plan_blocking) *plan_blocking = plan;
  if (alg.documenting()) {
    for (const auto& n : AlgorithmRegistry::names()) {
      const auto& e = AlgorithmRegistry::get(n);
      const std::string text = "Settings of the `" + n + "` algorithm: " + e.summary +
                               (e.reference.empty() ? "." : " (" + e.reference + ").");
      e.keys(alg.section(algorithm_section_key(n), text.c_str()));
    }
  } else {
    for (const auto& n : AlgorithmRegistry::names())
      if (n != name) alg.ignore(algorithm_section_key(n));
  }
  return name;
}

// feeder.reject_fraction: the target fraction of a sorter's characteristic curve, as one key (a
// sweep over it needs no pair of feed_fractions that sum to 1). Read here, not by the DEM, since
// which classes are ejected is the sorter's to say.
void apply_reject_fraction(config::Section root, ScenarioSettings& s) {
  auto f = root.section("feeder", "");
  if (!f.documenting() && !f.has("reject_fraction")) return;
  const double r = f.get(
      "reject_fraction", 0.3,
      {"", "Mass fraction of the feed in the classes to be ejected (the target fraction of a sorter's "
           "characteristic curve). When given, it replaces particle_classes.<name>.feed_fraction: "
           "the ejected classes share it, the others share the rest, each in proportion to its own "
           "feed_fraction. Absent: the feed_fractions as given.",
       Range::fraction()});
  if (f.documenting()) return;
  double eject_sum = 0.0, accept_sum = 0.0;
  for (std::size_t c = 0; c < s.dem.classes.size(); ++c)
    (s.class_eject[c] ? eject_sum : accept_sum) += s.dem.classes[c].feed_fraction;
  f.check(r == 0.0 || eject_sum > 0.0, "reject_fraction",
          "a class to eject with feed_fraction > 0 to share it", "none");
  f.check(r == 1.0 || accept_sum > 0.0, "reject_fraction",
          "a class to keep with feed_fraction > 0 to share the rest", "none");
  for (std::size_t c = 0; c < s.dem.classes.size(); ++c) {
    auto& x = s.dem.classes[c].feed_fraction;
    x = s.class_eject[c] ? (eject_sum > 0.0 ? r * x / eject_sum : 0.0)
                         : (accept_sum > 0.0 ? (1.0 - r) * x / accept_sum : 0.0);
  }
}

coupling::ValveSettings read_valves(config::Section root) {
  return coupling::read_valve_settings(
      root.section("sorter", "").section("nozzle_array", "")
          .section("valve", "The valves: dead times, first-order rise and fall, blocking."));
}

}  // namespace

ScenarioSettings read_scenario_settings(config::Scenario& scenario) {
  ScenarioSettings s;
  auto root = scenario.root();
  const std::string stem = std::filesystem::path(scenario.file()).stem().string();
  read_top_level(root, s, stem.empty() ? "scenario" : stem);
  s.machine = read_machine(root);
  s.valves = read_valves(root);
  s.jet = coupling::read_jet_settings(root.section("sorter", "").section("nozzle_array", ""));
  s.dem = dem::read_settings(root);
  s.render = render::read_settings(root);
  s.render.seed = s.seed;
  if (root.has("air")) s.air = cfd::read_settings(root);
  s.coupling = coupling::read_settings(root);
  read_classes(root, s);
  apply_reject_fraction(root, s);
  s.algorithm = read_algorithm_choice(root, &s.algorithm_latency, &s.algorithm_plan_blocking);
  return s;
}

config::Section algorithm_section(config::Scenario& scenario, const std::string& algorithm) {
  return scenario.root()
      .section("algorithm", "")
      .section(algorithm_section_key(algorithm), "");
}

namespace {
// Every name a scenario can choose from a registry, with what it is and where it comes from.
std::string registered_names_markdown() {
  std::string o =
      "### Names chosen in scenarios\n\nModels and algorithms registered by name (lower-case "
      "words joined by `_`; a `-` reads as `_`).\n\n| kind | name | what | source |\n|---|---|---|---|\n";
  for (const auto& e : registered_entries())
    if (e.kind != "validation suite" && e.kind.rfind("test ", 0) != 0)
      o += "| " + e.kind + " | `" + e.name + "` | " + e.summary + " | " + e.reference + " |\n";
  return o + "\n";
}
}  // namespace

std::string scenario_reference_markdown() {
  config::Documenter d;
  auto root = d.root();
  ScenarioSettings s;
  read_top_level(root, s, "<file name>");
  read_machine(root);
  read_valves(root);
  coupling::read_jet_settings(root.section("sorter", "").section("nozzle_array", ""));
  dem::read_settings(root);
  render::read_settings(root);
  cfd::read_settings(root);
  coupling::read_settings(root);
  read_classes(root, s);
  apply_reject_fraction(root, s);
  read_algorithm_choice(root);
  return d.markdown() + registered_names_markdown();
}

}  // namespace sortsim::sorter
