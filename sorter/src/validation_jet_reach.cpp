// `machine_jet_reach` (suite "coupling", slow): how far to the side of a firing nozzle a particle is
// still carried over the splitter, and how wide the jet is where the particles cross it.
//
// One nozzle fires (the window the KIT rules give the particle) at a lone sand-lime particle
// (1900 kg/m^3) of 4, 6 and 8 mm passing 0-12.5 mm to its side. The reach is the lateral offset
// beyond which the particle is no longer carried, found by bisection to 0.8 mm on the scenarios'
// 4 mm air grid, stepped as in the scenarios (Courant 10.5 in convection sub-steps of 3.5), and on a
// 2 mm grid stepped at Courant 2 in one step; the two must agree within 30 %, as the lift does
// (machine_jet_grid_check). Why the reference is finer in time too: at the scenarios' Courant number
// the 2 mm grid's lift is not converged in its step (a lone 8 mm particle on the axis: 13.9, 22.4,
// 26.9, 28.4, 27.7, 25.5 mm of lift at Courant 10.5 in one step, 10.5 in sub-steps, 4.5 in sub-steps,
// 4.5, 2, 1; carrying it needs ~23), while from Courant 4.5 down its reach does not change
// (docs/results.md, "The jets' sideways reach"); a reference has to be the finer solution in space
// and in time, and the case tests the scenarios' own steps against it.
//
// The jet's mean half-velocity radius r_1/2 across the belt where a particle leaving the belt crosses it
// (about 2.3 diameters of the effective, momentum-equivalent exit from it) is compared with a round
// free jet: r_1/2 = S (s - s0) with
// spreading rate S = 0.094 and virtual origin s0 = 4 d (Hussein, Capp & George 1994, J. Fluid Mech.
// 258, 31-75; Pope 2000, Turbulent Flows, Table 5.1), and not below d/2 nearer the exit, where the
// half-velocity point stays on the nozzle's lip line while the potential core lasts (Pope 2000,
// Sec. 5.1; Ball, Fellouah & Pollard 2012, Prog. Aerosp. Sci. 50, 1-26: a core of 4-6 d).
#if __has_include("sortsim/coupling/coupled_simulation.hpp") && __has_include("sortsim/dem/world.hpp") && \
    __has_include("sortsim/cfd/flow_solver.hpp")

#include "machine_shot.hpp"

#include "sortsim/core/validation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sortsim::sorter {
namespace {

using namespace shot;

constexpr double kMaxOffset = 0.0125;  // m: two and a half pitches
constexpr double kSandLimeDensity = 1900.0;
constexpr double kReferenceCourant = 2.0;  // the 2 mm grid's, in one step (no convection sub-steps)

// How a grid is stepped: the scenarios' steps, or the reference's.
struct Steps {
  double courant, advection_cfl;
  bool local_substeps;
};
constexpr Steps kScenarioSteps{kScenarioCourant, kScenarioAdvectionCourant, kScenarioLocalSubsteps};
constexpr Steps kReferenceSteps{kReferenceCourant, 0.0, false};

bool carried(double d, double cell, Steps steps, double offset) {
  Shot s;
  s.d = d;
  s.cell = cell;
  s.y_offset = offset;
  s.single_nozzle = true;
  s.density = kSandLimeDensity;
  s.courant = steps.courant;
  s.advection_cfl = steps.advection_cfl;
  s.local_substeps = steps.local_substeps;
  return fly(s).hopper == Machine::reject_hopper;
}

struct Reach {
  double value = 0.0;  // m: the middle of the last bracket
  std::string trace;   // the offsets tried and what happened
};

// Bisection on the offset between carried (lo) and not carried (hi).
Reach reach(double d, double cell, Steps steps) {
  Reach r;
  double lo = 0.0, hi = kMaxOffset;
  auto note = [&](double off, bool c) { r.trace += " " + num(off * 1e3) + (c ? "+" : "-"); };
  const bool at_axis = carried(d, cell, steps, lo);
  note(lo, at_axis);
  if (!at_axis) return r;  // not carried even on the axis: reach 0
  const bool far = carried(d, cell, steps, hi);
  note(hi, far);
  if (far) {
    r.value = hi;  // at least the scanned range
    return r;
  }
  for (int k = 0; k < 4; ++k) {
    const double mid = 0.5 * (lo + hi);
    const bool c = carried(d, cell, steps, mid);
    note(mid, c);
    (c ? lo : hi) = mid;
  }
  r.value = 0.5 * (lo + hi);
  return r;
}

// Where the speed along the axis falls to half its value on the axis, from the two sides' profiles.
double half_velocity_radius(const JetProfile& p, double& on_axis) {
  const auto mid = std::min_element(p.offset.begin(), p.offset.end(),
                                    [](double a, double b) { return std::fabs(a) < std::fabs(b); }) -
                   p.offset.begin();
  on_axis = p.speed[mid];
  double sum = 0.0;
  for (const int dir : {-1, 1}) {
    double r = std::fabs(p.offset[dir < 0 ? 0 : p.offset.size() - 1]);
    for (long i = mid; i + dir >= 0 && i + dir < static_cast<long>(p.offset.size()); i += dir)
      if (p.speed[i + dir] < 0.5 * on_axis) {  // interpolate between i and i + dir
        const double f = (p.speed[i] - 0.5 * on_axis) / (p.speed[i] - p.speed[i + dir]);
        r = std::fabs(p.offset[i] + f * (p.offset[i + dir] - p.offset[i]));
        break;
      }
    sum += r;
  }
  return 0.5 * sum;
}

std::vector<validation::Result> jet_reach() {
  std::vector<validation::Result> out;
  for (const double d : {0.004, 0.006, 0.008}) {
    const Reach coarse = reach(d, 0.004, kScenarioSteps), fine = reach(d, 0.002, kReferenceSteps);
    // Relative to the fine grid's reach, or to the coarse one's when the fine grid carries the
    // particle nowhere (a reach of 0 against one of 2.7 mm is a miss, not an error of 2.7 mm).
    const double scale = fine.value > 0.0 ? fine.value : coarse.value;
    out.push_back(validation::compare(
        "machine_jet_reach_" + num(d * 1e3) + "mm_4mm_vs_2mm_grid", coarse.value, fine.value, 0.3,
        "a lone sand-lime particle passing one firing nozzle to its side: the lateral offset beyond "
        "which it is no longer carried over the splitter, on the 4 mm air grid at the scenarios' "
        "steps against a grid twice as fine stepped at Courant 2",
        "m", scale,
        "reach 4 mm grid " + num(coarse.value * 1e3) + " mm (Courant " + num(kScenarioCourant) +
            " in sub-steps of " + num(kScenarioAdvectionCourant) + "; offsets in mm, + carried:" +
            coarse.trace + "), 2 mm grid " + num(fine.value * 1e3) + " mm (Courant " +
            num(kReferenceCourant) + " in one step; " + fine.trace.substr(1) + "); nozzle pitch 5 mm"));
  }
  for (const double cell : {0.004, 0.002}) {
    const JetProfile p = jet_profile(cell, kScenarioCourant, kScenarioAdvectionCourant, kScenarioLocalSubsteps);
    double on_axis = 0.0;
    const double r_half = half_velocity_radius(p, on_axis);
    const double S = 0.094, s0 = 4.0 * p.diameter;
    const double reference = std::max(0.5 * p.diameter, S * (p.distance - s0));
    out.push_back(validation::compare(
        "machine_jet_half_width_" + num(cell * 1e3) + "mm_grid", r_half, reference, 0.3,
        "round free jet: r_1/2 = S (s - s0), S = 0.094, s0 = 4 d (Hussein, Capp & George 1994, "
        "J. Fluid Mech. 258, 31), and d/2 on the lip line within the potential core (Pope 2000, "
        "Turbulent Flows, Sec. 5.1)",
        "m", 0.0,
        "across the belt through the jet axis, " + num(p.distance * 1e3) + " mm (" +
            num(p.distance / p.diameter) + " d) from the exit where a particle leaving the belt "
            "crosses it, mean of 6-12 ms after the valve opened: speed along the axis " + num(on_axis) +
            " m/s on it, "
            "half of it at " + num(r_half * 1e3) + " mm; exit diameter " + num(p.diameter * 1e3) +
            " mm (the effective, momentum-equivalent jet), air cells " + num(cell * 1e3) +
            " mm, air and jets at Courant " + num(kScenarioCourant) + " in convection sub-steps of " +
            num(kScenarioAdvectionCourant) + " as in the scenarios"));
  }
  return out;
}

std::vector<validation::Case> cases() { return {{"machine_jet_reach", false, [] { return jet_reach(); }}}; }

}  // namespace

const bool jet_reach_registered = validation::SuiteRegistry::add(
    {"coupling.machine_jet_reach", "the jets' sideways reach and width against a round free jet", "",
     &cases});

}  // namespace sortsim::sorter

#endif
