// Internal: the cases of `sortsim validate cfd`, one file per flow; each returns validation::Results
// stating reference, source and tolerance. Benchmarks reuse the cavity and jet drivers.
#pragma once

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/validation.hpp"

#include <string>
#include <vector>

namespace sortsim::cfd::validation_cases {

// Lid-driven square cavity (lid u = 1 at y = 1, L = 1, nu = 1 / Re) as a one-cell-thick slab with
// slip planes in z, run until the largest velocity change per unit time is below `steady_rate`.
struct CavityRun {
  double re = 100;
  int cells = 128;
  std::string scheme = "tvd_van_leer";
  double tanh_strength = 0.0;  // wall clustering (0: uniform)
  double cfl = 0.0;            // 0: the scheme's default
  double steady_rate = 1e-5;   // stop when max |du| / dt below this (U / L^... in lid units)
  double t_max = 200.0;
  Diffusion diffusion = Diffusion::Explicit;
  bool require_steady = true;  // the MacCormack limiter keeps a tiny limit cycle: time-limited instead
};
struct CavityOutcome {
  double max_error_u = 0.0, max_error_v = 0.0;  // vs Ghia et al. (1982), lid units
  double worst_y = 0.0, worst_x = 0.0;
  double excluded_error = -1.0;  // Re 400, v at x = 0.9063 (see validation_cavity.cpp)
  double time = 0.0, wall_seconds = 0.0;
  long steps = 0;
  double max_divergence = 0.0;
  double mean_pressure_iterations = 0.0;
  double mean_diffusion_iterations = 0.0;
  bool steady = false;
  std::vector<double> u_at_ghia, v_at_ghia;
};
CavityOutcome run_cavity(const CavityRun& run);
// Ghia, Ghia & Shin (1982) tables for Re 100, 400, 1000: y and u on x = 0.5, x and v on y = 0.5.
void ghia_tables(int re, std::vector<double>& y, std::vector<double>& u, std::vector<double>& x,
                 std::vector<double>& v);

std::vector<validation::Result> cavity_re100();
std::vector<validation::Result> cavity_re100_semi_lagrangian();
std::vector<validation::Result> cavity_re400();
std::vector<validation::Result> cavity_re1000();
std::vector<validation::Result> poiseuille();
std::vector<validation::Result> taylor_green();
std::vector<validation::Result> taylor_green_legendre();
std::vector<validation::Result> cavity_re100_legendre();
std::vector<validation::Result> round_jet();
std::vector<validation::Result> patch_switching();
std::vector<validation::Result> divergence_free_projection();

}  // namespace sortsim::cfd::validation_cases
