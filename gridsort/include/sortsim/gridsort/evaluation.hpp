// Offline evaluation of a GridSort model on a data set split (paper, Sec. 6.1): the pixel-wise
// confusion matrix of the forecast against the target, printed like the paper's Table 1, as JSON,
// and a few PNGs of inputs, forecast and truth side by side.
#pragma once

#include "sortsim/gridsort/dataset.hpp"
#include "sortsim/gridsort/model.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace sortsim::gridsort {

// counts[actual][predicted] over map values (0 background, 1 + class index).
struct Confusion {
  std::vector<std::string> labels;  // per map value
  std::vector<int> eject;           // per map value: 1 for classes to eject
  std::vector<std::vector<long long>> counts;
  static Confusion for_classes(const std::vector<std::string>& class_names,
                               const std::vector<bool>& class_eject);
  void add(const cv::Mat& truth, const cv::Mat& forecast);
  long long total() const;
  double class_accuracy(int value) const;  // share of that class's pixels predicted as it
  double pixel_accuracy() const;
  double mean_class_accuracy() const;      // over the classes present
  // Rows: actual, columns: predicted, each row normalised; classes to eject first, then the others,
  // background last (the order of the paper's Table 1: BR, SL, BG).
  std::string table() const;
  std::string json() const;
};

struct EvaluateOptions {
  std::string model_path, data_dir, out_dir;
  std::string mode;        // "window" | "streaming"; empty: what the model was trained for
  Split split = Split::test;
  int images = 8;          // PNGs of inputs, forecast and truth
  int threads = 0;
  std::string device = "cpu";
  Precision precision = Precision::float32;  // sortsim evaluate: --precision, default auto
  long long max_frames = 0;  // forecasts scored (0: the whole split)
  bool force = false;        // write into a non-empty out_dir
};

struct EvaluateReport {
  Confusion confusion;
  RunMode mode = RunMode::window;
  long long forecasts = 0;
  double ms_per_frame = 0.0;  // network time per frame (push) on this machine
  std::string json;           // what confusion.json holds
};

// The model forecasts every frame of each contiguous run of the split in turn, as in the loop
// (window: from N frames on; streaming: state carried from the run's start, scored after the
// warm-up), at the target part's native size. `on_forecast(last_input_position, runner)` sees each.
Confusion evaluate_split(const Model& model, const Dataset& data, Split split, RunMode mode,
                         int threads, long long max_frames, double* ms_per_frame = nullptr,
                         const std::function<void(int, const ForecastRunner&)>& on_forecast = {},
                         Precision precision = Precision::float32);

// Checks that the model fits the data set (image, split, classes, N, P); throws
// std::invalid_argument saying what differs.
void check_model_fits_data(const ModelInfo& model, const DatasetInfo& data);

EvaluateReport evaluate(const EvaluateOptions& options);

// A colour for each map value (background dark, brick red, sand-lime light grey, others distinct),
// RGB.
cv::Vec3b class_colour(int value, const std::vector<std::string>& class_names);
// Side by side: left the input part, gap and true target; right the same with the forecast.
cv::Mat side_by_side(const cv::Mat& input_rgb, const SplitRows& rows, const cv::Mat& truth,
                     const cv::Mat& forecast, const std::vector<std::string>& class_names);

}  // namespace sortsim::gridsort
