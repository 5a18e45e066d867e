// dem::World: set-up (materials, pair coefficients, walls, shapes, time-step check), insertion,
// the step sequence and read access.
#include "world_impl.hpp"

#include "sortsim/core/progress.hpp"
#include "sortsim/dem/shapes.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>


namespace sortsim::dem {

using Clock = std::chrono::steady_clock;

const char* fate_name(Fate f) {
  switch (f) {
    case Fate::InFlight: return "in_flight";
    case Fate::Absorbed: return "absorbed";
    case Fate::Lost: return "lost";
  }
  return "?";
}

namespace {
// Rayleigh step (Li, Xu & Thornton 2005, Powder Technol. 160, 219): pi r sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleigh(double r, const Material& m) {
  const double G = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r * std::sqrt(m.density / G) / (0.1631 * m.poisson_ratio + 0.8766);
}
std::string fmt(double x) { return config::format_double(x); }
}  // namespace

void World::Impl::check_time_step(double radius, int cls) {
  const Material& m = settings.classes[cls].material;
  const double tr = rayleigh(radius, m);
  if (radius < min_radius) {
    min_radius = radius;
    rayleigh_step = std::min(rayleigh_step, tr);
  }
  const double limit = settings.max_rayleigh_fraction * tr;
  if (dt > limit)
    throw config::Error(settings.time_step_location, "dem.time_step",
                        "a time step <= " + fmt(limit) + " s (max_rayleigh_fraction " +
                            fmt(settings.max_rayleigh_fraction) + " of the Rayleigh step " +
                            fmt(tr) + " s of the smallest sphere, r = " + fmt(radius) +
                            " m, class " + settings.classes[cls].name + ")",
                        fmt(dt) + " s");
}

World::World(const Settings& settings, const std::vector<geometry::Part>& parts,
             const geometry::Aabb& domain, std::optional<geometry::Box> feed_region,
             std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.settings = settings;
  w.seed = seed;
  w.threads = settings.threads > 0 ? settings.threads : std::max(1, omp_get_max_threads());
  w.dt = settings.time_step;
  w.gravity = settings.gravity;
  if (settings.classes.empty())
    throw config::Error("particle_classes: at least one particle class is needed by the DEM");
  if (!domain.valid()) throw std::invalid_argument("dem::World: empty domain");
  w.domain = domain;
  w.model = detail::ContactModelRegistry::create(settings.contact.model, settings.contact.parameters);
  w.rolling = detail::RollingModelRegistry::create(settings.contact.rolling,
                                                   settings.contact.rolling_parameters);

  // Material types: classes first (type = class index), then wall materials.
  std::vector<std::pair<double, double>> moduli;  // E, nu per type
  for (const auto& c : settings.classes) {
    w.type_names.push_back(c.name);
    w.class_names.push_back(c.name);
    moduli.emplace_back(c.material.youngs_modulus, c.material.poisson_ratio);
  }
  for (const auto& m : settings.wall_materials) {
    w.type_names.push_back(m.name);
    moduli.emplace_back(m.youngs_modulus, m.poisson_ratio);
  }
  w.type_count = static_cast<int>(w.type_names.size());
  w.coef.resize(static_cast<std::size_t>(w.type_count) * w.type_count);
  for (int a = 0; a < w.type_count; ++a)
    for (int b = 0; b < w.type_count; ++b) {
      Interaction in = settings.default_interaction;
      for (const auto& e : settings.interactions)
        if ((e.a == w.type_names[a] && e.b == w.type_names[b]) ||
            (e.a == w.type_names[b] && e.b == w.type_names[a]))
          in = e.value;
      detail::MaterialPair mp{moduli[a].first, moduli[a].second, moduli[b].first,
                              moduli[b].second, in};
      w.coef[static_cast<std::size_t>(a) * w.type_count + b] = w.model->mix(mp);
    }

  auto material_type = [&](const std::string& part, const std::string& material) {
    for (int t = static_cast<int>(settings.classes.size()); t < w.type_count; ++t)
      if (w.type_names[t] == material) return t;
    std::string defined;
    for (const auto& m : settings.wall_materials) defined += (defined.empty() ? "" : ", ") + m.name;
    throw config::Error(settings.wall_materials_location,
                        "dem.wall_materials." + (material.empty() ? "<none>" : material),
                        "a wall material used by machine part '" + part +
                            "' (youngs_modulus, poisson_ratio); defined: " + defined,
                        material.empty() ? "a part without material" : "no such entry");
  };
  w.walls.build(parts, settings.wall_motions, material_type);
  for (const auto& h : w.walls.hoppers()) w.hopper_names.push_back(h.name);

  // Shape libraries and the time-step check on the smallest sphere any class can have.
  w.class_shapes.resize(settings.classes.size());
  for (std::size_t c = 0; c < settings.classes.size(); ++c) {
    const auto& sh = settings.classes[c].shape;
    auto lib = generate_templates(sh, seed, 1000 + c);
    double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
    for (auto& t : lib) {
      w.class_shapes[c].push_back(static_cast<int>(w.shapes.size()));
      rmin = std::min(rmin, t.min_radius);
      rmax = std::max(rmax, t.max_radius);
      w.shapes.push_back(std::move(t));
    }
    w.check_time_step(rmin * smallest_equivalent_diameter(sh), static_cast<int>(c));
    w.max_radius = std::max(w.max_radius, rmax * largest_equivalent_diameter(sh));
  }
  w.generated_shapes = static_cast<int>(w.shapes.size());
  if (!w.model->hertzian()) {
    // A linear spring must resolve the shortest contact (the two lightest particles) with at
    // least 10 steps; the Rayleigh criterion alone does not see its stiffness.
    for (std::size_t c = 0; c < settings.classes.size(); ++c) {
      double vmin = std::numeric_limits<double>::infinity();
      for (int k : w.class_shapes[c]) vmin = std::min(vmin, w.shapes[k].volume);
      const double d = smallest_equivalent_diameter(settings.classes[c].shape);
      const double m = settings.classes[c].material.density * vmin * d * d * d;
      const auto& pc = w.coef[c * w.type_count + c];
      const double tc = w.model->contact_duration(pc, 0.0, 0.5 * m, 0.0);
      if (w.dt > tc / 10.0)
        throw config::Error(settings.time_step_location, "dem.time_step",
                            "a time step <= " + fmt(tc / 10.0) +
                                " s (10 steps in the shortest linear-spring contact, " + fmt(tc) +
                                " s, of the lightest " + settings.classes[c].name + " particles)",
                            fmt(w.dt) + " s");
      // Its dashpot force jumps in at first touch: restitution is first-order in dt / t_c
      // (validation: 7 % off at 33 steps per contact, 2 % at 160).
      if (w.dt > tc / 150.0)
        warn("linear_spring_dashpot: the shortest contact (" + settings.classes[c].name +
             ") lasts " + fmt(std::round(tc / w.dt)) +
             " steps; restitution is resolved to about 3/steps (2 % needs 150 steps, dt <= " +
             fmt(tc / 150.0) + " s). hertz_mindlin is within 0.2 % at 40 steps.");
    }
  }
  w.mesh_scratch.resize(w.threads);
  w.thread_flags.resize(w.threads);
  w.thread_contacts.assign(w.threads, 0);
  w.setup_feeder(feed_region);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

std::uint64_t World::Impl::insert(int cls, int shape_index, double scale, const Vec3& origin,
                                  const Eigen::Quaterniond& orientation, const Vec3& v0,
                                  const Vec3& w0) {
  if (cls < 0 || cls >= static_cast<int>(settings.classes.size()))
    throw std::invalid_argument("dem::World::add_particle: class index " + std::to_string(cls) +
                                " out of range");
  if (shape_index < 0 || shape_index >= static_cast<int>(shapes.size()))
    throw std::invalid_argument("dem::World::add_particle: shape " + std::to_string(shape_index) +
                                " out of range");
  if (!(scale > 0.0)) throw std::invalid_argument("dem::World::add_particle: scale must be > 0");
  const ClusterTemplate& T = shapes[shape_index];
  const double rho = settings.classes[cls].material.density;
  const double r_small = T.min_radius * scale;
  if (r_small < min_radius) check_time_step(r_small, cls);
  max_radius = std::max(max_radius, T.max_radius * scale);

  const Eigen::Quaterniond q = (orientation * T.frame).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Vec3 com = origin + orientation * (scale * T.centre);
  const double mass = rho * T.volume * scale * scale * scale;
  const Vec3 inertia = rho * T.principal_moments * std::pow(scale, 5);
  const long index = static_cast<long>(p.size());
  const std::uint64_t id = records.size();
  p.x.push_back(com);
  p.v.push_back(v0);
  p.w.push_back(w0);
  p.L.push_back(R * inertia.cwiseProduct(R.transpose() * w0));
  p.f.push_back(mass * gravity);
  p.t.push_back(Vec3::Zero());
  p.f_ext.push_back(Vec3::Zero());
  p.t_ext.push_back(Vec3::Zero());
  p.q.push_back(q);
  p.inertia.push_back(inertia);
  p.mass.push_back(mass);
  p.id.push_back(id);
  p.cls.push_back(cls);
  p.shape.push_back(shape_index);
  p.first.push_back(static_cast<int>(s.size()));
  p.count.push_back(static_cast<int>(T.spheres.size()));
  p.scale.push_back(scale);
  p.inserted_at.push_back(time);
  p.fate.push_back(static_cast<std::uint8_t>(Fate::InFlight));
  p.isotropic.push_back(inertia.maxCoeff() - inertia.minCoeff() <= 1e-12 * inertia.maxCoeff());
  p.centred.push_back(T.spheres.size() == 1 && T.spheres[0].centre.squaredNorm() == 0.0);
  for (const auto& sp : T.spheres) {
    const Vec3 body = scale * sp.centre;
    const Vec3 lever = R * body;
    const Vec3 x = com + lever;
    const Vec3 u = v0 + w0.cross(lever);
    s.pos.push_back({x.x(), x.y(), x.z(), scale * sp.radius});
    s.vel.push_back({u.x(), u.y(), u.z(), mass});
    s.omega.push_back({w0.x(), w0.y(), w0.z(), 0.0});
    s.body.push_back(body);
    s.owner.push_back(static_cast<int>(index));
    s.type.push_back(cls);
    s.ref.push_back(s.pos.back());
  }
  ParticleRecord r;
  r.id = id;
  r.class_index = cls;
  r.mass = mass;
  r.equivalent_diameter = T.equivalent_diameter * scale;
  r.inserted_at = time;
  records.push_back(r);
  index_of_id.push_back(index);
  rebuild_needed = true;
  return id;
}

void World::step() {
  Impl& w = *impl_;
  auto t0 = Clock::now();
  w.first_half();
  w.time = w.time_origin + static_cast<double>(w.steps + 1 - w.step_origin) * w.dt;
  ++w.steps;
  w.walls.set_time(w.time);
  auto t1 = Clock::now();
  w.cost.integration_s += std::chrono::duration<double>(t1 - t0).count();
  if (w.feeder.active && w.time >= w.feeder.next_time) {
    w.run_feeder();
    auto t2 = Clock::now();
    w.cost.feeder_s += std::chrono::duration<double>(t2 - t1).count();
    t1 = t2;
  }
  if (w.walls.any_moving() && w.walls.displacement_since(w.nb.wall_time) > 0.5 * w.settings.skin)
    w.rebuild_needed = true;
  if (w.pending_removals > 0 && (w.pending_removals >= 64 || w.steps_since_rebuild >= 2000))
    w.rebuild_needed = true;
  if (w.rebuild_needed) {
    w.rebuild();
    auto t2 = Clock::now();
    w.cost.neighbour_s += std::chrono::duration<double>(t2 - t1).count();
    ++w.cost.rebuilds;
  }
  const double before = w.cost.pair_forces_s + w.cost.wall_forces_s;
  const auto t3 = Clock::now();
  w.compute_forces(true);
  w.record_fates();
  // What the force pass spent beyond pairs and walls is the closing kick: integration.
  w.cost.integration_s += std::chrono::duration<double>(Clock::now() - t3).count() -
                          (w.cost.pair_forces_s + w.cost.wall_forces_s - before);
  ++w.steps_since_rebuild;
  ++w.cost.steps;
}

void World::advance(double duration) {
  const long long n = std::llround(duration / impl_->dt);
  for (long long k = 0; k < n; ++k) step();
}

double World::time() const { return impl_->time; }
long long World::step_count() const { return impl_->steps; }
double World::time_step() const { return impl_->dt; }
void World::set_gravity(const Vec3& g) { impl_->gravity = g; }
Vec3 World::gravity() const { return impl_->gravity; }
std::size_t World::particle_count() const { return impl_->p.size(); }
std::size_t World::sphere_count() const { return impl_->s.size(); }

ParticleState World::particle(std::size_t i) const {
  const Impl& w = *impl_;
  const ClusterTemplate& T = w.shapes[w.p.shape[i]];
  ParticleState o;
  o.id = w.p.id[i];
  o.class_index = w.p.cls[i];
  o.shape = w.p.shape[i];
  o.scale = w.p.scale[i];
  o.position = w.p.x[i];
  o.orientation = w.p.q[i];
  o.velocity = w.p.v[i];
  o.angular_velocity = w.p.w[i];
  o.mass = w.p.mass[i];
  o.principal_inertia = w.p.inertia[i];
  o.equivalent_diameter = T.equivalent_diameter * o.scale;
  o.half_extent = T.half_extent * o.scale;
  o.bounding_radius = T.bounding_radius * o.scale;
  o.inserted_at = w.p.inserted_at[i];
  o.fate = static_cast<Fate>(w.p.fate[i]);
  o.first_sphere = w.p.first[i];
  o.sphere_count = w.p.count[i];
  return o;
}

long World::index_of(std::uint64_t id) const {
  return id < impl_->index_of_id.size() ? impl_->index_of_id[id] : -1;
}

geometry::Aabb World::particle_bounds(std::size_t i) const {
  const Impl& w = *impl_;
  geometry::Aabb b;
  for (int k = w.p.first[i]; k < w.p.first[i] + w.p.count[i]; ++k) {
    const P4& s = w.s.pos[k];
    b.extend(Vec3(s.x - s.w, s.y - s.w, s.z - s.w));
    b.extend(Vec3(s.x + s.w, s.y + s.w, s.z + s.w));
  }
  return b;
}

SphereState World::sphere(std::size_t k) const {
  const Impl& w = *impl_;
  const P4& s = w.s.pos[k];
  const int i = w.s.owner[k];
  SphereState o;
  o.centre = Vec3(s.x, s.y, s.z);
  o.radius = s.w;
  o.velocity = w.p.v[i] + w.p.w[i].cross(o.centre - w.p.x[i]);
  o.particle = i;
  o.particle_id = w.p.id[i];
  o.class_index = w.p.cls[i];
  return o;
}

void World::spheres(std::vector<SphereState>& out) const {
  out.resize(impl_->s.size());
  const long n = static_cast<long>(out.size());
  run_parallel(impl_->team(), [&](int tid, int nth) {
    for (long k = n * tid / nth; k < n * (tid + 1) / nth; ++k) out[k] = sphere(k);
  });
}

void World::set_external_load(std::size_t i, const Vec3& force, const Vec3& torque) {
  impl_->p.f_ext.at(i) = force;
  impl_->p.t_ext.at(i) = torque;
  impl_->external_loads = true;
}

void World::clear_external_loads() {
  std::fill(impl_->p.f_ext.begin(), impl_->p.f_ext.end(), Vec3::Zero());
  std::fill(impl_->p.t_ext.begin(), impl_->p.t_ext.end(), Vec3::Zero());
  impl_->external_loads = false;
}

int World::shape_count() const { return static_cast<int>(impl_->shapes.size()); }
const ClusterTemplate& World::shape(int i) const { return impl_->shapes.at(i); }
const std::vector<int>& World::class_shapes(int c) const { return impl_->class_shapes.at(c); }

int World::add_shape(const std::vector<Sphere>& spheres) {
  impl_->shapes.push_back(make_template(spheres));
  return static_cast<int>(impl_->shapes.size()) - 1;
}

std::uint64_t World::add_particle(int class_index, int shape, double scale, const Vec3& position,
                                  const Eigen::Quaterniond& orientation, const Vec3& velocity,
                                  const Vec3& angular_velocity) {
  return impl_->insert(class_index, shape, scale, position, orientation, velocity,
                       angular_velocity);
}

void World::take_fate_events(std::vector<FateEvent>& out) {
  out.clear();
  std::swap(out, impl_->events);
}
const std::vector<ParticleRecord>& World::records() const { return impl_->records; }
const std::vector<std::string>& World::hopper_names() const { return impl_->hopper_names; }
const std::vector<std::string>& World::class_names() const { return impl_->class_names; }
std::vector<geometry::Part> World::wall_parts() const { return impl_->walls.current_parts(); }
bool World::walls_move() const { return impl_->walls.any_moving(); }
const StepCost& World::cost() const { return impl_->cost; }
int World::threads() const { return impl_->threads; }
const Settings& World::settings() const { return impl_->settings; }
double World::rayleigh_time_step() const { return impl_->rayleigh_step; }
double World::smallest_sphere_radius() const { return impl_->min_radius; }

double World::kinetic_energy() const {
  const Impl& w = *impl_;
  double e = 0.0;
  for (std::size_t i = 0; i < w.p.size(); ++i)
    e += 0.5 * w.p.mass[i] * w.p.v[i].squaredNorm() + 0.5 * w.p.w[i].dot(w.p.L[i]);
  return e;
}

double World::elastic_energy() const {
  const Impl& w = *impl_;
  double e = 0.0;
  const auto& nb = w.nb;
  for (std::size_t i = 0; i + 1 < nb.row_start.size(); ++i)
    for (int k = nb.row_start[i]; k < nb.row_start[i + 1]; ++k) {
      const P4 &a = w.s.pos[i], &b = w.s.pos[nb.pair_j[k]];
      const double d = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                 (a.z - b.z) * (a.z - b.z));
      const double overlap = a.w + b.w - d;
      if (overlap <= 0) continue;
      const auto& c = w.coef[w.s.type[i] * w.type_count + w.s.type[nb.pair_j[k]]];
      e += w.model->elastic_energy(c, a.w * b.w / (a.w + b.w), overlap);
    }
  for (std::size_t k = 0; k < nb.wall_sphere.size(); ++k) {
    const P4& a = w.s.pos[nb.wall_sphere[k]];
    const auto h = w.walls.query(nb.wall_element[k], Vec3(a.x, a.y, a.z));
    const double overlap = a.w - h.distance;
    if (overlap <= 0) continue;
    const int wt = w.walls.parts()[w.walls.elements()[nb.wall_element[k]].part].type;
    e += w.model->elastic_energy(w.coef[w.s.type[nb.wall_sphere[k]] * w.type_count + wt], a.w,
                                 overlap);
  }
  return e;
}

double World::contact_duration(const std::string& a, const std::string& b, double r_eff,
                               double m_eff, double speed) const {
  const Impl& w = *impl_;
  auto type = [&](const std::string& n) {
    for (int t = 0; t < w.type_count; ++t)
      if (w.type_names[t] == n) return t;
    throw std::invalid_argument("dem::World::contact_duration: no material '" + n + "'");
  };
  return w.model->contact_duration(w.coef[type(a) * w.type_count + type(b)], r_eff, m_eff, speed);
}

}  // namespace sortsim::dem
