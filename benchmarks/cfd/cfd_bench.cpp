// Work for the air-solver benchmarks (benchmarks/cfd/bench_*.sh run it and the peer side by side):
//   cfd_bench cavity [--cells N] [--re R] [--scheme S] [--diffusion explicit|implicit|legendre] [--cfl C] [--steady RATE]
//   cfd_bench jetbox [--nx N] [--end T]            3D box with a round jet (the icoFoam case)
//   cfd_bench sorterbox [--duration T] [--dt DT]   the coupled nozzle box with 36 switching jets
//   cfd_bench stream [--kib N]                    memory bandwidth (STREAM triad) for the roofline
// Each prints one JSON object per line with the figures; the thread count is OMP_NUM_THREADS.
#include "validation_cases.hpp"

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/core/rng.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace sortsim;
using namespace sortsim::cfd;

namespace {
double arg(int argc, char** argv, const char* name, double def) {
  for (int i = 2; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], name)) return std::atof(argv[i + 1]);
  return def;
}
std::string sarg(int argc, char** argv, const char* name, const char* def) {
  for (int i = 2; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], name)) return argv[i + 1];
  return def;
}
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

int cavity(int argc, char** argv) {
  validation_cases::CavityRun run;
  run.cells = static_cast<int>(arg(argc, argv, "--cells", 128));
  run.re = arg(argc, argv, "--re", 100);
  run.scheme = sarg(argc, argv, "--scheme", "tvd_van_leer");
  const std::string diffusion = sarg(argc, argv, "--diffusion", "implicit");
  if (diffusion != "explicit" && diffusion != "implicit" && diffusion != "legendre") {
    std::fprintf(stderr, "cfd_bench cavity: --diffusion expects explicit, implicit or legendre, found '%s'\n",
                 diffusion.c_str());
    return 2;
  }
  run.diffusion = diffusion == "implicit" ? Diffusion::Implicit
                  : diffusion == "legendre" ? Diffusion::Legendre : Diffusion::Explicit;
  run.cfl = arg(argc, argv, "--cfl", 0.9);
  run.steady_rate = arg(argc, argv, "--steady", 1e-5);
  run.t_max = arg(argc, argv, "--tmax", 200);
  const double c0 = cpu_seconds();
  const auto o = validation_cases::run_cavity(run);
  const double cells = static_cast<double>(run.cells) * run.cells;
  std::printf(
      "{\"case\":\"cavity\",\"cells\":%.0f,\"re\":%g,\"scheme\":\"%s\",\"diffusion\":\"%s\",\"cfl\":%g,"
      "\"threads\":%d,\"steps\":%ld,\"t_end_s\":%.4f,\"steady\":%s,\"wall_s\":%.3f,\"cpu_s\":%.3f,"
      "\"cell_steps_per_s\":%.4g,\"max_abs_err_u\":%.5f,\"max_abs_err_v\":%.5f,\"mean_pressure_iterations\":%.2f,"
      "\"mean_diffusion_iterations\":%.2f,\"max_divergence\":%.2e}\n",
      cells, run.re, run.scheme.c_str(), diffusion.c_str(), run.cfl,
      omp_get_max_threads(), o.steps, o.time, o.steady ? "true" : "false", o.wall_seconds, cpu_seconds() - c0,
      cells * o.steps / o.wall_seconds, o.max_error_u, o.max_error_v, o.mean_pressure_iterations,
      o.mean_diffusion_iterations, o.max_divergence);
  return 0;
}
}  // namespace

// The bandwidth side of the air step's roofline: the STREAM triad a = b + s c (McCalpin 1995, counted
// as 24 bytes per element, no write-allocate) on three arrays of N KiB in all, repeated for at least
// 0.5 s, best of five, on OMP_NUM_THREADS threads. A 4 mm sorter box's fields are about 0.46 MB
// each, so the solver's passes stream from the caches; the large set shows the DRAM figure.
int stream(int argc, char** argv) {
  const long kib = static_cast<long>(arg(argc, argv, "--kib", 1536));
  const long n = std::max(1024L, kib * 1024 / 24);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const double scalar = 3.0;
  double best = 0.0;
  long reps_done = 0;
  for (int trial = 0; trial < 5; ++trial) {
    long reps = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double el = 0.0;
    do {
#pragma omp parallel for schedule(static)
      for (long i = 0; i < n; ++i) a[i] = b[i] + scalar * c[i];
      ++reps;
      el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < 0.1);
    best = std::max(best, 24.0 * static_cast<double>(n) * static_cast<double>(reps) / el);
    reps_done += reps;
  }
  if (a[n / 2] != 7.0) {
    std::fprintf(stderr, "cfd_bench stream: wrong result %g\n", a[n / 2]);
    return 1;
  }
  std::printf("{\"case\":\"stream_triad\",\"kib\":%ld,\"threads\":%d,\"bytes_per_s\":%.4e,\"repeats\":%ld}\n", kib,
              omp_get_max_threads(), best, reps_done);
  return 0;
}

int jetbox(int argc, char** argv);
int sorterbox(int argc, char** argv);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cfd_bench cavity|jetbox|sorterbox|stream [options]\n");
    return 2;
  }
  const std::string what = argv[1];
  try {
    if (what == "cavity") return cavity(argc, argv);
    if (what == "jetbox") return jetbox(argc, argv);
    if (what == "sorterbox") return sorterbox(argc, argv);
    if (what == "stream") return stream(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cfd_bench: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "cfd_bench: unknown case '%s'\n", what.c_str());
  return 2;
}

namespace {
}  // namespace
