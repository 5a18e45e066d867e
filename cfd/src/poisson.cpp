#include "poisson.hpp"
#include "poisson_rows.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sortsim::cfd::detail {

namespace {
// Below this many cells a level runs serially: a parallel region costs more than it saves.
constexpr long kParallelCells = 4096;
// Coarsen until the coarsest level has at most this many cells, then factor it densely.
constexpr long kCoarsestCells = 96;

bool can_coarsen(int n, bool periodic) { return periodic ? (n % 2 == 0 && n >= 4) : n >= 2; }

// Distance between the pressure nodes on either side of face f (0..n) of an axis with widths w.
double face_distance(const std::vector<double>& w, int f, bool periodic) {
  const int n = static_cast<int>(w.size());
  if (periodic) return 0.5 * (w[(f - 1 + n) % n] + w[f % n]);
  if (f == 0) return 0.5 * w[0];
  if (f == n) return 0.5 * w[n - 1];
  return 0.5 * (w[f - 1] + w[f]);
}

// Runs row_fn(j, k) for every row of a level, split statically over threads; returns the partial
// results combined in thread order by `combine`, so the result never depends on timing.
template <class RowFn, class Combine>
double reduce_rows(int ny, int nz, bool parallel, std::vector<double>& partial, double init,
                   RowFn row_fn, Combine combine) {
  const long rows = static_cast<long>(ny) * nz;
  const int max_threads = parallel ? omp_get_max_threads() : 1;
  if (static_cast<int>(partial.size()) < max_threads) partial.resize(max_threads);
  int used = 1;
#pragma omp parallel num_threads(max_threads) if (parallel)
  {
    const int t = omp_get_thread_num(), T = omp_get_num_threads();
#pragma omp single
    used = T;
    const long r0 = rows * t / T, r1 = rows * (t + 1) / T;
    double acc = init;
    for (long r = r0; r < r1; ++r) acc = combine(acc, row_fn(static_cast<int>(r % ny), static_cast<int>(r / ny)));
    partial[t] = acc;
  }
  double total = init;
  for (int t = 0; t < used; ++t) total = combine(total, partial[t]);
  return total;
}

// Runs row(base, j, k) for every row (j, k) of a level's cells, base = the padded index of the
// row's first cell; the rows split statically over the threads when the level is large enough.
template <class Lvl, class Row>
void for_each_row(const Lvl& L, Row row) {
  const int ny = L.n[1], nz = L.n[2];
#pragma omp parallel for collapse(2) schedule(static) if (L.parallel)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) row(L.idx(0, j, k), j, k);
}
}  // namespace

void Multigrid::build_level_storage(Level& L) {
  L.s1 = L.n[0] + 2;
  L.s2 = L.s1 * (L.n[1] + 2);
  L.size = L.s2 * (L.n[2] + 2);
  L.parallel = static_cast<long>(L.n[0]) * L.n[1] * L.n[2] >= kParallelCells;
  for (auto& t : L.t) t.assign(L.size, 0.0);
  L.shift.assign(L.size, 0.0);
  L.diag.assign(L.size, 0.0);
  L.inv_diag.assign(L.size, 0.0);
  L.x.assign(L.size, 0.0);
  L.b.assign(L.size, 0.0);
  L.residual.assign(L.size, 0.0);
  L.xv = L.x.data();
  L.bv = L.b.data();
}

void Multigrid::setup(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                      const std::array<std::vector<double>, 3>& widths, int sweeps) {
  sweeps_ = std::max(1, sweeps);
  levels_.clear();
  Level L0;
  L0.n = n;
  L0.w = widths;
  for (int d = 0; d < 3; ++d) L0.periodic[d] = periodic[d] && n[d] > 1;
  build_level_storage(L0);
  levels_.push_back(std::move(L0));
  for (;;) {
    const Level& f = levels_.back();
    const long cells = static_cast<long>(f.n[0]) * f.n[1] * f.n[2];
    if (cells <= kCoarsestCells) break;
    Level c;
    bool any = false;
    for (int d = 0; d < 3; ++d) {
      c.periodic[d] = f.periodic[d];
      c.coarsened[d] = can_coarsen(f.n[d], f.periodic[d]);
      any = any || c.coarsened[d];
      c.n[d] = c.coarsened[d] ? (f.n[d] + 1) / 2 : f.n[d];
      c.w[d].assign(c.n[d], 0.0);
      for (int i = 0; i < f.n[d]; ++i) c.w[d][c.coarsened[d] ? i / 2 : i] += f.w[d][i];
    }
    if (!any) break;
    build_level_storage(c);
    levels_.push_back(std::move(c));
  }
  const long n0 = size();
  r_.assign(n0, 0.0);
  z_.assign(n0, 0.0);
  p_.assign(n0, 0.0);
  q_.assign(n0, 0.0);
  partial_.assign(std::max(1, omp_get_max_threads()), 0.0);
}

int Multigrid::coarsest_cells() const {
  const auto& c = levels_.back();
  return c.n[0] * c.n[1] * c.n[2];
}

void Multigrid::coarsen_coefficients(const Level& f, Level& c) {
  for (int d = 0; d < 3; ++d) {
    auto& tc = c.t[d];
    std::fill(tc.begin(), tc.end(), 0.0);
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    const int faces = c.n[d] + 1, rows = c.n[e2];
    // Each coarse face sums its own fine faces: parallel over them, the same bits.
#pragma omp parallel for collapse(2) schedule(static) if (f.parallel)
    for (int I = 0; I < faces; ++I)
      for (int B = 0; B < rows; ++B) {
        const int fi = I == c.n[d] ? f.n[d] : (c.coarsened[d] ? 2 * I : I);
        const double ratio = face_distance(f.w[d], fi, f.periodic[d]) /
                             face_distance(c.w[d], I, c.periodic[d]);
        for (int A = 0; A < c.n[e1]; ++A) {
          double sum = 0.0;
          const int a0 = c.coarsened[e1] ? 2 * A : A, b0 = c.coarsened[e2] ? 2 * B : B;
          const int a1 = c.coarsened[e1] ? std::min(2 * A + 1, f.n[e1] - 1) : A;
          const int b1 = c.coarsened[e2] ? std::min(2 * B + 1, f.n[e2] - 1) : B;
          for (int bb = b0; bb <= b1; ++bb)
            for (int aa = a0; aa <= a1; ++aa) {
              std::array<int, 3> ijk;
              ijk[d] = fi;
              ijk[e1] = aa;
              ijk[e2] = bb;
              sum += f.t[d][f.idx(ijk[0], ijk[1], ijk[2])];
            }
          std::array<int, 3> IJK;
          IJK[d] = I;
          IJK[e1] = A;
          IJK[e2] = B;
          tc[c.idx(IJK[0], IJK[1], IJK[2])] = sum * ratio;
        }
    }
  }
}

void Multigrid::coarsen_shift(const Level& f, Level& c) {
  std::fill(c.shift.begin(), c.shift.end(), 0.0);
  // The pressure operator has no shift: a sum of zeros is zero (and +0.0, as the fill).
  if (std::all_of(f.shift.begin(), f.shift.end(), [](double v) { return v == 0.0; })) return;
  for (int k = 0; k < f.n[2]; ++k)
    for (int j = 0; j < f.n[1]; ++j)
      for (int i = 0; i < f.n[0]; ++i) {
        const int I = c.coarsened[0] ? i / 2 : i, J = c.coarsened[1] ? j / 2 : j, K = c.coarsened[2] ? k / 2 : k;
        c.shift[c.idx(I, J, K)] += f.shift[f.idx(i, j, k)];
      }
}

void Multigrid::compute_diagonals() {
  bool any_shift = false;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    Level& L = levels_[l];
    long active = 0;
    const int nz = L.n[2], ny = L.n[1];
    // Integer and boolean reductions: exact in any order.
#pragma omp parallel for collapse(2) schedule(static) reduction(+ : active) reduction(|| : any_shift) if (L.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < L.n[0]; ++i) {
          const long c = L.idx(i, j, k);
          const double dg = L.t[0][c] + L.t[0][c + 1] + L.t[1][c] + L.t[1][c + L.s1] + L.t[2][c] +
                            L.t[2][c + L.s2] + L.shift[c];
          L.diag[c] = dg;
          L.inv_diag[c] = dg > 0.0 ? 1.0 / dg : 0.0;
          if (dg > 0.0) ++active;
          if (l == 0 && L.shift[c] > 0.0) any_shift = true;
        }
    if (l == 0) active_cells_ = active;
  }
  singular_ = !has_dirichlet_ && !any_shift;
  factor_coarsest();
}

void Multigrid::update_shift() {
  for (std::size_t l = 1; l < levels_.size(); ++l) coarsen_shift(levels_[l - 1], levels_[l]);
  compute_diagonals();
}

void Multigrid::update_coefficients(bool has_dirichlet) {
  has_dirichlet_ = has_dirichlet;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    Level& L = levels_[l];
    if (l > 0) {
      coarsen_coefficients(levels_[l - 1], L);
      coarsen_shift(levels_[l - 1], L);
    }
    // Periodic axes: the high face n is the same face as 0.
    for (int d = 0; d < 3; ++d) {
      if (!L.periodic[d]) continue;
      const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
      for (int b = 0; b < L.n[e2]; ++b)
        for (int a = 0; a < L.n[e1]; ++a) {
          std::array<int, 3> lo, hi;
          lo[d] = 0;
          hi[d] = L.n[d];
          lo[e1] = hi[e1] = a;
          lo[e2] = hi[e2] = b;
          L.t[d][L.idx(hi[0], hi[1], hi[2])] = L.t[d][L.idx(lo[0], lo[1], lo[2])];
        }
    }
  }
  compute_diagonals();
}

void Multigrid::factor_coarsest() {
  const Level& L = levels_.back();
  coarse_cells_.clear();
  for (int k = 0; k < L.n[2]; ++k)
    for (int j = 0; j < L.n[1]; ++j)
      for (int i = 0; i < L.n[0]; ++i)
        if (L.diag[L.idx(i, j, k)] > 0.0) coarse_cells_.push_back(L.idx(i, j, k));
  const int m = static_cast<int>(coarse_cells_.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
  double dmax = 0.0;
  for (int r = 0; r < m; ++r) {
    const long c = coarse_cells_[r];
    A(r, r) = L.diag[c];
    dmax = std::max(dmax, L.diag[c]);
    const long nb[6] = {c - 1, c + 1, c - L.s1, c + L.s1, c - L.s2, c + L.s2};
    const double tt[6] = {L.t[0][c], L.t[0][c + 1], L.t[1][c], L.t[1][c + L.s1], L.t[2][c], L.t[2][c + L.s2]};
    for (int q = 0; q < 6; ++q) {
      if (tt[q] == 0.0) continue;
      // Map ghost neighbours back through periodic wrap.
      long target = nb[q];
      const int i = static_cast<int>(target % L.s1) - 1;
      const int j = static_cast<int>((target / L.s1) % (L.n[1] + 2)) - 1;
      const int k = static_cast<int>(target / L.s2) - 1;
      int ii = i, jj = j, kk = k;
      if (L.periodic[0]) ii = (i + L.n[0]) % L.n[0];
      if (L.periodic[1]) jj = (j + L.n[1]) % L.n[1];
      if (L.periodic[2]) kk = (k + L.n[2]) % L.n[2];
      if (ii < 0 || ii >= L.n[0] || jj < 0 || jj >= L.n[1] || kk < 0 || kk >= L.n[2]) continue;  // Dirichlet ghost
      target = L.idx(ii, jj, kk);
      const auto it = std::lower_bound(coarse_cells_.begin(), coarse_cells_.end(), target);
      if (it != coarse_cells_.end() && *it == target) A(r, it - coarse_cells_.begin()) -= tt[q];
    }
  }
  // Pure Neumann: add (dmax / m) 1 1^T, which makes the matrix definite without changing the solution
  // of a compatible system (the result then has zero mean). A tiny shift guards sealed-off pockets.
  if (singular_ && m > 0) A.array() += dmax / m;
  A.diagonal().array() += 1e-12 * std::max(dmax, 1e-300);
  coarse_llt_.compute(A);
  coarse_rhs_.resize(m);
  coarse_sol_.resize(m);
}

void Multigrid::exchange(const Level& L, double* v) const {
  for (int d = 0; d < 3; ++d) {
    if (!L.periodic[d]) continue;
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    for (int b = 0; b < L.n[e2]; ++b)
      for (int a = 0; a < L.n[e1]; ++a) {
        std::array<int, 3> g0, i0, g1, i1;
        g0[d] = -1;
        i0[d] = L.n[d] - 1;
        g1[d] = L.n[d];
        i1[d] = 0;
        g0[e1] = i0[e1] = g1[e1] = i1[e1] = a;
        g0[e2] = i0[e2] = g1[e2] = i1[e2] = b;
        v[L.idx(g0[0], g0[1], g0[2])] = v[L.idx(i0[0], i0[1], i0[2])];
        v[L.idx(g1[0], g1[1], g1[2])] = v[L.idx(i1[0], i1[1], i1[2])];
      }
  }
}

void Multigrid::smooth(Level& L, int colour) {
  exchange(L, L.xv);
  const int nx = L.n[0];
  const long s1 = L.s1, s2 = L.s2;
  const double* tx = L.t[0].data();
  const double* ty = L.t[1].data();
  const double* tz = L.t[2].data();
  const double* b = L.bv;
  const double* inv = L.inv_diag.data();
  double* x = L.xv;
  for_each_row(L, [&](long base, int j, int k) {
    gauss_seidel_row(b, tx, ty, tz, inv, x, base, nx, s1, s2, (colour + j + k) & 1);
  });
}

void Multigrid::apply_operator(const Level& L, std::vector<double>& v, std::vector<double>& out) {
  exchange(L, v);
  const int nx = L.n[0];
  const long s1 = L.s1, s2 = L.s2;
  const double* tx = L.t[0].data();
  const double* ty = L.t[1].data();
  const double* tz = L.t[2].data();
  const double* dg = L.diag.data();
  const double* x = v.data();
  double* o = out.data();
  for_each_row(L, [&](long base, int, int) { operator_row(dg, tx, ty, tz, x, o, base, nx, s1, s2); });
}

void Multigrid::restrict_residual(Level& f, Level& c) {
  exchange(f, f.xv);
  const long s1 = f.s1, s2 = f.s2;
  const double* tx = f.t[0].data();
  const double* ty = f.t[1].data();
  const double* tz = f.t[2].data();
  const double* dg = f.diag.data();
  const double* x = f.xv;
  const double* b = f.bv;
  double* r = f.residual.data();
  const int nx = f.n[0];
  for_each_row(f, [&](long base, int, int) { residual_row(dg, tx, ty, tz, x, b, r, base, nx, s1, s2); });
  const int cnx = c.n[0], cny = c.n[1], cnz = c.n[2];
#pragma omp parallel for collapse(2) schedule(static) if (f.parallel)
  for (int K = 0; K < cnz; ++K)
    for (int J = 0; J < cny; ++J) {
      const int k0 = c.coarsened[2] ? 2 * K : K, k1 = c.coarsened[2] ? std::min(2 * K + 1, f.n[2] - 1) : K;
      const int j0 = c.coarsened[1] ? 2 * J : J, j1 = c.coarsened[1] ? std::min(2 * J + 1, f.n[1] - 1) : J;
      for (int I = 0; I < cnx; ++I) {
        const int i0 = c.coarsened[0] ? 2 * I : I, i1 = c.coarsened[0] ? std::min(2 * I + 1, f.n[0] - 1) : I;
        double sum = 0.0;
        for (int k = k0; k <= k1; ++k)
          for (int j = j0; j <= j1; ++j) {
            const long row = f.idx(0, j, k);
            for (int i = i0; i <= i1; ++i) sum += r[row + i];
          }
        const long C = c.idx(I, J, K);
        c.b[C] = sum;
        c.x[C] = 0.0;
      }
    }
}

void Multigrid::prolong_add(const Level& c, Level& f) {
  const int nx = f.n[0];
  for_each_row(f, [&](long base, int j, int k) {
    const long cbase = c.idx(0, c.coarsened[1] ? j / 2 : j, c.coarsened[2] ? k / 2 : k);
    if (c.coarsened[0]) {
      for (int i = 0; i < nx; ++i)
        if (f.inv_diag[base + i] != 0.0) f.xv[base + i] += c.x[cbase + i / 2];
    } else {
      for (int i = 0; i < nx; ++i)
        if (f.inv_diag[base + i] != 0.0) f.xv[base + i] += c.x[cbase + i];
    }
  });
}

void Multigrid::vcycle(int l) {
  Level& L = levels_[l];
  if (l + 1 == static_cast<int>(levels_.size())) {
    const int m = static_cast<int>(coarse_cells_.size());
    double mean_b = 0.0;
    for (int r = 0; r < m; ++r) mean_b += L.bv[coarse_cells_[r]];
    mean_b = singular_ && m > 0 ? mean_b / m : 0.0;
    for (int r = 0; r < m; ++r) coarse_rhs_[r] = L.bv[coarse_cells_[r]] - mean_b;
    coarse_sol_ = coarse_llt_.solve(coarse_rhs_);
    std::fill(L.xv, L.xv + L.size, 0.0);
    for (int r = 0; r < m; ++r) L.xv[coarse_cells_[r]] = coarse_sol_[r];
    return;
  }
  for (int s = 0; s < sweeps_; ++s) {
    smooth(L, 0);
    smooth(L, 1);
  }
  restrict_residual(L, levels_[l + 1]);
  vcycle(l + 1);
  prolong_add(levels_[l + 1], L);
  for (int s = 0; s < sweeps_; ++s) {
    smooth(L, 1);
    smooth(L, 0);
  }
}

void Multigrid::apply_preconditioner(const std::vector<double>& r, std::vector<double>& z) {
  Level& L = levels_[0];
  std::fill(z.begin(), z.end(), 0.0);
  L.bv = r.data();
  L.xv = z.data();
  vcycle(0);
  L.bv = L.b.data();
  L.xv = L.x.data();
}

double Multigrid::dot(const Level& L, const std::vector<double>& a, const std::vector<double>& b) const {
  auto row = [&](int j, int k) {
    const long base = L.idx(0, j, k);
    double s = 0.0;
    for (int i = 0; i < L.n[0]; ++i) s += a[base + i] * b[base + i];
    return s;
  };
  return reduce_rows(L.n[1], L.n[2], L.parallel, partial_, 0.0, row,
                     [](double x, double y) { return x + y; });
}

double Multigrid::mean(const Level& L, const std::vector<double>& v) const {
  auto row = [&](int j, int k) {
    const long base = L.idx(0, j, k);
    double s = 0.0;
    for (int i = 0; i < L.n[0]; ++i)
      if (L.inv_diag[base + i] != 0.0) s += v[base + i];
    return s;
  };
  const double total = reduce_rows(L.n[1], L.n[2], L.parallel, partial_,
                                   0.0, row, [](double x, double y) { return x + y; });
  return active_cells_ > 0 ? total / active_cells_ : 0.0;
}

void Multigrid::remove_mean(const Level& L, std::vector<double>& v) const {
  const double m = mean(L, v);
  const int nx = L.n[0];
  for_each_row(L, [&, m](long base, int, int) {
    for (int i = 0; i < nx; ++i)
      if (L.inv_diag[base + i] != 0.0) v[base + i] -= m;
  });
}

PoissonStats Multigrid::solve(std::vector<double>& b, std::vector<double>& x,
                              const std::vector<double>& weight, double tol, int max_iterations,
                              bool pcg) {
  Level& L = levels_[0];
  PoissonStats st;
  if (singular_) remove_mean(L, b);
  auto weighted_max = [&](const std::vector<double>& r) {
    auto row = [&](int j, int k) {
      const long base = L.idx(0, j, k);
      double m = 0.0;
      for (int i = 0; i < L.n[0]; ++i) m = std::max(m, std::fabs(r[base + i]) * weight[base + i]);
      return m;
    };
    return reduce_rows(L.n[1], L.n[2], L.parallel, partial_, 0.0, row,
                       [](double a, double c) { return std::max(a, c); });
  };
  const int nx = L.n[0], ny = L.n[1], nz = L.n[2];
  auto residual = [&] {  // r = b - A x on the cells of the problem
    apply_operator(L, x, r_);
    for_each_row(L, [&](long base, int, int) {
      for (int i = 0; i < nx; ++i) {
        const long c = base + i;
        r_[c] = L.inv_diag[c] != 0.0 ? b[c] - r_[c] : 0.0;
      }
    });
  };
  residual();
  st.initial_residual = st.residual = weighted_max(r_);
  if (st.residual <= tol) return st;

  if (!pcg) {
    for (int it = 1; it <= max_iterations; ++it) {
      apply_preconditioner(r_, z_);
      if (singular_) remove_mean(L, z_);
      for (long c = 0; c < L.size; ++c) x[c] += z_[c];
      residual();
      st.iterations = it;
      st.residual = weighted_max(r_);
      if (st.residual <= tol) return st;
    }
    st.converged = false;
    return st;
  }

  apply_preconditioner(r_, z_);
  if (singular_) remove_mean(L, z_);
  std::copy(z_.begin(), z_.end(), p_.begin());
  double rz = dot(L, r_, z_);
  for (int it = 1; it <= max_iterations; ++it) {
    apply_operator(L, p_, q_);
    const double pq = dot(L, p_, q_);
    if (!(pq > 0.0)) break;  // breakdown: nothing left to reduce in exact arithmetic
    const double alpha = rz / pq;
    double res = 0.0;  // max is exact in any order: a plain reduction stays deterministic
#pragma omp parallel for collapse(2) schedule(static) reduction(max : res) if (L.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = L.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long c = base + i;
          x[c] += alpha * p_[c];
          r_[c] -= alpha * q_[c];
          res = std::max(res, std::fabs(r_[c]) * weight[c]);
        }
      }
    st.iterations = it;
    st.residual = res;
    if (st.residual <= tol) return st;
    apply_preconditioner(r_, z_);
    if (singular_) remove_mean(L, z_);
    const double rz_new = dot(L, r_, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
    for_each_row(L, [&, beta](long base, int, int) {
      for (int i = 0; i < nx; ++i) p_[base + i] = z_[base + i] + beta * p_[base + i];
    });
  }
  st.converged = st.residual <= tol;
  return st;
}

}  // namespace sortsim::cfd::detail
