// Internal: the state of a FlowSolver and the pieces of a step, each defined in its own file:
//   mesh_build.cpp   solid cells, face states, wall links, stencil coefficients (from geometry)
//   boundary.cpp     ghost values of the domain boundary conditions
//   momentum.cpp     diffusion, momentum sources, inlet patches
//   projection.cpp   pressure Poisson right-hand side, solve, correction, divergence
//   advection_*.cpp  the convection schemes (registered by name)
//   probe.cpp        interpolation at points; output.cpp VTK and log; checkpoint.cpp state
#pragma once

#include "poisson.hpp"
#include "staggered.hpp"

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/core/registry.hpp"
#include "sortsim/core/vtk_output.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sortsim::cfd {

using VelocityField = std::array<std::vector<double>, 3>;

// A convection scheme: advects the face velocities over dt. Small class chosen by name
// (`air.convection`); registered in its own file.
class AdvectionScheme {
 public:
  virtual ~AdvectionScheme() = default;
  // Courant number (dt sum_d |u_d| / h_d) above which the scheme is unstable; infinity if none.
  virtual double cfl_limit() const = 0;
  // Default target Courant number of the adaptive time step.
  virtual double default_cfl() const = 0;
  // out[a][f] = u[a] advected over dt at every kActive face f, out[a][f] = u[a][f] at the other faces
  // of the interior range (ghosts of `out` are not set). The ghosts of s.u are filled on entry.
  virtual void advect(FlowSolver::Impl& s, double dt, VelocityField& out) = 0;
  // Local sub-steps (air.time_step.local_substeps) need both of these; a scheme without them
  // convects everywhere in every sub-step. advect_local: as advect(), over dt at the faces of
  // s.substep (the region) and over dt_outside at the others. advect_region: out[a][f] at the
  // region's faces only, nothing else written.
  virtual bool has_local_substeps() const { return false; }
  virtual void advect_local(FlowSolver::Impl& s, double dt, double dt_outside, VelocityField& out) {
    (void)dt_outside;
    advect(s, dt, out);
  }
  virtual void advect_region(FlowSolver::Impl& s, double dt, VelocityField& out) { advect(s, dt, out); }
};
struct AdvectionSchemes {
  static constexpr const char* kind = "convection scheme";
  using Factory = std::unique_ptr<AdvectionScheme>();
  using Keys = void();
};
using AdvectionRegistry = Registry<AdvectionSchemes>;

namespace detail {
struct PatchData {
  PatchInfo info;
  double velocity = 0.0;
  std::vector<std::pair<int, long>> boundary_faces;  // (axis, padded index) of Boundary patches
  std::vector<double> boundary_value;                // velocity per unit patch speed on each
  std::vector<PatchFaceWeight> face_weights;         // Volume patches
  std::vector<PatchCellWeight> cell_weights;
};

// Where a step convects in sub-steps when they are local (substep_region.cpp): cells whose Courant
// number over the step exceeds air.time_step.advection_cfl, the reach of the blowing inlet patches
// in the step, and a margin around both. A face belongs to it when a cell beside it does.
struct RegionFace {
  long f;
  int i, j, k;
};
struct SubstepRegion {
  std::vector<std::uint8_t> cell;               // padded cells: 1 inside
  std::array<std::vector<RegionFace>, 3> faces;  // kActive faces inside, per component
  std::vector<std::uint8_t> hot, scratch;       // interior cells, dense: before and during the dilation
  bool in(long f, long stride) const { return (cell[f] | cell[f - stride]) != 0; }
};
}  // namespace detail

// Backward-Euler diffusion solves, one Helmholtz multigrid per velocity component
// (diffusion_implicit.cpp).
struct ImplicitDiffusion {
  struct Coupling {
    long cell;        // multigrid index of the active face
    double coef;      // its share of the diagonal, times the neighbour value goes to the right side
    long neighbour;   // padded index of a held face whose current value is used, or -1: `value`
    double value;
  };
  std::array<detail::Multigrid, 3> mg;
  std::array<std::vector<double>, 3> volume, bc_shift;
  std::array<std::vector<Coupling>, 3> couplings;
  std::vector<double> b, x, w;
  double dt_nu = -1.0;
  int iterations = 0;
  void setup(const FlowSolver::Impl& s);
  void solve(FlowSolver::Impl& s, double dt, double u_ref, VelocityField& out);
};

struct FlowSolver::Impl {
  Settings settings;
  Grid grid;
  detail::Layout lay;
  std::array<detail::AxisGeom, 3> ax;
  std::array<bool, 3> periodic{};
  double nu = 0.0;   // m^2/s
  // Loops go parallel only on grids where that pays: under load a parallel region on a small grid
  // costs more in waiting than it saves.
  bool parallel = true;
  double rho = 1.0;  // kg/m^3

  // Staggered fields (padded layout) and scratch of the same shape.
  VelocityField u, ustar, scratch_lo, scratch_hi;
  VelocityField u_start;  // the field at the start of a step convected in sub-steps
  detail::SubstepRegion substep;  // where sub-steps are taken, when they are local
  std::vector<double> p;
  // The pressure of the step before and that step's length: the solve starts from the linear
  // extrapolation p^n + (dt / dt_prev) (p^n - p^{n-1}). dt_prev = 0: no history (first step, or
  // after an initial projection), start from p^n.
  std::vector<double> p_prev;
  double dt_prev = 0.0;
  std::array<std::vector<std::uint8_t>, 3> state;  // detail::FaceState per face
  std::vector<std::uint8_t> fluid;                  // per padded cell: 1 fluid, 0 solid or outside
  std::array<std::vector<detail::WallLink>, 3> links;
  std::array<std::vector<long>, 3> active_faces;    // kActive faces, in index order

  // Per-axis 1D coefficients (index + G) for component a along direction d:
  // diffusion cp/cm (faces +/-), inverse CV length for convection, inverse distance for gradients.
  std::array<std::array<std::vector<double>, 3>, 3> diff_plus, diff_minus, inv_len;
  std::array<std::vector<double>, 3> inv_grad_dist;  // along axis a, at face index i (+G)

  // Coupling fields: public cell numbering.
  std::vector<double> eps, eps_next;
  std::vector<Vec3> source;
  bool eps_changed = true;
  std::array<std::vector<double>, 3> eps_face;        // padded, faces
  std::array<std::vector<double>, 3> share_lo, share_hi;  // padded cells: force shares to faces
  std::array<std::vector<double>, 3> face_volume;     // padded faces: control volume V_f

  // Inlet patches.
  std::vector<detail::PatchData> patches;
  VelocityField q_face, j_face;  // 1/s and m/s^2: implicit patch source q (u_in - u)
  std::vector<double> q_cell;    // m^3/s into each padded cell
  std::vector<long> patch_cells_touched;
  std::array<std::vector<long>, 3> patch_faces_touched;

  // Pressure solve.
  detail::Multigrid mg;
  std::vector<double> mg_b, mg_x, mg_w, cell_h_over_v;  // MG layout
  bool has_dirichlet = false;
  bool has_open_faces = false;
  // Pressure held at open boundary faces (padded layout, at the ghost cell beyond each face; Pa):
  // 0, or -rho u_n^2 / 2 where air enters (settings.outlet_total_pressure), from the velocity of the
  // last step.
  std::vector<double> p_open;

  std::unique_ptr<AdvectionScheme> advection;
  std::unique_ptr<ImplicitDiffusion> implicit;  // when settings.diffusion is Implicit
  VelocityField stage_a, stage_b;               // Legendre diffusion: two earlier stages
  double cfl_target = 0.5;
  // Cache of the cells' part of max_rate() for the current velocities (the patches' part is cheap
  // and changes with every valve switch: it is added on each call).
  mutable bool rate_valid = false;
  mutable double rate_cache = 0.0, speed_cache = 0.0;
  double boundary_speed = 0.0;  // m/s, largest wall/inlet velocity of the domain faces
  double viscous_rate = 0.0;    // 1/s: Gershgorin bound of nu L (forward Euler stable for dt * it <= 1)
  double diffusion_rate = 0.0;  // 1/s: the viscous rate where it limits the step (explicit diffusion), else 0

  double time = 0.0;
  long step_count = 0;
  StepStats stats;

  // Output.
  std::string out_dir;
  vtk::Series series;
  io::LineLog log;
  double next_output_time = 0.0;
  int output_index = 0;

  Impl(const Settings& s, const std::vector<geometry::Part>& parts);

  // mesh_build.cpp
  void build_mesh(const std::vector<geometry::Part>& parts);
  void compute_shares();
  Vec3 face_position(int a, int i, int j, int k) const;
  // boundary.cpp
  // Ghost layers 1..layers of every face (the diffusion stencil needs one, the TVD limiters G).
  void fill_ghosts(VelocityField& v, int layers = detail::G) const;
  void fill_pressure_ghosts(std::vector<double>& q) const;
  void update_open_pressure();  // p_open from u (total-pressure open faces only)
  // momentum.cpp
  void add_diffusion_and_sources(double dt, VelocityField& out, bool explicit_diffusion) const;
  void apply_patch_sources(double dt, VelocityField& out) const;
  // diffusion_legendre.cpp: v <- v diffused for dt in stages; returns the number of stages.
  int diffuse_legendre(double dt, VelocityField& v);
  void update_patches();
  int add_patch(const InletPatchSpec& spec);
  // projection.cpp
  void update_pressure_coefficients();
  void project(double dt, double u_ref, bool with_sources = true);
  // One pass over the cells: the cells' part of max_rate() into its cache and, with `divergence`
  // (after a step), the returned largest |net flux - source| h / (V u_ref); 0 without.
  double scan_cells(bool divergence, double dt, double u_ref) const;
  // flow_solver.cpp
  double max_rate(double* cfl_rate, double* max_speed) const;  // see stable_time_step()
  // Cell (i, j, k) at padded index c: its rate sum_d max|u_d| / h_d and squared speed bound.
  void cell_rate(long c, int i, int j, int k, double& rate, double& speed2) const {
    const int ijk[3] = {i, j, k};
    for (int d = 0; d < 3; ++d) {
      const double v = std::max(std::fabs(u[d][c]), std::fabs(u[d][c + lay.s[d]]));
      rate += v / ax[d].width(ijk[d]);
      speed2 += v * v;
    }
  }
  double stable_dt() const;
  double next_dt() const;
  int advection_substeps(double dt) const;
  // substep_region.cpp: builds `substep` for a step of dt; returns its share of the active faces.
  double mark_substep_region(double dt);
  void do_step(double dt);
  // output.cpp
  void write_vtk(const std::string& path) const;
  void after_step_output();
  // probe.cpp
  double interpolate_face(const std::vector<double>& f, int a, const Vec3& x) const;
  Vec3 velocity_at(const VelocityField& v, const Vec3& x) const;
};

}  // namespace sortsim::cfd
