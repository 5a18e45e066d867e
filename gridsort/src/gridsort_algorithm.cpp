// The `gridsort` sorting algorithm: every camera frame's input part goes to the ConvLSTM, whose
// forecast of the scene at the nozzle array P frames ahead becomes nozzle activations.
#include "sortsim/core/progress.hpp"
#include "sortsim/gridsort/deployment.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace sortsim::gridsort {
namespace {

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", 1e3 * m);
  return b;
}

class GridsortAlgorithm : public sorter::SortingAlgorithm {
 public:
  GridsortAlgorithm(const sorter::AlgorithmContext& ctx, config::Section s) {
    if (!ctx.machine) throw std::logic_error("gridsort: no machine in the algorithm context");
    GridsortSettings g = read_gridsort_settings(s, ctx.class_names);
    const std::string path = resolve_model_path(g.model, ctx.scenario_dir);
    if (path.empty())
      s.fail("model",
             "a GridSort model file (make one with `sortsim dataset SCENARIO --out DATA` and "
             "`sortsim train --data DATA --out MODEL`; see models/README.md)",
             "'" + g.model + "', which is neither in '" + ctx.scenario_dir + "' nor in '" +
                 models_dir() + "'");
    Model model = [&] {
      try {
        check_device(g.device);
        return Model::load(path, g.device);
      } catch (const std::exception& e) {
        s.fail("model", "a loadable GridSort model", e.what());
      }
    }();
    const ModelGeometry& t = model.info().geometry;
    const std::string mismatch = camera_mismatch(t, ctx.image, ctx.frame_interval, ctx.class_names);
    if (!mismatch.empty())
      s.fail("model", "a model trained for this scenario's camera and classes",
             "'" + path + "', which differs in:" + mismatch +
                 "\n  (train one on this camera: sortsim dataset + sortsim train)");
    const double v_belt = ctx.machine->belt_speed();
    const double lead = g.follow_belt_speed ? speed_lead(t, v_belt, ctx.frame_interval) : 0.0;
    if (const std::string k = kinematics_mismatch(t, v_belt, ctx.mass_flow); !k.empty())
      warn("gridsort: '" + path + "' was trained on another feed than this scenario's:" + k +
           (lead != 0.0 ? "\n  the activation times are corrected for the belt speed "
                          "(algorithm.gridsort.follow_belt_speed)"
                        : "") +
           "\n  (train on this feed, or on several: sortsim dataset + sortsim train)");
    if (t.mass_flow <= 0.0)
      info("gridsort: the model does not record the mass flow it was trained at (made before "
           "2026-12-23); the load is not checked");
    // Paper, Sec. 5.1: the live view is cut to the trained input part and shifted so that the
    // virtual nozzle line of training coincides with the real one.
    try {
      rows_ = deployment_rows(ctx.image, t.rows.input_rows(), t.input_end_to_nozzle_m(),
                              ctx.machine->nozzle_line_x());
    } catch (const std::invalid_argument& e) {
      s.fail("model", "a model whose input part fits this camera's frame", e.what());
    }
    if (rows_.clamped)
      warn("gridsort: the trained input part does not fit the live frame at the nozzle distance "
           "it was trained for; it is moved by " + mm(rows_.shift_m) +
           " mm and the activation times corrected for it");
    const Precision precision = precision_from_name(g.precision);
    info("gridsort: " + path + " (" + model.info().spec.preset + ", " +
         std::to_string(model.parameter_count()) + " parameters, " + precision_name(precision) +
         "); input part = rows [" +
         std::to_string(rows_.input_begin) + ", " + std::to_string(rows_.input_end) +
         ") of the live frame, x from " + mm(ctx.image.x_of_row(rows_.input_begin)) + " to " +
         mm(ctx.image.x_of_row(rows_.input_end)) + " mm (nozzle line at " +
         mm(ctx.machine->nozzle_line_x()) + " mm, " + mm(t.input_end_to_nozzle_m()) +
         " mm downstream of the input part as in training; shift " + mm(rows_.shift_m) + " mm)");

    const RunMode mode = g.mode == "model" ? model.info().trained_for : run_mode(g.mode);
    if (mode != model.info().trained_for)
      warn(std::string("gridsort: running a model trained for ") +
           run_mode_name(model.info().trained_for) + " in " + run_mode_name(mode) + " mode");
    const ForecastGeometry fg = forecast_geometry(
        t, rows_, ctx.image, g.output_height_px, g.output_width_px,
        g.average_speed > 0 ? g.average_speed : v_belt, ctx.frame_interval, lead);
    for (std::size_t c = 0; c < ctx.class_eject.size(); ++c)
      if (ctx.class_eject[c]) g.activation.eject_values.push_back(static_cast<std::uint8_t>(c + 1));
    eject_probability_ = g.eject_probability;
    eject_values_ = g.activation.eject_values;
    if (precision == Precision::bfloat16 && !cpu_has_native_bfloat16())
      warn("gridsort: precision bfloat16 on a CPU without AVX512-BF16: oneDNN emulates it, "
           "likely slower than float32");
    runner_ = std::make_unique<ForecastRunner>(model, mode, fg.height_px, fg.width_px, g.threads,
                                               precision);
    // A sorter runs its network before the material arrives: the first calls build LibTorch's
    // kernels and buffers (tens of ms each), which no camera frame waits for on a real machine.
    // A throwaway runner on blank frames, so the run's own state and results are untouched.
    {
      const auto t0 = std::chrono::steady_clock::now();
      ForecastRunner warm(model, mode, fg.height_px, fg.width_px, g.threads, precision);
      const cv::Mat blank = cv::Mat::zeros(rows_.input_end - rows_.input_begin, ctx.image.width_px, CV_8UC3);
      for (int i = 0; i < model.info().warmup_frames + 3; ++i) warm.push(blank);
      warmup_seconds_ = wall_seconds_since(t0);
    }
    extractor_ = std::make_unique<ActivationExtractor>(fg, g.activation, *ctx.machine);
  }

  std::vector<sorter::Activation> on_frame(const sorter::Frame& frame) override {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ready = runner_->push(frame.rgb.rowRange(rows_.input_begin, rows_.input_end));
    network_seconds_ += wall_seconds_since(t0);
    ++frames_;
    if (!ready) return {};
    ++forecasts_;
    auto acts = extractor_->extract(eject_map(), frame.time);
    for (const auto& b : extractor_->boxes()) boxes_emitted_ += b.emitted ? 1 : 0;
    activations_ += static_cast<long long>(acts.size());
    return acts;
  }

  // The class map the activations are taken from: the forecast's, or with eject_probability the
  // pixels of classes to eject kept only where that class is at least that likely.
  const cv::Mat& eject_map() {
    if (eject_probability_ <= 0.0) return runner_->class_map();
    keep_likely_ejects(runner_->class_map(), runner_->probabilities(), eject_values_,
                       eject_probability_, filtered_);
    return filtered_;
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    return {{"frames", static_cast<double>(frames_)},
            {"forecasts", static_cast<double>(forecasts_)},
            {"boxes_acted_on", static_cast<double>(boxes_emitted_)},
            {"boxes_seen_again", static_cast<double>(extractor_->suppressed())},
            {"activations", static_cast<double>(activations_)},
            {"network_ms_per_frame", frames_ ? 1e3 * network_seconds_ / frames_ : 0.0},
            {"network_warmup_ms", 1e3 * warmup_seconds_},
            {"network_bfloat16", runner_->precision() == Precision::bfloat16 ? 1.0 : 0.0}};
  }

  void save_state(ArchiveWriter& out) const override {
    out.tag("gridsort");
    runner_->save_state(out);
    extractor_->save_state(out);
    out.write(frames_);
    out.write(forecasts_);
    out.write(boxes_emitted_);
    out.write(activations_);
  }

  void load_state(ArchiveReader& in) override {
    in.tag("gridsort");
    runner_->load_state(in);
    extractor_->load_state(in);
    in.read(frames_);
    in.read(forecasts_);
    in.read(boxes_emitted_);
    in.read(activations_);
  }

 private:
  DeploymentRows rows_;
  std::unique_ptr<ForecastRunner> runner_;
  double eject_probability_ = 0.0;
  std::vector<std::uint8_t> eject_values_;
  cv::Mat filtered_;
  std::unique_ptr<ActivationExtractor> extractor_;
  long long frames_ = 0, forecasts_ = 0, boxes_emitted_ = 0, activations_ = 0;
  double network_seconds_ = 0.0;  // wall time: reported, never part of the state's results
  double warmup_seconds_ = 0.0;   // the same: the throwaway runs before the first frame
};

const bool registered = sorter::AlgorithmRegistry::add(
    {"gridsort", "a ConvLSTM forecast of the segmented scene at the nozzle array",
     "Reith-Braun et al. (2023), GridSort, IFAC-PapersOnLine 56(2)",
     [](const sorter::AlgorithmContext& ctx, config::Section s) -> std::unique_ptr<sorter::SortingAlgorithm> {
       return std::make_unique<GridsortAlgorithm>(ctx, s);
     },
     [](config::Section s) {
       // Marks (or documents) every key. The class names are not known here: take those the
       // segmentation names, so their colour ranges count as read.
       std::vector<std::string> names{"<class name>"};
       if (!s.documenting()) {
         names.clear();
         for (auto& entry : s.section("segmentation", "").named_sections("classes", "", ""))
           names.push_back(entry.first);
       }
       read_gridsort_settings(s, names);
     }});

}  // namespace
}  // namespace sortsim::gridsort
