// Internal: the pressure Poisson solver. Cell-centred geometric multigrid on the variable-coefficient
// operator (A p)_c = sum_f T_f (p_c - p_nb), T_f = beta_f A_f / d_f (beta = void fraction on the face,
// 0 across walls and solids), used as a preconditioner for conjugate gradients (MGPCG) or on its own.
//
// Written here rather than taken from Eigen/SUNDIALS: neither has geometric multigrid, and Eigen's
// ConjugateGradient with an incomplete-Cholesky preconditioner needs O(N^{1/3}) times more iterations
// on these grids. Coarsening halves every axis that can be halved (odd counts leave one single-width
// coarse cell); coarse transmissibilities are the sums of the fine ones across the coarse face scaled
// by d_fine / d_coarse, i.e. a rediscretisation that keeps walls and void fraction (consistent with
// the piecewise-constant prolongation and summed restriction, Wesseling 1992 ch. 5). The smoother is
// red-black Gauss-Seidel, symmetric (red-black before, black-red after), so the V-cycle is an SPD
// preconditioner; every loop is OpenMP-parallel with a static schedule and the dot products add
// per-thread partial sums in thread order: results depend on the thread count, never on timing.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <vector>

namespace sortsim::cfd::detail {

struct PoissonStats {
  int iterations = 0;
  double residual = 0.0;  // max_c |r_c| weight_c at the end
  double initial_residual = 0.0;
  bool converged = true;
};

class Multigrid {
 public:
  // Cells per axis, periodic axes, cell widths (n values per axis), smoothing sweeps.
  void setup(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
             const std::array<std::vector<double>, 3>& widths, int sweeps);

  // Level-0 padded layout (one ghost layer): index of cell (i, j, k), i in [-1, n].
  long index(int i, int j, int k) const { return levels_[0].idx(i, j, k); }
  long size() const { return levels_[0].size; }
  // Transmissibility of the low face of cell (i, j, k) along each axis; faces 0..n (face n is the
  // high boundary). Boundary faces with T > 0 couple to a ghost held at 0 (Dirichlet p = 0).
  std::array<std::vector<double>, 3>& transmissibility() { return levels_[0].t; }
  // After changing transmissibility(): rebuilds the diagonals, the coarse levels and the coarsest
  // factorisation. `has_dirichlet`: some boundary face couples to a fixed pressure; else the
  // operator is singular (pure Neumann) and right-hand sides are projected onto its range.
  void update_coefficients(bool has_dirichlet);
  // Extra diagonal per cell (volume-integrated, >= 0): A + diag(shift) is a Helmholtz operator, used
  // for implicit diffusion. Set shift(), then update_coefficients() or, when only the shift changed
  // (a new time step), the cheaper update_shift().
  std::vector<double>& shift() { return levels_[0].shift; }
  void update_shift();

  // Solves A x = b for x (level-0 layout; x holds the initial guess). Stops when
  // max_c |b - A x|_c * weight_c <= tol or after max_iterations.
  PoissonStats solve(std::vector<double>& b, std::vector<double>& x,
                     const std::vector<double>& weight, double tol, int max_iterations, bool pcg);
  int level_count() const { return static_cast<int>(levels_.size()); }
  int coarsest_cells() const;

 private:
  struct Level {
    std::array<int, 3> n{};
    std::array<bool, 3> periodic{};
    std::array<bool, 3> coarsened{};  // this level's axis is half of the finer level's
    long s1 = 0, s2 = 0, size = 0;
    bool parallel = false;
    std::array<std::vector<double>, 3> w;  // cell widths
    std::array<std::vector<double>, 3> t;
    std::vector<double> shift, diag, inv_diag, x, b;
    std::vector<double> residual;  // scratch of restrict_residual
    // What the V-cycle works on: own x, b on coarse levels, the caller's vectors on level 0 (no copies).
    double* xv = nullptr;
    const double* bv = nullptr;
    long idx(int i, int j, int k) const { return (i + 1) + s1 * (j + 1) + s2 * (k + 1); }
  };
  void build_level_storage(Level& L);
  void coarsen_coefficients(const Level& fine, Level& coarse);
  void factor_coarsest();
  void coarsen_shift(const Level& fine, Level& coarse);
  void compute_diagonals();
  void exchange(const Level& L, double* v) const;
  void exchange(const Level& L, std::vector<double>& v) const { exchange(L, v.data()); }
  void smooth(Level& L, int colour);
  // Coarse right-hand side = the sum of the fine residuals b - A x over each coarse cell: the residual
  // in one contiguous pass (it vectorises), then the sums in the same order as the cells.
  void restrict_residual(Level& fine, Level& coarse);
  void prolong_add(const Level& coarse, Level& fine);
  void vcycle(int level);
  void apply_preconditioner(const std::vector<double>& r, std::vector<double>& z);
  void apply_operator(const Level& L, std::vector<double>& v, std::vector<double>& out);
  double dot(const Level& L, const std::vector<double>& a, const std::vector<double>& b) const;
  double mean(const Level& L, const std::vector<double>& v) const;
  void remove_mean(const Level& L, std::vector<double>& v) const;

  std::vector<Level> levels_;
  int sweeps_ = 2;
  bool singular_ = false;
  bool has_dirichlet_ = false;
  long active_cells_ = 0;
  std::vector<long> coarse_cells_;  // padded indices of the coarsest level's active cells
  Eigen::LLT<Eigen::MatrixXd> coarse_llt_;
  Eigen::VectorXd coarse_rhs_, coarse_sol_;
  std::vector<double> r_, z_, p_, q_;  // CG vectors (level-0 layout)
  mutable std::vector<double> partial_;  // per-thread partial sums
};

}  // namespace sortsim::cfd::detail
