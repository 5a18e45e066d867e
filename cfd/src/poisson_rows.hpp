// Internal: the multigrid's inner loops over one row of cells (7-point operator on the padded
// layout of poisson.hpp). They are built for the baseline x86-64 (SSE2) and, as clones picked at load
// time, for AVX2 and AVX-512 (GCC target_clones): the packages are built for the baseline, and these
// rows are most of the air solver's time. The file is compiled with -ffp-contract=off, so no clone
// fuses a multiply and an add: every clone gives the same bits, on any host.
#pragma once

namespace sortsim::cfd::detail {

// Red-black Gauss-Seidel on the cells i = first, first + 2, ... of the row starting at padded index
// c0: x_c = (b_c + sum_nb T x_nb) / diag_c (inv = 1 / diag, 0 outside the problem). The update of a
// colour reads only the other colour, so the row is computed whole (contiguous, it vectorises) and
// only the colour is stored: the same bits as the strided loop.
void gauss_seidel_row(const double* b, const double* tx, const double* ty, const double* tz,
                      const double* inv, double* x, long c0, int nx, long s1, long s2, int first);

// out_c = diag_c x_c - sum_nb T x_nb over the row.
void operator_row(const double* diag, const double* tx, const double* ty, const double* tz,
                  const double* x, double* out, long c0, int nx, long s1, long s2);

// r_c = b_c - (A x)_c over the row, 0 on cells outside the problem (diag 0).
void residual_row(const double* diag, const double* tx, const double* ty, const double* tz,
                  const double* x, const double* b, double* r, long c0, int nx, long s1, long s2);

}  // namespace sortsim::cfd::detail
