// Machine-level cases of the suite "coupling" (`sortsim validate coupling`): the real Machine from the
// default `sorter:` settings, the DEM with its walls and hoppers, the air solver around the nozzles
// and the two-way coupling with the jets. A brick particle on the belt, blown by the nozzles the KIT
// rules select for it (duration ceil(L_mm / 4.8) 4.8 + 3.3 ms, window placed as the shared rules
// place it, on its arrival predicted from its true state 20 mm before the nozzle line), must land in the reject hopper; the same particle past closed nozzles
// in the accept hopper; the controller must keep the blocking rule over a burst of close commands.
//
// The nozzle line is written out (kNozzleLine) although it is the machine's default since this case
// found that the former default, x = 0.015 m with exits at z = -0.012 m, put the exits inside the
// 30 mm end drum (its surface at x = 15 mm is at z = -4 mm), where the air solver has solid cells.
//
// Compiled only where the sorter library sees the dem, cfd and coupling headers (sortsim_sorter
// linking sortsim_coupling).
#if __has_include("sortsim/coupling/coupled_simulation.hpp") && __has_include("sortsim/dem/world.hpp") && \
    __has_include("sortsim/cfd/flow_solver.hpp")

#include "machine_shot.hpp"

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/config.hpp"
#include "sortsim/core/validation.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/dem/settings.hpp"
#include "sortsim/dem/world.hpp"
#include "sortsim/sorter/machine.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace sortsim::sorter {
namespace {

using namespace shot;

validation::Result landing(const std::string& name, const Flight& f, const std::string& want, double d,
                           const std::string& what) {
  return validation::compare(name, f.hopper == want ? 1.0 : 0.0, 1.0, 0.0,
                             what + "; real Machine, default settings",
                             "", 1.0, describe(f, d));
}

std::vector<validation::Result> ejected(double d) {
  const Flight f = fly(d, true, 0.004);
  return {landing("machine_jet_ejects_brick_" + num(d * 1e3) + "mm", f, Machine::reject_hopper, d,
                  "a particle passing a firing nozzle lands in the reject hopper")};
}

std::vector<validation::Result> kept() {
  const double d = 0.006;
  const Flight f = fly(d, false, 0.004);
  return {landing("machine_closed_nozzle_accept", f, Machine::accept_hopper, d,
                  "the same particle passing a closed nozzle lands in the accept hopper")};
}

// Close commands on one nozzle: every accepted pair keeps the blocking gap, every refused one is
// counted, and the valve (CVODE) never opens for a refused command.
std::vector<validation::Result> blocking() {
  coupling::ValveSettings v;
  coupling::NozzleController c(1, v);
  int accepted = 0, blocked = 0;
  for (int k = 0; k < 200; ++k) {
    // Gaps alternating around the 3.5 ms rule: 2.5 .. 4.5 ms after the previous command's end.
    const double start = 0.01 + k * 0.0075 + (k % 5) * 2.5e-4;
    const auto st = c.command({0, start, 0.004}, 0.0);
    if (st == coupling::CommandStatus::scheduled) ++accepted;
    if (st == coupling::CommandStatus::blocked) ++blocked;
  }
  const auto acts = c.activations(0, 0.0);
  int violations = 0;
  for (std::size_t i = 1; i < acts.size(); ++i)
    if (acts[i].start - acts[i - 1].end < v.blocking_time - 1e-12) ++violations;
  const bool counted = c.counts().blocked == blocked && c.counts().issued == 200 &&
                       c.counts().scheduled + c.counts().merged + c.counts().blocked + c.counts().late +
                               c.counts().invalid ==
                           200;
  return {validation::compare(
      "machine_blocking_rule", violations + (counted ? 0 : 1), 0.0, 0.0,
      "paper: a nozzle cannot be activated within 3.5 ms before and after another activation; "
      "dropped commands are counted",
      "", 1.0,
      "200 commands of 4 ms at gaps of 3.5 ms +- 0.5 ms: " + std::to_string(accepted) + " accepted, " +
          std::to_string(blocked) + " blocked; accepted pairs closer than 3.5 ms: " +
          std::to_string(violations) + (counted ? "" : "; counts inconsistent"))};
}

// The deflection that decides the sort, on the default 4 mm air grid and on a 2 mm grid.
std::vector<validation::Result> grid_check() {
  const double d = 0.006;
  const Flight coarse = fly(d, true, 0.004), fine = fly(d, true, 0.002), none = fly(d, false, 0.004);
  const double lift_coarse = coarse.z_at_probe - none.z_at_probe;
  const double lift_fine = fine.z_at_probe - none.z_at_probe;
  std::vector<validation::Result> out;
  out.push_back(validation::compare(
      "machine_jet_lift_4mm_vs_2mm_grid", lift_coarse, lift_fine, 0.3,
      "the same shot on a grid twice as fine (effective inlet 2 cells wide, same thrust)", "m", 0.0,
      "rise over the unblown flight at x = " + num(kProbeX * 1e3) + " mm: 4 mm grid " +
          num(lift_coarse * 1e3) + " mm, 2 mm grid " + num(lift_fine * 1e3) + " mm (unblown centre there " +
          num(none.z_at_probe * 1e3) + " mm); 2 mm grid: " +
          describe(fine, d)));
  out.push_back(landing("machine_jet_ejects_brick_6mm_2mm_grid", fine, Machine::reject_hopper, d,
                        "a particle passing a firing nozzle lands in the reject hopper"));
  return out;
}

// The same deflection with the air stepped at Courant 4 and 8 instead of the defaults (air 0.5, jets
// 2), and as the scenarios step it (Courant 10.5 in convection sub-steps of 3.5): the
// semi-Lagrangian scheme is stable there, the question is accuracy.
std::vector<validation::Result> time_step_check() {
  const double d = 0.006;
  const Flight none = fly(d, false, 0.004);
  const double lift_reference = fly(d, true, 0.004).z_at_probe - none.z_at_probe;
  std::vector<validation::Result> out;
  for (const double courant : {4.0, 8.0}) {
    const Flight f = fly(d, true, 0.004, 0.0, 0, Eigen::Quaterniond::Identity(), 0.0, courant);
    const double lift = f.z_at_probe - none.z_at_probe;
    out.push_back(validation::compare(
        "machine_jet_lift_courant_" + num(courant) + "_vs_default", lift, lift_reference, 0.3,
        "the same shot with the air and the jets stepped at Courant " + num(courant) +
            " (the default steps: air 0.5, jets 2)",
        "m", 0.0,
        "rise over the unblown flight at x = " + num(kProbeX * 1e3) + " mm: Courant " + num(courant) + " " +
            num(lift * 1e3) + " mm, default steps " + num(lift_reference * 1e3) + " mm; " + describe(f, d)));
  }
  Shot s;
  s.d = d;
  s.courant = kScenarioCourant;
  s.advection_cfl = kScenarioAdvectionCourant;
  s.local_substeps = kScenarioLocalSubsteps;
  const Flight f = fly(s);
  const double lift = f.z_at_probe - none.z_at_probe;
  out.push_back(validation::compare(
      "machine_jet_lift_scenario_steps_vs_default", lift, lift_reference, 0.3,
      "the same shot with the air and the jets stepped as in the scenarios: Courant " + num(kScenarioCourant) +
          " in convection sub-steps of " + num(kScenarioAdvectionCourant) +
          (kScenarioLocalSubsteps ? " where the air is fast" : "") + " (the default steps: air 0.5, jets 2)",
      "m", 0.0,
      "rise over the unblown flight at x = " + num(kProbeX * 1e3) + " mm: scenario steps " + num(lift * 1e3) +
          " mm, default steps " + num(lift_reference * 1e3) + " mm; " + describe(f, d)));
  return out;
}

// What the machine can do for an isolated brick when the valve timing is right: shots over sizes,
// cross-belt offsets from the nozzle centre (0 to half the pitch), shape templates and random
// orientations; and for 6 mm, the valve window placed early or late. One result per size (fraction
// carried over the splitter, and the mean clearance in the note), one per timing error.
// Measured: the lift of a lone 6 mm brick peaks at lead_time ~2.7 ms (the default is 1.2 ms), and
// with 3.7 ms it was still carried 5 ms early and 4 ms late. The stream does not follow the lone
// particle: lead_time 3.7 ms lowered the demo's oracle TNR (seed 7) from 0.980 to 0.895, so the
// default stays; this map is the single-particle tolerance, not the tuning.
std::vector<validation::Result> ejection_map() {
  std::vector<validation::Result> out;
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g;
  auto random_orientation = [&] {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    return q.normalized();
  };
  const double pitch = Machine(read_machine(config::Scenario::from_string(kNozzleLine, "map").root()))
                           .spec().nozzles.pitch;
  for (const double d : {0.004, 0.005, 0.006, 0.007, 0.008}) {
    int shots = 0, carried = 0;
    double clearance = 0.0, worst = 1e9;
    std::string missed;
    for (const double f : {0.0, 0.25, 0.5})
      for (int k = 0; k < 2; ++k) {
        const Flight fl = fly(d, true, 0.004, f * pitch, k, random_orientation());
        ++shots;
        carried += fl.hopper == Machine::reject_hopper;
        if (fl.hopper != Machine::reject_hopper)
          missed += "; missed at offset " + num(f) + " pitch, shape " + std::to_string(k) + ": " +
                    (fl.reached_splitter ? "centre " + num((fl.z_at_splitter - fl.tip_z) * 1e3) +
                                               " mm (lowest point " +
                                               num((fl.bottom_at_splitter - fl.tip_z) * 1e3) + " mm) above the tip"
                                         : "centre at z = " + num(fl.z_at_probe * 1e3) + " mm at x = " +
                                               num(kProbeX * 1e3) + " mm, short of the splitter's x") +
                    ", landed " + (fl.hopper.empty() ? std::string("nowhere") : fl.hopper);
        if (fl.reached_splitter) {
          clearance += fl.z_at_splitter - fl.tip_z;
          worst = std::min(worst, fl.z_at_splitter - fl.tip_z);
        }
      }
    out.push_back(validation::compare(
        "machine_jet_ejection_map_" + num(d * 1e3) + "mm", double(carried) / shots, 1.0, 0.1,
        "an isolated brick fired at by the KIT rules with the right timing is carried over the splitter",
        "", 1.0,
        std::to_string(carried) + " of " + std::to_string(shots) +
            " shots carried (offsets 0, 1/4, 1/2 pitch; 2 shapes in random orientations); centre above "
            "the tip at its x: mean " + num(clearance / shots * 1e3) + " mm, least " + num(worst * 1e3) + " mm" + missed));
  }
  for (const double e : {-0.003, -0.002, -0.001, 0.001, 0.002, 0.003}) {
    const Flight fl = fly(0.006, true, 0.004, 0.0, 0, Eigen::Quaterniond::Identity(), e);
    out.push_back(validation::compare(
        "machine_jet_timing_error_" + num(e * 1e3) + "ms", fl.hopper == Machine::reject_hopper ? 1.0 : 0.0,
        1.0, 0.0, "a 6 mm brick is still carried when the valve window is off by this much", "", 1.0,
        describe(fl, 0.006)));
  }
  return out;
}

std::vector<validation::Case> machine_jet_cases() {
  return {
      {"machine_jet_ejects_brick_4mm", false, [] { return ejected(0.004); }},
      {"machine_jet_ejects_brick_6mm", true, [] { return ejected(0.006); }},
      {"machine_jet_ejects_brick_8mm", false, [] { return ejected(0.008); }},
      {"machine_closed_nozzle_accept", true, [] { return kept(); }},
      {"machine_blocking_rule", true, [] { return blocking(); }},
      {"machine_jet_grid_check", false, [] { return grid_check(); }},
      {"machine_jet_time_step_check", true, [] { return time_step_check(); }},
      {"machine_jet_ejection_map", false, [] { return ejection_map(); }},
  };
}

const bool registered = validation::SuiteRegistry::add(
    {"coupling.machine_jets", "the machine's jets on lone particles: ejection, lift, grid and step checks", "",
     &machine_jet_cases});

}  // namespace
}  // namespace sortsim::sorter

#endif
