// Taylor-Green vortex in a periodic box [0, 2 pi]^2: u = sin x cos y F, v = -cos x sin y F,
// F = exp(-2 nu t) is an exact Navier-Stokes solution (Taylor & Green, Proc. R. Soc. A 158 (1937) 499;
// the convective term is balanced by the pressure). Checks the decay rate and the order of accuracy
// over three grids. The time step is fixed at 0.5 h^2 so that the first-order time error shrinks like
// the spatial one: the observed order is that of the whole scheme.
#include "validation_cases.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::cfd::validation_cases {

namespace {
struct TgOutcome {
  double rms_error = 0.0;     // relative to the amplitude F(T)
  double max_error = 0.0;
  double decay_rate = 0.0;    // of the velocity amplitude, from the kinetic energy
  double divergence = 0.0;
  long steps = 0;
  double stages = 0.0;        // diffusion stages per step (Legendre)
};

// dt: the step (0: 0.5 h^2); amplitude: of the vortex (the error is relative to it).
TgOutcome run_tg(int n, double nu, double t_end, const std::string& scheme, double dt = 0.0,
                 double amplitude = 1.0, Diffusion diffusion = Diffusion::Explicit) {
  const double L = 2.0 * M_PI, h = L / n;
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(L, L, h);
  s.axes[0].cells = s.axes[1].cells = n;
  s.axes[2].cells = 1;
  for (int f = 0; f < 4; ++f) s.boundaries[f].type = BoundaryType::Periodic;
  s.boundaries[4].type = s.boundaries[5].type = BoundaryType::Slip;
  s.density = 1.0;
  s.viscosity = nu;
  s.convection = scheme;
  s.time.adaptive = false;
  s.time.fixed_dt = dt > 0.0 ? dt : 0.5 * h * h;
  s.diffusion = diffusion;
  FlowSolver air(s);
  air.set_velocity([amplitude](const Vec3& x) -> Vec3 {
    return amplitude * Vec3(std::sin(x.x()) * std::cos(x.y()), -std::cos(x.x()) * std::sin(x.y()), 0.0);
  });
  const double e0 = air.kinetic_energy();
  TgOutcome o;
  while (air.time() < t_end - 1e-12) {
    air.step(std::min(s.time.fixed_dt, t_end - air.time()));
    o.divergence = std::max(o.divergence, air.last_step().divergence);
    o.stages += air.last_step().diffusion_iterations;
  }
  o.steps = air.steps();
  o.stages /= std::max(1L, o.steps);
  const double F = amplitude * std::exp(-2.0 * nu * air.time());
  double sum = 0.0;
  long count = 0;
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = a == 0 ? air.grid().node(0, i) : air.grid().centre(0, i);
        const double y = a == 0 ? air.grid().centre(1, j) : air.grid().node(1, j);
        const double exact = a == 0 ? std::sin(x) * std::cos(y) * F : -std::cos(x) * std::sin(y) * F;
        const double e = (air.face_velocity(a, i, j, 0) - exact) / F;
        sum += e * e;
        ++count;
        o.max_error = std::max(o.max_error, std::fabs(e));
      }
  o.rms_error = std::sqrt(sum / count);
  o.decay_rate = -0.5 * std::log(air.kinetic_energy() / e0) / air.time();
  return o;
}
}  // namespace

std::vector<validation::Result> taylor_green() {
  const double nu = 0.1, t_end = 1.0;
  const std::string scheme = "tvd_van_leer";
  const int grids[3] = {24, 48, 96};
  TgOutcome o[3];
  for (int g = 0; g < 3; ++g) o[g] = run_tg(grids[g], nu, t_end, scheme);
  const double p1 = std::log2(o[0].rms_error / o[1].rms_error);
  const double p2 = std::log2(o[1].rms_error / o[2].rms_error);
  const std::string src = "Taylor & Green, Proc. R. Soc. A 158 (1937) 499: exact decay F = exp(-2 nu t)";
  char note[512];
  std::snprintf(note, sizeof note,
                "%s, nu = 0.1, t = 1, dt = 0.5 h^2; rms error / amplitude on 24^2, 48^2, 96^2: %.3e, %.3e, "
                "%.3e (max %.3e, %.3e, %.3e); observed orders %.2f, %.2f; max divergence %.1e",
                scheme.c_str(), o[0].rms_error, o[1].rms_error, o[2].rms_error, o[0].max_error,
                o[1].max_error, o[2].max_error, p1, p2,
                std::max({o[0].divergence, o[1].divergence, o[2].divergence}));
  std::vector<validation::Result> r;
  r.push_back(validation::compare("taylor_green_decay_rate_96", o[2].decay_rate, 2.0 * nu, 0.005, src, "1/s",
                                  0.0, note));
  // Second order means an observed order of at least 2 (within 10 %): the coarse grids converge
  // faster than that because the limiters' clipping error at the vortex extrema vanishes quickly,
  // leaving the h^2 error of the discrete Laplacian's eigenvalue on the fine grids.
  auto order = [&](const char* name, double p, const char* what) {
    auto res = validation::compare(name, p, 2.0, 0.1, src, "", 0.0, what);
    res.rel_error = std::max(0.0, (2.0 - p) / 2.0);
    res.pass = std::isfinite(p) && res.rel_error <= res.tolerance;
    return res;
  };
  r.push_back(order("taylor_green_order_48_96", p2,
                    "observed order of the rms velocity error between 48^2 and 96^2 (pass: >= 1.8)"));
  r.push_back(order("taylor_green_order_24_48", p1, "observed order between 24^2 and 48^2 (pass: >= 1.8)"));
  return r;
}

// The same vortex with the viscous term in Legendre stages at 4.7x the forward-Euler limit
// (h^2 / (4 nu) on the 96^2 grid; 0.8 of it taken: 3 stages), where forward Euler would amplify the
// grid's highest mode by 8 per step. Small amplitude (Courant 0.008), so that the decay is the
// diffusion scheme's alone. RKL1 is first order in time: for this mode (z = dt lambda = -0.01) its
// amplification P_3(1 + z / 6) decays 0.26 % faster than exp(z) (computed from the polynomial), so
// the decay rate is held to 0.5 % and the field to 1 % of the amplitude.
std::vector<validation::Result> taylor_green_legendre() {
  const double nu = 0.1, t_end = 2.0, dt = 0.05;
  const int n = 96;
  const TgOutcome o = run_tg(n, nu, t_end, "tvd_van_leer", dt, 0.01, Diffusion::Legendre);
  const std::string src = "Taylor & Green, Proc. R. Soc. A 158 (1937) 499: exact decay F = exp(-2 nu t)";
  char note[320];
  const double h = 2.0 * M_PI / n;
  std::snprintf(note, sizeof note,
                "tvd_van_leer, diffusion in Legendre stages, 96^2, nu = 0.1, t = 2, dt = 0.05 (%.1fx the "
                "forward-Euler limit), %.1f stages per step, %ld steps; rms error / amplitude %.2e (max %.2e); "
                "max divergence %.1e",
                dt / (h * h / (4.0 * nu)), o.stages, o.steps, o.rms_error, o.max_error, o.divergence);
  std::vector<validation::Result> r;
  r.push_back(validation::compare("taylor_green_legendre_decay_rate_96", o.decay_rate, 2.0 * nu, 0.005, src,
                                  "1/s", 0.0, note));
  r.push_back(validation::compare("taylor_green_legendre_rms_error_96", o.rms_error, 0.0, 0.01, src, "amplitude",
                                  1.0, note));
  return r;
}

}  // namespace sortsim::cfd::validation_cases
