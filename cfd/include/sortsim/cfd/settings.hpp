// Settings of the air solver, read from the scenario's `air:` section (every key documented through
// its Doc, see read_settings). Validation cases and the coupling may also fill a Settings in code.
#pragma once

#include "sortsim/core/config.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace sortsim::cfd {

using Vec3 = Eigen::Vector3d;

// Domain faces in the order x_min, x_max, y_min, y_max, z_min, z_max (face = 2 * axis + side).
enum class BoundaryType {
  Wall,      // no-slip; `velocity` is the wall's own (tangential) velocity: a moving wall or lid
  Slip,      // free slip / symmetry plane: no normal flow, no shear
  Inlet,     // prescribed velocity vector over the whole face
  Outlet,    // open: static pressure 0, velocity zero-gradient out, tangential 0 where air enters
  Periodic,  // both faces of the axis
};
const char* boundary_type_name(BoundaryType t);

struct FaceBoundary {
  BoundaryType type = BoundaryType::Wall;
  Vec3 velocity = Vec3::Zero();
};

// Cells along one axis, uniform or clustered.
enum class Stretching {
  Uniform,
  Tanh,   // clustered at both ends: x = L/2 (1 + tanh(beta (2 xi - 1)) / tanh(beta))
  Focus,  // clustered around an interior coordinate (Vinokur/Anderson sinh mapping)
};
struct AxisSpec {
  int cells = 0;
  Stretching stretching = Stretching::Uniform;
  double strength = 0.0;  // beta of the mapping (0: uniform)
  double focus = 0.0;     // m, the coordinate cells cluster at (Focus)
};

// A velocity inlet patch: a round nozzle exit of `diameter` at `centre`, blowing along `direction`
// with `velocity` (m/s, changeable every step through FlowSolver::set_patch_velocity). A patch on a
// domain face is a Dirichlet inlet of those boundary faces; inside the domain it is a volume source
// carrying the patch's volume flux and momentum flux (see flow_solver.hpp).
struct InletPatchSpec {
  std::string name;
  Vec3 centre = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();
  double diameter = 0.0;
  double velocity = 0.0;
};

struct TimeControl {
  bool adaptive = true;
  double fixed_dt = 0.0;       // s, when not adaptive
  double cfl = 0.5;            // target Courant number dt * sum_d |u_d| / h_d (adaptive)
  double viscous_number = 0.8; // fraction of the explicit-diffusion limit (adaptive)
  double max_dt = 1e-3;        // s
  // Largest Courant number of one convection sub-step (0: none). A step above it convects in
  // ceil(cfl / advection_cfl) sub-steps, the inlet patches' sources in each; diffusion and the
  // pressure projection once per step.
  double advection_cfl = 0.0;
  // Sub-steps only where the air is fast (and around it); the rest convects once per step.
  bool local_substeps = false;
  // Where fixed_dt came from, for the refusal message.
  config::Location fixed_dt_location;
  std::string fixed_dt_key = "air.time_step.fixed";
};

struct PressureSettings {
  std::string method = "mgpcg";  // "mgpcg" (multigrid-preconditioned CG) or "multigrid" (V-cycles)
  // Stop when max over cells of |div u| * h / U_ref after the projection is below this.
  double tolerance = 5e-9;
  int max_iterations = 200;
  int smoothing_sweeps = 2;  // red-black Gauss-Seidel sweeps before and after each coarse correction
};

struct OutputSettings {
  double interval = 0.0;  // s between VTK snapshots; 0: none
  int log_every_steps = 1;
};

enum class Diffusion { Explicit, Implicit, Legendre };

struct Settings {
  Vec3 domain_min = Vec3::Zero();
  Vec3 domain_max = Vec3::Ones();
  std::array<AxisSpec, 3> axes{};
  std::array<FaceBoundary, 6> boundaries{};
  double density = 1.204;     // kg/m^3, air at 20 C
  double viscosity = 1.81e-5; // Pa s
  std::string convection = "tvd_van_leer";
  // Viscous term: explicit (forward Euler; the step is held below the viscous limit), implicit
  // (backward Euler, a multigrid solve per component), or legendre (explicit in s stages whose
  // stability reaches s(s+1)/2 forward-Euler steps: RKL1, Meyer, Balsara & Aslam 2012).
  Diffusion diffusion = Diffusion::Explicit;
  TimeControl time;
  PressureSettings pressure;
  OutputSettings output;
  Vec3 initial_velocity = Vec3::Zero();
  std::vector<InletPatchSpec> inlets;
  // Open faces where air enters: false holds the static pressure at 0 (air enters freely, which
  // leaves a through-flow between open faces undamped); true holds the total pressure at 0, so
  // entering air starts from rest, p = -rho u_n^2 / 2 (OpenFOAM's totalPressure with
  // pressureInletOutletVelocity: the usual set-up for jets entraining ambient air).
  bool outlet_total_pressure = false;

  double kinematic_viscosity() const { return viscosity / density; }
};

// Reads `air:` from the scenario root. Raises config::Error for bad values.
Settings read_settings(config::Section root);

// Names of the convection schemes (registered in their own files).
std::vector<std::string> convection_scheme_names();

}  // namespace sortsim::cfd
