// The air solver: incompressible Navier-Stokes on a staggered Cartesian grid by a projection
// (fractional-step) method (Chorin 1968; Kim & Moin 1985), second order in space.
//
// Equations (unresolved CFD-DEM, "model A" of Zhou, Kuang, Chu & Yu, J. Fluid Mech. 661 (2010)
// 482-510, in the advective form that follows from its continuity equation):
//   d(eps)/dt + div(eps u) = q                                 (q: volume sources of inlet patches)
//   eps (du/dt + (u . grad) u) = -(eps / rho) grad p + eps nu lap u + S / rho + eps q (u_in - u)
// with u the interstitial air velocity, eps the void fraction (1 without particles), S the momentum
// source per unit volume from the particles (N/m^3; the coupling puts minus the drag there) and p the
// dynamic pressure (p_static - rho g . x: uniform gravity is absorbed, so the coupling adds rho_air g
// to the pressure gradient it gives the particles). The viscous term is nu lap u rather than
// div(eps tau) / rho: the difference, nu grad(eps) . grad(u), is negligible against drag for particles
// of millimetres (Zhou et al. 2010, sec. 2). With eps = 1 and S = 0 these are the plain equations.
//
// One step: u* = A(u^n, dt) + dt (nu lap u^n + S / (rho eps)) with the patch sources implicit
// (A: the advection scheme chosen by name), then
//   div(eps_f grad p) = rho / dt (div(eps_f u*) - q + d(eps)/dt),   u^{n+1} = u* - dt / rho grad p,
// solved by multigrid-preconditioned CG warm-started from p^n, so that after every step the discrete
// divergence (relative to the velocity scale) is below `air.pressure.tolerance`.
//
// Threading: OpenMP with static schedules only; the same settings and thread count give bit-identical
// results, and save_state/load_state resume bit for bit.
#pragma once

#include "sortsim/cfd/grid.hpp"
#include "sortsim/cfd/settings.hpp"
#include "sortsim/core/archive.hpp"
#include "sortsim/core/geometry.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sortsim::cfd {

struct StepStats {
  long step = 0;
  double time = 0.0;               // s, after the step
  double dt = 0.0;                 // s
  double cfl = 0.0;                // max over cells of dt * sum_d |u_d| / h_d
  double max_velocity = 0.0;       // m/s, largest face velocity magnitude
  int pressure_iterations = 0;
  int advection_substeps = 1;      // convection sub-steps (air.time_step.advection_cfl)
  double substep_region = 1.0;     // share of the active faces that took them (local_substeps)
  int diffusion_iterations = 0;    // implicit diffusion: solver iterations, all components
  double pressure_initial_residual = 0.0;  // relative divergence of u* before the solve
  double pressure_residual = 0.0;  // relative divergence the solver reached
  double divergence = 0.0;         // measured after the step: max |div u| h / U_ref
  double max_change = 0.0;         // m/s, largest change of a face velocity in the step
  double wall_seconds = 0.0;
  double seconds_momentum = 0.0;   // of which: advection, diffusion, sources
  double seconds_pressure = 0.0;   // of which: the projection
};

enum class PatchKind {
  Boundary,  // on a domain face: the boundary faces inside the exit disk get the inflow velocity
  Volume,    // inside the domain: volume flux U A and momentum flux rho U^2 A spread over cells
};

// Where the air is fastest (or not finite): for blow-up messages. Not for hot loops (scans the grid).
struct FastestCell {
  int cell = -1;          // Grid::cell_index; -1 when there is no fluid cell
  Vec3 centre = Vec3::Zero();
  double speed = 0.0;     // m/s, magnitude from the largest face velocity per axis; inf if not finite
  bool finite = true;     // false: this is the first cell whose face velocities are NaN or inf
};

struct PatchInfo {
  InletPatchSpec spec;
  PatchKind kind = PatchKind::Volume;
  double area = 0.0;           // m^2, pi D^2 / 4
  double discrete_area = 0.0;  // m^2 of boundary faces covered (Boundary) or of the spread (Volume)
  double velocity_scale = 1.0; // boundary faces carry velocity_scale * U (momentum-preserving when
                               // the disk covers no face centre)
};

class FlowSolver {
 public:
  // Builds grid, solid cells (parts whose role is not Hopper; plates block the faces they cut; parts
  // with a SurfaceMotion are moving walls) and the inlet patches of the settings. Throws
  // config::Error / std::invalid_argument with a clear message for settings that cannot run.
  explicit FlowSolver(const Settings& settings, const std::vector<geometry::Part>& parts = {});
  ~FlowSolver();
  FlowSolver(FlowSolver&&) noexcept;
  FlowSolver& operator=(FlowSolver&&) noexcept;

  const Settings& settings() const;
  const Grid& grid() const;

  // --- time stepping ------------------------------------------------------------------------
  double time() const;
  long steps() const;
  // Largest stable step for the current velocities (CFL of the scheme, explicit diffusion), s.
  double stable_time_step() const;
  // The step step() takes: the adaptive one (cfl, viscous_number, max_dt) or the fixed one.
  double next_time_step() const;
  void step();
  // One step of exactly dt. A dt above stable_time_step() is refused with a config::Error that names
  // the time-step key and the limit.
  void step(double dt);
  // Steps until time() has advanced by `duration` (the last step shortened to land on it).
  void advance(double duration);

  // --- inlet patches (the nozzles) ------------------------------------------------------------
  int add_inlet_patch(const InletPatchSpec& spec);
  int patch_count() const;
  int patch_index(const std::string& name) const;  // -1 if none
  const PatchInfo& patch(int index) const;
  void set_patch_velocity(int index, double velocity);  // m/s along the patch direction; any step
  double patch_velocity(int index) const;

  // --- fields for the coupling (cells numbered as Grid::cell_index) ----------------------------
  // Void fraction for the next step, in (0, 1]; its change per step enters the continuity equation.
  void set_void_fraction(const std::vector<double>& eps);
  const std::vector<double>& void_fraction() const;
  // Momentum source S (N/m^3) per cell, applied every step until changed; distributed to the faces
  // so that sum_cells S V is exactly the force on the air.
  std::vector<Vec3>& momentum_source();
  const std::vector<Vec3>& momentum_source() const;
  // The force (N) the momentum source field puts on the air: sum_cells S V less what falls on cells
  // walled in on both sides along an axis (none in open air). For the coupling's conservation check.
  Vec3 applied_source_force() const;
  bool is_fluid(int cell) const;
  // Trilinear interpolation of the staggered fields at any point in the box (clamped to it).
  Vec3 velocity_at(const Vec3& p) const;
  double pressure_at(const Vec3& p) const;
  Vec3 pressure_gradient_at(const Vec3& p) const;  // of the dynamic pressure, Pa/m
  Vec3 cell_velocity(int cell) const;              // average of the cell's face velocities
  double cell_pressure(int cell) const;

  // --- initial conditions and diagnostics -----------------------------------------------------
  // Samples f at every active face, then projects to a divergence-free field.
  void set_velocity(const std::function<Vec3(const Vec3&)>& f);
  // Velocity component `axis` on face (i, j, k): i, j, k count faces along `axis` (0..n) and cells
  // across it.
  double face_velocity(int axis, int i, int j, int k) const;
  FastestCell fastest_cell() const;
  double kinetic_energy() const;  // J: sum over faces of rho u^2 / 2 V_face
  const StepStats& last_step() const;

  // --- output -------------------------------------------------------------------------------
  // Enables the VTK series (folder/air.pvd, air_NNNNNN.vtr every settings().output.interval s) and
  // the per-step log folder/air_log.csv (step, time, dt, CFL, pressure iterations and residual).
  void set_output_folder(const std::string& folder);
  void write_vtk(const std::string& path) const;

  // --- checkpoints --------------------------------------------------------------------------
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortsim::cfd
