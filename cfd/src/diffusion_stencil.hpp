// Internal: the explicit viscous stencil of the face velocities, written once for the two schemes
// that apply it: explicit diffusion (momentum.cpp) and the Legendre stages (diffusion_legendre.cpp).
// lap u at a face from its six neighbours on the padded layout, with the per-axis coefficients
// diff_plus / diff_minus of mesh_build.cpp, and the wall links that replace the plain neighbour term
// where the neighbour lies across a wall.
#pragma once

#include "solver_impl.hpp"

namespace sortsim::cfd::detail {

// The coefficients of one row of faces (x varies along the row; y and z are fixed on it).
struct DiffusionRow {
  const double *cpx, *cmx;
  double cpy, cmy, cpz, cmz;
  long s0, s1, s2;
  int nx;
};

// The Laplacian's stencil at face i of a row: sum over the six neighbours of coef (u_nb - u_i). The
// coefficients come as plain arguments (not the struct) so that the rows keep their restrict
// pointers and vectorise.
__attribute__((always_inline)) inline double laplacian(const double* __restrict u, int i,
                                                       const double* __restrict cpx,
                                                       const double* __restrict cmx, double cpy, double cmy,
                                                       double cpz, double cmz, long s0, long s1, long s2) {
  const double c = u[i];
  return cpx[i] * (u[i + s0] - c) + cmx[i] * (u[i - s0] - c) + cpy * (u[i + s1] - c) + cmy * (u[i - s1] - c) +
         cpz * (u[i + s2] - c) + cmz * (u[i - s2] - c);
}

// What a wall link adds to the Laplacian at its face: the wall's shear in place of the plain term.
inline double wall_link_term(const WallLink& l, const double* u) {
  return l.coef_wall * (l.u_wall - u[l.face]) - l.coef_plain * (u[l.neighbour] - u[l.face]);
}

// Runs row(base, r) for every row of component a's faces (base: the padded index of the row's first
// face), split statically over the threads when the solver's loops are parallel.
template <class Row>
void for_each_diffusion_row(const FlowSolver::Impl& s, int a, Row row) {
  const auto& lay = s.lay;
  const double *cpx = s.diff_plus[a][0].data() + G, *cmx = s.diff_minus[a][0].data() + G;
  const double *cpy = s.diff_plus[a][1].data() + G, *cmy = s.diff_minus[a][1].data() + G;
  const double *cpz = s.diff_plus[a][2].data() + G, *cmz = s.diff_minus[a][2].data() + G;
  const int nx = lay.faces(a, 0), ny = lay.faces(a, 1), nz = lay.faces(a, 2);
  const long s0 = lay.s[0], s1 = lay.s[1], s2 = lay.s[2];
#pragma omp parallel for collapse(2) schedule(static) if (s.parallel)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      row(lay.idx(0, j, k), DiffusionRow{cpx, cmx, cpy[j], cmy[j], cpz[k], cmz[k], s0, s1, s2, nx});
}

}  // namespace sortsim::cfd::detail
