// Round free jet from an inlet patch of the nozzle kind (a volume source of momentum flux K = U^2 A)
// against the Landau-Squire jet: the exact Navier-Stokes solution for a point force in unbounded fluid
// (Landau, Dokl. Akad. Nauk SSSR 43 (1944) 286; Squire, Q. J. Mech. Appl. Math. 4 (1951) 321;
// Batchelor, An Introduction to Fluid Dynamics (1967) sec. 4.6):
//   u_r = 2 nu / r ((a^2 - 1) / (a - cos t)^2 - 1),  u_t = -2 nu / r sin t / (a - cos t),
//   K / nu^2 = 16 pi a (1 + 4 / (3 (a^2 - 1)) - a / 2 ln((a + 1) / (a - 1))).
// Its far field is self-similar: centreline u_c = 4 nu / ((a - 1) x), half-width r_1/2 = S x; for large
// K it becomes Schlichting's boundary-layer jet (u_c = 3 K / (8 pi nu x)).
//
// Why a laminar jet: the solver has no turbulence model, and a turbulent round jet (Hussein, Capp &
// George 1994: B ~ 5.8, S ~ 0.094) would need a resolved LES far beyond 2 cores. Laminar and
// turbulent round jets are both momentum-conserving and self-similar (u_c ~ 1/x, r_1/2 ~ x); the
// laminar one has an exact solution, so the comparison tests the discretisation and the patch model
// (momentum flux in, entrainment through open boundaries) without modelling error. Momentum Reynolds
// number Re_K = sqrt(K) / nu = 25 (Re_D = U D / nu = 28 for a top-hat nozzle of the same K).
#include "validation_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace sortsim::cfd::validation_cases {

namespace {
double landau_squire_k(double a) {
  return 16.0 * M_PI * a * (1.0 + 4.0 / (3.0 * (a * a - 1.0)) - 0.5 * a * std::log((a + 1.0) / (a - 1.0)));
}
// The Landau-Squire parameter a for K / nu^2 (K / nu^2 decreases monotonically in a).
double landau_squire_a(double k_over_nu2) {
  double lo = 1.0 + 1e-12, hi = 1e3;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (landau_squire_k(mid) > k_over_nu2 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
// Axial velocity at axial distance x and radius r from the point force.
double ls_axial(double a, double nu, double x, double r) {
  const double R = std::hypot(x, r), t = std::atan2(r, x);
  const double ur = 2.0 * nu / R * ((a * a - 1.0) / std::pow(a - std::cos(t), 2) - 1.0);
  const double ut = -2.0 * nu / R * std::sin(t) / (a - std::cos(t));
  return ur * std::cos(t) - ut * std::sin(t);
}
// Spreading rate S = r_1/2 / x of the axial velocity in a plane x = const.
double ls_spreading(double a, double nu) {
  const double uc = ls_axial(a, nu, 1.0, 0.0);
  double lo = 0.0, hi = 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ls_axial(a, nu, 1.0, mid) > 0.5 * uc ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Least-squares line y = m x + c.
void fit(const std::vector<double>& x, const std::vector<double>& y, double& m, double& c) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  m = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  c = (sy - m * sx) / n;
}

// Half-width along +y at station x: where the axial velocity falls to half the centreline value.
double half_width(const FlowSolver& air, double x) {
  const double uc = air.velocity_at(Vec3(x, 0, 0)).x();
  double prev_r = 0.0, prev_u = uc;
  for (double r = 0.02; r < 20.0; r += 0.02) {
    const double u = air.velocity_at(Vec3(x, r, 0)).x();
    if (u <= 0.5 * uc) return prev_r + (prev_u - 0.5 * uc) / (prev_u - u) * (r - prev_r);
    prev_r = r;
    prev_u = u;
  }
  return NAN;
}
}  // namespace

std::vector<validation::Result> round_jet() {
  const double K = 1.0, re_k = 25.0, nu = std::sqrt(K) / re_k;
  const double U = 10.0, area = K / (U * U);
  Settings s;
  s.domain_min = Vec3(-8, -24, -24);
  s.domain_max = Vec3(48, 24, 24);
  s.axes[0].cells = 56;
  for (int d = 1; d < 3; ++d) {
    s.axes[d].cells = 41;  // odd: the jet axis runs through cell centres
    s.axes[d].stretching = Stretching::Focus;
    s.axes[d].strength = 5.0;  // 0.48 at the axis, 2.8 at the sides
    s.axes[d].focus = 0.0;
  }
  for (auto& b : s.boundaries) b.type = BoundaryType::Outlet;
  s.density = 1.0;
  s.viscosity = nu;
  s.time.max_dt = 1.0;
  InletPatchSpec nozzle;
  nozzle.name = "nozzle";
  nozzle.centre = Vec3(0, 0, 0);
  nozzle.direction = Vec3::UnitX();
  nozzle.diameter = std::sqrt(4.0 * area / M_PI);
  nozzle.velocity = U;
  s.inlets.push_back(nozzle);
  FlowSolver air(s);

  // Measurement window and time: the starting jet's front passes x = 30 near t = 300, and the
  // entrainment around it takes until t ~ 800 to settle. Measured on this grid (fits every 100 time
  // units to t = 2500): S within 0.5 % of its final value from t = 800 on, the slope of 1/u_c within
  // 1 % per 100 time units after t = 700 (a slow drift down, -3 % from t = 1000 to 2500, most likely from the
  // open side boundaries, which take the place of the unbounded fluid). Read at t = 1000; the change
  // of u_c over t = 900..1000 is in the note.
  std::vector<double> xs;
  for (double x = 12; x <= 30.0 + 1e-9; x += 2.0) xs.push_back(x);
  const auto t0 = std::chrono::steady_clock::now();
  double div = 0.0;
  std::vector<double> uc_before;
  air.advance(900.0);
  for (double x : xs) uc_before.push_back(air.velocity_at(Vec3(x, 0, 0)).x());
  while (air.time() < 1000.0 - 1e-9) {
    air.advance(std::min(10.0, 1000.0 - air.time()));
    div = std::max(div, air.last_step().divergence);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<double> inv_uc, rh, change;
  double max_change = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double uc = air.velocity_at(Vec3(xs[i], 0, 0)).x();
    inv_uc.push_back(1.0 / uc);
    rh.push_back(half_width(air, xs[i]));
    max_change = std::max(max_change, std::fabs(uc - uc_before[i]) / uc);
  }
  double m, c, S, cs;
  fit(xs, inv_uc, m, c);
  fit(xs, rh, S, cs);
  const double a = landau_squire_a(K / (nu * nu));
  const double m_ref = (a - 1.0) / (4.0 * nu);
  const double s_ref = ls_spreading(a, nu);
  char note[512];
  std::snprintf(note, sizeof note,
                "point-force patch K = U^2 A = 1 (U = 10, A = 0.01), nu = 0.04 (Re_K = 25), Landau-Squire a = "
                "%.5f; grid 56 x 41 x 41 (h = 1 along the axis, 0.48 across it), tvd_van_leer, open "
                "boundaries; fits over x = 12..30: 1/u_c = %.4f (x - %.2f), r_1/2 = %.4f (x - %.2f); u_c "
                "changed by at most %.2f %% over t = 900..1000; %ld steps, %.0f s wall; max divergence %.1e",
                a, m, -c / m, S, -cs / S, 100.0 * max_change, air.steps(), wall, div);
  const std::string src =
      "Landau-Squire jet (Landau 1944; Squire 1951; Batchelor 1967 sec. 4.6): u_c = 4 nu / ((a - 1) x)";
  std::vector<validation::Result> r;
  r.push_back(validation::compare("round_jet_centreline_decay", m, m_ref, 0.05, src, "1/(m/s)/m", 0.0, note));
  r.push_back(validation::compare("round_jet_spreading_rate", S, s_ref, 0.05,
                                  "Landau-Squire jet: half-velocity radius r_1/2 = S x in planes x = const", "",
                                  0.0, "same run; S from the fitted half-widths"));
  return r;
}

}  // namespace sortsim::cfd::validation_cases
