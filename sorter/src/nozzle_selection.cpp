#include "sortsim/sorter/nozzle_selection.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

namespace sortsim::sorter {

using config::Doc;
using config::Range;

NozzleRules read_nozzle_rules(config::Section s, const std::string& default_rule) {
  NozzleRules r;
  r.rule = default_rule;
  return read_nozzle_rules(s, r);
}

NozzleRules read_nozzle_rules(config::Section s, const NozzleRules& defaults) {
  NozzleRules r = defaults;
  r.rule = s.choice("rule", r.rule, NozzleRuleRegistry::names(),
                    {"", "Which nozzles fire for a predicted particle and for how long (the rules are "
                         "listed under Names chosen in scenarios)."});
  for (const auto& name : NozzleRuleRegistry::names()) NozzleRuleRegistry::get(name).keys(s, r);
  r.lead_time = s.get("lead_time", r.lead_time,
                      {"s", "The valve window is moved this much earlier than the predicted arrival "
                            "at the jet (compensates the valve: default opening delay 1 ms plus half "
                            "its 0.4 ms rise; 0: centred on the arrival).",
                       Range::any()});
  return r;
}

namespace {
// One instance per rule, made on first use (the rules are stateless).
const NozzleRule& nozzle_rule(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<NozzleRule>> made;
  std::lock_guard<std::mutex> lock(mutex);
  auto& r = made[canonical_name(name)];
  if (!r) r = NozzleRuleRegistry::create(name);
  return *r;
}
}  // namespace

double passage_duration(const Machine& machine, const NozzlePrediction& p, double margin) {
  const double v = p.speed > 0.0 ? p.speed : machine.belt_speed();
  return std::max(0.0, p.length) / v + margin;
}

double window_centre_offset(const Machine& machine, const NozzleRules& rules) {
  return (machine.jet_crossing_x() - machine.nozzle_line_x()) / machine.belt_speed() - rules.lead_time;
}

void append_activations(const Machine& machine, const NozzleRules& rules,
                        const NozzlePrediction& p, double now, std::vector<Activation>& out,
                        std::vector<int>& nozzle_buffer) {
  const NozzleRule& rule = nozzle_rule(rules.rule);
  const double duration = rule.duration(machine, rules, p);
  double start = p.arrival_time + window_centre_offset(machine, rules) - 0.5 * duration;
  double length = duration;
  if (start < now) {  // too late to open early: open now, keep the planned closing time
    length = std::max(0.0, start + duration - now);
    start = now;
  }
  if (length <= 0.0) return;
  rule.select(machine, rules, p, nozzle_buffer);
  for (int n : nozzle_buffer) out.push_back(Activation{n, start, length});
}

bool predict_to_nozzle_line(const Machine& machine, double t, double x, double y, double vx,
                            double vy, double& arrival_time, double& y_at_nozzle) {
  if (!(vx > 0.0)) return false;
  const double dt = (machine.nozzle_line_x() - x) / vx;
  arrival_time = t + dt;
  y_at_nozzle = y + vy * dt;
  return true;
}

bool bridge_blocked_window(Activation& a, double blocking_time, std::vector<double>& last_end) {
  constexpr double overlap = 1e-4;  // s: enough for the controller to see an overlap
  if (static_cast<std::size_t>(a.nozzle) >= last_end.size()) last_end.resize(a.nozzle + 1, -1e30);
  double& last = last_end[a.nozzle];
  const double end = a.start_time + a.duration;
  const bool moved = a.start_time > last && a.start_time < last + blocking_time;
  if (moved) {
    a.start_time = last - overlap;
    a.duration = end - a.start_time;
  }
  last = std::max(last, end);
  return moved;
}

}  // namespace sortsim::sorter
