#include "simulation.hpp"

#include "sortsim/core/rng.hpp"

#include <cmath>
#include <filesystem>

namespace sortsim::sorter {

namespace {
render::CameraView camera_view(const Machine& m) {
  const CameraPlacement& c = m.camera();
  render::CameraView v;
  v.centre = c.centre;
  v.along = c.along;
  v.across = c.across;
  v.normal = c.normal;
  v.fov_along = c.fov_along;
  v.fov_across = c.fov_across;
  v.key = "sorter.camera_view";
  return v;
}

// A stable colour/texture seed per particle, independent of the order particles are drawn in.
std::uint32_t appearance_seed(std::uint64_t seed, std::uint64_t id) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + id;
  return static_cast<std::uint32_t>(splitmix64(x) >> 32);
}
}  // namespace

Simulation::Simulation(const ScenarioSettings& settings, WallTimers& timers)
    : settings_(settings), timers_(timers), machine_(settings.machine) {
  // The feed runs for the scenario's duration; then the machine empties.
  settings_.dem.feeder.stop_time = std::min(settings_.dem.feeder.stop_time, settings_.duration);
  world_ = std::make_unique<dem::World>(settings_.dem, machine_.parts(), machine_.domain(),
                                        machine_.feed_region(), settings_.seed);
  const double dt = world_->time_step();
  const auto& cam = settings_.render.camera;
  const double steps = 1.0 / (cam.sample_rate * dt);
  steps_per_sample_ = std::max(1LL, std::llround(steps));
  if (std::fabs(steps - steps_per_sample_) > 1e-6 * steps)
    throw config::Error(cam.where, "camera.sample_rate",
                        "a sample period that is a whole number of DEM steps (dem.time_step = " +
                            config::format_double(dt) + " s)",
                        config::format_double(cam.sample_rate) + " Hz (" +
                            config::format_double(steps) + " steps)");
  const render::CameraView view = camera_view(machine_);
  const render::BeltRectangle belt = render::belt_rectangle_from_parts(machine_.parts(), view);
  camera_ = std::make_unique<render::AreaScanCamera>(settings_.render, view, belt);
  camera_->set_walls(render::walls_from_parts(machine_.parts(), cam.belt, false));
  image_.width_px = camera_->width_px();
  image_.height_px = camera_->height_px();
  image_.x_first = view.centre.x() - view.fov_along / 2;
  image_.x_last = view.centre.x() + view.fov_along / 2;
  image_.y_first = view.centre.y() - view.fov_across / 2;
  image_.y_last = view.centre.y() + view.fov_across / 2;
  controller_ = std::make_unique<coupling::NozzleController>(
      static_cast<int>(machine_.nozzles().size()), settings_.valves);
  valves_ = std::make_unique<coupling::ValveArray>(*controller_);
  if (settings_.air) air_ = std::make_unique<cfd::FlowSolver>(*settings_.air, machine_.parts());
  std::vector<coupling::NozzleGeometry> nozzles;
  for (const auto& n : machine_.nozzles()) nozzles.push_back({n.exit, n.direction, n.diameter});
  coupled_ = std::make_unique<coupling::CoupledSimulation>(settings_.coupling, *world_, air_.get(),
                                                           nozzles, settings_.jet, *controller_);
}

Simulation::~Simulation() = default;

void Simulation::step() {
  if (!coupled_->enabled()) {
    ScopedTimer t(timers_, "dem");
    coupled_->step();
    return;
  }
  // The coupling times its own parts: the DEM, the air solver and the exchange between them.
  const coupling::CouplingStats& c = coupled_->stats();
  const double dem0 = c.dem_wall_s, air0 = c.air_wall_s, ex0 = c.coupling_wall_s;
  coupled_->step();
  timers_.add("dem", c.dem_wall_s - dem0);
  timers_.add("cfd", c.air_wall_s - air0);
  timers_.add("coupling", c.coupling_wall_s - ex0);
}

std::string Simulation::check_health() const {
  const auto& b = settings_.safety;
  const double t = world_->time();
  const std::string when = "at t = " + config::format_double(t) + " s: ";
  const std::size_t n = world_->particle_count();
  for (std::size_t i = 0; i < n; ++i) {
    const dem::ParticleState p = world_->particle(i);
    const double speed = p.velocity.norm();
    const bool finite = p.position.allFinite() && p.velocity.allFinite() && p.angular_velocity.allFinite();
    if (finite && speed <= b.max_particle_speed) continue;
    const bool young = t - p.inserted_at < 0.01;
    std::string cause =
        young ? "it was inserted " + config::format_double(t - p.inserted_at) +
                    " s ago: an overlap at insertion (feeder region too small for the mass flow?)"
              : "a contact too stiff for the time step (dem.time_step " +
                    config::format_double(world_->time_step()) + " s; Rayleigh step of the smallest sphere " +
                    config::format_double(world_->rayleigh_time_step()) + " s) or a blow-up of the air";
    return when + "particle " + std::to_string(p.id) + " (" + settings_.class_names.at(p.class_index) +
           ") " + (finite ? "moves at " + config::format_double(speed) + " m/s, beyond safety.max_particle_speed = " +
                                config::format_double(b.max_particle_speed) + " m/s"
                          : std::string("has a position or velocity that is not finite")) +
           ", at (" + config::format_double(p.position.x()) + ", " + config::format_double(p.position.y()) + ", " +
           config::format_double(p.position.z()) + ") m. Likely cause: " + cause;
  }
  if (air_ && air_->steps() > 0) {
    const cfd::StepStats& s = air_->last_step();
    if (!std::isfinite(s.max_velocity) || s.max_velocity > b.max_air_speed) {
      const cfd::FastestCell f = air_->fastest_cell();
      const auto ijk = air_->grid().cell_ijk(std::max(f.cell, 0));
      const std::string where =
          "air cell " + std::to_string(f.cell) + " (i, j, k = " + std::to_string(ijk[0]) + ", " +
          std::to_string(ijk[1]) + ", " + std::to_string(ijk[2]) + "; centre (" + config::format_double(f.centre.x()) +
          ", " + config::format_double(f.centre.y()) + ", " + config::format_double(f.centre.z()) + ") m)";
      return when + (f.finite ? "the air's largest velocity is " + config::format_double(s.max_velocity) +
                                    " m/s, in " + where
                              : where + " has a velocity that is not finite") +
             " (beyond safety.max_air_speed = " + config::format_double(b.max_air_speed) +
             " m/s) after air step " + std::to_string(s.step) + " of dt " + config::format_double(s.dt) +
             " s at Courant number " + config::format_double(s.cfl) +
             ". Likely cause: an air time step beyond the scheme's limit (air.time_step.cfl, "
             "coupling.jet_courant) or a momentum source from a packed bed (coupling.min_void_fraction)";
    }
  }
  return {};
}

void Simulation::open_air_output(const std::string& folder) {
  if (!air_) return;
  std::filesystem::create_directories(folder);
  air_->set_output_folder(folder);
}

void Simulation::update_valves() {
  ScopedTimer t(timers_, "sorter");
  valves_->advance_to(world_->time());
  controller_->retire(world_->time());
}

void Simulation::render_frame(render::Frame& out, bool with_labels) {
  ScopedTimer t(timers_, "render");
  world_->spheres(spheres_);
  scene_.clear();
  scene_.time = world_->time();
  // Only spheres that can be in view: the camera culls too, but this keeps the upload small.
  const double x0 = image_.x_first - 0.01, x1 = image_.x_last + 0.01;
  for (const auto& s : spheres_) {
    if (s.centre.x() < x0 || s.centre.x() > x1) continue;
    scene_.add_sphere(s.centre, s.radius, static_cast<long long>(s.particle_id),
                      static_cast<std::uint8_t>(s.class_index + 1),
                      appearance_seed(settings_.seed, s.particle_id), s.velocity);
  }
  camera_->render(scene_, frame_index(), out, with_labels);
}

void Simulation::truth(std::vector<TrueParticle>& out) const {
  out.clear();
  const std::size_t n = world_->particle_count();
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const dem::ParticleState p = world_->particle(i);
    if (p.fate != dem::Fate::InFlight) continue;
    TrueParticle t;
    t.id = static_cast<long long>(p.id);
    t.class_index = p.class_index;
    t.eject = settings_.class_eject[p.class_index];
    t.position = p.position;
    t.velocity = p.velocity;
    const geometry::Aabb b = world_->particle_bounds(i);
    t.extent_lo = b.lo;
    t.extent_hi = b.hi;
    out.push_back(t);
  }
}

bool Simulation::finished() const {
  const double t = world_->time();
  if (t >= end_time() - 0.5 * world_->time_step()) return true;
  return t > settings_.duration && world_->particle_count() == 0;
}

void Simulation::save_state(ArchiveWriter& out) const {
  out.tag("simulation");
  world_->save_state(out);
  controller_->save_state(out);
  valves_->save_state(out);
  coupled_->save_state(out);
  if (air_) air_->save_state(out);
}

void Simulation::load_state(ArchiveReader& in) {
  in.tag("simulation");
  world_->load_state(in);
  controller_->load_state(in);
  valves_->load_state(in);
  coupled_->load_state(in);
  if (air_) air_->load_state(in);
}

}  // namespace sortsim::sorter
