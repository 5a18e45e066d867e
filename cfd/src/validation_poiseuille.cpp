// Plane Poiseuille flow driven by a uniform body force (through the momentum-source field the
// coupling uses): u(y) = G / (2 mu) y (H - y) between no-slip walls at y = 0 and y = H, periodic in x.
// Exact solution of the Navier-Stokes equations (e.g. White, Viscous Fluid Flow, 3rd ed., eq. 3-36).
#include "validation_cases.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace sortsim::cfd::validation_cases {

namespace {
struct PoiseuilleOutcome {
  double max_rel_error = 0.0;  // max |u - u_exact| / u_max over the faces
  double time = 0.0;
  long steps = 0;
  double divergence = 0.0;
  double stages = 0.0;  // diffusion iterations or stages per step
};

PoiseuilleOutcome run_poiseuille(int ny, double tanh_strength, Diffusion diffusion) {
  const double H = 0.01, mu = 1.81e-5, rho = 1.204;  // air in a 10 mm channel
  const double u_max = 0.5;                           // m/s: Re = rho u H / mu = 333, laminar
  const double G = 8.0 * mu * u_max / (H * H);       // N/m^3
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(0.25 * H, H, H / ny);
  s.axes[0].cells = 4;
  s.axes[1].cells = ny;
  s.axes[2].cells = 1;
  if (tanh_strength > 0.0) {
    s.axes[1].stretching = Stretching::Tanh;
    s.axes[1].strength = tanh_strength;
  }
  s.boundaries[0].type = s.boundaries[1].type = BoundaryType::Periodic;
  s.boundaries[2].type = s.boundaries[3].type = BoundaryType::Wall;
  s.boundaries[4].type = s.boundaries[5].type = BoundaryType::Slip;
  s.density = rho;
  s.viscosity = mu;
  s.time.max_dt = diffusion == Diffusion::Explicit ? 1.0 : 0.05;
  s.diffusion = diffusion;
  FlowSolver air(s);
  for (auto& f : air.momentum_source()) f = Vec3(G, 0, 0);
  // The slowest mode decays as exp(-pi^2 nu t / H^2): 14 of those e-foldings leave 1e-6.
  const double t_end = 14.0 * H * H * rho / (M_PI * M_PI * mu);
  PoiseuilleOutcome o;
  while (air.time() < t_end) {
    air.step();
    o.divergence = std::max(o.divergence, air.last_step().divergence);
    o.stages += air.last_step().diffusion_iterations;
  }
  o.time = air.time();
  o.steps = air.steps();
  o.stages /= std::max(1L, o.steps);
  for (int j = 0; j < ny; ++j) {
    const double y = air.grid().centre(1, j);
    const double exact = G / (2.0 * mu) * y * (H - y);
    for (int i = 0; i < 4; ++i)
      o.max_rel_error = std::max(o.max_rel_error, std::fabs(air.face_velocity(0, i, j, 0) - exact) / u_max);
  }
  return o;
}
}  // namespace

std::vector<validation::Result> poiseuille() {
  const std::string src = "exact solution u = G y (H - y) / (2 mu) (White, Viscous Fluid Flow, eq. 3-36)";
  std::vector<validation::Result> r;
  // Explicit diffusion on the uniform grid; implicit and in Legendre stages on the stretched one,
  // where the small wall cells would hold the explicit step at 1/10 of the uniform grid's.
  for (const auto& [ny, beta, diffusion, name] :
       {std::tuple<int, double, Diffusion, const char*>{16, 0.0, Diffusion::Explicit, "poiseuille_16_uniform"},
        std::tuple<int, double, Diffusion, const char*>{24, 1.5, Diffusion::Implicit,
                                                        "poiseuille_24_tanh_stretched_implicit"},
        std::tuple<int, double, Diffusion, const char*>{24, 1.5, Diffusion::Legendre,
                                                        "poiseuille_24_tanh_stretched_legendre"}}) {
    const auto o = run_poiseuille(ny, beta, diffusion);
    const char* how = diffusion == Diffusion::Explicit ? "uniform, explicit diffusion"
                      : diffusion == Diffusion::Implicit
                          ? "tanh-clustered at the walls (beta 1.5), implicit diffusion"
                          : "tanh-clustered at the walls (beta 1.5), diffusion in Legendre stages";
    char note[320];
    std::snprintf(note, sizeof note,
                  "max |u - u_exact| / u_max over all faces; %d cells across, %s (%.1f iterations or stages "
                  "per step); body force through the momentum-source field; t = %.3g s, %ld steps; max "
                  "divergence %.1e",
                  ny, how, o.stages, o.time, o.steps, o.divergence);
    r.push_back(validation::compare(name, o.max_rel_error, 0.0, 0.01, src, "u_max", 1.0, note));
  }
  return r;
}

}  // namespace sortsim::cfd::validation_cases
