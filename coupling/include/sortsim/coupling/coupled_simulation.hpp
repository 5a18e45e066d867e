// Two-way CFD-DEM coupling of the particles and the air, with the nozzle jets as air inflow. What the
// run loop drives:
//
//   auto cs = coupling::read_settings(root);                       // `coupling:`
//   auto jet = coupling::read_jet_settings(nozzle_array_section);  // `sorter.nozzle_array.jet`
//   auto valves = coupling::read_valve_settings(nozzle_array_section.section("valve", ...));
//   coupling::NozzleController controller(nozzles.size(), valves);
//   std::optional<cfd::FlowSolver> air;  if (cs.enabled && root.has("air")) air.emplace(...);
//   coupling::CoupledSimulation sim(cs, world, air ? &*air : nullptr, nozzles, jet, controller);
//   while (world.time() < duration) {
//     controller.command(...);     // from the sorting algorithm, any time
//     sim.step();                  // one DEM step; the air and the drag when an interval starts
//   }
//
// Scheme (stated, and tested for momentum conservation): the coupling interval is n DEM steps,
// n = floor(dt_c / dt_DEM) with dt_c the smallest of the air's adaptive step, coupling.max_interval,
// the jet Courant limit while a valve is open (or about to open), and coupling.response_fraction of the
// particles' and the air's drag response times. At the start of an interval (time t^n) the void
// fraction, the air velocity and pressure gradient at every sphere and the drag on every sphere are
// evaluated from the state at t^n; the summed force and torque per cluster is set as the DEM's external
// load, held for the n DEM steps, and minus the drag goes into the air as the momentum source of one
// air step of exactly n dt_DEM (t^n -> t^{n+1}). Both sides therefore receive equal and opposite
// impulses, F n dt_DEM, in every interval (explicit, first order in the interval: the particles'
// response times, 1e-2-1 s here, are long against intervals of ~1e-4 s).
//
// Void fraction (why a kernel): particles of 4-8 mm are larger than air cells of 2-4 mm, so counting a
// particle into the cell that holds its centre would leave void fractions near 0 in one cell and 1 next
// to it. Each cluster's volume is spread instead by a Gaussian kernel centred at its centre of mass,
// integrated exactly over each cell (erf), truncated at 3 sigma, with a full width at half maximum of at
// least kernel_cells cells and kernel_diameters equivalent diameters (Capecelatro & Desjardins, J.
// Comput. Phys. 238 (2013) 1-31, sec. 3; Sun & Xiao, Int. J. Multiphase Flow 72 (2015) 233-247, who
// show widths of a few particle diameters make the results independent of the grid). Kernel mass that
// falls on solid cells is moved onto the fluid cells of the stencil, mass beyond a wall or slip face is
// mirrored back (method of images), mass beyond an open face leaves the domain. The momentum source
// uses the same kernel, normalised to one over the fluid cells, so sum_cells S V = -sum drag exactly.
//
// Drag per sphere, clusters: every sphere k of a cluster c takes its share V_k' = V_c V_k / sum_j V_j
// of the cluster's volume (the spheres overlap, so their own volumes would count the overlaps twice),
// feels the air velocity interpolated at its own centre, and gets F_k = beta V_k' (u(x_k) - v_k) with
// beta from the drag law at the cluster's equivalent diameter and at the void fraction that the
// *other* particles leave at the sphere (the field interpolated at its centre minus the cluster's own
// share there; in full among dilute neighbours, not at all in a packed bed, where the hole around a
// particle that no other can fill cancels its own share: kernel.cpp).
// Shielding inside a cluster is thus the volume share: in a uniform stream a cluster feels the drag of
// its volume-equivalent sphere, not the sum of its spheres' (which, with overlaps, is up to twice as
// much); between clusters it is the void fraction in the law. Why not the field's void fraction: the
// kernel is wider than a cluster, so a particle would count its own smeared volume as a crowd and an
// isolated particle would get the dense-suspension factor of the law (eps^-2.65 in Wen-Yu).
// Own blockage: the air solver's continuity, div(eps u) = 0, speeds the air up by 1/eps where a
// particle's smeared volume sits, which for an isolated particle is an artefact of the kernel (drag
// laws want the velocity the particle would see without itself). With blockage_correction the velocity
// at a sphere is scaled by eps / eps_others (both interpolated at the sphere): the superficial velocity
// is kept and the particle's own share taken out; in a bed (many particles per kernel) the factor is ~1.
// Pressure-gradient force: F_p,k = -V_k' (grad p + rho_air g) (p is the solver's dynamic pressure,
// gravity absorbed; in still air this is the buoyancy). Torque: sum_k (x_k - x_c) x (F_k + F_p,k).
//
// Clusters whose centre is outside the air domain (or every cluster, when there is no air solver but
// the coupling is enabled) feel still air: drag at u = 0, eps = 1, and buoyancy; the air outside the
// box is not modelled, so that drag has no counterpart (it is reported apart, stats().still_air_drag).
//
// Jets: each nozzle becomes a volume inlet patch of the air solver with the effective diameter
// (sorter.nozzle_array.jet: the width of the real jet where particles cross it, at least cells_across
// cells so that the grid resolves it) and, every air step, the
// velocity ValveArray::opening(i) (at the middle of the step) x effective_jet().velocity, which
// carries the real nozzle's thrust (choked or subsonic flow from the supply pressure) as momentum flux.
//
// Disabled (coupling.enabled false): step() is World::step() and nothing else.
// Threads: the DEM's thread count; per-particle work in parallel (static schedule), every sum and every
// scatter onto the grid serial in particle order, so results are bit-identical for a thread count.
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/core/config.hpp"
#include "sortsim/coupling/drag.hpp"
#include "sortsim/coupling/nozzle_array.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace sortsim::dem {
class World;
}
namespace sortsim::cfd {
class FlowSolver;
}

namespace sortsim::coupling {

using Vec3 = Eigen::Vector3d;

struct Settings {
  bool enabled = false;
  std::string drag_model = "gidaspow";
  bool pressure_gradient_force = true;
  bool still_air_drag = true;
  bool blockage_correction = true;
  double kernel_cells = 2.0;
  double kernel_diameters = 4.0;
  double min_void_fraction = 0.3;
  double max_interval = 5e-4;       // s
  double idle_interval = 0.0;       // s: longest interval while the air is idle (0: max_interval)
  double response_fraction = 0.25;  // of the drag response times
  double jet_courant = 2.0;         // effective exit velocity x interval / smallest cell
};

// Reads `coupling:` (all keys optional). `enabled` defaults to whether the scenario has an `air:`
// section (cfd/settings.hpp has no enabled key of its own).
Settings read_settings(config::Section root);

// The nozzles as the machine gives them (sorter::Machine::nozzles()), as plain data.
struct NozzleGeometry {
  Vec3 exit = Vec3::Zero();          // centre of the exit, m
  Vec3 direction = Vec3::UnitX();    // unit jet axis
  double diameter = 0.0;             // m, real exit diameter
};

struct JetSettings {
  double supply_pressure = 2.0e5;        // Pa, absolute
  double discharge_coefficient = 0.8;
  double effective_diameter = 0.005;     // m; raised to cells_across cells where the grid is coarser
  double cells_across = 1.25;
  double ambient_pressure = 101325.0;    // Pa
  double supply_temperature = 293.15;    // K
  // Where the nozzle array's keys are, for errors about the nozzle geometry (e.g. an exit inside a
  // solid part of the machine).
  config::Location location;
  std::string section_path;
};

// Reads the sub-section `jet` of the given section (the machine's `sorter.nozzle_array`).
JetSettings read_jet_settings(config::Section nozzle_array);

// One nozzle's jet now, for output (VTK, scene video).
struct JetState {
  Vec3 exit = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();
  double opening = 0.0;              // valve opening in [0, 1]
  double velocity = 0.0;             // m/s, effective exit velocity now (opening x full)
  double effective_diameter = 0.0;   // m
  double momentum_flux = 0.0;        // N, rho u^2 A_eff now
  bool commanded_open = false;
};

struct CouplingStats {
  long long intervals = 0;       // coupling intervals (= air steps) so far
  double interval = 0.0;         // s, the current one
  int interval_steps = 0;        // DEM steps in it
  int steps_left = 0;            // DEM steps of it still to come
  int coupled_particles = 0;     // clusters in the air domain at the last evaluation
  int still_air_particles = 0;
  Vec3 drag = Vec3::Zero();             // N, total drag on the coupled clusters (last evaluation)
  Vec3 source = Vec3::Zero();           // N, sum over cells of S V (last evaluation)
  double momentum_error = 0.0;          // |drag + source| / sum |F_k| (last evaluation)
  double max_momentum_error = 0.0;      // the largest so far
  Vec3 still_air_drag = Vec3::Zero();   // N, drag of still air outside the domain (no counterpart)
  Vec3 impulse_particles = Vec3::Zero();  // N s, cumulated drag impulse given to coupled clusters
  Vec3 impulse_air = Vec3::Zero();        // N s, cumulated sum S V dt given to the air
  double min_void_fraction = 1.0;       // smallest cell value at the last evaluation
  long long clamped_cells = 0;          // cells raised to min_void_fraction, cumulated
  double air_wall_s = 0.0, coupling_wall_s = 0.0, dem_wall_s = 0.0;  // wall seconds spent
};

class CoupledSimulation {
 public:
  // `air` may be null (no air solver: still air for every cluster when enabled). Nozzles become
  // inlet patches of `air`; an exit outside the air domain or inside a solid part is a config::Error
  // naming the nozzle array's keys. The controller stays the caller's (commands go to it directly);
  // the valves (ValveArray) are this object's.
  CoupledSimulation(const Settings& settings, dem::World& world, cfd::FlowSolver* air,
                    const std::vector<NozzleGeometry>& nozzles, const JetSettings& jet,
                    NozzleController& controller);
  ~CoupledSimulation();
  CoupledSimulation(const CoupledSimulation&) = delete;
  CoupledSimulation& operator=(const CoupledSimulation&) = delete;

  // One DEM step; at the start of a coupling interval also the drag, the void fraction and one air
  // step over the whole interval.
  void step();
  // Steps until the DEM time has advanced by `duration` (whole DEM steps).
  void advance(double duration);

  bool enabled() const;
  bool has_air() const;
  const Settings& settings() const;
  const CouplingStats& stats() const;
  // Jets now (valves advanced to the DEM time).
  std::vector<JetState> jets() const;
  // The full jet of one nozzle (valve open): thrust, real mass flow, effective velocity and area.
  const EffectiveJet& effective_jet() const;
  double effective_diameter() const;
  // Points at the nozzle exits with opening, velocity, direction, momentum flux (.vtp).
  void write_jets_vtp(const std::string& path) const;
  // Air-on-particle force of each particle at the last evaluation (index as World::particle(i) then;
  // empty before the first), N.
  const std::vector<Vec3>& particle_forces() const;
  // Void fraction each particle felt in its drag law at the last evaluation (1 in still air).
  const std::vector<double>& particle_void_fractions() const;

  // Exact checkpoints of what is this object's (valves, interval position, statistics). The world,
  // the air solver and the controller save their own state.
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortsim::coupling
