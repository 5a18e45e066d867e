// The Gaussian smoothing kernel on the air grid: which cells a particle's kernel touches, the exact
// cell integrals of the Gaussian (erf), images at walls, and the void fraction it deposits. Why a
// kernel and how wide: coupled_simulation.hpp.
#include "coupled_impl.hpp"

#include <algorithm>
#include <cmath>

namespace sortsim::coupling {

namespace detail {

namespace {
// Full width at half maximum of a Gaussian in units of sigma: 2 sqrt(2 ln 2).
constexpr double kFwhmPerSigma = 2.3548200450309493;
constexpr double kReach = 3.0;  // truncation, in sigma

int locate(const KernelAxis& a, double x) {
  const auto it = std::upper_bound(a.nodes.begin(), a.nodes.end(), x);
  return std::clamp(static_cast<int>(it - a.nodes.begin()) - 1, 0, a.n - 1);
}

// Lower node of an unwrapped cell index on a periodic axis (or a plain one).
double lower_node(const KernelAxis& a, int i) {
  if (!a.periodic) return a.nodes[i];
  const double L = a.nodes[a.n] - a.nodes[0];
  const int m = static_cast<int>(std::floor(static_cast<double>(i) / a.n));
  return a.nodes[i - m * a.n] + m * L;
}
double upper_node(const KernelAxis& a, int i) {
  if (!a.periodic) return a.nodes[i + 1];
  const double L = a.nodes[a.n] - a.nodes[0];
  const int m = static_cast<int>(std::floor(static_cast<double>(i) / a.n));
  return a.nodes[i - m * a.n + 1] + m * L;
}

// Integral of the unit Gaussian (centre c, width sigma, truncated at kReach sigma) over [lo, hi].
double cell_integral(double lo, double hi, double c, double sigma) {
  lo = std::max(lo, c - kReach * sigma);
  hi = std::min(hi, c + kReach * sigma);
  if (hi <= lo) return 0.0;
  const double s = 1.0 / (std::sqrt(2.0) * sigma);
  return 0.5 * (std::erf((hi - c) * s) - std::erf((lo - c) * s));
}
}  // namespace

double sigma_for_width(double fwhm) { return fwhm / kFwhmPerSigma; }

void kernel_range(const KernelAxis& a, double x, double sigma, int& start, int& count) {
  double lo = x - kReach * sigma, hi = x + kReach * sigma;
  if (!a.periodic) {
    lo = std::max(lo, a.nodes.front());
    hi = std::min(hi, a.nodes.back());
    start = locate(a, lo);
    count = locate(a, hi) - start + 1;
    return;
  }
  const double x0 = a.nodes.front(), L = a.nodes.back() - x0;
  auto unwrapped = [&](double y) {
    const double m = std::floor((y - x0) / L);
    return locate(a, y - m * L) + static_cast<int>(m) * a.n;
  };
  start = unwrapped(lo);
  count = unwrapped(hi) - start + 1;
}

void kernel_weights(const KernelAxis& a, double x, double sigma, int start, int count, double* w) {
  const double norm = 1.0 / std::erf(kReach / std::sqrt(2.0));
  const double x_lo = a.nodes.front(), x_hi = a.nodes.back();
  for (int m = 0; m < count; ++m) {
    const int i = start + m;
    const double lo = lower_node(a, i), hi = upper_node(a, i);
    double v = cell_integral(lo, hi, x, sigma);
    // Method of images: the tail beyond a wall or slip face comes back mirrored.
    if (a.reflect_lo) v += cell_integral(lo, hi, 2.0 * x_lo - x, sigma);
    if (a.reflect_hi) v += cell_integral(lo, hi, 2.0 * x_hi - x, sigma);
    w[m] = v * norm;
  }
}

}  // namespace detail

void CoupledSimulation::Impl::setup_grid() {
  const auto& g = air->grid();
  const auto& bc = air->settings().boundaries;
  for (int d = 0; d < 3; ++d) {
    auto& a = axes[d];
    a.nodes = g.nodes(d);
    a.n = g.cells(d);
    a.periodic = bc[2 * d].type == cfd::BoundaryType::Periodic && a.n >= 2;
    // Particles cannot pass a wall, a slip face or an inlet (air flows in: a distributor, a grid):
    // their kernel's tail comes back. At an outlet they leave, and the tail goes with them.
    auto reflects = [](cfd::BoundaryType t) {
      return t == cfd::BoundaryType::Wall || t == cfd::BoundaryType::Slip || t == cfd::BoundaryType::Inlet;
    };
    a.reflect_lo = !a.periodic && reflects(bc[2 * d].type);
    a.reflect_hi = !a.periodic && reflects(bc[2 * d + 1].type);
  }
  domain_lo = g.lo();
  domain_hi = g.hi();
  min_cell = std::min({g.min_width(0), g.min_width(1), g.min_width(2)});
  const int nc = g.cell_count();
  cell_flags.assign(nc, 0);
  inv_volume.assign(nc, 0.0);
  for (int c = 0; c < nc; ++c) {
    inv_volume[c] = 1.0 / g.cell_volume(c);
    if (!air->is_fluid(c)) continue;
    std::uint8_t f = 1;
    // A cell next to an outlet face hands half of its momentum source to that open face, which the
    // air solver does not advance (cfd/src/momentum.cpp): the force would be lost. Keep sources off
    // those cells so that the air really receives minus the drag.
    const auto ijk = g.cell_ijk(c);
    bool at_outlet = false;
    for (int d = 0; d < 3; ++d) {
      if (axes[d].periodic) continue;
      if (ijk[d] == 0 && bc[2 * d].type == cfd::BoundaryType::Outlet) at_outlet = true;
      if (ijk[d] == axes[d].n - 1 && bc[2 * d + 1].type == cfd::BoundaryType::Outlet) at_outlet = true;
    }
    if (!at_outlet) f |= 2;
    cell_flags[c] = f;
  }
  solid.assign(nc, 0.0);
  void_fraction.assign(nc, 1.0);
}

void CoupledSimulation::Impl::build_stencils() {
  const long nc = static_cast<long>(coupled.size());
  stencils.resize(nc);
  const auto& g = air->grid();
  const int threads = world.threads();
  // Widths and ranges first (cheap), then the weights into one buffer.
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long q = 0; q < nc; ++q) {
    const auto& p = particles[coupled[q]];
    const int cell = g.cell_of(p.position);
    const Vec3 h = g.cell_size(cell < 0 ? 0 : cell);
    const double fwhm = std::max(settings.kernel_cells * h.maxCoeff(),
                                 settings.kernel_diameters * p.equivalent_diameter);
    auto& st = stencils[q];
    st.sigma = detail::sigma_for_width(fwhm);
    for (int d = 0; d < 3; ++d) detail::kernel_range(axes[d], p.position[d], st.sigma, st.start[d], st.count[d]);
  }
  long total = 0;
  for (auto& st : stencils)
    for (int d = 0; d < 3; ++d) {
      st.offset[d] = total;
      total += st.count[d];
    }
  if (static_cast<long>(weights.size()) < total) weights.resize(total);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long q = 0; q < nc; ++q) {
    const auto& p = particles[coupled[q]];
    auto& st = stencils[q];
    double sums[3];
    for (int d = 0; d < 3; ++d) {
      double* w = weights.data() + st.offset[d];
      detail::kernel_weights(axes[d], p.position[d], st.sigma, st.start[d], st.count[d], w);
      sums[d] = 0.0;
      for (int m = 0; m < st.count[d]; ++m) sums[d] += w[m];
    }
    st.total = sums[0] * sums[1] * sums[2];
    double fluid = 0.0, force = 0.0;
    for_each_cell(st, [&](int c, double w) {
      const std::uint8_t f = cell_flags[c];
      if (f & 1) fluid += w;
      if (f & 2) force += w;
    });
    st.fluid_sum = fluid;
    st.force_sum = force;
  }
  // A particle whose kernel covers no fluid cell (buried in a solid part) is not coupled.
  long kept = 0;
  for (long q = 0; q < nc; ++q) {
    if (!(stencils[q].fluid_sum > 0.0)) continue;
    coupled[kept] = coupled[q];
    stencils[kept] = stencils[q];
    ++kept;
  }
  coupled.resize(kept);
  stencils.resize(kept);
}

void CoupledSimulation::Impl::deposit_void_fraction() {
  std::fill(solid.begin(), solid.end(), 0.0);
  // In particle order, each thread into its own planes of cells: the sums do not depend on the
  // thread count.
  scatter_by_planes([&](long q, int k_lo, int k_hi) {
    const auto& p = particles[coupled[q]];
    const auto& st = stencils[q];
    const double volume = M_PI / 6.0 * std::pow(p.equivalent_diameter, 3);
    // Kernel mass inside the domain (images included) is kept; the part on solid cells is moved onto
    // the stencil's fluid cells.
    const double scale = volume * st.total / st.fluid_sum;
    for_each_cell_in_planes(st, k_lo, k_hi, [&](int c, double w) {
      if (cell_flags[c] & 1) solid[c] += scale * w * inv_volume[c];
    });
  });
  double lowest = 1.0;
  long long clamped = 0;
  for (std::size_t c = 0; c < solid.size(); ++c) {
    double e = 1.0 - solid[c];
    if (e < settings.min_void_fraction) {
      e = settings.min_void_fraction;
      ++clamped;
    }
    void_fraction[c] = std::min(1.0, e);
    lowest = std::min(lowest, void_fraction[c]);
  }
  stats.min_void_fraction = lowest;
  stats.clamped_cells += clamped;
  air->set_void_fraction(void_fraction);
}

void CoupledSimulation::Impl::local_void_fraction(const detail::Stencil& st, double own_scale,
                                                 const Vec3& x, double& with, double& others) const {
  int i0[3];
  double t[3];
  for (int d = 0; d < 3; ++d) {
    const auto& a = axes[d];
    if (a.n == 1) {
      i0[d] = 0;
      t[d] = 0.0;
      continue;
    }
    // Cell centres c(i) <= x < c(i + 1), clamped to the interior centres.
    const auto it = std::upper_bound(a.nodes.begin(), a.nodes.end(), x[d]);
    int i = std::clamp(static_cast<int>(it - a.nodes.begin()) - 1, 0, a.n - 1);
    const double ci = 0.5 * (a.nodes[i] + a.nodes[i + 1]);
    if (x[d] < ci) --i;
    i = std::clamp(i, 0, a.n - 2);
    const double c0 = 0.5 * (a.nodes[i] + a.nodes[i + 1]), c1 = 0.5 * (a.nodes[i + 1] + a.nodes[i + 2]);
    i0[d] = i;
    t[d] = std::clamp((x[d] - c0) / (c1 - c0), 0.0, 1.0);
  }
  // The particle's own weight of cell index i along axis d (0 outside its stencil).
  auto own_axis = [&](int d, int i) {
    int m = i - st.start[d];
    if (axes[d].periodic && (m < 0 || m >= st.count[d])) {
      const int n = axes[d].n;
      m = ((m % n) + n) % n;
    }
    return m >= 0 && m < st.count[d] ? weights[st.offset[d] + m] : 0.0;
  };
  const int nx = axes[0].n, ny = axes[1].n;
  double eps = 0.0, own = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    int ijk[3];
    double w = 1.0;
    for (int d = 0; d < 3; ++d) {
      const int bit = (corner >> d) & 1;
      ijk[d] = std::min(i0[d] + bit, axes[d].n - 1);
      w *= bit ? t[d] : 1.0 - t[d];
    }
    if (w == 0.0) continue;
    const int c = ijk[0] + nx * (ijk[1] + ny * ijk[2]);
    eps += w * void_fraction[c];
    if (cell_flags[c] & 1)
      own += w * own_scale * own_axis(0, ijk[0]) * own_axis(1, ijk[1]) * own_axis(2, ijk[2]) * inv_volume[c];
  }
  with = eps;
  // Without the particle's own share the field is exact for an isolated particle. Among neighbours
  // it is not: no other particle can sit within a diameter of it, and in a packed bed that hole in
  // the others' density cancels the particle's own share (the field at the particles equals the
  // bed's mean void fraction there: coupling validation, fluidised bed). The own share is therefore
  // taken out in full when the others are dilute and not at all when they are packed, linearly in
  // their solid fraction (random close packing 0.64, Scott & Kilgour, J. Phys. D 2 (1969) 863).
  const double alone = std::min(1.0, eps + own);
  const double crowding = std::clamp((1.0 - alone) / 0.64, 0.0, 1.0);
  others = std::clamp(alone - own * crowding, settings.min_void_fraction, 1.0);
}

}  // namespace sortsim::coupling
