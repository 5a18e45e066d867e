#include "poisson_rows.hpp"

#include <algorithm>

namespace sortsim::cfd::detail {

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define SORTSIM_ROW_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SORTSIM_ROW_CLONES
#endif

namespace {
// The whole-row values go through a block on the stack: rows of any length, no allocation.
constexpr int kBlock = 64;
}  // namespace

SORTSIM_ROW_CLONES
void gauss_seidel_row(const double* __restrict b, const double* __restrict tx, const double* __restrict ty,
                      const double* __restrict tz, const double* __restrict inv, double* __restrict x,
                      long c0, int nx, long s1, long s2, int first) {
  double value[kBlock];
  for (int i0 = 0; i0 < nx; i0 += kBlock) {
    const int m = std::min(kBlock, nx - i0);
    const long c = c0 + i0;
    for (int i = 0; i < m; ++i) {
      const long q = c + i;
      const double s = b[q] + tx[q] * x[q - 1] + tx[q + 1] * x[q + 1] + ty[q] * x[q - s1] +
                       ty[q + s1] * x[q + s1] + tz[q] * x[q - s2] + tz[q + s2] * x[q + s2];
      value[i] = s * inv[q];
    }
    for (int i = first; i < m; i += 2) x[c + i] = value[i];  // kBlock is even: the parity holds
  }
}

SORTSIM_ROW_CLONES
void operator_row(const double* __restrict diag, const double* __restrict tx, const double* __restrict ty,
                  const double* __restrict tz, const double* __restrict x, double* __restrict out, long c0,
                  int nx, long s1, long s2) {
  for (int i = 0; i < nx; ++i) {
    const long c = c0 + i;
    out[c] = diag[c] * x[c] - (tx[c] * x[c - 1] + tx[c + 1] * x[c + 1] + ty[c] * x[c - s1] +
                               ty[c + s1] * x[c + s1] + tz[c] * x[c - s2] + tz[c + s2] * x[c + s2]);
  }
}

SORTSIM_ROW_CLONES
void residual_row(const double* __restrict diag, const double* __restrict tx, const double* __restrict ty,
                  const double* __restrict tz, const double* __restrict x, const double* __restrict b,
                  double* __restrict r, long c0, int nx, long s1, long s2) {
  for (int i = 0; i < nx; ++i) {
    const long q = c0 + i;
    const double res = b[q] - (diag[q] * x[q] - (tx[q] * x[q - 1] + tx[q + 1] * x[q + 1] + ty[q] * x[q - s1] +
                                                 ty[q + s1] * x[q + s1] + tz[q] * x[q - s2] + tz[q + s2] * x[q + s2]));
    r[q] = diag[q] == 0.0 ? 0.0 : res;  // cells outside the problem add nothing
  }
}

}  // namespace sortsim::cfd::detail
