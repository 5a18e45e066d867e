// `oracle` and `ideal`: know the true particle states (Frame::truth) and fire for every particle of
// a reject class, from the true position, velocity and extent at the frame in which it crosses a line
// just before the nozzles, with the same constant-velocity prediction as predictive tracking.
// `oracle` blows with the tracking's own nozzle rules (kit): it measures those rules with perfect
// knowledge, not the machine's limit; what it misses comes from the rules (blow footprints that
// reach neighbours), the air jets, valve blocking and collisions in flight. `ideal` blows with the
// rule of a lone particle (reach): the fewest nozzles whose jets carry it, for its own passage, and
// plans around the valves' blocking: a window that would open a nozzle again within the blocking
// time of its own last window on it starts inside that one instead, so that the controller joins the
// two (the valve stays open across the gap) rather than dropping the second. What is still lost
// then is the machine's: the jets, the neighbours in a window, collisions in flight.
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"

#include <algorithm>

namespace sortsim::sorter {
namespace {

using config::Doc;
using config::Range;

struct OracleSettings {
  double line_to_nozzle = 0.02;  // m upstream of the nozzle line
  NozzleRules rules;
  bool plan_blocking = false;    // ideal: bridge gaps shorter than the blocking time
};

// ideal's defaults: rule reach with the reach a particle has in the stream rather than alone. With
// the lone particle's (2.7 mm for 4-6 mm wide, machine_jet_reach) 0.09 of the bricks stayed on the
// belt at S2; 1 mm is the smallest TNR >= 0.99 on each of S2's seeds 1-3 (0.5 s of feed: TNR
// 0.991/0.994/0.997, TPR 0.902/0.880/0.903; the trade-off in docs/results.md).
NozzleRules ideal_rules() {
  NozzleRules r;
  r.rule = "reach";
  r.reach = {0.001, 0.001, 0.0};
  return r;
}

OracleSettings read_oracle(config::Section s, const NozzleRules& default_rules, bool plan_blocking) {
  OracleSettings o;
  o.plan_blocking = plan_blocking;
  o.line_to_nozzle = s.get(
      "line_to_nozzle", o.line_to_nozzle,
      {"m", "The prediction is made in the first frame in which a particle's true centre is past "
            "this distance upstream of the nozzle line. 20 mm (5 mm before the belt end at the "
            "default geometry) leaves more than one frame of travel (5.5 mm at 200 fps) to open "
            "the valve in time.",
       Range::positive()});
  o.rules = read_nozzle_rules(s.section("nozzle_rules", "Nozzle selection and valve timing."),
                              default_rules);
  return o;
}

class Oracle final : public SortingAlgorithm {
 public:
  Oracle(const AlgorithmContext& ctx, const OracleSettings& s) : ctx_(ctx), s_(s) {
    if (!ctx_.machine) throw std::invalid_argument("oracle: no machine in the context");
    line_x_ = ctx_.machine->nozzle_line_x() - s_.line_to_nozzle;
  }
  bool needs_truth() const override { return true; }

  std::vector<Activation> on_frame(const Frame& frame) override {
    if (!frame.truth) throw std::invalid_argument("oracle: the frame carries no true particle states");
    std::vector<Activation> out;
    upstream_now_.clear();
    // Only particles above the nozzle exits count: on the belt or just leaving it, not in a hopper.
    const double z_min = ctx_.machine->spec().nozzles.z;
    for (const TrueParticle& p : *frame.truth) {
      if (p.position.z() < z_min) continue;
      if (p.position.x() < line_x_) {
        upstream_now_.push_back(p.id);
        continue;
      }
      // Past the line now: fire once, in the frame after it was last seen upstream.
      if (!std::binary_search(upstream_before_.begin(), upstream_before_.end(), p.id)) continue;
      ++crossed_;
      if (!p.eject) continue;
      NozzlePrediction np;
      if (!predict_to_nozzle_line(*ctx_.machine, frame.time, p.position.x(), p.position.y(),
                                  p.velocity.x(), p.velocity.y(), np.arrival_time, np.y))
        continue;
      np.length = p.extent_hi.x() - p.extent_lo.x();
      np.width = p.extent_hi.y() - p.extent_lo.y();
      np.speed = p.velocity.x();
      const std::size_t before = out.size();
      append_activations(*ctx_.machine, s_.rules, np, frame.time, out, nozzles_);
      if (out.size() > before) ++fired_;
      if (s_.plan_blocking) bridge_blocked_windows(out, before);
    }
    std::sort(upstream_now_.begin(), upstream_now_.end());
    upstream_before_.swap(upstream_now_);
    activations_ += static_cast<long long>(out.size());
    ++frames_;
    return out;
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    std::vector<std::pair<std::string, double>> s = {{"frames", double(frames_)},
                                                     {"particles_crossed", double(crossed_)},
                                                     {"particles_fired", double(fired_)},
                                                     {"activations", double(activations_)}};
    if (s_.plan_blocking) s.push_back({"windows_bridged", double(bridged_)});
    return s;
  }
  void save_state(ArchiveWriter& out) const override {
    out.tag("algorithm_oracle 2");
    out.write(upstream_before_);
    out.write(frames_);
    out.write(crossed_);
    out.write(fired_);
    out.write(activations_);
    out.write(last_end_);
    out.write(bridged_);
  }
  void load_state(ArchiveReader& in) override {
    in.tag("algorithm_oracle 2");
    in.read(upstream_before_);
    in.read(frames_);
    in.read(crossed_);
    in.read(fired_);
    in.read(activations_);
    in.read(last_end_);
    in.read(bridged_);
  }

 private:
  AlgorithmContext ctx_;
  OracleSettings s_;
  double line_x_ = 0.0;
  std::vector<long long> upstream_before_, upstream_now_;  // sorted ids upstream of the line
  std::vector<int> nozzles_;
  long long frames_ = 0, crossed_ = 0, fired_ = 0, activations_ = 0, bridged_ = 0;
  std::vector<double> last_end_;  // per nozzle: end of the last window planned on it (s)

  // The windows out[from...] of one particle: one that would reopen its nozzle within the blocking
  // time after the last window on it starts 0.1 ms inside that window (the controller joins
  // overlapping commands); under command_rule drop, which drops those too, nothing is bridged.
  void bridge_blocked_windows(std::vector<Activation>& out, std::size_t from) {
    const double blocking = ctx_.blocking_time;
    if (!(blocking > 0.0) || !ctx_.overlap_joins) return;
    for (std::size_t i = from; i < out.size(); ++i)
      if (bridge_blocked_window(out[i], blocking, last_end_)) ++bridged_;
  }
};

const bool registered =
    AlgorithmRegistry::add(
        {"oracle", "the tracking's nozzle rules (kit) fed with the true particle states", "",
         [](const AlgorithmContext& ctx, config::Section s) -> std::unique_ptr<SortingAlgorithm> {
           return std::make_unique<Oracle>(ctx, read_oracle(s, NozzleRules{}, false));
         },
         [](config::Section s) { read_oracle(s, NozzleRules{}, false); }}) &&
    // The same true states, with the nozzle rule of a lone particle: the fewest nozzles whose jets
    // carry it, for its own passage, planned around the valves' blocking (what any algorithm could
    // ask of these jets and valves).
    AlgorithmRegistry::add(
        {"ideal",
         "true particle states, the fewest nozzles whose jets carry each (rule reach), windows "
         "planned around the valves' blocking",
         "",
         [](const AlgorithmContext& ctx, config::Section s) -> std::unique_ptr<SortingAlgorithm> {
           return std::make_unique<Oracle>(ctx, read_oracle(s, ideal_rules(), true));
         },
         [](config::Section s) { read_oracle(s, ideal_rules(), true); }});

}  // namespace
}  // namespace sortsim::sorter
