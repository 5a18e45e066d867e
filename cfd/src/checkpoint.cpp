// Exact checkpoints: everything a step reads that is not rebuilt from the settings and geometry.
// The pressure and the one before it are part of it because the solve starts from their
// extrapolation.
#include "solver_impl.hpp"

#include <stdexcept>

namespace sortsim::cfd {

namespace {
std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) out[3 * i + a] = v[i][a];
  return out;
}
}  // namespace

void FlowSolver::save_state(ArchiveWriter& out) const {
  const auto& s = *impl_;
  out.tag("cfd.flow_solver");
  for (int d = 0; d < 3; ++d) out.write<std::int32_t>(s.lay.n[d]);
  out.write(s.time);
  out.write<std::int64_t>(s.step_count);
  for (int a = 0; a < 3; ++a) out.write(s.u[a]);
  out.write(s.p);
  out.write(s.p_prev);
  out.write(s.dt_prev);
  out.write(s.eps);
  out.write(s.eps_next);
  out.write<std::uint8_t>(s.eps_changed ? 1 : 0);
  out.write(flatten(s.source));
  out.write<std::uint64_t>(s.patches.size());
  for (const auto& pd : s.patches) {
    out.write(pd.info.spec.name);
    out.write(pd.velocity);
  }
  out.write(s.stats);
  out.write(s.next_output_time);
  out.write<std::int32_t>(s.output_index);
  s.series.save_entries(out);
}

void FlowSolver::load_state(ArchiveReader& in) {
  auto& s = *impl_;
  in.tag("cfd.flow_solver");
  for (int d = 0; d < 3; ++d)
    if (in.read<std::int32_t>() != s.lay.n[d])
      throw std::runtime_error("checkpoint: the air grid differs from this scenario's");
  in.read(s.time);
  s.step_count = in.read<std::int64_t>();
  for (int a = 0; a < 3; ++a) in.read(s.u[a]);
  in.read(s.p);
  in.read(s.p_prev);
  in.read(s.dt_prev);
  in.read(s.eps);
  in.read(s.eps_next);
  const bool eps_changed = in.read<std::uint8_t>() != 0;
  std::vector<double> src;
  in.read(src);
  if (src.size() != 3 * s.source.size()) throw std::runtime_error("checkpoint: momentum source size");
  for (std::size_t i = 0; i < s.source.size(); ++i) s.source[i] = Vec3(src[3 * i], src[3 * i + 1], src[3 * i + 2]);
  const auto np = in.read<std::uint64_t>();
  if (np != s.patches.size())
    throw std::runtime_error("checkpoint: " + std::to_string(np) + " inlet patches saved, " +
                             std::to_string(s.patches.size()) + " here");
  for (auto& pd : s.patches) {
    std::string name;
    in.read(name);
    if (name != pd.info.spec.name)
      throw std::runtime_error("checkpoint: inlet patch '" + name + "' where '" + pd.info.spec.name + "' is");
    in.read(pd.velocity);
  }
  in.read(s.stats);
  in.read(s.next_output_time);
  s.output_index = in.read<std::int32_t>();
  s.series.load_entries(in);
  if (s.u[0].size() != static_cast<std::size_t>(s.lay.size) || s.p.size() != static_cast<std::size_t>(s.lay.size) ||
      s.p_prev.size() != s.p.size())
    throw std::runtime_error("checkpoint: air field sizes differ");
  // Coefficients follow from eps_next exactly as in the uninterrupted run.
  s.update_pressure_coefficients();
  s.eps_changed = eps_changed;
  s.fill_ghosts(s.u);
  s.update_open_pressure();
  s.fill_pressure_ghosts(s.p);
  s.rate_valid = false;
}

}  // namespace sortsim::cfd
