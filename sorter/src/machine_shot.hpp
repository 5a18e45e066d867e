// One lone particle shot past the machine's nozzles, for the machine-level validation cases: the
// real Machine from the default `sorter:` settings (nozzle line at x = 35 mm), the DEM with its
// walls and hoppers, the air solver in a box around nine nozzles and the flight past them, and the
// two-way coupling with the jets.
#pragma once

#include "sortsim/sorter/machine.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace sortsim::sorter::shot {

// The nozzle line moved past the drum: exits at x = 35 mm are 9 mm clear of its surface, the camera
// view still ends on the belt (35 - 58.6 mm), and the splitter is 85 mm further on.
inline constexpr const char* kNozzleLine = "sorter:\n  nozzle_array: {x: 0.035}\n";
// Where the lift is read: past the jets (they end near x = 0.05), before the splitter (x = 0.12),
// which an unblown particle never passes (it meets the plate 58 mm below the tip).
inline constexpr double kProbeX = 0.09;
// The air's Courant number and the jets' in the paper's scenarios (scenarios/s1.yaml, s2.yaml:
// air.time_step.cfl and coupling.jet_courant), and that of their convection sub-steps
// (air.time_step.advection_cfl).
inline constexpr double kScenarioCourant = 10.5;
inline constexpr double kScenarioAdvectionCourant = 3.5;
// ... taken only where the air is fast (air.time_step.local_substeps).
inline constexpr bool kScenarioLocalSubsteps = true;

std::string num(double x);  // "%.4g"

struct Flight {
  std::string hopper;        // where it landed ("" when lost or still flying)
  bool reached_splitter = false;
  double z_at_splitter = 0;  // m, centre height when crossing the splitter's x
  double bottom_at_splitter = 0;  // m, lowest point of the cluster then
  double z_at_probe = 0;     // m, centre height when crossing kProbeX (past the jets, before the splitter)
  double vx = 0, vz = 0;     // m/s, velocity when leaving the air box
  double tip_z = 0;
  int activations = 0;
  double duration = 0;       // s, of the activation
  double jet_velocity = 0;   // m/s, effective exit velocity
};

// A shot: a particle of equivalent diameter d from the belt past nozzle `centre` (firing or not):
// shape template `shape_k` of the class, laid on the belt in orientation `q`, `y_offset` across from
// the nozzle centre; the valve window placed `timing_error` s late (negative: early). `courant` > 0
// sets the air's CFL target and coupling.jet_courant both to it (as a scenario does); 0 keeps the
// defaults (0.5 and 2). The nozzles fire as the KIT rules select them for the particle, or, with
// `single_nozzle`, only the one it is offset from (with the same window). `density` is the
// particle's (kg/m^3; 1900 is the scenarios' sand-lime brick, their brick 1800).
struct Shot {
  double d = 0.006;
  bool fire = true;
  double cell = 0.004;  // m, air grid
  double y_offset = 0.0;
  int shape_k = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  double timing_error = 0.0;
  double courant = 0.0;
  double advection_cfl = 0.0;  // air.time_step.advection_cfl (0: no convection sub-steps)
  bool local_substeps = false; // air.time_step.local_substeps
  bool single_nozzle = false;
  double density = 1900.0;
};
Flight fly(const Shot& shot);
inline Flight fly(double d, bool fire, double cell, double y_offset = 0.0, int shape_k = 0,
                  const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity(),
                  double timing_error = 0.0, double courant = 0.0) {
  Shot s;
  s.d = d; s.fire = fire; s.cell = cell; s.y_offset = y_offset; s.shape_k = shape_k; s.q = q;
  s.timing_error = timing_error; s.courant = courant;
  return fly(s);
}
std::string describe(const Flight& f, double d);

// The jet of the centre nozzle, open (no particle), sampled across the belt (y) through its axis
// where a particle leaving the belt crosses it: offsets from the axis (m) and the mean velocity
// along the jet axis there (m/s), on air cells of `cell` stepped at `courant` (0: the defaults).
struct JetProfile {
  double distance = 0.0;  // m along the axis from the exit to the crossing point
  double diameter = 0.0;  // m, the effective (momentum-equivalent) jet's exit diameter
  std::vector<double> offset, speed;
};
JetProfile jet_profile(double cell, double courant = 0.0, double advection_cfl = 0.0,
                       bool local_substeps = false);

}  // namespace sortsim::sorter::shot
