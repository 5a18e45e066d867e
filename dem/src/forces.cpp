// Force evaluation of one step, in one parallel region:
//   sphere-sphere contacts by partition (rows of the half list; forces on partners beyond the
//   partition go to its spill buffer), spills summed in partition order, sphere-wall contacts
//   (geometry resolved, then the force law) by sphere ranges, and per particle the sum over its
//   spheres plus gravity and the external load. Every sum runs in a fixed order for a given
//   thread count, so results are bit-identical run to run.
#include "world_impl.hpp"

#include <omp.h>

#include <algorithm>

namespace sortsim::dem {

void World::Impl::compute_forces(bool kick) {
  if (kick)
    for (auto& f : thread_flags) f.clear();
  const int P = threads;
  const int ns = static_cast<int>(s.size());
  const int np = static_cast<int>(p.size());
  Neighbours& n = nb;
  ft.resize(ns);
  detail::PairKernelArgs pa;
  pa.pos = s.pos.data();
  pa.vel = s.vel.data();
  pa.omega = s.omega.data();
  pa.type = s.type.data();
  pa.type_count = type_count;
  pa.coef = coef.data();
  pa.row_start = n.row_start.data();
  pa.pair_j = n.pair_j.data();
  pa.history = n.hist.data();
  pa.roll_history = n.roll.empty() ? nullptr : n.roll.data();
  pa.out = ft.data();
  pa.dt = dt;
  pa.rolling = rolling.get();
  detail::WallKernelArgs wa;
  wa.pos = s.pos.data();
  wa.vel = s.vel.data();
  wa.omega = s.omega.data();
  wa.type = s.type.data();
  wa.type_count = type_count;
  wa.coef = coef.data();
  wa.contact = n.wall_contact.data();
  wa.history = n.wall_hist.data();
  wa.roll_history = n.wall_roll.empty() ? nullptr : n.wall_roll.data();
  wa.out = ft.data();
  wa.dt = dt;
  wa.rolling = rolling.get();
  std::fill(thread_contacts.begin(), thread_contacts.end(), 0);
  double t_pair = 0.0, t_wall = 0.0;

  run_parallel(team(), [&](int tid, int nth) {
    const double t0 = omp_get_wtime();
    for (int t = tid; t < P; t += nth) {
      const int a = static_cast<int>(static_cast<long>(ns) * t / P);
      const int b = static_cast<int>(static_cast<long>(ns) * (t + 1) / P);
      std::fill(ft.begin() + a, ft.begin() + b, FT{{0, 0, 0}, {0, 0, 0}});
      std::fill(spill[t].begin(), spill[t].end(), FT{{0, 0, 0}, {0, 0, 0}});
    }
#pragma omp barrier
    for (int t = tid; t < P; t += nth) {
      detail::PairKernelArgs a = pa;
      a.row_begin = n.row_part[t];
      a.row_end = n.row_part[t + 1];
      a.spill_begin = a.row_end;
      a.spill = spill[t].data();
      a.contacts = &thread_contacts[t];
      model->pair_forces(a);
    }
#pragma omp barrier
#pragma omp single
    {
      for (int t = 0; t < P; ++t) {
        const int b = n.row_part[t + 1];
        for (std::size_t k = 0; k < spill[t].size(); ++k)
          for (int q = 0; q < 3; ++q) {
            ft[b + k].f[q] += spill[t][k].f[q];
            ft[b + k].t[q] += spill[t][k].t[q];
          }
      }
      t_pair = omp_get_wtime() - t0;
    }
    const double t1 = omp_get_wtime();
    for (int t = tid; t < P; t += nth) {
      const int k0 = n.wall_part[t], k1 = n.wall_part[t + 1];
      for (int k = k0; k < k1;) {
        const int sp = n.wall_sphere[k];
        const int end = std::min(k1, n.wall_row_start[sp + 1]);
        walls.resolve(s.pos[sp], sp, &n.wall_element[k], end - k, &n.wall_contact[k],
                      mesh_scratch[t]);
        k = end;
      }
      detail::WallKernelArgs a = wa;
      a.begin = k0;
      a.end = k1;
      model->wall_forces(a);
    }
#pragma omp barrier
#pragma omp master
    t_wall = omp_get_wtime() - t1;
    // Per particle: sum over its spheres, then the closing half kick of velocity Verlet and the
    // fate check (one pass over the particles instead of two).
    auto& flags = thread_flags[tid];
#pragma omp for schedule(static)
    for (int i = 0; i < np; ++i) {
      Vec3 f = p.mass[i] * gravity;
      Vec3 tq = Vec3::Zero();
      if (external_loads) {
        f += p.f_ext[i];
        tq += p.t_ext[i];
      }
      const Vec3& xc = p.x[i];
      for (int k = p.first[i]; k < p.first[i] + p.count[i]; ++k) {
        const Vec3 F(ft[k].f[0], ft[k].f[1], ft[k].f[2]);
        f += F;
        tq += Vec3(ft[k].t[0], ft[k].t[1], ft[k].t[2]);
        if (!p.centred[i]) {
          const Vec3 lever(s.pos[k].x - xc.x(), s.pos[k].y - xc.y(), s.pos[k].z - xc.z());
          tq += lever.cross(F);
        }
      }
      p.f[i] = f;
      p.t[i] = tq;
      if (kick) close_step(i, flags);
    }
  });
  cost.pair_forces_s += t_pair;
  cost.wall_forces_s += t_wall;
  long long c = 0;
  for (auto v : thread_contacts) c += v;
  cost.contacts = c;
}

}  // namespace sortsim::dem
