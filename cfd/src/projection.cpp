// The projection: div(eps_f grad p) = rho / dt (div(eps_f u*) - q + d(eps)/dt), u = u* - dt/rho grad p.
// Volume-integrated on each cell: sum_f T_f (p_c - p_nb) = rho / dt (m_c - sum_f eps_f A_f u*_f . n)
// with T_f = eps_f A_f / d_f and m_c = Q_c - V_c (eps^{n+1} - eps^n) / dt, so that after the
// correction the net volume flux out of every cell equals m_c to the solver tolerance.
#include "solver_impl.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::cfd {

using detail::G;
using detail::kFixed;

void FlowSolver::Impl::update_pressure_coefficients() {
  const auto& n = lay.n;
  // Every step the particles move: one pass over each row of faces with the row's cell indices,
  // widths and boundary tests hoisted (this runs once per air step over every face).
  for (int a = 0; a < 3; ++a) {
    auto& ef = eps_face[a];
    ef.assign(lay.size, 1.0);
    const int e1 = (a + 1) % 3, e2 = (a + 2) % 3;
    auto& T = mg.transmissibility()[a];
    std::fill(T.begin(), T.end(), 0.0);
    const int lim = periodic[a] ? n[a] - 1 : n[a];
    const double* ig = inv_grad_dist[a].data() + G;
    const std::uint8_t* sta = state[a].data();
    const bool inlet_lo = !periodic[a] && settings.boundaries[2 * a].type == BoundaryType::Inlet;
    const bool inlet_hi = !periodic[a] && settings.boundaries[2 * a + 1].type == BoundaryType::Inlet;
    const long cs[3] = {1, n[0], static_cast<long>(n[0]) * n[1]};  // Grid::cell_index strides
    const int nx = lay.faces(a, 0), ny = lay.faces(a, 1), nz = lay.faces(a, 2);
    // Rows write their own faces only: parallel, the same bits.
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const int row[3] = {0, j, k};
        if (a != 0 && row[a] > lim) continue;
        // Cells below and above the face along a, at i = 0 of the row (a = 0: per face below).
        int lo[3] = {0, j, k}, hi[3] = {0, j, k};
        if (a != 0) {
          lo[a] -= 1;
          if (lo[a] < 0) lo[a] = periodic[a] ? n[a] - 1 : 0;
          if (hi[a] >= n[a]) hi[a] = n[a] - 1;
        }
        const long lo_row = lo[1] * cs[1] + lo[2] * cs[2], hi_row = hi[1] * cs[1] + hi[2] * cs[2];
        const bool row_inlet = a != 0 && ((row[a] == 0 && inlet_lo) || (row[a] == n[a] && inlet_hi));
        const long f_row = lay.idx(0, j, k);
        const long m_row = mg.index(0, j, k);
        for (int i = 0; i < nx; ++i) {
          if (a == 0 && i > lim) continue;
          long cl = lo_row + i, ch = hi_row + i;
          if (a == 0) {
            cl = lo_row + (i - 1 < 0 ? (periodic[0] ? n[0] - 1 : 0) : i - 1);
            ch = hi_row + std::min(i, n[0] - 1);
          }
          double e = 0.5 * (eps_next[cl] + eps_next[ch]);
          // An inlet face takes its air from outside, where there are no particles: its volume flux
          // is the inflow velocity times the area whatever lies on the inner side (a fluidised bed
          // resting on its distributor would otherwise get only eps times the superficial velocity).
          if (a == 0 ? ((i == 0 && inlet_lo) || (i == n[0] && inlet_hi)) : row_inlet) e = 1.0;
          const long f = f_row + i;
          ef[f] = e;
          if (sta[f] == kFixed) continue;
          const int ijk[3] = {i, j, k};
          const double area = ax[e1].width(ijk[e1]) * ax[e2].width(ijk[e2]);
          T[m_row + i] = e * area * ig[ijk[a]];
        }
      }
  }
  has_dirichlet = has_open_faces;
  mg.update_coefficients(has_dirichlet);
  eps_changed = false;
}

namespace {
// Net volume flux sum_f eps_f A_f u_f . n out of cell (i, j, k).
inline double net_flux(const FlowSolver::Impl& s, const VelocityField& v, int i, int j, int k) {
  const long c = s.lay.idx(i, j, k);
  const double wx = s.ax[0].width(i), wy = s.ax[1].width(j), wz = s.ax[2].width(k);
  const long sx = s.lay.s[0], sy = s.lay.s[1], sz = s.lay.s[2];
  long hx = c + sx, hy = c + sy, hz = c + sz;
  // Periodic axes: the high face of the last cell is face 0 (its duplicate face n is kept equal by
  // the ghost exchange, but the predictor writes face 0 only).
  if (s.periodic[0] && i == s.lay.n[0] - 1) hx = c - (s.lay.n[0] - 1) * sx;
  if (s.periodic[1] && j == s.lay.n[1] - 1) hy = c - (s.lay.n[1] - 1) * sy;
  if (s.periodic[2] && k == s.lay.n[2] - 1) hz = c - (s.lay.n[2] - 1) * sz;
  const auto& e = s.eps_face;
  return wy * wz * (e[0][hx] * v[0][hx] - e[0][c] * v[0][c]) +
         wx * wz * (e[1][hy] * v[1][hy] - e[1][c] * v[1][c]) +
         wx * wy * (e[2][hz] * v[2][hz] - e[2][c] * v[2][c]);
}
}  // namespace

void FlowSolver::Impl::project(double dt, double u_ref, bool with_sources) {
  const auto& n = lay.n;
  const double rho_dt = rho / dt;
  const double wscale = dt / (rho * u_ref);
  // A smooth pressure history extrapolates well; the step after a valve switches does not (it
  // overshoots), but on S1 the average solve is 8-14 % shorter than from p^n (README).
  const double extrapolate = with_sources && dt_prev > 0.0 ? std::min(dt / dt_prev, 1.0) : 0.0;
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const long c = lay.idx(i, j, k);
        const long m = mg.index(i, j, k);
        if (!fluid[c]) {
          mg_b[m] = mg_w[m] = mg_x[m] = 0.0;
          continue;
        }
        const int pc = grid.cell_index(i, j, k);
        double src = 0.0;
        if (with_sources) {
          const double vol = ax[0].width(i) * ax[1].width(j) * ax[2].width(k);
          src = q_cell[c] - vol * (eps_next[pc] - eps[pc]) / dt;
        }
        mg_b[m] = rho_dt * (src - net_flux(*this, ustar, i, j, k));
        mg_w[m] = wscale * cell_h_over_v[m];
        mg_x[m] = p[c] + extrapolate * (p[c] - p_prev[c]);
      }
  if (settings.outlet_total_pressure) {
    // Dirichlet values at open faces: T (p_c - p_open) moves T p_open to the right-hand side.
    const auto& T = mg.transmissibility();
    for (int a = 0; a < 3; ++a) {
      if (periodic[a]) continue;
      const int e1 = (a + 1) % 3, e2 = (a + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        if (settings.boundaries[2 * a + side].type != BoundaryType::Outlet) continue;
        for (int q2 = 0; q2 < n[e2]; ++q2)
          for (int q1 = 0; q1 < n[e1]; ++q1) {
            int face[3], cell[3];
            face[a] = side == 0 ? 0 : n[a];
            cell[a] = side == 0 ? 0 : n[a] - 1;
            face[e1] = cell[e1] = q1;
            face[e2] = cell[e2] = q2;
            const long c = lay.idx(cell[0], cell[1], cell[2]);
            if (!fluid[c]) continue;
            const long g = side == 0 ? c - lay.s[a] : lay.idx(face[0], face[1], face[2]);
            mg_b[mg.index(cell[0], cell[1], cell[2])] += T[a][mg.index(face[0], face[1], face[2])] * p_open[g];
          }
      }
    }
  }
  const auto& ps = settings.pressure;
  const auto st = mg.solve(mg_b, mg_x, mg_w, ps.tolerance, ps.max_iterations, ps.method == "mgpcg");
  stats.pressure_iterations = st.iterations;
  stats.pressure_residual = st.residual;
  stats.pressure_initial_residual = st.initial_residual;
  std::copy(p.begin(), p.end(), p_prev.begin());
  dt_prev = with_sources ? dt : 0.0;
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const long c = lay.idx(i, j, k);
        p[c] = fluid[c] ? mg_x[mg.index(i, j, k)] : 0.0;
      }
  fill_pressure_ghosts(p);
  const double dt_rho = dt / rho;
  double change = 0.0;
  for (int a = 0; a < 3; ++a) {
    const long sa = lay.s[a];
    const int nx = lay.faces(a, 0), ny = lay.faces(a, 1), nz = lay.faces(a, 2);
    const double* ig = inv_grad_dist[a].data() + G;
    double* ua = u[a].data();
    const double* us = ustar[a].data();
    const std::uint8_t* sta = state[a].data();
#pragma omp parallel for collapse(2) schedule(static) reduction(max : change) if (parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long f = base + i;
          if (sta[f] == kFixed) continue;
          const int ia = a == 0 ? i : (a == 1 ? j : k);
          const double v = us[f] - dt_rho * (p[f] - p[f - sa]) * ig[ia];
          change = std::max(change, std::fabs(v - ua[f]));
          ua[f] = v;
        }
      }
  }
  stats.max_change = change;
  // The entering velocities of this step set the open faces' pressure for the next solve (and the
  // ghosts that pressure_at() and the coupling's pressure gradient read until then).
  if (settings.outlet_total_pressure) {
    update_open_pressure();
    fill_pressure_ghosts(p);
  }
}

double FlowSolver::Impl::scan_cells(bool divergence, double dt, double u_ref) const {
  const auto& n = lay.n;
  double worst = 0.0, rate = 0.0, speed = 0.0;
#pragma omp parallel for collapse(2) schedule(static) reduction(max : worst, rate, speed) if (parallel)
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const long c = lay.idx(i, j, k);
        if (!fluid[c]) continue;
        if (divergence) {
          const int pc = grid.cell_index(i, j, k);
          const double vol = ax[0].width(i) * ax[1].width(j) * ax[2].width(k);
          const double src = dt > 0.0 ? q_cell[c] - vol * (eps_next[pc] - eps[pc]) / dt : 0.0;
          const double h = std::min({ax[0].width(i), ax[1].width(j), ax[2].width(k)});
          worst = std::max(worst, std::fabs(net_flux(*this, u, i, j, k) - src) * h / (vol * u_ref));
        }
        double r = 0.0, s2 = 0.0;
        cell_rate(c, i, j, k, r, s2);
        rate = std::max(rate, r);
        speed = std::max(speed, s2);
      }
  rate_cache = rate;
  speed_cache = std::sqrt(speed);
  rate_valid = true;
  return worst;
}

}  // namespace sortsim::cfd
