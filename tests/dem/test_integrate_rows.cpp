// The first half-step's block kernel (dem/src/integrate_rows.hpp) against the scalar path
// (kick_drift_rotate, world_impl.hpp) that integrate.cpp takes for the other particles: the same
// bits, lane by lane, and the refusal where a sub-rotation's half-angle leaves the small-angle
// series.
#include "world_impl.hpp"

#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace sortsim::dem {
namespace {

using Eigen::Quaterniond;

using Particles = ParticleArrays;

// Clusters of 4-8 mm at S2's spins (up to a few hundred rad/s), some at rest and with zero torque,
// as the belt carries them.
Particles random_particles(int n, std::uint64_t seed, double spin) {
  Rng rng(seed);
  Particles p;
  for (int i = 0; i < n; ++i) {
    auto vec = [&](double s) { return Vec3(s * rng.normal(), s * rng.normal(), s * rng.normal()); };
    p.x.push_back(vec(0.05));
    p.v.push_back(vec(1.0));
    const double m = 1e-4 * (0.2 + rng.uniform());
    p.mass.push_back(m);
    const Vec3 I = Vec3(1.0 + rng.uniform(), 1.2 + rng.uniform(), 1.5 + rng.uniform()) * 4e-10;
    p.inertia.push_back(I);
    p.L.push_back(i % 5 == 0 ? Vec3::Zero() : Vec3(vec(spin).cwiseProduct(I)));
    p.f.push_back(vec(1e-3));
    p.t.push_back(i % 7 == 0 ? Vec3::Zero() : vec(1e-7));
    p.w.push_back(Vec3::Zero());
    p.q.push_back(Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized());
    p.isotropic.push_back(0);
  }
  return p;
}

TEST(DemIntegrateRows, BlockKernelGivesTheScalarPathsBits) {
  const double dt = 1.25e-5;
  const int n = detail::kRotationBlock;
  for (std::uint64_t seed : {17, 18, 19}) {
    Particles ref = random_particles(n, seed, 300.0);
    Particles blk = ref;
    std::vector<Eigen::Matrix3d> R_ref(n);
    for (int i = 0; i < n; ++i) {
      kick_drift_rotate(ref, i, dt);
      R_ref[i] = ref.q[i].toRotationMatrix();
    }
    double R[9 * detail::kRotationBlock];
    ASSERT_TRUE(detail::kick_drift_rotate_block(rotation_block_args(blk, dt), 0, R));
    auto same = [](const double* a, const double* b, int k) { return std::memcmp(a, b, k * sizeof(double)) == 0; };
    for (int i = 0; i < n; ++i) {
      SCOPED_TRACE(i);
      EXPECT_TRUE(same(ref.x[i].data(), blk.x[i].data(), 3));
      EXPECT_TRUE(same(ref.v[i].data(), blk.v[i].data(), 3));
      EXPECT_TRUE(same(ref.L[i].data(), blk.L[i].data(), 3));
      EXPECT_TRUE(same(ref.w[i].data(), blk.w[i].data(), 3));
      EXPECT_TRUE(same(ref.q[i].coeffs().data(), blk.q[i].coeffs().data(), 4));
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(R[9 * i + 3 * r + c], R_ref[i](r, c)) << r << c;
    }
  }
}

TEST(DemIntegrateRows, BlockKernelRefusesLargeAnglesAndWritesNothing) {
  // 40,000 rad/s for dt = 1e-5 s: half-angles of several 1e-2 rad about the axis nearest the spin.
  const double dt = 1e-5;
  Particles p = random_particles(8, 5, 4000.0);
  for (auto& L : p.L) L = Vec3(4e4 * 4e-10 * 3.0, 0.0, 0.0);
  const Particles before = p;
  double R[9 * detail::kRotationBlock];
  EXPECT_FALSE(detail::kick_drift_rotate_block(rotation_block_args(p, dt), 0, R));
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(p.x[i], before.x[i]);
    EXPECT_EQ(p.L[i], before.L[i]);
    EXPECT_EQ(p.q[i].coeffs(), before.q[i].coeffs());
  }
}

}  // namespace
}  // namespace sortsim::dem
