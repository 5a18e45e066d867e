// Internal state of dem::World, shared by its source files (world.cpp: set-up and access;
// neighbours.cpp: lists; forces.cpp; integrate.cpp; feeder.cpp; checkpoint.cpp).
//
// Layout: particles and spheres are structures of arrays. A particle's spheres are contiguous
// (first, count). Sphere arrays hold what the contact loop reads as 4-double records
// (position + radius, half-step velocity + particle mass, angular velocity).
#pragma once

#include "contact_model.hpp"
#include "integrate_rows.hpp"
#include "walls.hpp"

#include "sortsim/core/rng.hpp"
#include "sortsim/dem/world.hpp"

#include <omp.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sortsim::dem {

using detail::FT;
using detail::P4;

struct ParticleArrays {
  std::vector<Vec3> x, v, L, w, f, t, f_ext, t_ext;  // L: angular momentum, world frame
  std::vector<Eigen::Quaterniond> q;                 // principal frame -> world
  std::vector<Vec3> inertia;                         // principal moments, kg m^2
  std::vector<double> mass;
  std::vector<std::uint64_t> id;
  std::vector<int> cls, shape, first, count;
  std::vector<double> scale, inserted_at;
  std::vector<std::uint8_t> fate;       // Fate; not InFlight: removed at the next rebuild
  std::vector<std::uint8_t> isotropic;  // equal principal moments: rotation is trivial
  std::vector<std::uint8_t> centred;    // one sphere at the centre of mass
  std::size_t size() const { return id.size(); }
};

struct SphereArrays {
  std::vector<P4> pos, vel, omega;
  std::vector<Vec3> body;  // offset from the centre of mass, principal frame (scaled)
  std::vector<int> owner;  // particle index
  std::vector<int> type;   // material type (= class index)
  std::vector<P4> ref;     // positions at the last rebuild
  std::size_t size() const { return pos.size(); }
};

// Uniform cells over the domain, each listing the items (spheres or wall elements) in it.
struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double h = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<int> start;  // ncells + 1
  std::vector<int> items;
  long cells() const { return static_cast<long>(nx) * ny * nz; }
  int clampi(double u, int n) const {
    const int i = static_cast<int>(std::floor(u));
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
  }
  void cell_of(double x, double y, double z, int& i, int& j, int& k) const {
    i = clampi((x - lo.x()) / h, nx);
    j = clampi((y - lo.y()) / h, ny);
    k = clampi((z - lo.z()) / h, nz);
  }
  long index(int i, int j, int k) const { return (static_cast<long>(k) * ny + j) * nx + i; }
};

// History of an active contact carried across a rebuild.
struct CarriedHistory {
  int partner;  // sphere j (pairs) or wall element (walls)
  double h[3];
  double r[3];
};

struct Neighbours {
  CellGrid grid;        // spheres, at the last rebuild (over their extent)
  CellGrid wall_grid;   // wall elements by inflated bounds (only when there are many)
  std::vector<geometry::Aabb> element_bounds;  // inflated by r_max + skin
  double cell = 0.0;    // smallest cell size (2 r_max + skin)
  // Half list: row i holds partners j > i.
  std::vector<int> row_start, pair_j;
  std::vector<double> hist, roll;
  // Sphere-wall candidates, grouped by sphere.
  std::vector<int> wall_sphere, wall_element;
  std::vector<int> wall_row_start;  // per sphere into the candidate arrays
  std::vector<double> wall_hist, wall_roll;
  std::vector<detail::WallContact> wall_contact;
  // Work split: partition p holds rows [row_part[p], row_part[p+1]) and writes partners at or
  // beyond row_part[p+1] into its spill buffer [.., spill_end[p]).
  std::vector<int> row_part, spill_end;
  std::vector<int> wall_part;  // candidate ranges aligned to spheres
  // Reused scratch.
  std::vector<std::vector<int>> thread_pairs, thread_counts;
  std::vector<int> carried_start;
  std::vector<CarriedHistory> carried, carried_tmp;
  std::vector<int> wall_carried_start;
  std::vector<CarriedHistory> wall_carried;
  double wall_time = 0.0;  // wall time at the last rebuild (moving walls)
};

struct PendingParticle {
  bool valid = false;
  int shape = 0;
  double scale = 0.0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

struct FeederState {
  bool active = false;
  geometry::Box region;
  double next_time = 0.0;
  std::vector<double> owed;  // kg per class
  std::vector<PendingParticle> pending;
  std::vector<Rng> draw;     // per class: which shape, size, orientation
  Rng place;                 // where, and velocity spread
  long long failed_events = 0;
  bool warned = false;
};

struct World::Impl {
  Settings settings;
  std::uint64_t seed = 0;
  int threads = 1;
  // The team that runs a parallel pass: all threads only from this many spheres on. The work stays
  // split into `threads` parts whatever the team, so the results do not change. Measured on two
  // threads: S1's belt (at most 1,110 spheres) ran its DEM 5 % faster on one thread, S2's (up to
  // ~3,200) 1.46x faster on two.
  long parallel_spheres = 1500;
  int team() const { return static_cast<long>(s.pos.size()) >= parallel_spheres ? threads : 1; }
  double dt = 0.0;
  Vec3 gravity = Vec3::Zero();
  std::unique_ptr<detail::ContactModel> model;
  std::unique_ptr<detail::RollingModel> rolling;
  int type_count = 0;  // classes, then wall materials
  std::vector<std::string> type_names;
  std::vector<detail::PairCoefficients> coef;
  std::vector<std::string> class_names;

  std::vector<ClusterTemplate> shapes;
  std::vector<std::vector<int>> class_shapes;
  int generated_shapes = 0;  // shapes[0..generated_shapes) come from the settings

  detail::Walls walls;
  geometry::Aabb domain;
  std::vector<std::string> hopper_names;

  ParticleArrays p;
  SphereArrays s;
  std::vector<long> index_of_id;  // id -> particle index, -1 when removed
  Neighbours nb;
  std::vector<FT> ft;
  std::vector<std::vector<FT>> spill;
  std::vector<detail::MeshScratch> mesh_scratch;  // per thread
  std::vector<std::vector<int>> thread_flags;     // per thread: particles that met their fate
  std::vector<long long> thread_contacts;
  std::vector<double> thread_worst;

  FeederState feeder;
  std::vector<ParticleRecord> records;
  std::vector<FateEvent> events;

  double time = 0.0;
  long long steps = 0;
  // time = time_origin + (steps - step_origin) dt: exact multiples of dt, also after a resume
  // with another time step.
  double time_origin = 0.0;
  long long step_origin = 0;
  bool rebuild_needed = true;
  bool external_loads = false;  // any set: read f_ext / t_ext in the force sums
  long pending_removals = 0;
  long long steps_since_rebuild = 0;
  double min_radius = std::numeric_limits<double>::infinity();
  double max_radius = 0.0;
  double rayleigh_step = std::numeric_limits<double>::infinity();
  StepCost cost;

  // world.cpp
  void check_time_step(double radius, int class_index);
  std::uint64_t insert(int cls, int shape, double scale, const Vec3& origin,
                       const Eigen::Quaterniond& orientation, const Vec3& v, const Vec3& w);
  // neighbours.cpp
  void rebuild();
  void partition_work();
  // forces.cpp: forces at the current positions; with `kick`, also the closing half kick.
  void compute_forces(bool kick);
  // integrate.cpp
  void first_half();   // kick, drift, sphere update; sets rebuild_needed
  void close_step(int particle, std::vector<int>& flags);  // kick, fate check
  void record_fates();  // events for the particles flagged by close_step
  // feeder.cpp
  void setup_feeder(std::optional<geometry::Box> region);
  void run_feeder();
};

// Runs body(thread, threads) on an OpenMP team, or directly with one thread: libgomp makes a
// futex call per parallel region even for a team of one, which costs more than a small step.
// Worksharing directives inside the body (omp for, barrier, single) then run serially.
template <class F>
void run_parallel(int threads, F&& body) {
  if (threads <= 1) {
    body(0, 1);
    return;
  }
#pragma omp parallel num_threads(threads)
  body(omp_get_thread_num(), omp_get_num_threads());
}

// Small-angle-safe sine and cosine (series below 1e-2 rad: exact to double precision). The series
// multiplies by the reciprocals: its six divisions were a quarter of the integration's time.
inline void sincos_small(double x, double& s, double& c) {
  if (std::fabs(x) < 1e-2) {
    constexpr double k2 = 1.0 / 2.0, k6 = 1.0 / 6.0, k12 = 1.0 / 12.0, k20 = 1.0 / 20.0, k30 = 1.0 / 30.0,
                     k42 = 1.0 / 42.0;
    const double x2 = x * x;
    s = x * (1.0 - x2 * k6 * (1.0 - x2 * k20 * (1.0 - x2 * k42)));
    c = 1.0 - x2 * k2 * (1.0 - x2 * k12 * (1.0 - x2 * k30));
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Free rotation about principal axis k for time h: the body turns by phi = h L_k / I_k, the
// body-frame angular momentum turns by -phi (L fixed in the world frame).
inline void rotate_about(int k, double h, Eigen::Quaterniond& q, Vec3& Lb, const Vec3& I) {
  const double phi = h * Lb[k] / I[k];
  if (phi == 0.0) return;
  double sh, ch;
  sincos_small(0.5 * phi, sh, ch);
  const double s = 2.0 * sh * ch, c = (ch - sh) * (ch + sh);  // the full angle from the half
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double la = Lb[a], lb = Lb[b];
  Lb[a] = c * la + s * lb;
  Lb[b] = -s * la + c * lb;
  // q <- q (cos(phi/2), sin(phi/2) e_k), written out for the single non-zero vector component.
  const double w0 = q.w();
  const Vec3 v0 = q.vec();
  q.w() = ch * w0 - sh * v0[k];
  q.vec()[k] = ch * v0[k] + sh * w0;
  q.vec()[a] = ch * v0[a] + sh * v0[b];
  q.vec()[b] = ch * v0[b] - sh * v0[a];
}

// The first half-step of particle i, one particle at a time (first_half in integrate.cpp; its block
// kernel, integrate_rows.hpp, gives the same bits): kick v and L by dt/2, drift x by dt, rotate
// freely (isotropic: about w; otherwise NO_SQUISH's five sub-rotations), set w.
inline void kick_drift_rotate(ParticleArrays& p, int i, double dt) {
  const double h = 0.5 * dt;
  const double m = p.mass[i];
  p.v[i] += (h / m) * p.f[i];
  p.L[i] += h * p.t[i];
  p.x[i] += dt * p.v[i];
  const Vec3& I = p.inertia[i];
  Eigen::Quaterniond& q = p.q[i];
  if (p.isotropic[i]) {
    const Vec3 w = p.L[i] / I[0];
    p.w[i] = w;
    const double wn = w.norm();
    if (wn > 0.0) {
      double sh, ch;
      sincos_small(0.5 * wn * dt, sh, ch);
      const Vec3 axis = w * (sh / wn);
      q = Eigen::Quaterniond(ch, axis.x(), axis.y(), axis.z()) * q;
      q.normalize();
    }
  } else {
    Vec3 Lb = q.conjugate() * p.L[i];
    rotate_about(2, h, q, Lb, I);
    rotate_about(1, h, q, Lb, I);
    rotate_about(0, dt, q, Lb, I);
    rotate_about(1, h, q, Lb, I);
    rotate_about(2, h, q, Lb, I);
    q.normalize();
    p.w[i] = q * Lb.cwiseQuotient(I);
  }
}

// The particle arrays as the block kernel (integrate_rows.hpp) reads them.
inline detail::RotationBlockArgs rotation_block_args(ParticleArrays& p, double dt) {
  detail::RotationBlockArgs a;
  a.x = p.x.data()->data();
  a.v = p.v.data()->data();
  a.L = p.L.data()->data();
  a.w = p.w.data()->data();
  a.q = p.q.data()->coeffs().data();
  a.f = p.f.data()->data();
  a.t = p.t.data()->data();
  a.mass = p.mass.data();
  a.inertia = p.inertia.data()->data();
  a.dt = dt;
  return a;
}

}  // namespace sortsim::dem
