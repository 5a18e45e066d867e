// Semi-Lagrangian convection, stable at any Courant number: each face value is the old field at the
// departure point x - dt u(x) (Staniforth & Cote 1991), trilinear interpolation on the component's own
// staggered grid. "semi_lagrangian_maccormack" adds the error-compensating MacCormack step of Selle,
// Fedkiw, Kim, Liu & Rossignac (J. Sci. Comput. 35 (2008) 350): advect back again, take half the
// round-trip error off, and fall back to the plain value where that leaves the range of the eight
// interpolation corners (which keeps it bounded). It is second order in smooth regions for about twice
// the cost of the plain scheme. Departure points use the velocity at the face (one Euler step back):
// cheaper than an RK2 trajectory by three trilinear interpolations per face, and the trajectory error
// is what the jet problems care least about (nearly straight paths).
#include "interp.hpp"
#include "solver_impl.hpp"

#include <limits>

namespace sortsim::cfd {

using detail::G;
using detail::kActive;

namespace {

// Velocity at the position of face f of component A: its own value, the others averaged from the
// four faces around it (alpha along A on stretched grids, halves across).
template <int A>
inline void face_velocity(const FlowSolver::Impl& s, long f, int ia, double v[3]) {
  constexpr int B = (A + 1) % 3, C = (A + 2) % 3;
  const long sa = s.lay.s[A], sb = s.lay.s[B], sc = s.lay.s[C];
  const double al = s.ax[A].alpha(ia), bl = 1.0 - al;
  const double* ub = s.u[B].data();
  const double* uc = s.u[C].data();
  v[A] = s.u[A][f];
  v[B] = 0.5 * (bl * (ub[f - sa] + ub[f - sa + sb]) + al * (ub[f] + ub[f + sb]));
  v[C] = 0.5 * (bl * (uc[f - sa] + uc[f - sa + sc]) + al * (uc[f] + uc[f + sc]));
}

class SemiLagrangian final : public AdvectionScheme {
 public:
  explicit SemiLagrangian(bool maccormack) : maccormack_(maccormack) {}
  double cfl_limit() const override { return std::numeric_limits<double>::infinity(); }
  double default_cfl() const override { return 2.0; }

  void advect(FlowSolver::Impl& s, double dt, VelocityField& out) override {
    backward<0>(s, dt, out, maccormack_);
    backward<1>(s, dt, out, maccormack_);
    backward<2>(s, dt, out, maccormack_);
    if (!maccormack_) return;
    s.fill_ghosts(out);
    correct<0>(s, dt, out);
    correct<1>(s, dt, out);
    correct<2>(s, dt, out);
  }

 private:
  // out = u(x - dt u(x)); with corner_range (MacCormack only) the range of the eight interpolation
  // corners goes to the scratch arrays for the limiter.
  template <int A>
  static void backward(FlowSolver::Impl& s, double dt, VelocityField& out, bool corner_range) {
    if (detail::UniformBox::applies(s.ax.data())) {
      backward_uniform<A>(s, dt, out, corner_range);
      return;
    }
    const auto& lay = s.lay;
    const double* phi = s.u[A].data();
    double* o = out[A].data();
    double* lo = s.scratch_lo[A].data();
    double* hi = s.scratch_hi[A].data();
    const std::uint8_t* st = s.state[A].data();
    const int nx = lay.faces(A, 0), ny = lay.faces(A, 1), nz = lay.faces(A, 2);
#pragma omp parallel for collapse(2) schedule(static) if (s.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long f = base + i;
          if (st[f] != kActive) {
            o[f] = phi[f];
            continue;
          }
          const int ijk[3] = {i, j, k};
          double v[3];
          face_velocity<A>(s, f, ijk[A], v);
          double x[3];
          for (int d = 0; d < 3; ++d)
            x[d] = (d == A ? s.ax[d].node(ijk[d]) : s.ax[d].centre(ijk[d])) - dt * v[d];
          o[f] = corner_range ? detail::trilinear(phi, lay, s.ax.data(), A, x, lo + f, hi + f)
                              : detail::trilinear(phi, lay, s.ax.data(), A, x);
        }
      }
  }

  // The same as backward() on a box of uniform, non-periodic axes (the sorter's air), with the axis
  // facts in locals: the stores to `out` could alias the AxisGeom doubles, so the general loop
  // reloads them for every face. Bit for bit the same arithmetic.
  template <int A>
  static void backward_uniform(FlowSolver::Impl& s, double dt, VelocityField& out, bool corner_range) {
    constexpr int B = (A + 1) % 3, C = (A + 2) % 3;
    const auto& lay = s.lay;
    const detail::UniformBox box(s.ax.data(), lay, A);
    const double* phi = s.u[A].data();
    const double* ub = s.u[B].data();
    const double* uc = s.u[C].data();
    double* o = out[A].data();
    double* lo = s.scratch_lo[A].data();
    double* hi = s.scratch_hi[A].data();
    const std::uint8_t* st = s.state[A].data();
    const double* alpha = s.ax[A].alpha_.data() + G;
    // Face positions: nodes along A, centres across.
    const double* pos[3];
    for (int d = 0; d < 3; ++d) pos[d] = (d == A ? s.ax[d].node_.data() : s.ax[d].centre_.data()) + G;
    const long sa = lay.s[A], sb = lay.s[B], sc = lay.s[C];
    const int nx = lay.faces(A, 0), ny = lay.faces(A, 1), nz = lay.faces(A, 2);
#pragma omp parallel for collapse(2) schedule(static) if (s.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long f = base + i;
          if (st[f] != kActive) {
            o[f] = phi[f];
            continue;
          }
          const int ijk[3] = {i, j, k};
          const double al = alpha[ijk[A]], bl = 1.0 - al;
          double v[3];
          v[A] = phi[f];
          v[B] = 0.5 * (bl * (ub[f - sa] + ub[f - sa + sb]) + al * (ub[f] + ub[f + sb]));
          v[C] = 0.5 * (bl * (uc[f - sa] + uc[f - sa + sc]) + al * (uc[f] + uc[f + sc]));
          double x[3];
          for (int d = 0; d < 3; ++d) x[d] = pos[d][ijk[d]] - dt * v[d];
          o[f] = corner_range ? box.trilinear(phi, x, lo + f, hi + f) : box.trilinear(phi, x);
        }
      }
  }

  // MacCormack: out = phi_hat + (phi^n - phi_hat advected forward) / 2, limited to the corner range.
  template <int A>
  static void correct(FlowSolver::Impl& s, double dt, VelocityField& out) {
    const auto& lay = s.lay;
    const double* phi = s.u[A].data();
    const double* hat = out[A].data();
    double* lo = s.scratch_lo[A].data();
    const double* hi = s.scratch_hi[A].data();
    const std::uint8_t* st = s.state[A].data();
    const int nx = lay.faces(A, 0), ny = lay.faces(A, 1), nz = lay.faces(A, 2);
#pragma omp parallel for collapse(2) schedule(static) if (s.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i) {
          const long f = base + i;
          if (st[f] != kActive) continue;
          const int ijk[3] = {i, j, k};
          double v[3];
          face_velocity<A>(s, f, ijk[A], v);
          double x[3];
          for (int d = 0; d < 3; ++d)
            x[d] = (d == A ? s.ax[d].node(ijk[d]) : s.ax[d].centre(ijk[d])) + dt * v[d];
          const double back = detail::trilinear(hat, lay, s.ax.data(), A, x);
          const double corrected = hat[f] + 0.5 * (phi[f] - back);
          // The result lands in lo[] (read just before) so that `hat` stays intact for neighbours.
          lo[f] = (corrected < lo[f] || corrected > hi[f]) ? hat[f] : corrected;
        }
      }
    double* o = out[A].data();
    // Second pass after all faces of this component read `hat`.
#pragma omp parallel for collapse(2) schedule(static) if (s.parallel)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const long base = lay.idx(0, j, k);
        for (int i = 0; i < nx; ++i)
          if (st[base + i] == kActive) o[base + i] = lo[base + i];
      }
  }

  bool maccormack_;
};

const bool registered =
    AdvectionRegistry::add("semi_lagrangian",
                           [] { return std::unique_ptr<AdvectionScheme>(new SemiLagrangian(false)); }) &&
    AdvectionRegistry::add("semi_lagrangian_maccormack",
                           [] { return std::unique_ptr<AdvectionScheme>(new SemiLagrangian(true)); });

}  // namespace
}  // namespace sortsim::cfd
