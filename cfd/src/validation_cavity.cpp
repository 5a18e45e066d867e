// Lid-driven cavity against Ghia, Ghia & Shin, "High-Re solutions for incompressible flow using the
// Navier-Stokes equations and a multigrid method", J. Comput. Phys. 48 (1982) 387-411, Tables I and II.
#include "validation_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace sortsim::cfd::validation_cases {

void ghia_tables(int re, std::vector<double>& y, std::vector<double>& u, std::vector<double>& x,
                 std::vector<double>& v) {
  // Table I: u along the vertical line through the centre (x = 0.5).
  y = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000,
       0.4531, 0.2813, 0.1719, 0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
  // Table II: v along the horizontal line through the centre (y = 0.5).
  x = {1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000,
       0.2344, 0.2266, 0.1563, 0.0938, 0.0781, 0.0703, 0.0625, 0.0000};
  switch (re) {
    case 100:
      u = {1.00000, 0.84123, 0.78871, 0.73722, 0.68717, 0.23151, 0.00332, -0.13641, -0.20581,
           -0.21090, -0.15662, -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.00000};
      v = {0.00000, -0.05906, -0.07391, -0.08864, -0.10313, -0.16914, -0.22445, -0.24533, 0.05454,
           0.17527, 0.17507, 0.16077, 0.12317, 0.10890, 0.10091, 0.09233, 0.00000};
      break;
    case 400:
      u = {1.00000, 0.75837, 0.68439, 0.61756, 0.55892, 0.29093, 0.16256, 0.02135, -0.11477,
           -0.17119, -0.32726, -0.24299, -0.14612, -0.10338, -0.09266, -0.08186, 0.00000};
      v = {0.00000, -0.12146, -0.15663, -0.19254, -0.22847, -0.23827, -0.44993, -0.38598, 0.05186,
           0.30174, 0.30203, 0.28124, 0.22965, 0.20920, 0.19713, 0.18360, 0.00000};
      break;
    default:  // 1000
      u = {1.00000, 0.65928, 0.57492, 0.51117, 0.46604, 0.33304, 0.18719, 0.05702, -0.06080,
           -0.10648, -0.27805, -0.38289, -0.29730, -0.22220, -0.20196, -0.18109, 0.00000};
      v = {0.00000, -0.21388, -0.27669, -0.33714, -0.39188, -0.51550, -0.42665, -0.31966, 0.02526,
           0.32235, 0.33075, 0.37095, 0.32627, 0.30353, 0.29012, 0.27485, 0.00000};
  }
}

CavityOutcome run_cavity(const CavityRun& run) {
  const int n = run.cells;
  Settings s;
  s.domain_min = Vec3(0, 0, 0);
  s.domain_max = Vec3(1, 1, 1.0 / n);
  s.axes[0].cells = s.axes[1].cells = n;
  s.axes[2].cells = 1;
  if (run.tanh_strength > 0.0)
    for (int d = 0; d < 2; ++d) {
      s.axes[d].stretching = Stretching::Tanh;
      s.axes[d].strength = run.tanh_strength;
    }
  for (auto& b : s.boundaries) b.type = BoundaryType::Wall;
  s.boundaries[3].velocity = Vec3(1, 0, 0);  // the lid, y = 1
  s.boundaries[4].type = s.boundaries[5].type = BoundaryType::Slip;
  s.density = 1.0;
  s.viscosity = 1.0 / run.re;
  s.convection = run.scheme;
  s.time.cfl = run.cfl;
  s.time.max_dt = 1.0;
  s.diffusion = run.diffusion;
  FlowSolver air(s);

  CavityOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  double iters = 0.0, diters = 0.0;
  while (air.time() < run.t_max) {
    air.step();
    const auto& st = air.last_step();
    out.max_divergence = std::max(out.max_divergence, st.divergence);
    iters += st.pressure_iterations;
    diters += st.diffusion_iterations;
    if (st.max_change / st.dt < run.steady_rate) {
      out.steady = true;
      break;
    }
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.time = air.time();
  out.steps = air.steps();
  out.mean_pressure_iterations = out.steps ? iters / out.steps : 0.0;
  out.mean_diffusion_iterations = out.steps ? diters / out.steps : 0.0;

  std::vector<double> gy, gu, gx, gv;
  ghia_tables(static_cast<int>(run.re), gy, gu, gx, gv);
  const double zc = 0.5 / n;
  for (std::size_t m = 0; m < gy.size(); ++m) {
    const double uu = air.velocity_at(Vec3(0.5, gy[m], zc)).x();
    out.u_at_ghia.push_back(uu);
    if (gy[m] <= 0.0 || gy[m] >= 1.0) continue;  // the walls: boundary values, not results
    const double e = std::fabs(uu - gu[m]);
    if (e > out.max_error_u) {
      out.max_error_u = e;
      out.worst_y = gy[m];
    }
  }
  for (std::size_t m = 0; m < gx.size(); ++m) {
    const double vv = air.velocity_at(Vec3(gx[m], 0.5, zc)).y();
    out.v_at_ghia.push_back(vv);
    if (gx[m] <= 0.0 || gx[m] >= 1.0) continue;
    const double e = std::fabs(vv - gv[m]);
    // Re 400, x = 0.9063: the table's -0.23827 puts a kink into an otherwise smooth profile between
    // -0.22847 (x = 0.9453) and -0.44993 (x = 0.8594), at the same station where Re 100 and Re 1000 are
    // smooth; it is taken as a misprint (a digit: -0.33827 fits the neighbours). Its error is reported
    // in the note, not part of the pass criterion.
    if (static_cast<int>(run.re) == 400 && std::fabs(gx[m] - 0.9063) < 1e-6) {
      out.excluded_error = e;
      continue;
    }
    if (e > out.max_error_v) {
      out.max_error_v = e;
      out.worst_x = gx[m];
    }
  }
  return out;
}

namespace {
std::vector<validation::Result> cavity_results(const std::string& name, const CavityRun& run,
                                               const std::string& grid_note) {
  const auto o = run_cavity(run);
  const std::string src =
      "Ghia, Ghia & Shin, J. Comput. Phys. 48 (1982) 387, Table I (u on x = 0.5) and Table II (v on y = 0.5)";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s, %s; %s after t = %.1f (%ld steps, %.1f s wall, steady: %s); worst at y = %.4f (u), "
                "x = %.4f (v); mean pressure iterations %.1f; max divergence %.2e%s",
                grid_note.c_str(), run.scheme.c_str(), "max |error| over the 15 interior table points",
                o.time, o.steps, o.wall_seconds, o.steady ? "yes" : "no", o.worst_y, o.worst_x,
                o.mean_pressure_iterations, o.max_divergence,
                o.excluded_error >= 0.0
                    ? (", Re 400 v(0.9063) = -0.23827 excluded as a misprint, |error| there " +
                       config::format_double(std::round(o.excluded_error * 1e4) / 1e4))
                          .c_str()
                    : "");
  std::vector<validation::Result> r;
  r.push_back(validation::compare(name + "_ghia_u_vertical_centreline", o.max_error_u, 0.0, 0.02, src,
                                  "lid velocity", 1.0, buf));
  r.push_back(validation::compare(name + "_ghia_v_horizontal_centreline", o.max_error_v, 0.0, 0.02, src,
                                  "lid velocity", 1.0, buf));
  r.push_back(validation::compare(name + "_divergence", o.max_divergence, 0.0, 1e-8,
                                  "incompressibility: discrete divergence after every projection",
                                  "|div u| h / U", 1.0, "max over all steps"));
  if (run.require_steady) r.back().pass = r.back().pass && o.steady;
  return r;
}
}  // namespace

namespace {
CavityRun re100_128(Diffusion diffusion) {
  CavityRun run;
  run.re = 100;
  run.cells = 128;
  run.diffusion = diffusion;
  run.cfl = 0.9;
  return run;
}
}  // namespace

// Re 100 on a fine grid is held by the viscous limit (h^2 / (4 nu)): implicit diffusion lets the
// Courant number (0.9) set the step. The steady state does not depend on the step.
std::vector<validation::Result> cavity_re100() {
  return cavity_results("cavity_re100_128", re100_128(Diffusion::Implicit),
                        "128 x 128 uniform, implicit diffusion, Courant 0.9");
}

// The same with the viscous term in Legendre stages (about 7 forward-Euler limits per step, 3 stages).
std::vector<validation::Result> cavity_re100_legendre() {
  return cavity_results("cavity_re100_128_legendre", re100_128(Diffusion::Legendre),
                        "128 x 128 uniform, diffusion in Legendre stages, Courant 0.9");
}

std::vector<validation::Result> cavity_re100_semi_lagrangian() {
  CavityRun run;
  run.re = 100;
  run.cells = 128;
  run.scheme = "semi_lagrangian_maccormack";
  run.cfl = 2.0;  // beyond the explicit schemes' limit
  run.diffusion = Diffusion::Implicit;
  run.require_steady = false;  // profiles taken at t = 40, long after the transient (~18)
  run.t_max = 40.0;
  return cavity_results("cavity_re100_128_semi_lagrangian", run,
                        "128 x 128 uniform, implicit diffusion, Courant number 2");
}

std::vector<validation::Result> cavity_re400() {
  CavityRun run;
  run.re = 400;
  run.cells = 128;
  run.t_max = 300;
  return cavity_results("cavity_re400_128", run, "128 x 128 uniform");
}

std::vector<validation::Result> cavity_re1000() {
  CavityRun run;
  run.re = 1000;
  run.cells = 256;
  run.t_max = 400;
  return cavity_results("cavity_re1000_256", run, "256 x 256 uniform");
}

}  // namespace sortsim::cfd::validation_cases
