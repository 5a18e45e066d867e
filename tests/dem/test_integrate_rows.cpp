// The first half-step's block kernel (dem/src/integrate_rows.hpp) against the scalar path it
// replaces, written here with Eigen as integrate.cpp had it: the same bits, lane by lane, and the
// refusal where a sub-rotation's half-angle leaves the small-angle series.
#include "integrate_rows.hpp"
#include "world_impl.hpp"

#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace sortsim::dem {
namespace {

using Eigen::Quaterniond;

void rotate_about(int k, double h, Quaterniond& q, Vec3& Lb, const Vec3& I) {
  const double phi = h * Lb[k] / I[k];
  if (phi == 0.0) return;
  double sh, ch;
  sincos_small(0.5 * phi, sh, ch);
  const double s = 2.0 * sh * ch, c = (ch - sh) * (ch + sh);
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double la = Lb[a], lb = Lb[b];
  Lb[a] = c * la + s * lb;
  Lb[b] = -s * la + c * lb;
  const double w0 = q.w();
  const Vec3 v0 = q.vec();
  q.w() = ch * w0 - sh * v0[k];
  q.vec()[k] = ch * v0[k] + sh * w0;
  q.vec()[a] = ch * v0[a] + sh * v0[b];
  q.vec()[b] = ch * v0[b] - sh * v0[a];
}

struct Particles {
  std::vector<Vec3> x, v, L, w, f, t, inertia;
  std::vector<Quaterniond> q;
  std::vector<double> mass;
  detail::RotationBlockArgs args(double dt) {
    detail::RotationBlockArgs a;
    a.x = x.data()->data();
    a.v = v.data()->data();
    a.L = L.data()->data();
    a.w = w.data()->data();
    a.q = q.data()->coeffs().data();
    a.f = f.data()->data();
    a.t = t.data()->data();
    a.mass = mass.data();
    a.inertia = inertia.data()->data();
    a.dt = dt;
    return a;
  }
};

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
  }
  return p;
}

TEST(DemIntegrateRows, BlockKernelGivesTheScalarPathsBits) {
  const double dt = 1.25e-5, h = 0.5 * dt;
  const int n = detail::kRotationBlock;
  for (std::uint64_t seed : {17, 18, 19}) {
    Particles ref = random_particles(n, seed, 300.0);
    Particles blk = ref;
    std::vector<Eigen::Matrix3d> R_ref(n);
    for (int i = 0; i < n; ++i) {
      ref.v[i] += (h / ref.mass[i]) * ref.f[i];
      ref.L[i] += h * ref.t[i];
      ref.x[i] += dt * ref.v[i];
      Quaterniond& q = ref.q[i];
      const Vec3& I = ref.inertia[i];
      Vec3 Lb = q.conjugate() * ref.L[i];
      rotate_about(2, h, q, Lb, I);
      rotate_about(1, h, q, Lb, I);
      rotate_about(0, dt, q, Lb, I);
      rotate_about(1, h, q, Lb, I);
      rotate_about(2, h, q, Lb, I);
      q.normalize();
      ref.w[i] = q * Lb.cwiseQuotient(I);
      R_ref[i] = q.toRotationMatrix();
    }
    double R[9 * detail::kRotationBlock];
    ASSERT_TRUE(detail::kick_drift_rotate_block(blk.args(dt), 0, R));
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
  EXPECT_FALSE(detail::kick_drift_rotate_block(p.args(dt), 0, R));
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(p.x[i], before.x[i]);
    EXPECT_EQ(p.L[i], before.L[i]);
    EXPECT_EQ(p.q[i].coeffs(), before.q[i].coeffs());
  }
}

}  // namespace
}  // namespace sortsim::dem
