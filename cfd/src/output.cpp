// VTK series of the air fields and the per-step solver log.
#include "solver_impl.hpp"

#include "sortsim/core/vtk_output.hpp"

#include <cmath>
#include <cstdio>

namespace sortsim::cfd {

void FlowSolver::Impl::write_vtk(const std::string& path) const {
  const int nx = lay.n[0], ny = lay.n[1], nz = lay.n[2];
  const std::size_t cells = grid.cell_count();
  vtk::Array vel{"velocity", 3, std::vector<double>(3 * cells)};
  vtk::Array pres{"pressure", 1, std::vector<double>(cells)};
  vtk::Array vort{"vorticity_magnitude", 1, std::vector<double>(cells)};
  vtk::Array voidf{"void_fraction", 1, eps_next};
  vtk::Array solid{"solid", 1, std::vector<double>(cells)};
  // Cell-centred velocity (mean of the two faces per component).
  std::vector<Vec3> uc(cells);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const long c = lay.idx(i, j, k);
        const int pc = grid.cell_index(i, j, k);
        for (int a = 0; a < 3; ++a) uc[pc][a] = 0.5 * (u[a][c] + u[a][c + lay.s[a]]);
        pres.values[pc] = p[c];
        solid.values[pc] = fluid[c] ? 0.0 : 1.0;
        for (int a = 0; a < 3; ++a) vel.values[3 * pc + a] = uc[pc][a];
      }
  // Vorticity |curl u| from cell-centred velocities: central differences, one-sided at the walls.
  auto deriv = [&](int i, int j, int k, int comp, int d) {
    int ijk[3] = {i, j, k};
    const int n = lay.n[d];
    if (n < 2) return 0.0;
    int lo[3] = {i, j, k}, hi[3] = {i, j, k};
    lo[d] = std::max(ijk[d] - 1, 0);
    hi[d] = std::min(ijk[d] + 1, n - 1);
    const double x0 = grid.centre(d, lo[d]), x1 = grid.centre(d, hi[d]);
    return (uc[grid.cell_index(hi[0], hi[1], hi[2])][comp] - uc[grid.cell_index(lo[0], lo[1], lo[2])][comp]) /
           (x1 - x0);
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double wx = deriv(i, j, k, 2, 1) - deriv(i, j, k, 1, 2);
        const double wy = deriv(i, j, k, 0, 2) - deriv(i, j, k, 2, 0);
        const double wz = deriv(i, j, k, 1, 0) - deriv(i, j, k, 0, 1);
        vort.values[grid.cell_index(i, j, k)] = std::sqrt(wx * wx + wy * wy + wz * wz);
      }
  vtk::write_rectilinear(path, grid.nodes(0), grid.nodes(1), grid.nodes(2), {vel, pres, vort, voidf, solid});
}

void FlowSolver::Impl::after_step_output() {
  if (out_dir.empty()) return;
  const int every = std::max(1, settings.output.log_every_steps);
  if (log.open() && step_count % every == 0) {
    char line[256];
    std::snprintf(line, sizeof line, "%ld,%.9g,%.6g,%.4g,%.6g,%d,%.3g,%.3g,%.4g,%d,%.4g,%.4g,%.4g", stats.step,
                  stats.time, stats.dt, stats.cfl, stats.max_velocity, stats.pressure_iterations,
                  stats.pressure_residual, stats.divergence, stats.wall_seconds, stats.advection_substeps,
                  stats.seconds_momentum, stats.seconds_pressure, stats.substep_region);
    log.line(line);
  }
  const double interval = settings.output.interval;
  if (interval > 0.0 && time >= next_output_time - 1e-9 * interval) {
    char name[64];
    std::snprintf(name, sizeof name, "air_%06d.vtr", output_index++);
    write_vtk(out_dir + "/" + name);
    series.add(time, name);
    while (next_output_time <= time + 1e-9 * interval) next_output_time += interval;
  }
}

void FlowSolver::set_output_folder(const std::string& folder) {
  auto& s = *impl_;
  s.out_dir = folder;
  const auto entries = s.series.entries();
  s.series = vtk::Series(folder + "/air.pvd");
  if (!entries.empty()) s.series.set_entries(entries);
  const bool resume = s.step_count > 0;
  s.log = io::LineLog(folder + "/air_log.csv", resume);
  if (!resume)
    s.log.line("step,time_s,dt_s,cfl,max_velocity_m_s,pressure_iterations,pressure_residual,divergence,wall_s,"
               "advection_substeps,momentum_s,pressure_s,substep_region");
  if (!resume && s.settings.output.interval > 0.0) {
    s.next_output_time = s.time;
    char name[64];
    std::snprintf(name, sizeof name, "air_%06d.vtr", s.output_index++);
    s.write_vtk(folder + "/" + name);
    s.series.add(s.time, name);
    s.next_output_time += s.settings.output.interval;
  }
}

void FlowSolver::write_vtk(const std::string& path) const { impl_->write_vtk(path); }

}  // namespace sortsim::cfd
