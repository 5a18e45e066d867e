// Time integration. Translation: velocity Verlet (kick dt/2, drift dt, forces, kick dt/2); the
// contact forces see the half-step velocities, as in LAMMPS/LIGGGHTS. Rotation: angular momentum
// L in the world frame is kicked by the torque; the free rotation between the kicks is the
// symplectic splitting of Dullweber, Leimkuhler & McLachlan (1997), i.e. NO_SQUISH (Miller et al.
// 2002) in angular-momentum form: in the principal (body) frame, exact rotations about axes
// 3, 2, 1, 2, 3 for dt/2, dt/2, dt, dt/2, dt/2. It is time-reversible and stable for any full
// inertia tensor (the body frame is its principal frame); particles with equal principal moments
// rotate exactly with w = L / I.
#include "world_impl.hpp"

#include <omp.h>

#include <algorithm>

namespace sortsim::dem {

void World::Impl::first_half() {
  const int np = static_cast<int>(p.size());
  const double limit2 = 0.25 * settings.skin * settings.skin;
  std::vector<double>& worst_of = thread_worst;
  worst_of.assign(threads, 0.0);
  const detail::RotationBlockArgs ra = rotation_block_args(p, dt);
  run_parallel(team(), [&](int tid, int nth) {
  constexpr int B = detail::kRotationBlock;
  double block_R[9 * B];
  double worst = 0.0;
  const int begin = static_cast<int>(static_cast<long>(np) * tid / nth),
            end = static_cast<int>(static_cast<long>(np) * (tid + 1) / nth);
  for (int i0 = begin; i0 < end; i0 += B) {
    const int n = std::min(B, end - i0);
    // Full blocks of non-isotropic particles at once (integrate_rows.hpp), the rest one by one.
    bool vectorised = n == B;
    for (int l = 0; l < n; ++l) vectorised = vectorised && !p.isotropic[i0 + l];
    vectorised = vectorised && detail::kick_drift_rotate_block(ra, i0, block_R);
    for (int i = i0; i < i0 + n; ++i) {
      if (!vectorised) kick_drift_rotate(p, i, dt);
      const Vec3& x = p.x[i];
      const Vec3& v = p.v[i];
      const Vec3& w = p.w[i];
      const int k0 = p.first[i], k1 = k0 + p.count[i];
      if (p.centred[i]) {
        s.pos[k0].x = x.x(), s.pos[k0].y = x.y(), s.pos[k0].z = x.z();
        s.vel[k0].x = v.x(), s.vel[k0].y = v.y(), s.vel[k0].z = v.z();
      } else {
        Eigen::Matrix3d R;
        if (vectorised) {
          const double* r = block_R + 9 * (i - i0);
          R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
        } else {
          R = p.q[i].toRotationMatrix();
        }
        for (int k = k0; k < k1; ++k) {
          const Vec3 lever = R * s.body[k];
          const Vec3 u = v + w.cross(lever);
          s.pos[k].x = x.x() + lever.x(), s.pos[k].y = x.y() + lever.y(),
          s.pos[k].z = x.z() + lever.z();
          s.vel[k].x = u.x(), s.vel[k].y = u.y(), s.vel[k].z = u.z();
        }
      }
      for (int k = k0; k < k1; ++k) {
        s.omega[k].x = w.x(), s.omega[k].y = w.y(), s.omega[k].z = w.z();
        const double dx = s.pos[k].x - s.ref[k].x, dy = s.pos[k].y - s.ref[k].y,
                     dz = s.pos[k].z - s.ref[k].z;
        worst = std::max(worst, dx * dx + dy * dy + dz * dz);
      }
    }
  }
  worst_of[tid] = worst;
  });
  for (double w2 : worst_of)
    if (w2 > limit2) rebuild_needed = true;
}

void World::Impl::close_step(int i, std::vector<int>& flags) {
  const double h = 0.5 * dt;
  p.v[i] += (h / p.mass[i]) * p.f[i];
  p.L[i] += h * p.t[i];
  const Vec3& I = p.inertia[i];
  if (p.isotropic[i])
    p.w[i] = p.L[i] / I[0];
  else
    p.w[i] = p.q[i] * (p.q[i].conjugate() * p.L[i]).cwiseQuotient(I);
  if (p.fate[i] != static_cast<std::uint8_t>(Fate::InFlight)) return;
  if (!domain.contains(p.x[i]) || walls.hopper_containing(p.x[i]) >= 0) flags.push_back(i);
}

void World::Impl::record_fates() {
  // The force loop gave thread t the t-th block of particles, so this is index order.
  for (const auto& flags : thread_flags)
    for (int i : flags) {
      const int hopper = domain.contains(p.x[i]) ? walls.hopper_containing(p.x[i]) : -1;
      const Fate fate = hopper >= 0 ? Fate::Absorbed : Fate::Lost;
      p.fate[i] = static_cast<std::uint8_t>(fate);
      ParticleRecord& r = records[p.id[i]];
      r.fate = fate;
      r.hopper = hopper;
      r.fate_time = time;
      FateEvent e;
      e.id = p.id[i];
      e.class_index = p.cls[i];
      e.fate = fate;
      e.hopper = hopper;
      e.time = time;
      e.position = p.x[i];
      e.velocity = p.v[i];
      events.push_back(e);
      ++pending_removals;
    }
}

}  // namespace sortsim::dem
