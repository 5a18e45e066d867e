// Explicit diffusion in stages (first-order Runge-Kutta-Legendre, RKL1): Meyer, Balsara & Aslam,
// "A second-order accurate super time-stepping formula for the diffusion equation", MNRAS 422
// (2012) 2102-2115, Sec. 2. With L = nu lap (the explicit stencil of momentum.cpp, wall links
// included) and the step dt:
//   Y_0 = v,  Y_1 = Y_0 + w1 dt L Y_0,
//   Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + w1 mu_j dt L Y_{j-1}  (j = 2..s),  v <- Y_s,
//   w1 = 2 / (s^2 + s),  mu_j = (2j - 1) / j,  nu_j = (1 - j) / j.
// Its amplification is the Legendre polynomial P_s(1 + w1 dt lambda), bounded by 1 for
// dt |lambda| <= s (s + 1), so s stages reach s (s + 1) / 2 forward-Euler steps: the number of
// stages grows with the square root of dt over the viscous limit, against one multigrid solve per
// component for backward Euler. Like backward Euler it is first order in time and acts on the
// convected field (operator splitting), so a steady state is the same.
#include "solver_impl.hpp"

#include <cmath>
#include <utility>

namespace sortsim::cfd {

namespace {
// One stage on a row of faces: o = mu y1 + nu y2 + c lap(y1) at active faces; held faces keep y1.
void stage_row(const double* __restrict y1, const double* __restrict y2, double* __restrict o,
               const std::uint8_t* __restrict st, const double* __restrict cpx, const double* __restrict cmx,
               double cpy, double cmy, double cpz, double cmz, long s0, long s1, long s2, int nx, double mu,
               double nu, double c) {
  for (int i = 0; i < nx; ++i) {
    const double y = y1[i];
    const double lap = cpx[i] * (y1[i + s0] - y) + cmx[i] * (y1[i - s0] - y) + cpy * (y1[i + s1] - y) +
                       cmy * (y1[i - s1] - y) + cpz * (y1[i + s2] - y) + cmz * (y1[i - s2] - y);
    o[i] = (st[i] & 1u) ? mu * y + nu * y2[i] + c * lap : y;
  }
}
}  // namespace

int FlowSolver::Impl::diffuse_legendre(double dt, VelocityField& v) {
  // Stages for stability: s (s + 1) / 2 forward-Euler steps of dt_FE = viscous_number / viscous_rate
  // (the margin the explicit scheme keeps).
  const double ratio = dt * viscous_rate / settings.time.viscous_number;
  int s = 1;
  while (0.5 * s * (s + 1) < ratio) ++s;
  for (int a = 0; a < 3; ++a) {
    if (stage_a[a].size() != v[a].size()) stage_a[a] = v[a];
    if (stage_b[a].size() != v[a].size()) stage_b[a] = v[a];
  }
  const double w1 = 2.0 / (static_cast<double>(s) * (s + 1));
  VelocityField* y2 = &v;        // Y_{j-2}
  VelocityField* y1 = &v;        // Y_{j-1}
  VelocityField* out = &stage_a; // Y_j
  for (int j = 1; j <= s; ++j) {
    const double mu = j == 1 ? 1.0 : (2.0 * j - 1.0) / j;
    const double nuj = j == 1 ? 0.0 : (1.0 - j) / j;
    const double c = w1 * mu * dt * nu;
    fill_ghosts(*y1, 1);  // the stencil reaches one face out
    for (int a = 0; a < 3; ++a) {
      const double* ya = (*y1)[a].data();
      const double* yb = (*y2)[a].data();
      double* o = (*out)[a].data();
      const std::uint8_t* st = state[a].data();
      const long s0 = lay.s[0], s1 = lay.s[1], s2 = lay.s[2];
      const double *cpx = diff_plus[a][0].data() + detail::G, *cmx = diff_minus[a][0].data() + detail::G;
      const double *cpy = diff_plus[a][1].data() + detail::G, *cmy = diff_minus[a][1].data() + detail::G;
      const double *cpz = diff_plus[a][2].data() + detail::G, *cmz = diff_minus[a][2].data() + detail::G;
      const int nx = lay.faces(a, 0), ny = lay.faces(a, 1), nz = lay.faces(a, 2);
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
      for (int k = 0; k < nz; ++k)
        for (int jj = 0; jj < ny; ++jj) {
          const long base = lay.idx(0, jj, k);
          stage_row(ya + base, yb + base, o + base, st + base, cpx, cmx, cpy[jj], cmy[jj], cpz[k], cmz[k], s0,
                    s1, s2, nx, mu, nuj, c);
        }
      // Wall links replace the plain neighbour term, as in the explicit stencil (serial, fixed order).
      for (const auto& l : links[a])
        o[l.face] += c * (l.coef_wall * (l.u_wall - ya[l.face]) - l.coef_plain * (ya[l.neighbour] - ya[l.face]));
    }
    // Y_{j-1} becomes Y_{j-2} and Y_j becomes Y_{j-1}; the buffer of Y_{j-2} (after the first
    // stage: the third buffer) takes the next stage.
    VelocityField* next = j == 1 ? &stage_b : y2;
    y2 = y1;
    y1 = out;
    out = next;
  }
  if (y1 != &v) std::swap(v, *y1);
  return s;
}

}  // namespace sortsim::cfd
