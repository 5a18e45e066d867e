// The multigrid's row kernels (the clone this host picks: baseline, AVX2 or AVX-512) against the
// plain loops they replace, bit for bit: rows of every length around the 64-cell block, both
// colours, random coefficients. The file is compiled with -ffp-contract=off like the kernels.
#include "poisson_rows.hpp"

#include "sortsim/core/rng.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using namespace sortsim::cfd::detail;

namespace {
struct Rows {
  int nx;
  long s1, s2, size;
  std::vector<double> b, tx, ty, tz, diag, inv, x;
  explicit Rows(int n, std::uint64_t seed) : nx(n) {
    s1 = nx + 2;
    s2 = s1 * 5;
    size = s2 * 5;
    sortsim::Rng rng(seed);
    auto fill = [&](std::vector<double>& v, double lo, double hi) {
      v.resize(size);
      for (auto& e : v) e = rng.uniform(lo, hi);
    };
    fill(b, -1, 1);
    fill(tx, 0, 2);
    fill(ty, 0, 2);
    fill(tz, 0, 2);
    fill(x, -3, 3);
    diag.resize(size);
    inv.resize(size);
    for (long c = 0; c < size; ++c) {
      // Some cells outside the problem (diag 0), as walls and solids give.
      diag[c] = rng.uniform(0, 1) < 0.1 ? 0.0 : rng.uniform(1, 10);
      inv[c] = diag[c] > 0 ? 1.0 / diag[c] : 0.0;
    }
  }
  long row(int j, int k) const { return 1 + s1 * j + s2 * k; }  // first cell of an interior row
};

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

TEST(CfdPoissonRows, GaussSeidelRowIsTheStridedLoopBitForBit) {
  for (int nx = 1; nx <= 150; ++nx)
    for (int first = 0; first < 2; ++first) {
      Rows r(nx, 1000 + nx);
      std::vector<double> ref = r.x, got = r.x;
      const long c0 = r.row(2, 2);
      for (int i = first; i < nx; i += 2) {
        const long c = c0 + i;
        const double s = r.b[c] + r.tx[c] * ref[c - 1] + r.tx[c + 1] * ref[c + 1] + r.ty[c] * ref[c - r.s1] +
                         r.ty[c + r.s1] * ref[c + r.s1] + r.tz[c] * ref[c - r.s2] + r.tz[c + r.s2] * ref[c + r.s2];
        ref[c] = s * r.inv[c];
      }
      gauss_seidel_row(r.b.data(), r.tx.data(), r.ty.data(), r.tz.data(), r.inv.data(), got.data(), c0, nx,
                       r.s1, r.s2, first);
      ASSERT_TRUE(same_bits(ref, got)) << "nx " << nx << " first " << first;
    }
}

TEST(CfdPoissonRows, OperatorAndResidualRowsAreThePlainLoopsBitForBit) {
  for (int nx = 1; nx <= 150; ++nx) {
    Rows r(nx, 5000 + nx);
    const long c0 = r.row(1, 3);
    std::vector<double> ref_out(r.size, 7.0), out(r.size, 7.0), ref_res(r.size, 7.0), res(r.size, 7.0);
    for (int i = 0; i < nx; ++i) {
      const long c = c0 + i;
      const double nb = r.tx[c] * r.x[c - 1] + r.tx[c + 1] * r.x[c + 1] + r.ty[c] * r.x[c - r.s1] +
                        r.ty[c + r.s1] * r.x[c + r.s1] + r.tz[c] * r.x[c - r.s2] + r.tz[c + r.s2] * r.x[c + r.s2];
      ref_out[c] = r.diag[c] * r.x[c] - nb;
      ref_res[c] = r.diag[c] == 0.0 ? 0.0 : r.b[c] - (r.diag[c] * r.x[c] - nb);
    }
    operator_row(r.diag.data(), r.tx.data(), r.ty.data(), r.tz.data(), r.x.data(), out.data(), c0, nx, r.s1, r.s2);
    residual_row(r.diag.data(), r.tx.data(), r.ty.data(), r.tz.data(), r.x.data(), r.b.data(), res.data(), c0, nx,
                 r.s1, r.s2);
    ASSERT_TRUE(same_bits(ref_out, out)) << "operator, nx " << nx;
    ASSERT_TRUE(same_bits(ref_res, res)) << "residual, nx " << nx;
  }
}
