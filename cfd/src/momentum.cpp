// Explicit diffusion, the particles' momentum source and the inlet patches in the momentum equation.
#include "diffusion_stencil.hpp"
#include "solver_impl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sortsim::cfd {

using detail::G;
using detail::kActive;
using detail::kFixed;
using detail::kOpen;

namespace {
static_assert(kActive == 1 && (kFixed & 1) == 0 && (kOpen & 1) == 0, "the diffusion mask is the low bit");

// One row of faces: out += dnu lap u. Without a branch it vectorises: held and open faces add 0 (the
// mask is the low bit of the face state; their neighbours are the padded fields' finite values).
void diffusion_row(const double* __restrict u, double* __restrict o, const std::uint8_t* __restrict st,
                   const detail::DiffusionRow& r, double dnu) {
  const double* __restrict cpx = r.cpx;
  const double* __restrict cmx = r.cmx;
  const double cpy = r.cpy, cmy = r.cmy, cpz = r.cpz, cmz = r.cmz;
  const long s0 = r.s0, s1 = r.s1, s2 = r.s2;
  for (int i = 0; i < r.nx; ++i)
    o[i] += dnu * detail::laplacian(u, i, cpx, cmx, cpy, cmy, cpz, cmz, s0, s1, s2) * static_cast<double>(st[i] & 1u);
}
}  // namespace

// out += dt (nu lap u + S / (rho eps)) at the active faces, with the wall links replacing the plain
// stencil where a neighbour lies across a wall.
void FlowSolver::Impl::add_diffusion_and_sources(double dt, VelocityField& out, bool explicit_diffusion) const {
  const double dnu = explicit_diffusion ? dt * nu : 0.0;
  bool any_source = false;
  for (const auto& s : source)
    if (s.x() != 0.0 || s.y() != 0.0 || s.z() != 0.0) {
      any_source = true;
      break;
    }
  const auto& n = lay.n;
  for (int a = 0; a < 3; ++a) {
    const double* ua = u[a].data();
    double* o = out[a].data();
    const std::uint8_t* st = state[a].data();
    const int nx = lay.faces(a, 0), ny = lay.faces(a, 1), nz = lay.faces(a, 2);
    if (dnu > 0.0) {
      detail::for_each_diffusion_row(*this, a, [&](long base, const detail::DiffusionRow& r) {
        diffusion_row(ua + base, o + base, st + base, r, dnu);
      });
      // Wall links: few, and a face may have several, so they run serially in a fixed order.
      for (const auto& l : links[a]) o[l.face] += dnu * detail::wall_link_term(l, ua);
    }
    if (!any_source) continue;
    // Momentum source: each cell's force S V goes to its faces along a by the shares (all of it to
    // the open face next to a wall), so the force on the air is exactly sum_cells S V.
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long f = base + i;
          if (st[f] != kActive) continue;
          int hi[3] = {i, j, k}, lo[3] = {i, j, k};
          lo[a] -= 1;
          if (lo[a] < 0) lo[a] += n[a];  // only reached on periodic axes (face 0 is active)
          const int ch = grid.cell_index(hi[0], hi[1], hi[2]);
          const int cl = grid.cell_index(lo[0], lo[1], lo[2]);
          // Most faces are far from every particle: nothing to add (and no cell volumes to form).
          if (source[ch][a] == 0.0 && source[cl][a] == 0.0) continue;
          const long ph = lay.idx(hi[0], hi[1], hi[2]), pl = lay.idx(lo[0], lo[1], lo[2]);
          // grid.cell_volume() would recover (i, j, k) by integer division, twice per face.
          const double vol_h = grid.width(0, hi[0]) * grid.width(1, hi[1]) * grid.width(2, hi[2]);
          const double vol_l = grid.width(0, lo[0]) * grid.width(1, lo[1]) * grid.width(2, lo[2]);
          const double force = share_lo[a][ph] * source[ch][a] * vol_h + share_hi[a][pl] * source[cl][a] * vol_l;
          o[f] += dt * force / (rho * eps_face[a][f] * face_volume[a][f]);
        }
      }
  }
}

Vec3 FlowSolver::applied_source_force() const {
  const auto& s = *impl_;
  Vec3 total = Vec3::Zero();
  for (int c = 0; c < s.grid.cell_count(); ++c) {
    const auto ijk = s.grid.cell_ijk(c);
    const long pc = s.lay.idx(ijk[0], ijk[1], ijk[2]);
    for (int a = 0; a < 3; ++a)
      total[a] += (s.share_lo[a][pc] + s.share_hi[a][pc]) * s.source[c][a] * s.grid.cell_volume(c);
  }
  return total;
}

// Implicit patch source: du/dt = q (u_in - u) integrated by backward Euler, stable for any q dt.
void FlowSolver::Impl::apply_patch_sources(double dt, VelocityField& out) const {
  for (int a = 0; a < 3; ++a)
    for (long f : patch_faces_touched[a]) {
      if (state[a][f] != kActive) continue;
      out[a][f] = (out[a][f] + dt * j_face[a][f]) / (1.0 + dt * q_face[a][f]);
    }
}

void FlowSolver::Impl::update_patches() {
  for (int a = 0; a < 3; ++a)
    for (long f : patch_faces_touched[a]) q_face[a][f] = j_face[a][f] = 0.0;
  for (long c : patch_cells_touched) q_cell[c] = 0.0;
  for (const auto& pd : patches) {
    const double U = pd.velocity;
    if (pd.info.kind == PatchKind::Boundary) {
      for (std::size_t m = 0; m < pd.boundary_faces.size(); ++m) {
        const auto [a, f] = pd.boundary_faces[m];
        const double value = U * pd.boundary_value[m];
        if (u[a][f] != value) rate_valid = false;  // the cells beside it see the new face velocity
        u[a][f] = ustar[a][f] = value;
      }
      continue;
    }
    const Vec3& d = pd.info.spec.direction;
    // Blowing (U > 0) brings in air moving at U d; a sink (U < 0) takes air away with its own
    // velocity, which leaves the momentum of the rest unchanged in the advective form.
    if (U > 0.0)
      for (const auto& w : pd.face_weights) {
        q_face[w.axis][w.face] += w.kappa * U;
        j_face[w.axis][w.face] += w.kappa * U * U * d[w.axis];
      }
    for (const auto& w : pd.cell_weights) q_cell[w.cell] += w.area * U;
  }
}

int FlowSolver::Impl::add_patch(const InletPatchSpec& spec_in) {
  InletPatchSpec spec = spec_in;
  if (!(spec.diameter > 0.0))
    throw std::invalid_argument("inlet patch '" + spec.name + "': diameter must be > 0");
  if (!(spec.direction.norm() > 0.0))
    throw std::invalid_argument("inlet patch '" + spec.name + "': direction must be non-zero");
  spec.direction.normalize();
  const Vec3 lo = grid.lo(), hi = grid.hi();
  for (int d = 0; d < 3; ++d)
    if (spec.centre[d] < lo[d] - 1e-12 || spec.centre[d] > hi[d] + 1e-12)
      throw std::invalid_argument("inlet patch '" + spec.name + "': centre outside the air domain");
  detail::PatchData pd;
  pd.info.spec = spec;
  pd.info.area = M_PI * spec.diameter * spec.diameter / 4.0;
  pd.velocity = spec.velocity;
  const auto& n = lay.n;

  // On a domain face (within half a boundary cell), blowing inwards: a boundary patch.
  int face = -1;
  for (int d = 0; d < 3 && face < 0; ++d) {
    if (periodic[d]) continue;
    if (std::fabs(spec.centre[d] - lo[d]) <= 0.5 * ax[d].width(0) && spec.direction[d] > 0.0) face = 2 * d;
    else if (std::fabs(spec.centre[d] - hi[d]) <= 0.5 * ax[d].width(n[d] - 1) && spec.direction[d] < 0.0)
      face = 2 * d + 1;
  }
  if (face >= 0) {
    const int a = face / 2, side = face % 2;
    const int e1 = (a + 1) % 3, e2 = (a + 2) % 3;
    const int ia = side == 0 ? 0 : n[a];
    double covered = 0.0, best = 1e300;
    long best_f = -1;
    double best_area = 0.0;
    for (int q = 0; q < n[e2]; ++q)
      for (int p = 0; p < n[e1]; ++p) {
        int ijk[3];
        ijk[a] = ia;
        ijk[e1] = p;
        ijk[e2] = q;
        const long f = lay.idx(ijk[0], ijk[1], ijk[2]);
        Vec3 pos = face_position(a, ijk[0], ijk[1], ijk[2]);
        const double r = std::hypot(pos[e1] - spec.centre[e1], pos[e2] - spec.centre[e2]);
        const double area = ax[e1].width(p) * ax[e2].width(q);
        int cin[3] = {ijk[0], ijk[1], ijk[2]};
        if (side == 1) cin[a] -= 1;
        if (!fluid[lay.idx(cin[0], cin[1], cin[2])]) continue;
        if (r < best) {
          best = r;
          best_f = f;
          best_area = area;
        }
        if (r <= 0.5 * spec.diameter) {
          pd.boundary_faces.push_back({a, f});
          covered += area;
        }
      }
    if (best_f < 0)
      throw std::invalid_argument("inlet patch '" + spec.name + "' lies on solid cells only");
    if (pd.boundary_faces.empty()) {
      // Smaller than a face: one face carrying the patch's momentum flux rho U^2 A.
      pd.boundary_faces.push_back({a, best_f});
      covered = best_area;
      pd.info.velocity_scale = std::sqrt(pd.info.area / best_area);
    }
    pd.info.kind = PatchKind::Boundary;
    pd.info.discrete_area = covered;
    for (const auto& bf : pd.boundary_faces) {
      state[bf.first][bf.second] = kFixed;
      pd.boundary_value.push_back(spec.direction[a] * pd.info.velocity_scale);
    }
    // The faces are held now: shares and pressure coupling change (an outlet face may have become
    // an inlet).
    compute_shares();
    has_open_faces = false;
    for (int b = 0; b < 3; ++b)
      for (const auto st : state[b])
        if (st == kOpen) has_open_faces = true;
    eps_changed = true;
    if (implicit) implicit->setup(*this);
  } else {
    if (!has_open_faces)
      throw std::invalid_argument("inlet patch '" + spec.name +
                                  "' inside the domain needs an outlet boundary for its air to leave");
    // Volume patch: samples of a disk spread trilinearly over the cell centres. The trilinear
    // spread keeps the jet's position to a fraction of a cell but widens it, by a variance of h^2/6
    // per axis on average over where the exit lies in its cell (cells of width h); so the disk
    // sampled is the exit's shrunk until the spread one has the exit's variance, R^2/4 per axis:
    // R'^2 = R^2 - 2 h^2 / 3, a point where the cells are wider than that allows. Sampling the
    // exit itself made the 5 mm jets 4.2 mm wide at half velocity on the 4 mm grid, where a free
    // jet is 2.5 mm (validation machine_jet_reach).
    pd.info.kind = PatchKind::Volume;
    double hmin = 1e300, h_exit = 0.0;
    for (int d = 0; d < 3; ++d) {
      hmin = std::min(hmin, grid.min_width(d));
      h_exit = std::max(h_exit, ax[d].width(std::clamp(grid.locate(d, spec.centre[d]), 0, n[d] - 1)));
    }
    const double radius = 0.5 * spec.diameter;
    const double spread_radius = std::sqrt(std::max(0.0, radius * radius - 2.0 / 3.0 * h_exit * h_exit));
    std::vector<std::pair<Vec3, double>> samples;  // point, area fraction
    const int rings = static_cast<int>(std::ceil(2.0 * spread_radius / hmin));
    if (rings <= 1) {
      samples.push_back({spec.centre, 1.0});
    } else {
      Vec3 t1 = spec.direction.unitOrthogonal(), t2 = spec.direction.cross(t1);
      for (int r = 0; r < rings; ++r) {
        const double r0 = spread_radius * r / rings, r1 = spread_radius * (r + 1) / rings;
        const double rm = 0.5 * (r0 + r1);
        const int nphi = std::max(1, static_cast<int>(std::ceil(2.0 * M_PI * rm / (0.5 * hmin))));
        const double frac = (r1 * r1 - r0 * r0) / (spread_radius * spread_radius) / nphi;
        for (int q = 0; q < nphi; ++q) {
          const double phi = 2.0 * M_PI * (q + 0.5) / nphi;
          samples.push_back({spec.centre + rm * (std::cos(phi) * t1 + std::sin(phi) * t2), frac});
        }
      }
    }
    std::vector<std::pair<long, double>> cell_area;
    for (const auto& [x, frac] : samples) {
      int i0[3];
      double tw[3];
      for (int d = 0; d < 3; ++d) {
        // Cell centres c(i0), c(i0 + 1) around x (clamped to the interior).
        int i = grid.locate(d, x[d]);
        if (x[d] < ax[d].centre(i)) --i;
        i = std::clamp(i, 0, std::max(0, n[d] - 2));
        double t = n[d] > 1 ? (x[d] - ax[d].centre(i)) / ax[d].dc(i + 1) : 0.0;
        i0[d] = i;
        tw[d] = std::clamp(t, 0.0, 1.0);
      }
      std::vector<std::pair<long, double>> local;
      double wsum = 0.0;
      for (int c = 0; c < 8; ++c) {
        int ijk[3];
        double w = 1.0;
        for (int d = 0; d < 3; ++d) {
          const int bit = (c >> d) & 1;
          ijk[d] = std::min(i0[d] + bit, n[d] - 1);
          w *= bit ? tw[d] : 1.0 - tw[d];
        }
        const long pc = lay.idx(ijk[0], ijk[1], ijk[2]);
        if (w <= 0.0 || !fluid[pc]) continue;
        local.push_back({pc, w});
        wsum += w;
      }
      if (wsum <= 0.0) continue;
      for (auto& [pc, w] : local) cell_area.push_back({pc, pd.info.area * frac * w / wsum});
    }
    if (cell_area.empty())
      throw std::invalid_argument("inlet patch '" + spec.name + "' lies inside a solid part");
    std::sort(cell_area.begin(), cell_area.end());
    for (const auto& [pc, A] : cell_area) {
      if (!pd.cell_weights.empty() && pd.cell_weights.back().cell == pc) pd.cell_weights.back().area += A;
      else pd.cell_weights.push_back({pc, A});
    }
    double spread = 0.0;
    for (const auto& w : pd.cell_weights) {
      spread += w.area;
      for (int a = 0; a < 3; ++a) {
        long fh = w.cell + lay.s[a];
        // Periodic axis: the high face of the last cell is face 0 of the row.
        const int ia = static_cast<int>((w.cell / lay.s[a]) % (lay.n[a] + 2 * G + 1)) - G;
        if (periodic[a] && ia == n[a] - 1) fh = w.cell - (n[a] - 1) * lay.s[a];
        if (share_lo[a][w.cell] > 0.0)
          pd.face_weights.push_back({a, w.cell, w.area * share_lo[a][w.cell] / face_volume[a][w.cell]});
        if (share_hi[a][w.cell] > 0.0)
          pd.face_weights.push_back({a, fh, w.area * share_hi[a][w.cell] / face_volume[a][fh]});
      }
    }
    pd.info.discrete_area = spread;
    for (const auto& w : pd.face_weights) patch_faces_touched[w.axis].push_back(w.face);
    for (const auto& w : pd.cell_weights) patch_cells_touched.push_back(w.cell);
    for (int a = 0; a < 3; ++a) {
      auto& v = patch_faces_touched[a];
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    }
    std::sort(patch_cells_touched.begin(), patch_cells_touched.end());
    patch_cells_touched.erase(std::unique(patch_cells_touched.begin(), patch_cells_touched.end()),
                              patch_cells_touched.end());
  }
  patches.push_back(std::move(pd));
  return static_cast<int>(patches.size()) - 1;
}

}  // namespace sortsim::cfd
