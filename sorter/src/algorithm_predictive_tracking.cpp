// `predictive_tracking`: the classical state of the art (Pfaff et al. 2015; Maier et al. 2021).
// Each frame: colour segmentation and blob detection -> multitarget tracking (Kalman filters,
// optimal assignment) -> for each confirmed track crossing the prediction line, one
// constant-velocity prediction to the nozzle array (dt = (x_N - x) / vx, y_N = y + vy dt) and,
// if its majority class is a reject class, activations by the shared nozzle rules.
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/tracking/detection.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"
#include "sortsim/tracking/tracker.hpp"

#include <algorithm>
#include <chrono>

namespace sortsim::sorter {

using tracking::DetectionSettings;
using tracking::MultiTargetTracker;
using tracking::ParticleDetector;
using tracking::read_detection;
using tracking::read_tracker;
using tracking::Track;
using tracking::TrackerSettings;
namespace {

using config::Doc;
using config::Range;

struct PredictiveTrackingSettings {
  DetectionSettings detection;
  TrackerSettings tracking;
  double line_to_view_end = 0.01;  // m
  NozzleRules rules;
};

PredictiveTrackingSettings read_predictive_tracking(config::Section s,
                                                    const std::vector<std::string>& classes) {
  PredictiveTrackingSettings o;
  o.detection = read_detection(
      s.section("detection", "Blob detection: segmentation, connected components, splitting."),
      classes);
  o.tracking = read_tracker(
      s.section("tracking", "Multitarget tracking: Kalman filters, association, track scores."));
  o.line_to_view_end = s.get(
      "line_to_view_end", o.line_to_view_end,
      {"m", "The prediction line: a confirmed track is predicted to the nozzle array once, when "
            "its estimate passes this distance upstream of the view's downstream edge. 10 mm keeps "
            "an 8 mm particle whole in the image up to the line, so its last measurements are "
            "unclipped.",
       Range::non_negative()});
  o.rules = read_nozzle_rules(s.section("nozzle_rules", "Nozzle selection and valve timing."));
  return o;
}

class PredictiveTracking final : public SortingAlgorithm {
 public:
  PredictiveTracking(const AlgorithmContext& ctx, const PredictiveTrackingSettings& s)
      : ctx_(ctx),
        s_(s),
        detector_(s.detection, ctx.image),
        tracker_(s.tracking, ctx.image, ctx.machine ? ctx.machine->belt_speed() : 0.0,
                 ctx.frame_interval, int(s.detection.segmentation.classes.size())) {
    if (!ctx_.machine) throw std::invalid_argument("predictive-tracking: no machine in the context");
    if (ctx_.class_names.empty() || ctx_.class_eject.size() != ctx_.class_names.size())
      throw std::invalid_argument("predictive-tracking: the context must name the particle classes "
                                  "and say which are ejected");
    line_x_ = ctx_.image.x_last - s_.line_to_view_end;
  }

  std::vector<Activation> on_frame(const Frame& frame) override {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Activation> out;
    const auto& detections = detector_.detect(frame.rgb);
    const auto t1 = std::chrono::steady_clock::now();
    tracker_.step(frame.time, detections);
    for (Track& t : tracker_.tracks())
      if (t.confirmed && !t.predicted && t.state.x() >= line_x_) predict(t, frame.time, out);
    // A confirmed track that left (or vanished at the exit) before its estimate reached the line,
    // e.g. with a line close to the edge: predict from its last state rather than lose it.
    for (const Track& t : tracker_.ended())
      if (t.confirmed && !t.predicted && tracker_.in_exit_zone(t)) {
        Track copy = t;
        predict(copy, frame.time, out);
      }
    detection_seconds_ += std::chrono::duration<double>(t1 - t0).count();
    activations_ += static_cast<long long>(out.size());
    return out;
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    const auto& st = tracker_.statistics();
    const auto& tm = tracker_.timings();
    const double frames = std::max<long long>(1, st.frames);
    const double timed = std::max<long long>(1, tm.steps);
    return {{"frames", double(st.frames)},
            {"detections_per_frame", double(st.detections) / frames},
            {"tracks_started", double(st.tracks_started)},
            {"tracks_confirmed", double(st.tracks_confirmed)},
            {"tracks_deleted", double(st.tracks_deleted)},
            {"tracks_left_view", double(st.tracks_left_view)},
            {"max_simultaneous_tracks", double(st.max_tracks)},
            {"gated_pairs_per_frame", double(st.gated_pairs) / frames},
            {"assignment_ms_mean", 1e3 * tm.assignment_seconds_total / timed},
            {"assignment_ms_max", 1e3 * tm.assignment_seconds_max},
            {"detection_ms_mean", 1e3 * detection_seconds_ / timed},
            {"blobs_split", double(detector_.blobs_split())},
            {"predictions", double(predictions_)},
            {"reject_predictions", double(reject_predictions_)},
            {"activations", double(activations_)}};
  }

  void save_state(ArchiveWriter& out) const override {
    out.tag("algorithm_predictive_tracking");
    tracker_.save_state(out);
    out.write(predictions_);
    out.write(reject_predictions_);
    out.write(activations_);
  }
  void load_state(ArchiveReader& in) override {
    in.tag("algorithm_predictive_tracking");
    tracker_.load_state(in);
    in.read(predictions_);
    in.read(reject_predictions_);
    in.read(activations_);
  }

 private:
  void predict(Track& t, double now, std::vector<Activation>& out) {
    t.predicted = true;
    NozzlePrediction np;
    if (!predict_to_nozzle_line(*ctx_.machine, now, t.state.x(), t.state.y(), t.state.vx(),
                                t.state.vy(), np.arrival_time, np.y))
      return;
    ++predictions_;
    const int cls = t.majority_class();
    if (cls >= int(ctx_.class_eject.size()) || !ctx_.class_eject[cls]) return;
    ++reject_predictions_;
    np.length = t.length;
    np.width = t.width;
    np.speed = t.state.vx();
    append_activations(*ctx_.machine, s_.rules, np, now, out, nozzles_);
  }

  AlgorithmContext ctx_;
  PredictiveTrackingSettings s_;
  ParticleDetector detector_;
  MultiTargetTracker tracker_;
  double line_x_ = 0.0;
  std::vector<int> nozzles_;
  long long predictions_ = 0, reject_predictions_ = 0, activations_ = 0;
  // Wall-clock timings of this process (not checkpointed).
  double detection_seconds_ = 0.0;
};

const bool registered = AlgorithmRegistry::add(
    {"predictive_tracking", "detection, Kalman filters, optimal assignment, prediction to the nozzles",
     "Pfaff et al. (2015), TrackSort, Proc. IEEE MFI; KIT-ISAS TracksortAlgorithm code",
     [](const AlgorithmContext& ctx, config::Section s) -> std::unique_ptr<SortingAlgorithm> {
       return std::make_unique<PredictiveTracking>(ctx, read_predictive_tracking(s, ctx.class_names));
     },
     [](config::Section s) { read_predictive_tracking(s, {}); }});

}  // namespace
}  // namespace sortsim::sorter
