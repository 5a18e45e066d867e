// The coupling interval (scheme in coupled_simulation.hpp): choose its length, evaluate the forces at
// its start, advance the air over it once, then hand out the DEM steps. Checkpoints.
#include "coupled_impl.hpp"

#include "sortsim/core/progress.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace sortsim::coupling {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void put(ArchiveWriter& out, const Vec3& v) {
  for (int d = 0; d < 3; ++d) out.write(v[d]);
}
void get(ArchiveReader& in, Vec3& v) {
  for (int d = 0; d < 3; ++d) in.read(v[d]);
}
}  // namespace

CoupledSimulation::Impl::Impl(const Settings& s, dem::World& w, cfd::FlowSolver* a,
                              const std::vector<NozzleGeometry>& n, const JetSettings& j,
                              NozzleController& c)
    : settings(s), world(w), air(s.enabled ? a : nullptr), controller(c), jet_settings(j), nozzles(n) {
  drag = make_drag_model(s.drag_model);
  valves = std::make_unique<ValveArray>(controller);
  gravity = world.settings().gravity;
  if (air) {
    rho_air = air->settings().density;
    mu_air = air->settings().viscosity;
    setup_grid();
  }
  if (static_cast<int>(nozzles.size()) != controller.nozzle_count())
    throw std::invalid_argument("CoupledSimulation: " + std::to_string(nozzles.size()) +
                                " nozzles but the controller has " +
                                std::to_string(controller.nozzle_count()));
  setup_jets();
  if (s.enabled && !a && !nozzles.empty())
    warn("coupling: enabled without an air solver: particles feel still air and the jets blow nothing");
}

void CoupledSimulation::Impl::start_interval() {
  const auto t0 = Clock::now();
  const double t = world.time(), dt_dem = world.time_step();
  controller.retire(t);
  double dt = settings.max_interval;
  const double air_dt = air ? air->next_time_step() : 0.0;
  const bool jets = air && full_jet.velocity > 0.0;
  bool blowing = false;
  if (air) {
    dt = std::min(dt, air_dt);
    if (jets && jet_active_within(t, t + dt)) {
      dt = std::min(dt, settings.jet_courant * min_cell / full_jet.velocity);
      blowing = true;
    }
  }
  evaluate_forces();
  if (air && air->steps() == 0 && !coupled.empty()) initial_void_fraction();
  // Idle air (no particle in it, no jet): longer intervals, as long as no valve opens within one.
  if (air && !blowing && coupled.empty() && settings.idle_interval > dt) {
    const double idle = std::min(settings.idle_interval, air_dt);
    if (idle > dt && !(jets && jet_active_within(t, t + idle))) dt = idle;
  }
  double fastest = 0.0;
  for (std::size_t i = 0; i < rate.size(); ++i) fastest = std::max({fastest, rate[i], air_rate[i]});
  if (fastest > 0.0) dt = std::min(dt, settings.response_fraction / fastest);
  interval_steps = std::max(1, static_cast<int>(std::floor(dt / dt_dem * (1.0 + 1e-12))));
  interval = interval_steps * dt_dem;
  steps_left = interval_steps;
  ++stats.intervals;
  stats.interval = interval;
  stats.interval_steps = interval_steps;
  stats.impulse_particles += stats.drag * interval;
  if (air) {
    stats.impulse_air += stats.source * interval;
    stats.coupling_wall_s += since(t0);
    const auto t1 = Clock::now();
    set_jet_velocities(t + 0.5 * interval);
    air->step(interval);
    stats.air_wall_s += since(t1);
  } else {
    stats.coupling_wall_s += since(t0);
  }
}

// A fresh air solver starts at eps = 1: particles already in its domain would enter the continuity
// equation as d(eps)/dt = (eps - 1) / dt in the first step and blow the air out at hundreds of m/s.
// The solver offers no way to set the initial void fraction alone (cfd/flow_solver.hpp), so the
// change is taken in a step of 1e-12 s, after which the velocity the air had is put back (projected
// with the new void fraction) and the pressure restarts from zero, as at any start.
void CoupledSimulation::Impl::initial_void_fraction() {
  const auto& g = air->grid();
  std::array<std::vector<double>, 3> faces;
  for (int a = 0; a < 3; ++a) {
    int n[3] = {g.cells(0), g.cells(1), g.cells(2)};
    n[a] += 1;
    faces[a].resize(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) faces[a][i + n[0] * (j + static_cast<std::size_t>(n[1]) * k)] = air->face_velocity(a, i, j, k);
  }
  const std::vector<Vec3> source = air->momentum_source();
  std::fill(air->momentum_source().begin(), air->momentum_source().end(), Vec3::Zero());
  air->step(1e-12);
  air->momentum_source() = source;
  // Back to the velocity before, face by face (f is sampled at face positions: take the face value
  // of the component it is asked for, nearest face).
  auto before = [&](const Vec3& x) {
    Vec3 v;
    for (int a = 0; a < 3; ++a) {
      int n[3] = {g.cells(0), g.cells(1), g.cells(2)};
      n[a] += 1;
      int ijk[3];
      for (int d = 0; d < 3; ++d) {
        if (d == a) {
          const auto& nodes = g.nodes(d);
          ijk[d] = static_cast<int>(std::lower_bound(nodes.begin(), nodes.end(), x[d] - 1e-12) - nodes.begin());
        } else {
          ijk[d] = g.locate(d, x[d]);
        }
        ijk[d] = std::clamp(ijk[d], 0, n[d] - 1);
      }
      v[a] = faces[a][ijk[0] + n[0] * (ijk[1] + static_cast<std::size_t>(n[1]) * ijk[2])];
    }
    return v;
  };
  // Twice: the first projection is warm-started from the step's (huge) pressure, the second from 0.
  air->set_velocity(before);
  air->set_velocity(before);
}

CoupledSimulation::CoupledSimulation(const Settings& settings, dem::World& world,
                                     cfd::FlowSolver* air, const std::vector<NozzleGeometry>& nozzles,
                                     const JetSettings& jet, NozzleController& controller)
    : impl_(std::make_unique<Impl>(settings, world, air, nozzles, jet, controller)) {}

CoupledSimulation::~CoupledSimulation() = default;

void CoupledSimulation::step() {
  auto& s = *impl_;
  if (!s.settings.enabled) {
    s.world.step();
    return;
  }
  if (s.steps_left == 0) s.start_interval();
  const auto t0 = Clock::now();
  s.world.step();
  s.stats.dem_wall_s += since(t0);
  --s.steps_left;
  s.stats.steps_left = s.steps_left;
}

void CoupledSimulation::advance(double duration) {
  const long long n = std::llround(duration / impl_->world.time_step());
  for (long long k = 0; k < n; ++k) step();
}

bool CoupledSimulation::enabled() const { return impl_->settings.enabled; }
bool CoupledSimulation::has_air() const { return impl_->air != nullptr; }
const Settings& CoupledSimulation::settings() const { return impl_->settings; }
const CouplingStats& CoupledSimulation::stats() const { return impl_->stats; }
std::vector<JetState> CoupledSimulation::jets() const { return impl_->jet_states(); }
const EffectiveJet& CoupledSimulation::effective_jet() const { return impl_->full_jet; }
double CoupledSimulation::effective_diameter() const { return impl_->jet_diameter; }
const std::vector<Vec3>& CoupledSimulation::particle_forces() const { return impl_->force; }
const std::vector<double>& CoupledSimulation::particle_void_fractions() const { return impl_->eps_particle; }

void CoupledSimulation::save_state(ArchiveWriter& out) const {
  const auto& s = *impl_;
  out.tag("coupling");
  out.write<std::int32_t>(s.steps_left);
  out.write<std::int32_t>(s.interval_steps);
  out.write(s.interval);
  out.write<std::uint8_t>(s.eps_uniform ? 1 : 0);
  const auto& st = s.stats;
  out.write<std::int64_t>(st.intervals);
  out.write(st.interval);
  out.write<std::int32_t>(st.interval_steps);
  out.write<std::int32_t>(st.coupled_particles);
  out.write<std::int32_t>(st.still_air_particles);
  for (const Vec3* v : {&st.drag, &st.source, &st.still_air_drag, &st.impulse_particles, &st.impulse_air})
    put(out, *v);
  out.write(st.momentum_error);
  out.write(st.max_momentum_error);
  out.write(st.min_void_fraction);
  out.write<std::int64_t>(st.clamped_cells);
  s.valves->save_state(out);
}

void CoupledSimulation::load_state(ArchiveReader& in) {
  auto& s = *impl_;
  in.tag("coupling");
  s.steps_left = in.read<std::int32_t>();
  s.stats.steps_left = s.steps_left;
  s.interval_steps = in.read<std::int32_t>();
  in.read(s.interval);
  s.eps_uniform = in.read<std::uint8_t>() != 0;
  auto& st = s.stats;
  st.intervals = in.read<std::int64_t>();
  in.read(st.interval);
  st.interval_steps = in.read<std::int32_t>();
  st.coupled_particles = in.read<std::int32_t>();
  st.still_air_particles = in.read<std::int32_t>();
  for (Vec3* v : {&st.drag, &st.source, &st.still_air_drag, &st.impulse_particles, &st.impulse_air})
    get(in, *v);
  in.read(st.momentum_error);
  in.read(st.max_momentum_error);
  in.read(st.min_void_fraction);
  st.clamped_cells = in.read<std::int64_t>();
  s.valves->load_state(in);
}

}  // namespace sortsim::coupling
