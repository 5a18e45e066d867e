// A lone particle shot past the machine's nozzles (machine_shot.hpp).
#if __has_include("sortsim/coupling/coupled_simulation.hpp") && __has_include("sortsim/dem/world.hpp") && \
    __has_include("sortsim/cfd/flow_solver.hpp")

#include "machine_shot.hpp"

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/config.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/dem/settings.hpp"
#include "sortsim/dem/world.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sortsim::sorter::shot {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

namespace {

// The machine, an empty DEM world, the air box around nine nozzles and the coupling: what every
// shot and the jet profile share.
struct Rig {
  config::Scenario scenario = config::Scenario::from_string(kNozzleLine, "machine jets validation");
  Machine machine;
  coupling::JetSettings jet;
  coupling::ValveSettings valve;
  dem::World world;
  cfd::Settings air_settings;
  std::unique_ptr<cfd::FlowSolver> air;
  std::vector<coupling::NozzleGeometry> nozzles;
  int centre = 0, first = 0;
  std::unique_ptr<coupling::NozzleController> controller;
  std::unique_ptr<coupling::CoupledSimulation> sim;

  static dem::Settings dem_settings(double density) {
    auto dem_scenario = config::Scenario::from_string(
        "dem: {time_step: 1e-5, threads: 1}\nfeeder: {mass_flow: 0}\n"
        "particle_classes:\n  brick:\n    feed_fraction: 1\n    shape: {templates: 4}\n"
        "    material: {density: " + num(density) + "}\n",
        "machine jets validation");
    return dem::read_settings(dem_scenario.root());
  }

  Rig(double cell, double courant, double advection_cfl, bool local_substeps, double density)
      : machine(read_machine(scenario.root())),
        world(dem_settings(density), machine.parts(), machine.domain(), std::nullopt, 11) {
    auto nozzle_section = scenario.root().section("sorter", "").section("nozzle_array", "");
    jet = coupling::read_jet_settings(nozzle_section);
    valve = coupling::read_valve_settings(nozzle_section.section("valve", "Valve dynamics."));
    centre = static_cast<int>(machine.nozzles().size()) / 2;
    const double y_c = machine.nozzles()[centre].y;
    // Air in a box around nine nozzles and the flight past them.
    cfd::Settings& as = air_settings;
    const double half_y = 0.022;
    as.domain_min = Vec3(0.0, y_c - half_y, -0.04);
    as.domain_max = Vec3(0.1, y_c + half_y, 0.04);
    for (int a = 0; a < 3; ++a)
      as.axes[a].cells = static_cast<int>(std::lround((as.domain_max[a] - as.domain_min[a]) / cell));
    for (auto& b : as.boundaries) b.type = cfd::BoundaryType::Outlet;
    as.convection = "semi_lagrangian";
    as.outlet_total_pressure = true;  // as in scenarios/s1.yaml: entrained air starts from rest
    as.pressure.tolerance = 1e-6;
    if (courant > 0.0) as.time.cfl = courant;
    as.time.advection_cfl = advection_cfl;
    as.time.local_substeps = local_substeps;
    air = std::make_unique<cfd::FlowSolver>(as, machine.parts());
    first = centre - 4;
    for (int i = first; i <= centre + 4; ++i) {
      const auto& n = machine.nozzles()[i];
      nozzles.push_back({n.exit, n.direction, n.diameter});
    }
    controller = std::make_unique<coupling::NozzleController>(static_cast<int>(nozzles.size()), valve);
    coupling_settings.enabled = true;
    if (courant > 0.0) coupling_settings.jet_courant = courant;
  }
  // After the particles are in the world.
  void start() {
    sim = std::make_unique<coupling::CoupledSimulation>(coupling_settings, world, air.get(), nozzles, jet,
                                                        *controller);
  }
  coupling::Settings coupling_settings;
};

}  // namespace

Flight fly(const Shot& shot) {
  const double d = shot.d, cell = shot.cell, y_offset = shot.y_offset, timing_error = shot.timing_error,
               courant = shot.courant;
  const bool fire = shot.fire;
  const int shape_k = shot.shape_k;
  const Eigen::Quaterniond& q = shot.q;
  Rig rig(cell, courant, shot.advection_cfl, shot.local_substeps, shot.density);
  const Machine& machine = rig.machine;
  dem::World& world = rig.world;
  const int centre = rig.centre, first = rig.first;
  const double y_c = machine.nozzles()[centre].y;
  const auto& shapes = world.class_shapes(0);
  const int shape = shapes[static_cast<std::size_t>(shape_k) % shapes.size()];
  const auto& T = world.shape(shape);
  const double x0 = -0.04, v_belt = machine.belt_speed();
  // Dropped from just above its largest half extent so that any orientation clears the belt.
  const bool flat = q.isApprox(Eigen::Quaterniond::Identity());
  const double lift = (flat ? T.half_extent.z() : T.half_extent.maxCoeff()) * d + 3e-4;
  world.add_particle(0, shape, d, Vec3(x0, y_c + y_offset, lift), q, Vec3(v_belt, 0, 0));

  const cfd::Settings& as = rig.air_settings;
  coupling::NozzleController& controller = *rig.controller;
  Flight out;
  // What a sorting algorithm would command for it, as the oracle does: once its centre is 20 mm
  // before the nozzle line, the KIT rules on its true extent and its arrival and cross-belt position
  // extrapolated from its true velocity.
  bool commanded = !fire;
  auto command = [&](const dem::ParticleState& s, std::size_t index) {
    const auto box = world.particle_bounds(index);
    const double dt = (machine.nozzle_line_x() - s.position.x()) / s.velocity.x();
    NozzlePrediction p;
    p.arrival_time = world.time() + dt + timing_error;
    p.y = s.position.y() + s.velocity.y() * dt;
    p.length = box.hi.x() - box.lo.x();
    p.width = box.hi.y() - box.lo.y();
    std::vector<Activation> acts;
    std::vector<int> buffer;
    append_activations(machine, NozzleRules{}, p, world.time(), acts, buffer);
    if (shot.single_nozzle && !acts.empty()) {  // the rules' window, on the centre nozzle only
      const Activation a = acts.front();
      acts.assign(1, Activation{centre, a.start_time, a.duration});
    }
    for (const auto& a : acts) {
      if (a.nozzle < first || a.nozzle - first >= static_cast<int>(rig.nozzles.size())) continue;  // outside the box
      controller.command({a.nozzle - first, a.start_time, a.duration}, world.time());
      out.duration = a.duration;
    }
    out.activations = static_cast<int>(acts.size());
    commanded = true;
  };
  rig.start();
  coupling::CoupledSimulation& sim = *rig.sim;
  out.jet_velocity = sim.effective_jet().velocity;
  out.tip_z = machine.spec().splitter.tip_z;
  const double x_split = machine.spec().splitter.x;
  std::vector<dem::FateEvent> events;
  bool crossed = false, left_air = false, probed = false;
  while (world.time() < 0.8 && out.hopper.empty()) {
    sim.step();
    world.take_fate_events(events);
    for (const auto& e : events)
      out.hopper = e.hopper >= 0 ? world.hopper_names()[e.hopper] : "lost";
    if (world.index_of(0) < 0) break;
    const auto s = world.particle(world.index_of(0));
    if (!commanded && s.position.x() >= machine.nozzle_line_x() - 0.02) command(s, static_cast<std::size_t>(world.index_of(0)));
    if (!left_air && s.position.x() > as.domain_max.x()) {
      left_air = true;
      out.vx = s.velocity.x();
      out.vz = s.velocity.z();
    }
    if (!probed && s.position.x() >= kProbeX) {
      probed = true;
      out.z_at_probe = s.position.z();
    }
    if (!crossed && s.position.x() >= x_split) {
      crossed = true;
      out.reached_splitter = true;
      out.z_at_splitter = s.position.z();
      out.bottom_at_splitter = world.particle_bounds(world.index_of(0)).lo.z();
    }
  }
  return out;
}

JetProfile jet_profile(double cell, double courant, double advection_cfl, bool local_substeps) {
  Rig rig(cell, courant, advection_cfl, local_substeps, 1900.0);
  rig.start();
  const Machine& m = rig.machine;
  const auto& n = m.nozzles()[rig.centre];
  // Open from the start for longer than it is looked at (the valve is fully open after ~3 ms, the
  // jet front crosses the box in <1 ms).
  rig.controller->command({rig.centre - rig.first, 0.0, 0.05}, 0.0);
  JetProfile p;
  // The incompressible jet carries the choked nozzle's momentum flux over an effective exit: its
  // diameter is the one the free jet's similarity laws take (the momentum diameter).
  p.diameter = std::sqrt(4.0 * rig.sim->effective_jet().area / M_PI);
  const double x_c = m.jet_crossing_x();
  p.distance = (x_c - n.exit.x()) / n.direction.x();
  const Vec3 axis_point = n.exit + p.distance * n.direction;
  for (double off = -0.0125; off <= 0.0125 + 1e-12; off += 2.5e-4) p.offset.push_back(off);
  p.speed.assign(p.offset.size(), 0.0);
  // The free jet's laws are for the mean velocity: averaged over the last 6 ms of a 12 ms opening,
  // weighted by the air steps' lengths (the jet's shear layer sheds eddies of a few ms).
  constexpr double t_end = 0.012, t_from = 0.006;
  double weight = 0.0;
  while (rig.world.time() < t_end) {
    const double t0 = rig.world.time();
    rig.sim->step();
    const double w = rig.world.time() - std::max(t0, t_from);
    if (w <= 0.0) continue;
    for (std::size_t i = 0; i < p.offset.size(); ++i)
      p.speed[i] += w * rig.air->velocity_at(axis_point + Vec3(0, p.offset[i], 0)).dot(n.direction);
    weight += w;
  }
  for (auto& v : p.speed) v /= weight;
  return p;
}

std::string describe(const Flight& f, double d) {
  return "brick cluster " + num(d * 1e3) + " mm from the belt at 1.1 m/s; " + std::to_string(f.activations) +
         " activation(s) of " + num(f.duration * 1e3) + " ms, effective jet " + num(f.jet_velocity) +
         " m/s; " +
         (f.reached_splitter ? "centre " + num((f.z_at_splitter - f.tip_z) * 1e3) + " mm above the splitter tip at its x"
                             : std::string("it did not reach the splitter's x (met the plate below the tip)")) +
         "; leaving the air box at (vx, vz) = (" + num(f.vx) + ", " +
         num(f.vz) + ") m/s; landed: " + (f.hopper.empty() ? std::string("nowhere") : f.hopper);
}

}  // namespace sortsim::sorter::shot

#endif
