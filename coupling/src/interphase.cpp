// One evaluation of the air-particle forces at the start of a coupling interval: void fraction,
// drag and pressure-gradient force per sphere, force and torque per cluster (the DEM's external load),
// and minus the drag as the air's momentum source. The model and its reasons: coupled_simulation.hpp.
#include "coupled_impl.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::coupling {

void CoupledSimulation::Impl::evaluate_forces() {
  const long np = static_cast<long>(world.particle_count());
  const int threads = world.threads();
  world.spheres(spheres);
  particles.resize(np);
  force.assign(np, Vec3::Zero());
  torque.assign(np, Vec3::Zero());
  drag_force.assign(np, Vec3::Zero());
  abs_force.assign(np, 0.0);
  rate.assign(np, 0.0);
  air_rate.assign(np, 0.0);
  eps_particle.assign(np, 1.0);
  slot.assign(np, -1);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < np; ++i) particles[i] = world.particle(i);

  coupled.clear();
  if (air) {
    for (long i = 0; i < np; ++i) {
      const auto& p = particles[i];
      if (p.fate != dem::Fate::InFlight) continue;
      const bool inside = (p.position.array() >= domain_lo.array()).all() &&
                          (p.position.array() <= domain_hi.array()).all();
      if (inside) coupled.push_back(static_cast<int>(i));
    }
    build_stencils();
    for (std::size_t q = 0; q < coupled.size(); ++q) slot[coupled[q]] = static_cast<int>(q);
    if (!coupled.empty() || !eps_uniform) {
      deposit_void_fraction();
      eps_uniform = coupled.empty();
    } else {
      stats.min_void_fraction = 1.0;
    }
  }

  const double rho = rho_air, mu = mu_air;
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (long i = 0; i < np; ++i) {
    const auto& p = particles[i];
    if (p.fate != dem::Fate::InFlight) continue;
    const int q = slot[i];
    if (q < 0 && !settings.still_air_drag) continue;
    const double volume = M_PI / 6.0 * std::pow(p.equivalent_diameter, 3);
    const double rho_p = p.mass / volume;
    double sphere_volume_sum = 0.0;
    for (int k = p.first_sphere; k < p.first_sphere + p.sphere_count; ++k)
      sphere_volume_sum += std::pow(spheres[k].radius, 3);
    DragInput in;
    in.diameter = p.equivalent_diameter;
    in.density = rho;
    in.viscosity = mu;
    Vec3 F = Vec3::Zero(), T = Vec3::Zero(), D = Vec3::Zero();
    double absF = 0.0, beta_max = 0.0, air_max = 0.0, eps_sum = 0.0;
    for (int k = p.first_sphere; k < p.first_sphere + p.sphere_count; ++k) {
      const auto& s = spheres[k];
      const double share = volume * std::pow(s.radius, 3) / sphere_volume_sum;  // V_k'
      Vec3 u = Vec3::Zero(), grad_p = Vec3::Zero();
      // Void fraction at the sphere: of the field, and of the others (the law's crowding).
      double eps_with = 1.0, eps_others = 1.0;
      if (q >= 0) {
        const auto& st = stencils[q];
        local_void_fraction(st, volume * st.total / st.fluid_sum, s.centre, eps_with, eps_others);
        u = air->velocity_at(s.centre);
        if (settings.blockage_correction) u *= eps_with / eps_others;
        if (settings.pressure_gradient_force) grad_p = air->pressure_gradient_at(s.centre);
      }
      const Vec3 w = u - s.velocity;
      in.slip_speed = w.norm();
      in.void_fraction = eps_others;
      const double beta = drag->coefficient(in);
      beta_max = std::max(beta_max, beta);
      air_max = std::max(air_max, (1.0 - eps_with) * beta / (eps_with * rho));
      eps_sum += share * eps_others;
      const Vec3 f_drag = beta * share * w;
      Vec3 f = f_drag;
      if (settings.pressure_gradient_force) f -= share * (grad_p + rho * gravity);
      D += f_drag;
      F += f;
      T += (s.centre - p.position).cross(f);
      absF += f_drag.norm();
    }
    force[i] = F;
    torque[i] = T;
    drag_force[i] = D;
    abs_force[i] = absF;
    rate[i] = beta_max / rho_p;
    air_rate[i] = air_max;
    eps_particle[i] = eps_sum / volume;
  }
  for (long i = 0; i < np; ++i) world.set_external_load(i, force[i], torque[i]);

  // Totals in particle order, and the momentum source.
  Vec3 drag_sum = Vec3::Zero(), still = Vec3::Zero();
  double abs_sum = 0.0;
  for (long i = 0; i < np; ++i) {
    if (slot[i] >= 0) {
      drag_sum += drag_force[i];
      abs_sum += abs_force[i];
    } else {
      still += drag_force[i];
    }
  }
  stats.drag = drag_sum;
  stats.still_air_drag = still;
  stats.coupled_particles = static_cast<int>(coupled.size());
  stats.still_air_particles = 0;
  for (long i = 0; i < np; ++i)
    if (slot[i] < 0 && particles[i].fate == dem::Fate::InFlight) ++stats.still_air_particles;
  if (!air) return;
  auto& source = air->momentum_source();
  std::fill(source.begin(), source.end(), Vec3::Zero());
  scatter_by_planes([&](long q, int k_lo, int k_hi) {
    const auto& st = stencils[q];
    const Vec3 reaction = -drag_force[coupled[q]];
    // Normalised over the cells that may carry a source (fluid, not next to an outlet); a particle
    // whose kernel has none of those falls back to all its fluid cells.
    const std::uint8_t mask = st.force_sum > 0.0 ? 2 : 1;
    const double norm = 1.0 / (mask == 2 ? st.force_sum : st.fluid_sum);
    for_each_cell_in_planes(st, k_lo, k_hi, [&](int c, double w) {
      if (cell_flags[c] & mask) source[c] += (norm * w * inv_volume[c]) * reaction;
    });
  });
  Vec3 source_sum = Vec3::Zero();
  const auto& g = air->grid();
  // What the air solver applies: sum over cells of S V (cfd/flow_solver.hpp).
  // In cell order, with the volume formed as Grid::cell_volume() does, without its divisions.
  for (int k = 0, c = 0; k < g.cells(2); ++k)
    for (int j = 0; j < g.cells(1); ++j)
      for (int i = 0; i < g.cells(0); ++i, ++c)
        source_sum += source[c] * (g.width(0, i) * g.width(1, j) * g.width(2, k));
  stats.source = source_sum;
  stats.momentum_error = abs_sum > 0.0 ? (drag_sum + source_sum).norm() / abs_sum : 0.0;
  stats.max_momentum_error = std::max(stats.max_momentum_error, stats.momentum_error);
}

}  // namespace sortsim::coupling
