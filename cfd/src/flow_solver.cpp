// FlowSolver: construction, time-step control and the step itself.
#include "solver_impl.hpp"

#include "sortsim/core/progress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sortsim::cfd {

using detail::G;
using detail::kActive;
using detail::kFixed;

namespace {
// Gershgorin bound of the explicit diffusion operator: nu times the largest diagonal, wall links
// included. Forward Euler is stable for dt * this <= 1 (and the classic h^2 / (6 nu) on a cube).
double diffusion_diagonal(const FlowSolver::Impl& s) {
  if (s.nu == 0.0) return 0.0;
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) {
    double diag = 0.0;
    for (int d = 0; d < 3; ++d) {
      // One cell between faces without shear (slip, open): the mirrored ghosts cancel that axis.
      const auto t0 = s.settings.boundaries[2 * d].type, t1 = s.settings.boundaries[2 * d + 1].type;
      const auto no_shear = [](BoundaryType t) { return t == BoundaryType::Slip || t == BoundaryType::Outlet; };
      if (s.lay.n[d] == 1 && no_shear(t0) && no_shear(t1)) continue;
      double m = 0.0;
      const auto& cp = s.diff_plus[a][d];
      const auto& cm = s.diff_minus[a][d];
      for (std::size_t i = 0; i < cp.size(); ++i) m = std::max(m, cp[i] + cm[i]);
      diag += m;
    }
    double extra = 0.0;
    for (const auto& l : s.links[a]) extra = std::max(extra, l.coef_wall - l.coef_plain);
    worst = std::max(worst, diag + extra);
  }
  return s.nu * worst;
}
}  // namespace

FlowSolver::Impl::Impl(const Settings& s, const std::vector<geometry::Part>& parts) : settings(s) {
  if (!(s.density > 0.0) || !(s.viscosity >= 0.0))
    throw std::invalid_argument("air: density must be > 0 and viscosity >= 0");
  rho = s.density;
  nu = s.viscosity / s.density;
  grid = Grid(s.domain_min, s.domain_max, s.axes);
  for (int d = 0; d < 3; ++d) {
    const bool lo = s.boundaries[2 * d].type == BoundaryType::Periodic;
    const bool hi = s.boundaries[2 * d + 1].type == BoundaryType::Periodic;
    if (lo != hi)
      throw std::invalid_argument(std::string("air.boundaries: axis ") + "xyz"[d] +
                                  " is periodic on one face only");
    // One cell across a periodic axis couples a cell with itself: the same as a symmetry plane.
    periodic[d] = lo && grid.cells(d) >= 2;
    if (lo && !periodic[d]) settings.boundaries[2 * d].type = settings.boundaries[2 * d + 1].type = BoundaryType::Slip;
    if (periodic[d] && grid.cells(d) % 2 != 0)
      throw std::invalid_argument(std::string("air.grid: a periodic axis needs an even cell count (axis ") +
                                  "xyz"[d] + ")");
  }
  lay = detail::Layout({grid.cells(0), grid.cells(1), grid.cells(2)});
  parallel = grid.cell_count() >= 8192;
  for (int d = 0; d < 3; ++d) ax[d] = detail::make_axis(grid.nodes(d), periodic[d]);
  for (int a = 0; a < 3; ++a) {
    u[a].assign(lay.size, 0.0);
    ustar[a].assign(lay.size, 0.0);
    scratch_lo[a].assign(lay.size, 0.0);
    scratch_hi[a].assign(lay.size, 0.0);
    q_face[a].assign(lay.size, 0.0);
    j_face[a].assign(lay.size, 0.0);
    eps_face[a].assign(lay.size, 1.0);
  }
  p.assign(lay.size, 0.0);
  p_prev.assign(lay.size, 0.0);
  p_open.assign(lay.size, 0.0);
  q_cell.assign(lay.size, 0.0);
  eps.assign(grid.cell_count(), 1.0);
  eps_next = eps;
  source.assign(grid.cell_count(), Vec3::Zero());

  build_mesh(parts);
  for (int a = 0; a < 3; ++a)
    for (long f = 0; f < lay.size; ++f)
      if (state[a][f] != kFixed) u[a][f] = s.initial_velocity[a];

  std::array<std::vector<double>, 3> widths;
  for (int d = 0; d < 3; ++d)
    for (int i = 0; i < grid.cells(d); ++i) widths[d].push_back(grid.width(d, i));
  mg.setup(lay.n, periodic, widths, s.pressure.smoothing_sweeps);
  mg_b.assign(mg.size(), 0.0);
  mg_x.assign(mg.size(), 0.0);
  mg_w.assign(mg.size(), 0.0);
  cell_h_over_v.assign(mg.size(), 0.0);
  for (int k = 0; k < lay.n[2]; ++k)
    for (int j = 0; j < lay.n[1]; ++j)
      for (int i = 0; i < lay.n[0]; ++i) {
        const double wx = grid.width(0, i), wy = grid.width(1, j), wz = grid.width(2, k);
        cell_h_over_v[mg.index(i, j, k)] = std::min({wx, wy, wz}) / (wx * wy * wz);
      }

  advection = AdvectionRegistry::create(s.convection);
  cfl_target = s.time.cfl > 0.0 ? s.time.cfl : advection->default_cfl();
  if (cfl_target > advection->cfl_limit())
    throw std::invalid_argument("air.time_step.cfl = " + config::format_double(cfl_target) +
                                " exceeds the stability limit " +
                                config::format_double(advection->cfl_limit()) + " of " + s.convection);
  viscous_rate = diffusion_diagonal(*this);
  diffusion_rate = s.diffusion == Diffusion::Explicit ? viscous_rate : 0.0;
  for (const auto& b : settings.boundaries)
    if (b.type == BoundaryType::Wall || b.type == BoundaryType::Inlet)
      boundary_speed = std::max(boundary_speed, b.velocity.norm());
  if (s.diffusion == Diffusion::Implicit && nu > 0.0) {
    implicit = std::make_unique<ImplicitDiffusion>();
    implicit->setup(*this);
  }
  for (const auto& spec : s.inlets) add_patch(spec);
  update_pressure_coefficients();
  fill_ghosts(u);
}

// Largest rate of the explicit operators: sum_d |u_d| / h_d over cells (and inlet patches), and the
// diagonal of the explicit diffusion operator nu * (sum of stencil coefficients incl. wall links).
double FlowSolver::Impl::max_rate(double* cfl_rate, double* max_speed) const {
  if (!rate_valid) scan_cells(false, 0.0, 1.0);
  // Boundary patches set their face velocity at the start of the next step: count it now. Volume
  // patches act through an implicit source whose effect shows in the face velocities above.
  double rate = rate_cache;
  for (const auto& pd : patches) {
    if (pd.info.kind != PatchKind::Boundary) continue;
    double hmin = 1e300;
    for (int d = 0; d < 3; ++d) hmin = std::min(hmin, grid.min_width(d));
    rate = std::max(rate, std::fabs(pd.velocity) * pd.info.velocity_scale / hmin);
  }
  if (cfl_rate) *cfl_rate = rate;
  if (max_speed) *max_speed = speed_cache;
  return rate;
}

double FlowSolver::Impl::stable_dt() const {
  double conv = 0.0;
  max_rate(&conv, nullptr);
  const double visc = diffusion_rate;
  const double lim = advection->cfl_limit();
  const double rate = (std::isfinite(lim) ? conv / lim : 0.0) + visc;
  return rate > 0.0 ? 1.0 / rate : std::numeric_limits<double>::infinity();
}

// Sub-steps of the convection: the step's Courant number over air.time_step.advection_cfl, with the
// blowing volume patches counted at their exit speed (the field does not show a jet yet in the step
// that opens it).
int FlowSolver::Impl::advection_substeps(double dt) const {
  const double limit = settings.time.advection_cfl;
  if (!(limit > 0.0)) return 1;
  double rate = 0.0;
  max_rate(&rate, nullptr);
  double hmin = 1e300;
  for (int d = 0; d < 3; ++d) hmin = std::min(hmin, grid.min_width(d));
  for (const auto& pd : patches)
    if (pd.info.kind == PatchKind::Volume && pd.velocity > 0.0) rate = std::max(rate, pd.velocity / hmin);
  const double courant = rate * dt;
  return std::max(1, static_cast<int>(std::ceil(courant / limit * (1.0 - 1e-9))));
}

double FlowSolver::Impl::next_dt() const {
  const auto& tc = settings.time;
  if (!tc.adaptive) return tc.fixed_dt;
  double conv = 0.0;
  max_rate(&conv, nullptr);
  const double visc = diffusion_rate;
  const double rate = conv / cfl_target + visc / tc.viscous_number;
  const double limit = rate > 0.0 ? std::min(tc.max_dt, 1.0 / rate) : tc.max_dt;
  // Keep the last step while it is within 20 % below the limit: fewer changes of dt keep the implicit
  // operators (and the warm-started pressure) from being rebuilt every step.
  const double last = stats.dt;
  if (last > 0.0 && last <= limit && last >= limit / 1.2) return last;
  return limit;
}

void FlowSolver::Impl::do_step(double dt) {
  const auto t0 = std::chrono::steady_clock::now();
  update_patches();
  const double limit = stable_dt();
  if (dt > limit * (1.0 + 1e-9)) {
    double conv = 0.0, speed = 0.0;
    max_rate(&conv, &speed);
    const config::Location loc =
        settings.time.fixed_dt_location.file.empty() ? config::Location{"(settings)", 0, 0}
                                                     : settings.time.fixed_dt_location;
    throw config::Error(loc, settings.time.fixed_dt_key,
                        "a time step at or below the stability limit " + config::format_double(limit) +
                            " s of '" + settings.convection + "' (Courant number <= " +
                            config::format_double(advection->cfl_limit()) +
                            " and explicit diffusion) at the current air speed " +
                            config::format_double(speed) + " m/s",
                        config::format_double(dt) + " s");
  }
  fill_ghosts(u);
  // Velocity scale of the divergence tolerance: the air speed at the start of the step, the boundary
  // and patch speeds (the scale is all it sets; it need not be exact).
  double u_ref = std::max(speed_cache, boundary_speed);
  for (const auto& pd : patches) u_ref = std::max(u_ref, std::fabs(pd.velocity));
  u_ref = std::max(u_ref, 1e-30);
  const auto t_momentum = std::chrono::steady_clock::now();
  const int substeps = advection_substeps(dt);
  stats.advection_substeps = substeps;
  stats.substep_region = 0.0;
  if (substeps == 1) {
    advection->advect(*this, dt, ustar);
    add_diffusion_and_sources(dt, ustar, settings.diffusion == Diffusion::Explicit);
  } else {
    // Each sub-step convects the last one's field and blows the jets into it; diffusion and the
    // sources of the step then act on the field the step started from.
    u_start = u;
    const double h = dt / substeps;
    const bool local = settings.time.local_substeps && advection->has_local_substeps();
    stats.substep_region = local ? mark_substep_region(dt) : 1.0;
    if (!local) {
      for (int k = 0; k < substeps; ++k) {
        advection->advect(*this, h, ustar);
        apply_patch_sources(h, ustar);
        if (k + 1 < substeps) {
          std::swap(u, ustar);
          fill_ghosts(u);
        }
      }
    } else {
      // The first sub-step convects the region over h and the rest over the whole step; the others
      // convect the region alone, in place: their values go into u beside the rest's.
      advection->advect_local(*this, h, dt, ustar);
      apply_patch_sources(h, ustar);
      std::swap(u, ustar);
      for (int k = 1; k < substeps; ++k) {
        fill_ghosts(u);
        advection->advect_region(*this, h, ustar);
        for (int a = 0; a < 3; ++a) {
          double* to = u[a].data();
          const double* from = ustar[a].data();
          for (const auto& rf : substep.faces[a]) to[rf.f] = from[rf.f];
        }
        apply_patch_sources(h, u);
      }
      std::swap(u, ustar);
    }
    std::swap(u, u_start);
    add_diffusion_and_sources(dt, ustar, settings.diffusion == Diffusion::Explicit);
  }
  if (implicit) {
    implicit->solve(*this, dt, u_ref, ustar);
    stats.diffusion_iterations = implicit->iterations;
  } else if (settings.diffusion == Diffusion::Legendre && nu > 0.0) {
    stats.diffusion_iterations = diffuse_legendre(dt, ustar);
  }
  if (substeps == 1) apply_patch_sources(dt, ustar);
  // Outlets: the predicted boundary velocity continues the interior one (zero gradient).
  for (int a = 0; a < 3; ++a) {
    const int n = lay.n[a];
    if (periodic[a]) continue;
    for (int side = 0; side < 2; ++side) {
      if (settings.boundaries[2 * a + side].type != BoundaryType::Outlet) continue;
      const int b = side == 0 ? 0 : n;
      const long inward = side == 0 ? lay.s[a] : -lay.s[a];
      const int e1 = (a + 1) % 3, e2 = (a + 2) % 3;
      for (int q = 0; q < lay.n[e2]; ++q)
        for (int r = 0; r < lay.n[e1]; ++r) {
          int ijk[3];
          ijk[a] = b;
          ijk[e1] = r;
          ijk[e2] = q;
          const long f = lay.idx(ijk[0], ijk[1], ijk[2]);
          if (state[a][f] != detail::kOpen) continue;
          if (state[a][f + inward] == kActive) ustar[a][f] = ustar[a][f + inward];
        }
    }
  }
  const auto t_pressure = std::chrono::steady_clock::now();
  stats.seconds_momentum = std::chrono::duration<double>(t_pressure - t_momentum).count();
  if (eps_changed) update_pressure_coefficients();
  project(dt, u_ref);
  stats.seconds_pressure = wall_seconds_since(t_pressure);
  fill_ghosts(u);
  stats.divergence = scan_cells(true, dt, u_ref);
  eps = eps_next;
  time += dt;
  ++step_count;
  stats.step = step_count;
  stats.time = time;
  stats.dt = dt;
  double conv = 0.0, speed = 0.0;
  max_rate(&conv, &speed);
  stats.cfl = conv * dt;
  stats.max_velocity = speed;
  stats.wall_seconds = wall_seconds_since(t0);
  after_step_output();
}

// ---- public API ----------------------------------------------------------------------------

FlowSolver::FlowSolver(const Settings& settings, const std::vector<geometry::Part>& parts)
    : impl_(std::make_unique<Impl>(settings, parts)) {}
FlowSolver::~FlowSolver() = default;
FlowSolver::FlowSolver(FlowSolver&&) noexcept = default;
FlowSolver& FlowSolver::operator=(FlowSolver&&) noexcept = default;

const Settings& FlowSolver::settings() const { return impl_->settings; }
const Grid& FlowSolver::grid() const { return impl_->grid; }
double FlowSolver::time() const { return impl_->time; }
long FlowSolver::steps() const { return impl_->step_count; }
double FlowSolver::stable_time_step() const { return impl_->stable_dt(); }
double FlowSolver::next_time_step() const { return impl_->next_dt(); }
void FlowSolver::step() { impl_->do_step(impl_->next_dt()); }
void FlowSolver::step(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("FlowSolver::step: dt must be > 0");
  impl_->do_step(dt);
}

void FlowSolver::advance(double duration) {
  const double t_end = impl_->time + duration;
  while (impl_->time < t_end) {
    double dt = impl_->next_dt();
    const double left = t_end - impl_->time;
    // Land exactly on t_end; avoid a sliver of a last step by splitting the remainder evenly.
    if (left <= dt * (1.0 + 1e-9)) dt = left;
    else if (left < 2.0 * dt) dt = 0.5 * left;
    impl_->do_step(dt);
    if (dt == left) impl_->time = t_end;
  }
}

int FlowSolver::add_inlet_patch(const InletPatchSpec& spec) { return impl_->add_patch(spec); }
int FlowSolver::patch_count() const { return static_cast<int>(impl_->patches.size()); }
int FlowSolver::patch_index(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->patches.size(); ++i)
    if (impl_->patches[i].info.spec.name == name) return static_cast<int>(i);
  return -1;
}
const PatchInfo& FlowSolver::patch(int index) const { return impl_->patches.at(index).info; }
void FlowSolver::set_patch_velocity(int index, double velocity) {
  if (!std::isfinite(velocity)) throw std::invalid_argument("set_patch_velocity: not a number");
  impl_->patches.at(index).velocity = velocity;
}
double FlowSolver::patch_velocity(int index) const { return impl_->patches.at(index).velocity; }

void FlowSolver::set_void_fraction(const std::vector<double>& e) {
  if (e.size() != impl_->eps_next.size())
    throw std::invalid_argument("set_void_fraction: expected one value per cell (" +
                                std::to_string(impl_->eps_next.size()) + "), got " +
                                std::to_string(e.size()));
  for (double v : e)
    if (!(v > 0.0 && v <= 1.0)) throw std::invalid_argument("set_void_fraction: values must be in (0, 1]");
  impl_->eps_next = e;
  impl_->eps_changed = true;
}
const std::vector<double>& FlowSolver::void_fraction() const { return impl_->eps_next; }
std::vector<Vec3>& FlowSolver::momentum_source() { return impl_->source; }
const std::vector<Vec3>& FlowSolver::momentum_source() const { return impl_->source; }

void FlowSolver::set_velocity(const std::function<Vec3(const Vec3&)>& f) {
  auto& s = *impl_;
  for (int a = 0; a < 3; ++a) {
    int lim[3];
    for (int d = 0; d < 3; ++d) lim[d] = s.lay.faces(a, d);
    for (int k = 0; k < lim[2]; ++k)
      for (int j = 0; j < lim[1]; ++j)
        for (int i = 0; i < lim[0]; ++i) {
          const long face = s.lay.idx(i, j, k);
          if (s.state[a][face] == kFixed) continue;
          s.u[a][face] = f(s.face_position(a, i, j, k))[a];
        }
  }
  s.fill_ghosts(s.u);
  for (int a = 0; a < 3; ++a) s.ustar[a] = s.u[a];
  double u_ref = 1e-30;
  for (int a = 0; a < 3; ++a)
    for (double v : s.u[a]) u_ref = std::max(u_ref, std::fabs(v));
  s.project(1.0, u_ref, false);
  s.rate_valid = false;
  std::fill(s.p.begin(), s.p.end(), 0.0);  // the projection's pressure of an initial field means nothing
  s.fill_ghosts(s.u);
}

double FlowSolver::kinetic_energy() const {
  const auto& s = *impl_;
  double e = 0.0;
  for (int a = 0; a < 3; ++a)
    for (long f : s.active_faces[a]) e += 0.5 * s.rho * s.u[a][f] * s.u[a][f] * s.face_volume[a][f];
  return e;
}

const StepStats& FlowSolver::last_step() const { return impl_->stats; }

}  // namespace sortsim::cfd
