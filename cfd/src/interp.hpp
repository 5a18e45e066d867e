// Internal: trilinear interpolation of a staggered component at a point (used by the probes and the
// semi-Lagrangian schemes; inline because it runs once per face per step there).
#pragma once

#include "staggered.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::cfd::detail {

// Index i with node(i) <= x < node(i + 1) on an axis, x already inside [node(0), node(n)].
__attribute__((always_inline)) inline int locate_node(const AxisGeom& g, double x) {
  int i;
  if (g.uniform) {
    i = static_cast<int>((x - g.node(0)) / g.width(0));
  } else {
    // Binary search over the interior nodes.
    const double* b = g.node_.data() + G;
    i = static_cast<int>(std::upper_bound(b, b + g.n + 1, x) - b) - 1;
  }
  return std::clamp(i, 0, g.n - 1);
}

// Bring x into the axis: wrap on periodic axes, clamp otherwise.
__attribute__((always_inline)) inline double fold(const AxisGeom& g, double x) {
  const double lo = g.node(0), hi = g.node(g.n);
  if (g.periodic) {
    const double L = hi - lo;
    double y = std::fmod(x - lo, L);
    if (y < 0) y += L;
    return lo + y;
  }
  return std::clamp(x, lo, hi);
}

// Position of x on the sub-grid of component a along axis d: base index and weight. Along a the
// component lives on nodes, across it on cell centres (down to the ghost centre -1). Uniform axes
// take a multiply and a truncation (x86-64 without SSE4.1 has no inline floor).
__attribute__((always_inline)) inline void position(const AxisGeom& g, bool on_nodes, double x, int& i,
                                                     double& t) {
  if (g.uniform) {
    const double s = (x - (on_nodes ? g.node(0) : g.centre(0))) * g.inv_h;  // >= -1 inside the box
    i = std::clamp(static_cast<int>(s + 2.0) - 2, on_nodes ? 0 : -1, g.n - 1);
    t = s - i;
    return;
  }
  const int c = locate_node(g, x);
  if (on_nodes) {
    i = c;
    t = (x - g.node(c)) / g.width(c);
    return;
  }
  i = x < g.centre(c) ? c - 1 : c;
  t = (x - g.centre(i)) / g.dc(i + 1);
}

// The eight corners from `base` (strides s0, s1, s2) blended with weights t; their min/max when asked.
__attribute__((always_inline)) inline double blend_corners(const double* f, long base, long s0, long s1, long s2,
                                                           const double t[3], double* lo, double* hi) {
  const double c000 = f[base], c100 = f[base + s0], c010 = f[base + s1], c110 = f[base + s0 + s1];
  const double c001 = f[base + s2], c101 = f[base + s0 + s2], c011 = f[base + s1 + s2],
               c111 = f[base + s0 + s1 + s2];
  if (lo) {
    *lo = std::min({c000, c100, c010, c110, c001, c101, c011, c111});
    *hi = std::max({c000, c100, c010, c110, c001, c101, c011, c111});
  }
  const double x00 = c000 + t[0] * (c100 - c000), x10 = c010 + t[0] * (c110 - c010);
  const double x01 = c001 + t[0] * (c101 - c001), x11 = c011 + t[0] * (c111 - c011);
  const double y0 = x00 + t[1] * (x10 - x00), y1 = x01 + t[1] * (x11 - x01);
  return y0 + t[2] * (y1 - y0);
}

// Trilinear value of component a (array f) at x; min/max of the eight corners when asked.
__attribute__((always_inline)) inline double trilinear(const double* f, const Layout& lay, const AxisGeom* ax, int a, const double x[3],
                        double* lo = nullptr, double* hi = nullptr) {
  int i[3];
  double t[3];
  for (int d = 0; d < 3; ++d) position(ax[d], d == a, fold(ax[d], x[d]), i[d], t[d]);
  return blend_corners(f, lay.idx(i[0], i[1], i[2]), lay.s[0], lay.s[1], lay.s[2], t, lo, hi);
}

// trilinear() as an object, for code that takes either this or a UniformBox.
struct GeneralAxes {
  const Layout& lay;
  const AxisGeom* ax;
  int a;
  __attribute__((always_inline)) double trilinear(const double* f, const double x[3], double* lo = nullptr,
                                                  double* hi = nullptr) const {
    return detail::trilinear(f, lay, ax, a, x, lo, hi);
  }
};

// trilinear() for one component on a box whose three axes are uniform and not periodic, with every
// axis fact copied into the object: the same operations in the same order as fold() + position() +
// trilinear(), so the same bits.
struct UniformBox {
  static bool applies(const AxisGeom* ax) {
    for (int d = 0; d < 3; ++d)
      if (!ax[d].uniform || ax[d].periodic) return false;
    return true;
  }
  UniformBox(const AxisGeom* ax, const Layout& lay, int a) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = ax[d].node(0);
      hi[d] = ax[d].node(ax[d].n);
      origin[d] = d == a ? ax[d].node(0) : ax[d].centre(0);
      inv_h[d] = ax[d].inv_h;
      i_min[d] = d == a ? 0 : -1;
      i_max[d] = ax[d].n - 1;
      s[d] = lay.s[d];
    }
    offset = lay.idx(0, 0, 0);
  }
  __attribute__((always_inline)) double trilinear(const double* f, const double x[3], double* cmin = nullptr,
                                                  double* cmax = nullptr) const {
    int i[3];
    double t[3];
    for (int d = 0; d < 3; ++d) {
      const double sd = (std::clamp(x[d], lo[d], hi[d]) - origin[d]) * inv_h[d];
      i[d] = std::clamp(static_cast<int>(sd + 2.0) - 2, i_min[d], i_max[d]);
      t[d] = sd - i[d];
    }
    return blend_corners(f, offset + i[0] * s[0] + i[1] * s[1] + i[2] * s[2], s[0], s[1], s[2], t, cmin, cmax);
  }
  double lo[3], hi[3], origin[3], inv_h[3];
  int i_min[3], i_max[3];
  long s[3];
  long offset;
};

}  // namespace sortsim::cfd::detail
