// The semi-Lagrangian scheme's fast path for uniform boxes (detail::UniformBox) against the general
// trilinear interpolation: the same value and corner range, bit for bit, at points inside, on and
// outside the box, for each staggered component.
#include "interp.hpp"

#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using namespace sortsim::cfd::detail;

namespace {
std::vector<double> uniform_nodes(double lo, double hi, int n) {
  std::vector<double> x(n + 1);
  for (int i = 0; i <= n; ++i) x[i] = lo + (hi - lo) * i / n;
  return x;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST(CfdInterpolation, UniformBoxGivesTheGeneralTrilinearBitForBit) {
  // The sorter's air box: 33 x 48 x 26 cells of 4 mm, origin off zero.
  const std::array<AxisGeom, 3> ax = {make_axis(uniform_nodes(0.0, 0.132, 33), false),
                                      make_axis(uniform_nodes(-0.096, 0.096, 48), false),
                                      make_axis(uniform_nodes(-0.068, 0.036, 26), false)};
  ASSERT_TRUE(UniformBox::applies(ax.data()));
  const Layout lay({33, 48, 26});
  sortsim::Rng rng(7);
  std::vector<double> f(lay.size);
  for (auto& v : f) v = rng.uniform(-50.0, 50.0);
  for (int a = 0; a < 3; ++a) {
    const UniformBox box(ax.data(), lay, a);
    for (int q = 0; q < 20000; ++q) {
      // A tenth of the points beyond the box (clamped), some exactly on nodes and centres.
      double x[3];
      for (int d = 0; d < 3; ++d) {
        const double lo = ax[d].node(0), hi = ax[d].node(ax[d].n), pad = 0.1 * (hi - lo);
        x[d] = rng.uniform(lo - pad, hi + pad);
        if (q % 7 == 0) x[d] = ax[d].node(static_cast<int>(rng.uniform(0.0, ax[d].n + 0.999)));
        if (q % 11 == 0) x[d] = ax[d].centre(static_cast<int>(rng.uniform(0.0, ax[d].n - 0.001)));
      }
      double lo1, hi1, lo2, hi2;
      const double general = trilinear(f.data(), lay, ax.data(), a, x, &lo1, &hi1);
      const double fast = box.trilinear(f.data(), x, &lo2, &hi2);
      ASSERT_TRUE(same_bits(general, fast)) << "component " << a << " point " << x[0] << " " << x[1] << " " << x[2];
      ASSERT_TRUE(same_bits(lo1, lo2) && same_bits(hi1, hi2));
      ASSERT_TRUE(same_bits(trilinear(f.data(), lay, ax.data(), a, x), box.trilinear(f.data(), x)));
    }
  }
}

TEST(CfdInterpolation, UniformBoxIsOnlyForUniformNonPeriodicAxes) {
  std::array<AxisGeom, 3> ax = {make_axis(uniform_nodes(0.0, 1.0, 8), false),
                                make_axis(uniform_nodes(0.0, 1.0, 8), true),
                                make_axis(uniform_nodes(0.0, 1.0, 8), false)};
  EXPECT_FALSE(UniformBox::applies(ax.data()));
  ax[1] = make_axis({0.0, 0.1, 0.3, 0.6, 1.0}, false);
  EXPECT_FALSE(UniformBox::applies(ax.data()));
  ax[1] = make_axis(uniform_nodes(0.0, 1.0, 8), false);
  EXPECT_TRUE(UniformBox::applies(ax.data()));
}
