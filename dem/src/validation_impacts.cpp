// Validation of single contacts: restitution (sphere-wall and sphere-sphere) for e in
// {0.3, 0.5, 0.9} at 0.1, 1 and 5 m/s, and the Hertz contact duration. Head-on impacts without
// gravity or friction at the scenarios' time step (dem.time_step, 1/60000 s) and material (E 5e6 Pa,
// nu 0.25, rho 1900 kg/m^3, 6 mm spheres).
#include "validation_cases.hpp"
#include "validation_util.hpp"

#include <cmath>

namespace sortsim::dem::vcase {

namespace {

constexpr double kDiameter = 0.006;
constexpr double kDensity = 1900.0, kYoungs = 5e6, kPoisson = 0.25;
constexpr double kProductionStep = 1.0 / 60000.0;  // scenarios/s1.yaml

struct Impact {
  double restitution = NAN;
  double duration = NAN;  // from first touch to the end of overlap (interpolated)
};

// A sphere hits a floor plate at speed v, or two spheres meet at relative speed v.
Impact impact(const std::string& model, double e, double v, bool wall) {
  const double r = 0.5 * kDiameter;
  // The linear spring's dashpot force jumps in at first touch, so its restitution converges only
  // as dt / t_c (first order): measured off by up to 7 % with 33 steps per contact (1e-5 s), 2 %
  // with 160; 5e-7 s (650 steps) resolves the 3.3e-4 s contact. Hertz damping grows from zero
  // (d^1/4) and is within 0.2 % at the production step.
  const double dt = model == "linear_spring_dashpot" ? 5e-7 : kProductionStep;
  Settings s = settings_from_yaml(base_yaml(kDiameter, model, "none", e, 0.0, 0.0, dt));
  std::vector<geometry::Part> parts;
  if (wall) parts.push_back(plate("floor", Vec3::Zero(), Vec3::UnitZ(), 0.05));
  World w(s, parts, cube(0.1), std::nullopt, 1);
  const double gap = 3.0 * v * dt;  // first touch after 3 steps, at exactly t = gap / v
  const int shape = w.class_shapes(0)[0];
  const auto I = Eigen::Quaterniond::Identity();
  if (wall) {
    w.add_particle(0, shape, kDiameter, Vec3(0, 0, r + gap), I, Vec3(0, 0, -v));
  } else {
    w.add_particle(0, shape, kDiameter, Vec3(-r - 0.5 * gap, 0, 0), I, Vec3(0.5 * v, 0, 0));
    w.add_particle(0, shape, kDiameter, Vec3(r + 0.5 * gap, 0, 0), I, Vec3(-0.5 * v, 0, 0));
  }
  auto overlap_now = [&] {
    if (wall) return r - w.particle(0).position.z();
    return 2.0 * r - (w.particle(w.index_of(1)).position.x() - w.particle(w.index_of(0)).position.x());
  };
  Impact out;
  double prev = overlap_now();
  bool touched = false;
  long after = -1;
  for (long k = 0; k < 1000000; ++k) {
    w.step();
    const double ov = overlap_now();
    if (ov > 0.0) touched = true;
    if (touched && ov <= 0.0 && after < 0) {
      const double frac = prev / (prev - ov);  // where in the last step the overlap hit zero
      out.duration = w.time() - dt + frac * dt - gap / v;
      after = 0;
    }
    if (after >= 0 && ++after > 3) {
      if (wall) {
        out.restitution = w.particle(0).velocity.z() / v;
      } else {
        const double va = w.particle(w.index_of(0)).velocity.x();
        const double vb = w.particle(w.index_of(1)).velocity.x();
        out.restitution = (vb - va) / v;
      }
      break;
    }
    prev = ov;
  }
  return out;
}

std::vector<validation::Result> restitution(const std::string& model, bool wall) {
  std::vector<validation::Result> out;
  for (double e : {0.3, 0.5, 0.9})
    for (double v : {0.1, 1.0, 5.0}) {
      const Impact im = impact(model, e, v, wall);
      out.push_back(validation::compare(
          std::string("restitution_") + (wall ? "wall_" : "sphere_") + model + "_e" + num(e) +
              "_v" + num(v),
          im.restitution, e, 0.02,
          "definition of e (rebound / impact normal speed); must not depend on speed "
          "(Tsuji et al. 1992, Powder Technol. 71, 239)",
          "", 0.0,
          std::string(wall ? "6 mm sphere on a steel plate" : "two 6 mm spheres head-on") +
              " at " + num(v) + " m/s, dt " +
              (model == "linear_spring_dashpot" ? "5e-7 s (650 steps per contact)" : "1/60000 s")));
    }
  return out;
}

std::vector<validation::Result> hertz_duration() {
  std::vector<validation::Result> out;
  const double r = 0.5 * kDiameter;
  const double m = kDensity * M_PI * kDiameter * kDiameter * kDiameter / 6.0;
  // Equal materials: 1/E* = 2 (1 - nu^2) / E.
  const double e_star = kYoungs / (2.0 * (1.0 - kPoisson * kPoisson));
  for (bool wall : {true, false})
    for (double v : {0.1, 1.0, 5.0}) {
      const double r_eff = wall ? r : 0.5 * r, m_eff = wall ? m : 0.5 * m;
      const double reference =
          2.868 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
      const Impact im = impact("hertz_mindlin", 1.0, v, wall);
      out.push_back(validation::compare(
          std::string("hertz_contact_duration_") + (wall ? "wall" : "sphere") + "_v" + num(v),
          im.duration, reference, 0.03,
          "Hertz: t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5) (Johnson 1985, Contact Mechanics, "
          "ch. 11)",
          "s", 0.0, "e = 1, dt 1/60000 s, contact ends interpolated between steps"));
    }
  return out;
}

}  // namespace

std::vector<validation::Case> impact_cases() {
  std::vector<validation::Case> c;
  for (const char* model : {"hertz_mindlin", "linear_spring_dashpot"}) {
    const std::string m = model;
    c.push_back({"restitution_wall_" + m, true, [m] { return restitution(m, true); }});
    c.push_back({"restitution_sphere_" + m, true, [m] { return restitution(m, false); }});
  }
  c.push_back({"hertz_contact_duration", true, [] { return hertz_duration(); }});
  return c;
}

}  // namespace sortsim::dem::vcase
