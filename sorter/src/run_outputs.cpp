#include "run_outputs.hpp"

#include "sortsim/core/config.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/analysis/paired_statistics.hpp"

#include <cmath>
#include <sstream>

namespace sortsim::sorter {

namespace {
std::string num(double x) { return config::format_double(x); }
}  // namespace

RunRecorder::RunRecorder(const Simulation& sim) { next_trajectory_ = 0.0; (void)sim; }

void RunRecorder::sample(const Simulation& sim) {
  const dem::World& w = sim.world();
  // The decision is read where the particle meets the jets (past the nozzle line: they lean forward).
  const double x_n = sim.machine().jet_crossing_x();
  const double t = w.time();
  const auto& out = sim.settings().output;
  const bool take_trajectory = t >= next_trajectory_;
  if (take_trajectory) next_trajectory_ = t + out.trajectory_interval - 1e-12;
  const std::size_t records = w.records().size();
  if (last_x_.size() < records) {
    last_x_.resize(records, -1e30);
    crossings_.resize(records);
  }
  const std::size_t n = w.particle_count();
  for (std::size_t i = 0; i < n; ++i) {
    const dem::ParticleState p = w.particle(i);
    if (p.fate != dem::Fate::InFlight) continue;
    const double x = p.position.x();
    double& last = last_x_[p.id];
    Crossing& c = crossings_[p.id];
    if (c.time < 0.0 && last < x_n && x >= x_n) {
      c.time = t;
      c.y = p.position.y();
      c.opening = sim.valves().opening(sim.machine().nearest_nozzle(c.y));
    }
    last = x;
    if (take_trajectory && p.id % static_cast<std::uint64_t>(out.trajectory_every) == 0 &&
        x > sim.machine().belt_end_x() - 0.02)
      trajectories_.push_back({p.id, p.class_index, t, x, p.position.y(), p.position.z()});
  }
}

void RunRecorder::command(double now, const Activation& a, coupling::CommandStatus status) {
  commands_.push_back({now, a.nozzle, a.start_time, a.duration, static_cast<std::uint8_t>(status)});
}

void RunRecorder::save_state(ArchiveWriter& out) const {
  out.tag("recorder");
  out.write(last_x_);
  out.write(crossings_);
  out.write(commands_);
  out.write(trajectories_);
  out.write(next_trajectory_);
}

void RunRecorder::load_state(ArchiveReader& in) {
  in.tag("recorder");
  in.read(last_x_);
  in.read(crossings_);
  in.read(commands_);
  in.read(trajectories_);
  in.read(next_trajectory_);
}

namespace {
std::string fate_of(const dem::World& w, const dem::ParticleRecord& r) {
  switch (r.fate) {
    case dem::Fate::Absorbed: return w.hopper_names().at(r.hopper);
    case dem::Fate::Lost: return "lost";
    default: return "in_flight";
  }
}
}  // namespace

void RunRecorder::write_particles_csv(const Simulation& sim, const std::string& path) const {
  const dem::World& w = sim.world();
  const auto& names = sim.settings().class_names;
  const auto& eject = sim.settings().class_eject;
  io::write_file_atomic(path, [&](std::ostream& o) {
    o << "id,class,eject,mass_kg,diameter_m,inserted_s,fate,fate_s,crossing_s,crossing_y_m,"
         "decision\n";
    for (const auto& r : w.records()) {
      const Crossing c = r.id < crossings_.size() ? crossings_[r.id] : Crossing{};
      o << r.id << ',' << names[r.class_index] << ',' << (eject[r.class_index] ? 1 : 0) << ','
        << num(r.mass) << ',' << num(r.equivalent_diameter) << ',' << num(r.inserted_at) << ','
        << fate_of(w, r) << ',' << (r.fate_time >= 0 ? num(r.fate_time) : "") << ','
        << (c.time >= 0 ? num(c.time) : "") << ',' << (c.time >= 0 ? num(c.y) : "") << ','
        << (c.time < 0 ? "" : (c.opening >= 0.5 ? "fired" : "not_fired")) << '\n';
    }
  });
}

void RunRecorder::write_activations_csv(const std::string& path) const {
  io::write_file_atomic(path, [&](std::ostream& o) {
    o << "issued_s,nozzle,start_s,duration_s,status\n";
    for (const auto& c : commands_)
      o << num(c.issued) << ',' << c.nozzle << ',' << num(c.start) << ',' << num(c.duration) << ','
        << coupling::to_string(static_cast<coupling::CommandStatus>(c.status)) << '\n';
  });
}

void RunRecorder::write_trajectories_csv(const std::string& path,
                                         const std::vector<std::string>& names) const {
  io::write_file_atomic(path, [&](std::ostream& o) {
    o << "id,class,t_s,x_m,y_m,z_m\n";
    for (const auto& s : trajectories_)
      o << s.id << ',' << names[s.class_index] << ',' << num(s.t) << ',' << num(s.x) << ','
        << num(s.y) << ',' << num(s.z) << '\n';
  });
}

nlohmann::ordered_json RunRecorder::missed_ejections(const Simulation& sim) const {
  // Why particles of a class to eject reached the accept hopper, read from the commands and the
  // crossings: whether the machine failed them (its nearest valve was open as they crossed the jets
  // but did not carry them; the valve rule dropped the command that would have covered them) or
  // the algorithm did (a command on their nozzle, but mistimed; only a neighbour fired; no command).
  // A command covers a crossing that falls within its window moved by the valve's opening delay;
  // "mistimed": within one camera frame of that window.
  const dem::World& w = sim.world();
  const auto& eject = sim.settings().class_eject;
  const double delay = sim.controller().settings().opening_delay;
  const double near = sim.frame_interval();
  std::vector<std::vector<const CommandRecord*>> by_nozzle(sim.controller().nozzle_count());
  for (const auto& c : commands_)
    if (c.nozzle >= 0 && c.nozzle < static_cast<int>(by_nozzle.size()))
      by_nozzle[c.nozzle].push_back(&c);
  auto covered = [&](int nozzle, double t, double tol, bool dropped) {
    if (nozzle < 0 || nozzle >= static_cast<int>(by_nozzle.size())) return false;
    for (const CommandRecord* c : by_nozzle[nozzle]) {
      const auto st = static_cast<coupling::CommandStatus>(c->status);
      const bool was_dropped = st == coupling::CommandStatus::blocked ||
                               st == coupling::CommandStatus::late ||
                               st == coupling::CommandStatus::invalid;
      if (was_dropped != dropped) continue;
      if (t >= c->start + delay - tol && t <= c->start + c->duration + delay + tol) return true;
    }
    return false;
  };
  long long total = 0, not_carried = 0, dropped = 0, mistimed = 0, neighbour = 0, none = 0,
            not_crossed = 0;
  for (const auto& r : w.records()) {
    if (!eject[r.class_index] || r.fate != dem::Fate::Absorbed ||
        w.hopper_names().at(r.hopper) != Machine::accept_hopper)
      continue;
    ++total;
    const Crossing c = r.id < crossings_.size() ? crossings_[r.id] : Crossing{};
    if (c.time < 0.0) {
      ++not_crossed;
      continue;
    }
    const int k = sim.machine().nearest_nozzle(c.y);
    if (c.opening >= 0.5)
      ++not_carried;
    else if (covered(k, c.time, 0.0, true))
      ++dropped;
    else if (covered(k, c.time, near, false))
      ++mistimed;
    else if (covered(k - 1, c.time, 0.0, false) || covered(k + 1, c.time, 0.0, false))
      ++neighbour;
    else
      ++none;
  }
  nlohmann::ordered_json m;
  m["particles"] = total;
  m["valve_open_not_carried"] = not_carried;
  m["command_dropped_by_valve_rule"] = dropped;
  m["command_mistimed"] = mistimed;
  m["only_neighbour_fired"] = neighbour;
  m["no_command"] = none;
  m["never_crossed_nozzle_line"] = not_crossed;
  return m;
}

nlohmann::ordered_json RunRecorder::evaluation(const Simulation& sim) const {
  // Positive = a particle that should NOT be ejected (paper, Sec. 6.2).
  struct Tally {
    long long tp = 0, fn = 0, tn = 0, fp = 0, lost = 0, in_flight = 0, particles = 0;
  };
  Tally all, steady;
  const dem::World& w = sim.world();
  const auto& eject = sim.settings().class_eject;
  const auto& window = sim.settings().output.steady_window;
  for (const auto& r : w.records()) {
    const std::string fate = fate_of(w, r);
    const bool negative = eject[r.class_index];
    const bool in_window = window.size() == 2 && r.inserted_at >= window[0] && r.inserted_at < window[1];
    for (Tally* t : {&all, &steady}) {
      if (t == &steady && !in_window) continue;
      ++t->particles;
      if (fate == Machine::accept_hopper) {
        (negative ? t->fp : t->tp)++;
      } else if (fate == Machine::reject_hopper) {
        (negative ? t->tn : t->fn)++;
      } else if (fate == "lost") {
        ++t->lost;
      } else {
        ++t->in_flight;
      }
    }
  }
  auto rate = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); };
  auto rates = [&](const Tally& t, nlohmann::ordered_json& j) {
    const analysis::RateInterval tnr = analysis::wilson_interval(t.tn, t.tn + t.fp);
    const analysis::RateInterval tpr = analysis::wilson_interval(t.tp, t.tp + t.fn);
    j["counts"] = {{"tp", t.tp}, {"fn", t.fn}, {"tn", t.tn}, {"fp", t.fp}, {"lost", t.lost + t.in_flight}};
    j["tnr"] = rate(tnr.rate);
    j["tpr"] = rate(tpr.rate);
    j["tnr_ci95"] = {rate(tnr.lo), rate(tnr.hi)};
    j["tpr_ci95"] = {rate(tpr.lo), rate(tpr.hi)};
  };
  nlohmann::ordered_json j;
  rates(all, j);
  j["missed_ejections"] = missed_ejections(sim);
  j["in_flight_at_end"] = all.in_flight;
  j["particles_inserted"] = static_cast<long long>(w.records().size());
  if (window.size() == 2) {
    nlohmann::ordered_json st;
    st["window_s"] = {window[0], window[1]};
    st["particles"] = steady.particles;
    rates(steady, st);
    j["steady"] = st;
  }
  return j;
}

}  // namespace sortsim::sorter
