// Fields at arbitrary points, for the coupling (air velocity and pressure gradient at each sphere).
#include "interp.hpp"
#include "solver_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortsim::cfd {

using detail::G;

double FlowSolver::Impl::interpolate_face(const std::vector<double>& f, int a, const Vec3& x) const {
  const double xx[3] = {x.x(), x.y(), x.z()};
  return detail::trilinear(f.data(), lay, ax.data(), a, xx);
}

Vec3 FlowSolver::Impl::velocity_at(const VelocityField& v, const Vec3& x) const {
  return {interpolate_face(v[0], 0, x), interpolate_face(v[1], 1, x), interpolate_face(v[2], 2, x)};
}

namespace {
// Cell-centred position along an axis, clamped to the interior centres (no ghost pressures).
void centre_position(const detail::AxisGeom& g, double x, int& i, double& t) {
  if (g.n == 1) {
    i = 0;
    t = 0.0;
    return;
  }
  x = std::clamp(detail::fold(g, x), g.centre(0), g.centre(g.n - 1));
  const int c = detail::locate_node(g, x);
  i = std::clamp(x < g.centre(c) ? c - 1 : c, 0, g.n - 2);
  t = std::clamp((x - g.centre(i)) / g.dc(i + 1), 0.0, 1.0);
}
}  // namespace

Vec3 FlowSolver::velocity_at(const Vec3& p) const { return impl_->velocity_at(impl_->u, p); }

double FlowSolver::pressure_at(const Vec3& x) const {
  const auto& s = *impl_;
  int i[3];
  double t[3];
  for (int d = 0; d < 3; ++d) centre_position(s.ax[d], x[d], i[d], t[d]);
  double v = 0.0;
  for (int c = 0; c < 8; ++c) {
    int ijk[3];
    double w = 1.0;
    for (int d = 0; d < 3; ++d) {
      const int bit = (c >> d) & 1;
      ijk[d] = std::min(i[d] + bit, s.lay.n[d] - 1);
      w *= bit ? t[d] : 1.0 - t[d];
    }
    if (w != 0.0) v += w * s.p[s.lay.idx(ijk[0], ijk[1], ijk[2])];
  }
  return v;
}

// Gradient of p on the faces (where the projection uses it), interpolated like a velocity component
// over the interior faces; faces next to solid cells take the gradient of the fluid side.
Vec3 FlowSolver::pressure_gradient_at(const Vec3& x) const {
  const auto& s = *impl_;
  Vec3 g = Vec3::Zero();
  for (int a = 0; a < 3; ++a) {
    const auto& A = s.ax[a];
    if (A.n < 2 && !A.periodic) continue;
    int i[3];
    double t[3];
    for (int d = 0; d < 3; ++d) {
      if (d == a) {
        const int lo = A.periodic ? 0 : 1, hi = A.periodic ? A.n : A.n - 1;
        const double xx = std::clamp(detail::fold(A, x[d]), A.node(lo), A.node(hi));
        int c = std::clamp(detail::locate_node(A, xx), lo, std::max(lo, hi - 1));
        i[d] = c;
        t[d] = hi > lo ? std::clamp((xx - A.node(c)) / A.width(c), 0.0, 1.0) : 0.0;
      } else {
        centre_position(s.ax[d], x[d], i[d], t[d]);
      }
    }
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
      int ijk[3];
      double w = 1.0;
      for (int d = 0; d < 3; ++d) {
        const int bit = (c >> d) & 1;
        ijk[d] = i[d] + bit;
        if (d != a) ijk[d] = std::min(ijk[d], s.lay.n[d] - 1);
        w *= bit ? t[d] : 1.0 - t[d];
      }
      if (w == 0.0) continue;
      const long f = s.lay.idx(ijk[0], ijk[1], ijk[2]);
      const long fl = f - s.lay.s[a];
      const bool fh_ok = s.fluid[f] || (A.periodic && ijk[a] == A.n);
      const bool fl_ok = s.fluid[fl] || (A.periodic && ijk[a] == 0);
      double grad = 0.0;
      if (fh_ok && fl_ok) grad = (s.p[f] - s.p[fl]) * s.inv_grad_dist[a][ijk[a] + G];
      v += w * grad;
    }
    g[a] = v;
  }
  return g;
}

Vec3 FlowSolver::cell_velocity(int cell) const {
  const auto& s = *impl_;
  const auto ijk = s.grid.cell_ijk(cell);
  const long c = s.lay.idx(ijk[0], ijk[1], ijk[2]);
  return {0.5 * (s.u[0][c] + s.u[0][c + s.lay.s[0]]), 0.5 * (s.u[1][c] + s.u[1][c + s.lay.s[1]]),
          0.5 * (s.u[2][c] + s.u[2][c + s.lay.s[2]])};
}

double FlowSolver::cell_pressure(int cell) const {
  const auto ijk = impl_->grid.cell_ijk(cell);
  return impl_->p[impl_->lay.idx(ijk[0], ijk[1], ijk[2])];
}

double FlowSolver::face_velocity(int axis, int i, int j, int k) const {
  return impl_->u[axis][impl_->lay.idx(i, j, k)];
}

FastestCell FlowSolver::fastest_cell() const {
  const auto& s = *impl_;
  FastestCell best;
  double best2 = -1.0;
  for (int c = 0; c < s.grid.cell_count(); ++c) {
    const auto ijk = s.grid.cell_ijk(c);
    const long f = s.lay.idx(ijk[0], ijk[1], ijk[2]);
    if (!s.fluid[f]) continue;
    double s2 = 0.0;
    bool finite = true;
    for (int d = 0; d < 3; ++d) {
      const double lo = s.u[d][f], hi = s.u[d][f + s.lay.s[d]];
      finite = finite && std::isfinite(lo) && std::isfinite(hi);
      const double v = std::max(std::fabs(lo), std::fabs(hi));
      s2 += v * v;
    }
    if (!finite) return {c, s.grid.cell_centre(c), std::numeric_limits<double>::infinity(), false};
    if (s2 > best2) {
      best2 = s2;
      best = {c, s.grid.cell_centre(c), std::sqrt(s2), true};
    }
  }
  return best;
}

bool FlowSolver::is_fluid(int cell) const {
  const auto ijk = impl_->grid.cell_ijk(cell);
  return impl_->fluid[impl_->lay.idx(ijk[0], ijk[1], ijk[2])] != 0;
}

}  // namespace sortsim::cfd
