// Which nozzles fire for a particle predicted at the nozzle array, when and for how long, shared by
// every algorithm so that algorithms differ only in what they know of the particle, not in how they
// blow. The rule is chosen by name (`nozzle_rules.rule` in an algorithm's section):
//
// `kit`, the rules of the KIT lab sorter (the public KIT-ISAS TracksortAlgorithm code):
//  - The nozzle nearest to the predicted cross-belt centre y fires.
//  - Any other nozzle fires when its distance to y is below half the particle width plus half the
//    nozzle pitch (it would otherwise see part of the particle pass unblown).
//  - Duration = ceil(L / length_quantum) * time_quantum + extra_time with L the particle extent
//    along the belt (defaults 4.8 mm, 4.8 ms, 3.3 ms: (ceil(L_mm / 4.8) * 4.8 + 3.3) ms).
// `extent`, tighter: the nozzles whose own strip across the belt (one pitch wide) the particle's
// extent covers by at least min_overlap of the pitch (the nearest always), open for the particle's
// own passage, length / speed, plus `margin` for the valve's rise and fall and the timing error.
//
// `reach`, what a lone particle needs: the nearest nozzle, and the next one only where the particle
// is further from the nearest than the jet's sideways reach for its width (measured, `reach`), open
// for the particle's own passage plus `margin`, as `extent`.
//
// All: the valve window is centred on the predicted arrival of the particle centre at the jet,
// moved earlier by lead_time (to make up for a valve opening delay), and never starts before `now`.
#pragma once

#include "sortsim/core/config.hpp"
#include "sortsim/core/registry.hpp"
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/sorter/machine.hpp"

#include <memory>
#include <string>
#include <vector>

namespace sortsim::sorter {

struct NozzleRules {
  std::string rule = "kit";
  double length_quantum = 0.0048;  // m          (kit)
  double time_quantum = 0.0048;    // s per length quantum (kit)
  double extra_time = 0.0033;      // s          (kit)
  double min_overlap = 0.25;       // of the pitch (extent)
  double margin = 2.0e-3;          // s          (extent, reach)
  // reach: how far to the side of a firing nozzle a particle of this width is still carried
  // (machine_jet_reach in `sortsim validate coupling`), interpolated in the width.
  // Measured 2026-12-24 on the 4 mm grid at the scenarios' steps (Courant 10.5 in sub-steps of 3.5):
  // 2.7 mm for each width (the 2 mm reference grid at Courant 2: 3.5, 2.7 and 2.7 mm). Bisection to
  // 0.8 mm.
  std::vector<double> reach_widths = {0.004, 0.006, 0.008};  // m
  std::vector<double> reach = {0.0027, 0.0027, 0.0027};      // m
  double lead_time = 1.2e-3;       // s: the default valve's opening delay + half its rise
};

// Reads `<s>.rule` (default `default_rule`) and every rule's keys (all are valid whichever rule is
// chosen).
NozzleRules read_nozzle_rules(config::Section s, const std::string& default_rule = "kit");
// The same, from other defaults (an algorithm's own: `defaults.rule` and its values).
NozzleRules read_nozzle_rules(config::Section s, const NozzleRules& defaults);

// Where a valve window's centre lies relative to the predicted arrival of the particle's centre at
// the nozzle line (s): later by the jets' forward lean (the particle meets the blast at
// Machine::jet_crossing_x()), earlier by rules.lead_time (the valve's delay).
double window_centre_offset(const Machine& machine, const NozzleRules& rules);

// The `kit` rule's valve opening duration for a particle of extent `length` along the belt (m).
double activation_duration(const NozzleRules& rules, double length);

// The `kit` rule's nozzles for a particle centred at cross-belt position y with extent `width`
// across the belt, in increasing order, appended to `out` (cleared first).
void select_nozzles(const Machine& machine, double y, double width, std::vector<int>& out);

// A particle predicted at the nozzle line: centre arrival time, cross-belt centre and extents.
struct NozzlePrediction {
  double arrival_time = 0.0;  // s, when the centre crosses x_N
  double y = 0.0;             // m
  double length = 0.0;        // m, along the belt
  double width = 0.0;         // m, across
  double speed = 0.0;         // m/s along the belt at the nozzle line (0: the belt speed)
};

// A nozzle rule: which nozzles fire for a predicted particle, and for how long. Stateless: its
// settings come with each call, so one instance per rule serves every algorithm.
class NozzleRule {
 public:
  virtual ~NozzleRule() = default;
  virtual void select(const Machine& machine, const NozzleRules& rules, const NozzlePrediction& p,
                      std::vector<int>& out) const = 0;
  virtual double duration(const Machine& machine, const NozzleRules& rules,
                          const NozzlePrediction& p) const = 0;
};
struct NozzleRuleKinds {
  static constexpr const char* kind = "nozzle rule";
  using Factory = std::unique_ptr<NozzleRule>();
  using Keys = void(config::Section section, NozzleRules& settings);
};
using NozzleRuleRegistry = Registry<NozzleRuleKinds>;

// The particle's own passage past the jet, length / speed (the belt's when p.speed is 0), plus margin.
double passage_duration(const Machine& machine, const NozzlePrediction& p, double margin);

// Appends the activations for one predicted particle (one per selected nozzle) to `out`.
// `now` is the time of the frame the prediction was made in: no valve is asked to open earlier.
void append_activations(const Machine& machine, const NozzleRules& rules,
                        const NozzlePrediction& p, double now, std::vector<Activation>& out,
                        std::vector<int>& nozzle_buffer);

// Planning around the valves' blocking: a window that would open its nozzle again within
// `blocking_time` after the end of the last window planned on it (last_end, per nozzle, grown as
// needed) starts 0.1 ms inside that one instead, so that the controller joins the two. Updates
// last_end; true when the window was moved.
bool bridge_blocked_window(Activation& a, double blocking_time, std::vector<double>& last_end);

// Constant-velocity prediction to the nozzle line from a state at time t: dt = (x_N - x) / vx,
// y_N = y + vy dt. False when the particle does not move towards the nozzles (vx <= 0).
bool predict_to_nozzle_line(const Machine& machine, double t, double x, double y, double vx,
                            double vy, double& arrival_time, double& y_at_nozzle);

}  // namespace sortsim::sorter
