// Rebuild of the neighbour structures (Verlet lists with a skin, built from cell lists):
//  1. particles that met their fate are dropped, the rest sorted by the cell of their centre of
//     mass (memory follows space, so the contact loop reads nearby data);
//  2. the history of every active contact is carried over to the new indices (tangential and
//     rolling springs survive the rebuild; swapping i and j negates them);
//  3. spheres are binned into cells of size 2 r_max + skin, and each sphere lists the partners
//     j > i of other particles within r_i + r_j + skin (half list, so each pair once);
//  4. each sphere lists the wall elements within r + skin (elements binned by inflated bounds);
//  5. rows are split into one partition per thread by pair count, for the force loop.
// Nothing here is O(n^2); every buffer is reused, so a rebuild allocates only when it grows.
#include "world_impl.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace sortsim::dem {

namespace {

template <class T>
void permute(std::vector<T>& v, const std::vector<int>& order, std::vector<T>& tmp) {
  tmp.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
  v.swap(tmp);
}

template <class T>
void permute(std::vector<T>& v, const std::vector<int>& order) {
  std::vector<T> tmp;
  permute(v, order, tmp);
}

bool nonzero(const double* h) { return h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0; }

// Cells of at least size h over the box `b` (the spheres' extent, not the domain: memory and
// clearing follow the particles). At most `max_cells`; beyond, cells grow (correct, just more
// candidates per cell).
void setup_grid(CellGrid& g, const geometry::Aabb& b, double h, double max_cells) {
  const Vec3 ext = (b.hi - b.lo).cwiseMax(Vec3::Constant(h));
  for (;;) {
    g.nx = std::max(1, static_cast<int>(std::ceil(ext.x() / h)));
    g.ny = std::max(1, static_cast<int>(std::ceil(ext.y() / h)));
    g.nz = std::max(1, static_cast<int>(std::ceil(ext.z() / h)));
    if (static_cast<double>(g.nx) * g.ny * g.nz <= max_cells) break;
    h *= 1.25;
  }
  g.h = h;
  g.lo = b.lo;
}

}  // namespace

void World::Impl::rebuild() {
  Neighbours& n = nb;
  const int P = threads;
  const double skin = settings.skin;
  const double cell = std::max(2.0 * max_radius + skin, 1e-6);
  {
    geometry::Aabb b;
    for (const auto& q : s.pos) b.extend(Vec3(q.x, q.y, q.z));
    for (const auto& x : p.x)
      if (domain.contains(x)) b.extend(x);
    if (!b.valid()) b.lo = b.hi = domain.lo;
    b.lo = b.lo.cwiseMax(domain.lo) - Vec3::Constant(1e-9);
    b.hi = b.hi.cwiseMin(domain.hi) + Vec3::Constant(1e-9);
    if (!b.valid()) b.hi = b.lo;
    setup_grid(n.grid, b, cell, std::max(4096.0, 32.0 * static_cast<double>(s.size())));
    n.cell = cell;
  }
  CellGrid& g = n.grid;
  const long ncells = g.cells();

  // 1. Order of the particles that stay, sorted by cell (counting sort: stable, O(n + cells)).
  const std::size_t np_old = p.size();
  std::vector<int> order;
  {
    std::vector<long> key(np_old, -1);
    std::vector<int> count(ncells + 1, 0);
    for (std::size_t i = 0; i < np_old; ++i) {
      if (p.fate[i] != static_cast<std::uint8_t>(Fate::InFlight)) continue;
      int a, b, c;
      g.cell_of(p.x[i].x(), p.x[i].y(), p.x[i].z(), a, b, c);
      key[i] = g.index(a, b, c);
      ++count[key[i] + 1];
    }
    for (long c = 0; c < ncells; ++c) count[c + 1] += count[c];
    order.resize(count[ncells]);
    for (std::size_t i = 0; i < np_old; ++i)
      if (key[i] >= 0) order[count[key[i]]++] = static_cast<int>(i);
  }
  const std::size_t np = order.size();
  const std::size_t ns_old = s.size();
  std::vector<int> sphere_map(ns_old, -1), sphere_order;
  sphere_order.reserve(ns_old);
  std::vector<int> new_first(np);
  for (std::size_t k = 0; k < np; ++k) {
    const int i = order[k];
    new_first[k] = static_cast<int>(sphere_order.size());
    for (int q = p.first[i]; q < p.first[i] + p.count[i]; ++q) {
      sphere_map[q] = static_cast<int>(sphere_order.size());
      sphere_order.push_back(q);
    }
  }
  for (std::size_t i = 0; i < np_old; ++i) index_of_id[p.id[i]] = -1;
  {
    std::vector<Vec3> t3;
    for (auto* v : {&p.x, &p.v, &p.L, &p.w, &p.f, &p.t, &p.f_ext, &p.t_ext, &p.inertia})
      permute(*v, order, t3);
    permute(p.q, order);
    permute(p.mass, order);
    permute(p.id, order);
    permute(p.cls, order);
    permute(p.shape, order);
    permute(p.count, order);
    permute(p.scale, order);
    permute(p.inserted_at, order);
    permute(p.fate, order);
    permute(p.isotropic, order);
    permute(p.centred, order);
    p.first = new_first;
    std::vector<P4> t4;
    for (auto* v : {&s.pos, &s.vel, &s.omega, &s.ref}) permute(*v, sphere_order, t4);
    permute(s.body, sphere_order, t3);
    permute(s.type, sphere_order);
    s.owner.resize(sphere_order.size());
    for (std::size_t k = 0; k < np; ++k)
      for (int q = p.first[k]; q < p.first[k] + p.count[k]; ++q) s.owner[q] = static_cast<int>(k);
  }
  for (std::size_t k = 0; k < np; ++k) index_of_id[p.id[k]] = static_cast<long>(k);
  const int ns = static_cast<int>(s.size());

  // 2. Carry the history of active contacts, keyed by the new (lower) sphere index.
  {
    n.carried_start.assign(ns + 1, 0);
    n.carried_tmp.clear();
    std::vector<int> lo_of;
    const bool rh = !n.roll.empty();
    for (std::size_t i = 0; i + 1 < n.row_start.size() && i < ns_old; ++i)
      for (int k = n.row_start[i]; k < n.row_start[i + 1]; ++k) {
        const double* h = &n.hist[3 * static_cast<long>(k)];
        const double* r = rh ? &n.roll[3 * static_cast<long>(k)] : nullptr;
        if (!nonzero(h) && !(r && nonzero(r))) continue;
        const int a = sphere_map[i], b = sphere_map[n.pair_j[k]];
        if (a < 0 || b < 0) continue;
        const double sign = a < b ? 1.0 : -1.0;
        CarriedHistory c;
        c.partner = std::max(a, b);
        for (int d = 0; d < 3; ++d) {
          c.h[d] = sign * h[d];
          c.r[d] = r ? sign * r[d] : 0.0;
        }
        n.carried_tmp.push_back(c);
        lo_of.push_back(std::min(a, b));
        ++n.carried_start[std::min(a, b) + 1];
      }
    for (int i = 0; i < ns; ++i) n.carried_start[i + 1] += n.carried_start[i];
    n.carried.resize(n.carried_tmp.size());
    std::vector<int> fill(n.carried_start.begin(), n.carried_start.end() - 1);
    for (std::size_t k = 0; k < n.carried_tmp.size(); ++k) n.carried[fill[lo_of[k]]++] = n.carried_tmp[k];

    n.wall_carried_start.assign(ns + 1, 0);
    n.carried_tmp.clear();
    lo_of.clear();
    const bool wrh = !n.wall_roll.empty();
    for (std::size_t k = 0; k < n.wall_sphere.size(); ++k) {
      const double* h = &n.wall_hist[3 * k];
      const double* r = wrh ? &n.wall_roll[3 * k] : nullptr;
      if (!nonzero(h) && !(r && nonzero(r))) continue;
      const int a = n.wall_sphere[k] < static_cast<int>(ns_old) ? sphere_map[n.wall_sphere[k]] : -1;
      if (a < 0) continue;
      CarriedHistory c;
      c.partner = n.wall_element[k];
      for (int d = 0; d < 3; ++d) {
        c.h[d] = h[d];
        c.r[d] = r ? r[d] : 0.0;
      }
      n.carried_tmp.push_back(c);
      lo_of.push_back(a);
      ++n.wall_carried_start[a + 1];
    }
    for (int i = 0; i < ns; ++i) n.wall_carried_start[i + 1] += n.wall_carried_start[i];
    n.wall_carried.resize(n.carried_tmp.size());
    fill.assign(n.wall_carried_start.begin(), n.wall_carried_start.end() - 1);
    for (std::size_t k = 0; k < n.carried_tmp.size(); ++k)
      n.wall_carried[fill[lo_of[k]]++] = n.carried_tmp[k];
  }

  // 3. Spheres into cells.
  g.start.assign(ncells + 1, 0);
  std::vector<long> scell(ns);
  for (int i = 0; i < ns; ++i) {
    int a, b, c;
    g.cell_of(s.pos[i].x, s.pos[i].y, s.pos[i].z, a, b, c);
    scell[i] = g.index(a, b, c);
    ++g.start[scell[i] + 1];
  }
  for (long c = 0; c < ncells; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(ns);
  {
    std::vector<int> fill(g.start.begin(), g.start.end() - 1);
    for (int i = 0; i < ns; ++i) g.items[fill[scell[i]]++] = i;
  }

  // Wall elements: few are tested by their inflated bounds; many (meshes) are binned into the
  // cells their inflated bounds cover.
  const auto& elems = walls.elements();
  const bool binned_walls = elems.size() > 64;
  n.element_bounds.resize(elems.size());
  for (std::size_t e = 0; e < elems.size(); ++e)
    n.element_bounds[e] = walls.current_bounds(static_cast<int>(e)).inflated(max_radius + skin);
  if (binned_walls) {
    CellGrid& wg = n.wall_grid;
    wg.lo = g.lo, wg.h = g.h, wg.nx = g.nx, wg.ny = g.ny, wg.nz = g.nz;
    wg.start.assign(ncells + 1, 0);
    std::vector<std::pair<long, int>> reg;
    for (std::size_t e = 0; e < elems.size(); ++e) {
      const auto& b = n.element_bounds[e];
      const Vec3 glo = g.lo, ghi = g.lo + g.h * Vec3(g.nx, g.ny, g.nz);
      if ((b.hi.array() < glo.array()).any() || (b.lo.array() > ghi.array()).any()) continue;
      int i0, j0, k0, i1, j1, k1;
      wg.cell_of(b.lo.x(), b.lo.y(), b.lo.z(), i0, j0, k0);
      wg.cell_of(b.hi.x(), b.hi.y(), b.hi.z(), i1, j1, k1);
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) reg.emplace_back(wg.index(i, j, k), static_cast<int>(e));
    }
    for (const auto& r : reg) ++wg.start[r.first + 1];
    for (long c = 0; c < ncells; ++c) wg.start[c + 1] += wg.start[c];
    wg.items.resize(reg.size());
    std::vector<int> fill(wg.start.begin(), wg.start.end() - 1);
    for (const auto& r : reg) wg.items[fill[r.first]++] = r.second;  // ascending e per cell
  }

  // 3./4. Pair and wall lists, one contiguous range of spheres per thread.
  n.thread_pairs.resize(P);
  n.thread_counts.resize(P);
  std::vector<std::vector<int>> thread_wall(P), thread_wall_counts(P);
  const bool rolling_history = rolling && rolling->has_history();
  run_parallel(team(), [&](int tid, int nth) {
    for (int t = tid; t < P; t += nth) {
      const int i0 = static_cast<int>(static_cast<long>(ns) * t / P);
      const int i1 = static_cast<int>(static_cast<long>(ns) * (t + 1) / P);
      auto& pairs = n.thread_pairs[t];
      auto& counts = n.thread_counts[t];
      auto& wpairs = thread_wall[t];
      auto& wcounts = thread_wall_counts[t];
      pairs.clear();
      counts.assign(i1 - i0, 0);
      wpairs.clear();
      wcounts.assign(i1 - i0, 0);
      for (int i = i0; i < i1; ++i) {
        const P4 pi = s.pos[i];
        const int oi = s.owner[i];
        int ci, cj, ck;
        g.cell_of(pi.x, pi.y, pi.z, ci, cj, ck);
        for (int dk = -1; dk <= 1; ++dk) {
          const int k = ck + dk;
          if (k < 0 || k >= g.nz) continue;
          for (int dj = -1; dj <= 1; ++dj) {
            const int j = cj + dj;
            if (j < 0 || j >= g.ny) continue;
            // The three cells along x are consecutive in the cell list: one range.
            const int q0 = g.start[g.index(std::max(ci - 1, 0), j, k)];
            const int q1 = g.start[g.index(std::min(ci + 1, g.nx - 1), j, k) + 1];
            for (int q = q0; q < q1; ++q) {
              const int jj = g.items[q];
              if (jj <= i || s.owner[jj] == oi) continue;
              const P4& pj = s.pos[jj];
              const double dx = pi.x - pj.x, dy = pi.y - pj.y, dz = pi.z - pj.z;
              const double cut = pi.w + pj.w + skin;
              if (dx * dx + dy * dy + dz * dz < cut * cut) {
                pairs.push_back(jj);
                ++counts[i - i0];
              }
            }
          }
        }
        const Vec3 x(pi.x, pi.y, pi.z);
        auto consider = [&](int e) {
          if (n.element_bounds[e].contains(x) && walls.query(e, x).distance < pi.w + skin) {
            wpairs.push_back(e);
            ++wcounts[i - i0];
          }
        };
        if (binned_walls) {
          const long c = g.index(ci, cj, ck);
          for (int q = n.wall_grid.start[c]; q < n.wall_grid.start[c + 1]; ++q)
            consider(n.wall_grid.items[q]);
        } else {
          for (int e = 0; e < static_cast<int>(elems.size()); ++e) consider(e);
        }
      }
    }
  });
  n.row_start.assign(ns + 1, 0);
  n.wall_row_start.assign(ns + 1, 0);
  for (int t = 0; t < P; ++t) {
    const int i0 = static_cast<int>(static_cast<long>(ns) * t / P);
    for (std::size_t r = 0; r < n.thread_counts[t].size(); ++r) {
      n.row_start[i0 + r + 1] = n.thread_counts[t][r];
      n.wall_row_start[i0 + r + 1] = thread_wall_counts[t][r];
    }
  }
  for (int i = 0; i < ns; ++i) {
    n.row_start[i + 1] += n.row_start[i];
    n.wall_row_start[i + 1] += n.wall_row_start[i];
  }
  const long npairs = n.row_start[ns];
  const long nwall = n.wall_row_start[ns];
  n.pair_j.resize(npairs);
  n.hist.resize(3 * npairs);
  n.roll.resize(rolling_history ? 3 * npairs : 0);
  n.wall_sphere.resize(nwall);
  n.wall_element.resize(nwall);
  n.wall_hist.resize(3 * nwall);
  n.wall_roll.resize(rolling_history ? 3 * nwall : 0);
  n.wall_contact.resize(nwall);
  run_parallel(team(), [&](int tid, int nth) {
    for (int t = tid; t < P; t += nth) {
      const int i0 = static_cast<int>(static_cast<long>(ns) * t / P);
      const int i1 = static_cast<int>(static_cast<long>(ns) * (t + 1) / P);
      std::copy(n.thread_pairs[t].begin(), n.thread_pairs[t].end(),
                n.pair_j.begin() + n.row_start[i0]);
      std::copy(thread_wall[t].begin(), thread_wall[t].end(),
                n.wall_element.begin() + n.wall_row_start[i0]);
      for (int i = i0; i < i1; ++i) {
        for (int k = n.row_start[i]; k < n.row_start[i + 1]; ++k) {
          double* h = &n.hist[3 * static_cast<long>(k)];
          double* r = rolling_history ? &n.roll[3 * static_cast<long>(k)] : nullptr;
          h[0] = h[1] = h[2] = 0.0;
          if (r) r[0] = r[1] = r[2] = 0.0;
          for (int c = n.carried_start[i]; c < n.carried_start[i + 1]; ++c)
            if (n.carried[c].partner == n.pair_j[k]) {
              for (int d = 0; d < 3; ++d) {
                h[d] = n.carried[c].h[d];
                if (r) r[d] = n.carried[c].r[d];
              }
              break;
            }
        }
        for (int k = n.wall_row_start[i]; k < n.wall_row_start[i + 1]; ++k) {
          n.wall_sphere[k] = i;
          double* h = &n.wall_hist[3 * static_cast<long>(k)];
          double* r = rolling_history ? &n.wall_roll[3 * static_cast<long>(k)] : nullptr;
          h[0] = h[1] = h[2] = 0.0;
          if (r) r[0] = r[1] = r[2] = 0.0;
          for (int c = n.wall_carried_start[i]; c < n.wall_carried_start[i + 1]; ++c)
            if (n.wall_carried[c].partner == n.wall_element[k]) {
              for (int d = 0; d < 3; ++d) {
                h[d] = n.wall_carried[c].h[d];
                if (r) r[d] = n.wall_carried[c].r[d];
              }
              break;
            }
        }
      }
    }
  });

  partition_work();
  s.ref = s.pos;
  n.wall_time = walls.time();
  rebuild_needed = false;
  pending_removals = 0;
  steps_since_rebuild = 0;
}


// 5. Partitions for the force loop: balanced by pairs (+1 per row for its fixed cost). A pure
// function of the lists and the thread count (also run after load_state).
void World::Impl::partition_work() {
  Neighbours& n = nb;
  const int P = threads;
  const int ns = static_cast<int>(s.size());
  const long npairs = n.row_start.empty() ? 0 : n.row_start[ns];
  const long nwall = n.wall_row_start.empty() ? 0 : n.wall_row_start[ns];
  n.row_part.assign(P + 1, ns);
  n.spill_end.assign(P, 0);
  n.row_part[0] = 0;
  {
    const double total = static_cast<double>(npairs + ns);
    int part = 1;
    for (int i = 0; i < ns && part < P; ++i) {
      const double done = static_cast<double>(n.row_start[i + 1] + i + 1);
      while (part < P && done >= total * part / P) n.row_part[part++] = i + 1;
    }
    for (; part < P; ++part) n.row_part[part] = ns;
    for (int q = 0; q < P; ++q) {
      int hi = n.row_part[q + 1];
      for (int k = n.row_start[n.row_part[q]]; k < n.row_start[n.row_part[q + 1]]; ++k)
        hi = std::max(hi, n.pair_j[k] + 1);
      n.spill_end[q] = hi;
    }
    spill.resize(P);
    for (int q = 0; q < P; ++q) spill[q].resize(n.spill_end[q] - n.row_part[q + 1]);
    // Wall candidates: ranges that start at sphere boundaries.
    n.wall_part.assign(P + 1, static_cast<int>(nwall));
    n.wall_part[0] = 0;
    part = 1;
    for (int i = 0; i < ns && part < P; ++i)
      while (part < P && n.wall_row_start[i + 1] >= static_cast<double>(nwall) * part / P)
        n.wall_part[part++] = n.wall_row_start[i + 1];
  }

}

}  // namespace sortsim::dem
