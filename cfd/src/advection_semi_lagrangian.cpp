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

// Faces of component A: position (nodes along A, centres across) and velocity at the face, its own
// value and the others averaged from the four faces around it (alpha along A on stretched grids,
// halves across). The pointers are taken once per sweep.
template <int A>
struct FaceGeometry {
  static constexpr int B = (A + 1) % 3, C = (A + 2) % 3;
  const double *ua, *ub, *uc, *alpha, *pos[3];
  long sa, sb, sc;
  explicit FaceGeometry(const FlowSolver::Impl& s)
      : ua(s.u[A].data()), ub(s.u[B].data()), uc(s.u[C].data()), alpha(s.ax[A].alpha_.data() + G),
        sa(s.lay.s[A]), sb(s.lay.s[B]), sc(s.lay.s[C]) {
    for (int d = 0; d < 3; ++d) pos[d] = (d == A ? s.ax[d].node_.data() : s.ax[d].centre_.data()) + G;
  }
  // x = position of face f + h u(face): h = -dt for the departure point, +dt for the way back.
  __attribute__((always_inline)) void point(long f, const int ijk[3], double h, double x[3]) const {
    const double al = alpha[ijk[A]], bl = 1.0 - al;
    double v[3];
    v[A] = ua[f];
    v[B] = 0.5 * (bl * (ub[f - sa] + ub[f - sa + sb]) + al * (ub[f] + ub[f + sb]));
    v[C] = 0.5 * (bl * (uc[f - sa] + uc[f - sa + sc]) + al * (uc[f] + uc[f + sc]));
    for (int d = 0; d < 3; ++d) x[d] = pos[d][ijk[d]] + h * v[d];
  }
};

// The interpolation for a sweep: on a box of uniform, non-periodic axes (the sorter's air) a local
// UniformBox, since stores to the output could alias the AxisGeom doubles and the general code
// reloads them for every face. Both give the same bits.
template <class Sweep>
void with_interpolation(const FlowSolver::Impl& s, int a, const Sweep& sweep) {
  if (detail::UniformBox::applies(s.ax.data()))
    sweep(detail::UniformBox(s.ax.data(), s.lay, a));
  else
    sweep(detail::GeneralAxes{s.lay, s.ax.data(), a});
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

  // Local sub-steps for the plain scheme (MacCormack's correction reads the whole predicted field).
  bool has_local_substeps() const override { return !maccormack_; }
  void advect_local(FlowSolver::Impl& s, double dt, double dt_outside, VelocityField& out) override {
    if (maccormack_) return advect(s, dt, out);
    backward<0>(s, dt, out, false, s.substep.cell.data(), dt_outside);
    backward<1>(s, dt, out, false, s.substep.cell.data(), dt_outside);
    backward<2>(s, dt, out, false, s.substep.cell.data(), dt_outside);
  }
  void advect_region(FlowSolver::Impl& s, double dt, VelocityField& out) override {
    if (maccormack_) return advect(s, dt, out);
    region<0>(s, dt, out);
    region<1>(s, dt, out);
    region<2>(s, dt, out);
  }

 private:
  // out = u(x - dt u(x)); with corner_range (MacCormack only) the range of the eight interpolation
  // corners goes to the scratch arrays for the limiter. With a region (padded cells, see
  // SubstepRegion), faces outside it go back over dt_outside instead.
  template <int A>
  static void backward(FlowSolver::Impl& s, double dt, VelocityField& out, bool corner_range,
                       const std::uint8_t* region = nullptr, double dt_outside = 0.0) {
    with_interpolation(s, A, [&](const auto& interp) {
      const auto& lay = s.lay;
      const FaceGeometry<A> face(s);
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
            double x[3];
            const double h = region && !(region[f] | region[f - face.sa]) ? dt_outside : dt;
            face.point(f, ijk, -h, x);
            o[f] = corner_range ? interp.trilinear(phi, x, lo + f, hi + f) : interp.trilinear(phi, x);
          }
        }
    });
  }

  // out = u(x - dt u(x)) at the faces of the sub-step region only.
  template <int A>
  static void region(FlowSolver::Impl& s, double dt, VelocityField& out) {
    with_interpolation(s, A, [&](const auto& interp) {
      const FaceGeometry<A> face(s);
      const double* phi = s.u[A].data();
      double* o = out[A].data();
      const auto& list = s.substep.faces[A];
      const long m = static_cast<long>(list.size());
#pragma omp parallel for schedule(static) if (s.parallel)
      for (long q = 0; q < m; ++q) {
        const detail::RegionFace& rf = list[q];
        const int ijk[3] = {rf.i, rf.j, rf.k};
        double x[3];
        face.point(rf.f, ijk, -dt, x);
        o[rf.f] = interp.trilinear(phi, x);
      }
    });
  }

  // MacCormack: out = phi_hat + (phi^n - phi_hat advected forward) / 2, limited to the corner range.
  template <int A>
  static void correct(FlowSolver::Impl& s, double dt, VelocityField& out) {
    with_interpolation(s, A, [&](const auto& interp) { correct_with<A>(s, dt, out, interp); });
  }

  template <int A, class Interpolation>
  static void correct_with(FlowSolver::Impl& s, double dt, VelocityField& out, const Interpolation& interp) {
    const auto& lay = s.lay;
    const FaceGeometry<A> face(s);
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
          double x[3];
          face.point(f, ijk, dt, x);
          const double back = interp.trilinear(hat, x);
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
    AdvectionRegistry::add(
        {"semi_lagrangian", "semi-Lagrangian departure values, stable beyond Courant 1",
         "Staniforth & Cote (1991), Mon. Weather Rev. 119, 2206-2223",
         [] { return std::unique_ptr<AdvectionScheme>(new SemiLagrangian(false)); }}) &&
    AdvectionRegistry::add(
        {"semi_lagrangian_maccormack", "semi-Lagrangian with a MacCormack correction, limited",
         "Selle, Fedkiw, Kim, Liu & Rossignac (2008), J. Sci. Comput. 35, 350-371",
         [] { return std::unique_ptr<AdvectionScheme>(new SemiLagrangian(true)); }});

}  // namespace
}  // namespace sortsim::cfd
