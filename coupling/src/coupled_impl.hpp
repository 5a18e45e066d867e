// Internal: the state of a CoupledSimulation and the pieces of a coupling interval, each in its file:
//   kernel.cpp       Gaussian kernel stencils of the particles on the air grid, void fraction
//   interphase.cpp   drag and pressure-gradient force per sphere, loads per cluster, momentum source
//   jets.cpp         nozzles as inlet patches, valve openings to patch velocities, jet output
//   coupled_simulation.cpp  the interval scheme, checkpoints
#pragma once

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/dem/world.hpp"

#include <omp.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace sortsim::coupling {

namespace detail {

// One axis of the air grid as the kernel sees it.
struct KernelAxis {
  std::vector<double> nodes;  // n + 1
  int n = 0;
  bool periodic = false;
  bool reflect_lo = false, reflect_hi = false;  // wall, slip or inlet face: mirror the kernel's tail back
};

// A particle's kernel on the grid: per axis the first cell (may be < 0 or >= n on periodic axes,
// wrapped when used), the count and where its weights start in the shared buffer.
struct Stencil {
  std::array<int, 3> start{}, count{};
  std::array<long, 3> offset{};
  double sigma = 0.0;
  double fluid_sum = 0.0;   // sum of the 3D weights over fluid cells
  double force_sum = 0.0;   // ... over cells that may carry a momentum source
  double total = 0.0;       // sum over all cells of the stencil inside the domain
};

// Gaussian sigma of a kernel with this full width at half maximum.
double sigma_for_width(double fwhm);
// Number of cells of an axis the kernel at x with width sigma touches (before the weights).
void kernel_range(const KernelAxis& a, double x, double sigma, int& start, int& count);
// Weights of those cells: the Gaussian integrated over each cell (erf), truncated at 3 sigma and
// normalised to 1 over the untruncated +-3 sigma; images added at reflecting faces.
void kernel_weights(const KernelAxis& a, double x, double sigma, int start, int count, double* w);

}  // namespace detail

struct CoupledSimulation::Impl {
  Settings settings;
  dem::World& world;
  cfd::FlowSolver* air = nullptr;
  NozzleController& controller;
  std::unique_ptr<DragModel> drag;
  JetSettings jet_settings;
  std::vector<NozzleGeometry> nozzles;
  std::vector<int> patch_of_nozzle;
  EffectiveJet full_jet;
  double jet_diameter = 0.0;
  mutable std::unique_ptr<ValveArray> valves;

  // Grid, as the kernel sees it.
  std::array<detail::KernelAxis, 3> axes;
  std::vector<std::uint8_t> cell_flags;  // bit 0: fluid; bit 1: may carry a momentum source
  std::vector<double> inv_volume;
  double min_cell = 0.0;
  Vec3 domain_lo = Vec3::Zero(), domain_hi = Vec3::Zero();
  double rho_air = 1.204, mu_air = 1.81e-5;
  Vec3 gravity = Vec3(0, 0, -9.81);

  // Interval bookkeeping.
  int steps_left = 0;        // DEM steps still to take in the current interval
  int interval_steps = 0;
  double interval = 0.0;
  CouplingStats stats;

  // Per-interval scratch (reused, grows only).
  std::vector<dem::SphereState> spheres;
  std::vector<dem::ParticleState> particles;
  std::vector<detail::Stencil> stencils;
  std::vector<int> coupled;          // particle indices coupled to the air, in index order
  std::vector<double> weights;       // the stencils' 1D weights
  std::vector<double> solid;         // solid volume fraction per cell (unclamped)
  std::vector<double> void_fraction;
  std::vector<double> eps_particle;  // void fraction felt by each particle (others only)
  std::vector<Vec3> force, torque, drag_force;  // per particle: total, torque, drag alone
  std::vector<double> abs_force;     // per particle: sum_k |F_k| (drag), for the relative error
  std::vector<double> rate;          // per particle: largest drag response rate, 1/s
  std::vector<double> air_rate;      // per particle: largest air response rate, 1/s
  std::vector<int> slot;             // per particle: its index in `coupled`, -1 if not coupled
  bool eps_uniform = true;           // the air's void fraction is 1 everywhere now

  Impl(const Settings& s, dem::World& w, cfd::FlowSolver* a, const std::vector<NozzleGeometry>& n,
       const JetSettings& j, NozzleController& c);

  // kernel.cpp
  void setup_grid();
  void build_stencils();             // for the particles in `coupled`
  void deposit_void_fraction();
  // Void fraction at x interpolated trilinearly between cell centres: of the field (`with`, the
  // particle's own share included) and the one its drag law takes (`others`: the own share out,
  // fully when the neighbours are dilute; see kernel.cpp).
  void local_void_fraction(const detail::Stencil& st, double own_scale, const Vec3& x, double& with,
                           double& others) const;
  template <class F>
  void for_each_cell(const detail::Stencil& st, F&& f) const;
  // The same, only for the cells with k in [k_lo, k_hi) (after wrapping), in the same order: a
  // thread that owns those planes scatters into them in particle order, as the serial loop does.
  template <class F>
  void for_each_cell_in_planes(const detail::Stencil& st, int k_lo, int k_hi, F&& f) const;
  // Calls body(q, k_lo, k_hi) for every coupled particle q in order, on each thread with the planes
  // of cells [k_lo, k_hi) it owns: a scatter into them through for_each_cell_in_planes sums every
  // cell in the serial order, whatever the thread count.
  template <class F>
  void scatter_by_planes(F&& body) const;
  // interphase.cpp
  void evaluate_forces();            // one evaluation at the start of an interval
  // jets.cpp
  void setup_jets();
  void set_jet_velocities(double t_mid);
  bool jet_active_within(double t0, double t1) const;
  std::vector<JetState> jet_states() const;
  // coupled_simulation.cpp
  void start_interval();
  void initial_void_fraction();
};

// Calls f(cell, weight) for every cell of the stencil (weights are the product of the axis weights;
// the caller applies the masks). Periodic axes wrap.
template <class F>
void CoupledSimulation::Impl::for_each_cell(const detail::Stencil& st, F&& f) const {
  for_each_cell_in_planes(st, 0, axes[2].n, f);
}

template <class F>
void CoupledSimulation::Impl::for_each_cell_in_planes(const detail::Stencil& st, int k_lo, int k_hi,
                                                      F&& f) const {
  const int nx = axes[0].n, ny = axes[1].n, nz = axes[2].n;
  const double* wx = weights.data() + st.offset[0];
  const double* wy = weights.data() + st.offset[1];
  const double* wz = weights.data() + st.offset[2];
  for (int c = 0; c < st.count[2]; ++c) {
    int k = st.start[2] + c;
    if (k < 0 || k >= nz) k = ((k % nz) + nz) % nz;
    if (k < k_lo || k >= k_hi) continue;
    for (int b = 0; b < st.count[1]; ++b) {
      int j = st.start[1] + b;
      if (j < 0 || j >= ny) j = ((j % ny) + ny) % ny;
      const double wyz = wy[b] * wz[c];
      const long row = static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
      for (int a = 0; a < st.count[0]; ++a) {
        int i = st.start[0] + a;
        if (i < 0 || i >= nx) i = ((i % nx) + nx) % nx;
        f(static_cast<int>(row + i), wx[a] * wyz);
      }
    }
  }
}

template <class F>
void CoupledSimulation::Impl::scatter_by_planes(F&& body) const {
  const int nz = axes[2].n;
  const long nc = static_cast<long>(coupled.size());
#pragma omp parallel num_threads(nc >= 64 ? world.threads() : 1)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int k_lo = static_cast<int>(static_cast<long>(nz) * t / nt);
    const int k_hi = static_cast<int>(static_cast<long>(nz) * (t + 1) / nt);
    for (long q = 0; q < nc; ++q) body(q, k_lo, k_hi);
  }
}

}  // namespace sortsim::coupling
