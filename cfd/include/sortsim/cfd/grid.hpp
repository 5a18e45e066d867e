// The Cartesian grid of the air solver: nodes per axis (uniform or stretched), cells between them.
// Pressure, void fraction and momentum sources live at cell centres; each velocity component on the
// faces normal to it (staggered MAC arrangement, Harlow & Welch 1965).
#pragma once

#include "sortsim/cfd/settings.hpp"

#include <array>
#include <vector>

namespace sortsim::cfd {

class Grid {
 public:
  Grid() = default;
  // Nodes of every axis from the domain box and the axis specs; throws std::invalid_argument for a
  // spec that cannot make a grid (read_settings has checked scenario input before).
  Grid(const Vec3& lo, const Vec3& hi, const std::array<AxisSpec, 3>& axes);

  int cells(int axis) const { return n_[axis]; }
  int cell_count() const { return n_[0] * n_[1] * n_[2]; }
  // n + 1 node coordinates along `axis`, increasing.
  const std::vector<double>& nodes(int axis) const { return nodes_[axis]; }
  double node(int axis, int i) const { return nodes_[axis][i]; }
  double centre(int axis, int i) const { return 0.5 * (nodes_[axis][i] + nodes_[axis][i + 1]); }
  double width(int axis, int i) const { return nodes_[axis][i + 1] - nodes_[axis][i]; }
  double min_width(int axis) const { return min_width_[axis]; }
  bool uniform(int axis) const { return uniform_[axis]; }
  Vec3 lo() const { return {nodes_[0].front(), nodes_[1].front(), nodes_[2].front()}; }
  Vec3 hi() const { return {nodes_[0].back(), nodes_[1].back(), nodes_[2].back()}; }

  // Cells are numbered i + nx (j + ny k).
  int cell_index(int i, int j, int k) const { return i + n_[0] * (j + n_[1] * k); }
  std::array<int, 3> cell_ijk(int c) const {
    return {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
  }
  // The cell containing p, or -1 outside the box (points on the upper faces belong to the last cell).
  int cell_of(const Vec3& p) const;
  // Index i of the cell along `axis` with node(i) <= x < node(i + 1), clamped to [0, n - 1].
  int locate(int axis, double x) const;
  double cell_volume(int c) const {
    const auto ijk = cell_ijk(c);
    return width(0, ijk[0]) * width(1, ijk[1]) * width(2, ijk[2]);
  }
  Vec3 cell_centre(int c) const;
  Vec3 cell_size(int c) const;

 private:
  std::array<int, 3> n_{};
  std::array<std::vector<double>, 3> nodes_;
  std::array<double, 3> min_width_{};
  std::array<double, 3> inv_h_{};  // 1 / width on uniform axes
  std::array<bool, 3> uniform_{};
};

// Node coordinates of one axis from lo to hi (n + 1 values).
std::vector<double> axis_nodes(double lo, double hi, const AxisSpec& spec);

}  // namespace sortsim::cfd
