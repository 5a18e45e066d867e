#include "sortsim/cfd/grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sortsim::cfd {

std::vector<double> axis_nodes(double lo, double hi, const AxisSpec& spec) {
  const int n = spec.cells;
  if (n < 1) throw std::invalid_argument("axis needs at least one cell, got " + std::to_string(n));
  if (!(hi > lo)) throw std::invalid_argument("axis needs hi > lo");
  const double L = hi - lo;
  const double beta = spec.strength;
  std::vector<double> x(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double xi = static_cast<double>(i) / n;
    double s = xi;  // mapped coordinate in [0, 1]
    if (spec.stretching == Stretching::Tanh && beta > 0.0) {
      // Two-sided clustering (Vinokur 1983): spacing ratio centre/wall ~ cosh^2(beta).
      s = 0.5 * (1.0 + std::tanh(beta * (2.0 * xi - 1.0)) / std::tanh(beta));
    } else if (spec.stretching == Stretching::Focus && beta > 0.0) {
      // Clustering at an interior point D from lo (Anderson, Computational Fluid Dynamics, 1995,
      // eq. 5.7 after Roberts): x = D [1 + sinh(beta (xi - B)) / sinh(beta B)].
      const double d = std::clamp((spec.focus - lo) / L, 1e-6, 1.0 - 1e-6);
      const double B = 0.5 / beta *
                       std::log((1.0 + (std::exp(beta) - 1.0) * d) / (1.0 + (std::exp(-beta) - 1.0) * d));
      s = d * (1.0 + std::sinh(beta * (xi - B)) / std::sinh(beta * B));
    }
    x[i] = lo + L * s;
  }
  x.front() = lo;
  x.back() = hi;
  for (int i = 0; i < n; ++i)
    if (!(x[i + 1] > x[i])) throw std::invalid_argument("stretching produced non-increasing nodes");
  return x;
}

Grid::Grid(const Vec3& lo, const Vec3& hi, const std::array<AxisSpec, 3>& axes) {
  for (int a = 0; a < 3; ++a) {
    nodes_[a] = axis_nodes(lo[a], hi[a], axes[a]);
    n_[a] = axes[a].cells;
    double wmin = std::numeric_limits<double>::infinity(), wmax = 0.0;
    for (int i = 0; i < n_[a]; ++i) {
      wmin = std::min(wmin, width(a, i));
      wmax = std::max(wmax, width(a, i));
    }
    min_width_[a] = wmin;
    uniform_[a] = (wmax - wmin) <= 1e-12 * wmax;
    inv_h_[a] = n_[a] / (hi[a] - lo[a]);
  }
}

int Grid::locate(int axis, double x) const {
  const auto& nd = nodes_[axis];
  const int n = n_[axis];
  int i;
  if (uniform_[axis]) {
    i = static_cast<int>(std::floor((x - nd[0]) * inv_h_[axis]));
  } else {
    i = static_cast<int>(std::upper_bound(nd.begin(), nd.end(), x) - nd.begin()) - 1;
  }
  return std::clamp(i, 0, n - 1);
}

int Grid::cell_of(const Vec3& p) const {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= nodes_[a].front() && p[a] <= nodes_[a].back())) return -1;
  return cell_index(locate(0, p.x()), locate(1, p.y()), locate(2, p.z()));
}

Vec3 Grid::cell_centre(int c) const {
  const auto ijk = cell_ijk(c);
  return {centre(0, ijk[0]), centre(1, ijk[1]), centre(2, ijk[2])};
}

Vec3 Grid::cell_size(int c) const {
  const auto ijk = cell_ijk(c);
  return {width(0, ijk[0]), width(1, ijk[1]), width(2, ijk[2])};
}

}  // namespace sortsim::cfd
