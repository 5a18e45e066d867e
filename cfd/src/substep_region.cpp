// Local convection sub-steps (air.time_step.local_substeps): the region of a step where the
// convection sub-steps are taken, and only there. In the sorter's air a jet step needs sub-steps
// for the jets' cores alone (0.07 % of the faces exceed a sub-step's Courant number on S1,
// docs/performance.md), yet sub-stepping the whole box made the convection half of a jet step.
//
// The region: cells whose Courant number over the step (cell_rate: sum_d max|u_d| / h_d, times dt)
// exceeds advection_cfl; the cells a blowing inlet patch's jet can reach in the step (from its
// centre along its direction, exit speed times dt, one patch radius and one cell around: the field
// shows no jet yet in the step that opens it); then every cell within a margin of those. The margin
// is ceil(advection_cfl) + 1 cells: a sub-step's departure point reaches advection_cfl cells and its
// trilinear stencil one more, so the departure values of the fast faces come from faces that were
// sub-stepped too. Outside it every face has a Courant number below advection_cfl over the whole
// step and convects once, over dt, from the field at the start of the step: as accurate as one
// sub-step there, since no fast air is within its reach.
#include "solver_impl.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::cfd {

namespace {

// Dilation by r cells along x of the dense n[0] x n[1] x n[2] array `in` into `out`: two sweeps per
// row (the distance to the last and to the next marked cell).
void dilate_x(const std::uint8_t* in, std::uint8_t* out, const int n[3], int r, bool parallel) {
  const long rows = static_cast<long>(n[1]) * n[2];
  const int nx = n[0];
#pragma omp parallel for schedule(static) if (parallel)
  for (long row = 0; row < rows; ++row) {
    const std::uint8_t* a = in + row * nx;
    std::uint8_t* o = out + row * nx;
    int last = -r - 1;
    for (int i = 0; i < nx; ++i) {
      if (a[i]) last = i;
      o[i] = i - last <= r;
    }
    int next = nx + r + 1;
    for (int i = nx - 1; i >= 0; --i) {
      if (a[i]) next = i;
      if (next - i <= r) o[i] = 1;
    }
  }
}

// Dilation by r rows along y (axis 1) or r planes along z (axis 2): each output row the OR of the
// input rows within r of it (whole rows at a time: contiguous, it vectorises). `out` row (j, k)
// starts at out_row(j, k).
template <class OutRow>
void dilate_rows(const std::uint8_t* in, const int n[3], int axis, int r, bool parallel, OutRow out_row) {
  const int nx = n[0], ny = n[1], nz = n[2], m = n[axis];
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      std::uint8_t* o = out_row(j, k);
      for (int i = 0; i < nx; ++i) o[i] = 0;
      const int at = axis == 1 ? j : k;
      for (int q = std::max(0, at - r); q <= std::min(m - 1, at + r); ++q) {
        const std::uint8_t* a = in + static_cast<long>(nx) * (axis == 1 ? q + static_cast<long>(ny) * k
                                                                         : j + static_cast<long>(ny) * q);
        for (int i = 0; i < nx; ++i) o[i] |= a[i];
      }
    }
}

}  // namespace

double FlowSolver::Impl::mark_substep_region(double dt) {
  auto& R = substep;
  const int n[3] = {lay.n[0], lay.n[1], lay.n[2]};
  const long cells = static_cast<long>(n[0]) * n[1] * n[2];
  R.hot.assign(cells, 0);
  R.scratch.assign(cells, 0);
  std::uint8_t* hot = R.hot.data();
  const double limit = settings.time.advection_cfl;
  const int nx = n[0], ny = n[1], nz = n[2];
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double rate = 0.0, speed2 = 0.0;
        cell_rate(lay.idx(i, j, k), i, j, k, rate, speed2);
        if (rate * dt > limit) hot[i + static_cast<long>(nx) * (j + static_cast<long>(ny) * k)] = 1;
      }
  double hmin = 1e300;
  for (int d = 0; d < 3; ++d) hmin = std::min(hmin, grid.min_width(d));
  for (const auto& pd : patches) {
    if (pd.info.kind != PatchKind::Volume || !(pd.velocity > 0.0)) continue;
    const Vec3 dir = pd.info.spec.direction.normalized();
    const double reach = pd.velocity * dt, r = 0.5 * pd.info.spec.diameter + hmin;
    const int samples = static_cast<int>(std::ceil(reach / (0.5 * hmin))) + 1;
    for (int q = 0; q <= samples; ++q) {
      const Vec3 x = pd.info.spec.centre + dir * (reach * q / samples);
      int lo[3], hi[3];
      for (int d = 0; d < 3; ++d) {
        lo[d] = grid.locate(d, x[d] - r);
        hi[d] = grid.locate(d, x[d] + r);
      }
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i) hot[i + static_cast<long>(nx) * (j + static_cast<long>(ny) * k)] = 1;
    }
  }
  const int margin = static_cast<int>(std::ceil(limit)) + 1;
  dilate_x(R.hot.data(), R.scratch.data(), n, margin, parallel);
  std::uint8_t* dense = R.hot.data();
  dilate_rows(R.scratch.data(), n, 1, margin, parallel,
              [&](int j, int k) { return dense + static_cast<long>(nx) * (j + static_cast<long>(ny) * k); });
  R.cell.assign(lay.size, 0);  // ghost cells stay outside
  std::uint8_t* padded = R.cell.data();
  dilate_rows(R.hot.data(), n, 2, margin, parallel, [&](int j, int k) { return padded + lay.idx(0, j, k); });
  long total = 0, in = 0;
  for (int a = 0; a < 3; ++a) {
    auto& list = R.faces[a];
    list.clear();
    const std::uint8_t* st = state[a].data();
    const long sa = lay.s[a];
    const int fx = lay.faces(a, 0), fy = lay.faces(a, 1), fz = lay.faces(a, 2);
    for (int k = 0; k < fz; ++k)
      for (int j = 0; j < fy; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < fx; ++i) {
          const long f = base + i;
          if (st[f] != detail::kActive) continue;
          ++total;
          if (R.in(f, sa)) list.push_back({f, i, j, k});
        }
      }
    in += static_cast<long>(list.size());
  }
  return total > 0 ? static_cast<double>(in) / total : 0.0;
}

}  // namespace sortsim::cfd
