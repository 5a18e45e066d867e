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
#include "diffusion_stencil.hpp"
#include "solver_impl.hpp"

#include <cmath>
#include <utility>

namespace sortsim::cfd {

namespace {
// One stage on a row of faces: o = mu y1 + nu y2 + c lap(y1) at active faces; held faces keep y1.
void stage_row(const double* __restrict y1, const double* __restrict y2, double* __restrict o,
               const std::uint8_t* __restrict st, const detail::DiffusionRow& r, double mu, double nu, double c) {
  const double* __restrict cpx = r.cpx;
  const double* __restrict cmx = r.cmx;
  const double cpy = r.cpy, cmy = r.cmy, cpz = r.cpz, cmz = r.cmz;
  const long s0 = r.s0, s1 = r.s1, s2 = r.s2;
  for (int i = 0; i < r.nx; ++i) {
    const double lap = detail::laplacian(y1, i, cpx, cmx, cpy, cmy, cpz, cmz, s0, s1, s2);
    o[i] = (st[i] & 1u) ? mu * y1[i] + nu * y2[i] + c * lap : y1[i];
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
      detail::for_each_diffusion_row(*this, a, [&](long base, const detail::DiffusionRow& r) {
        stage_row(ya + base, yb + base, o + base, st + base, r, mu, nuj, c);
      });
      // Wall links replace the plain neighbour term, as in the explicit stencil (serial, fixed order).
      for (const auto& l : links[a]) o[l.face] += c * detail::wall_link_term(l, ya);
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
