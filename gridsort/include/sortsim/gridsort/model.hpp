// The GridSort network (paper, Sec. 3.1): an encoder CNN compresses each standardised input frame, a
// stack of ConvLSTM layers carries the motion, a decoder CNN and a 1x1 convolution with softmax give
// the class probabilities of the scene at the (virtual) nozzle array P frames ahead.
//
// This header holds no LibTorch type: the network lives behind Model's pointer to implementation.
//
//   gridsort::Model m = gridsort::Model::load("models/gridsort-fast-streaming.model");
//   gridsort::ForecastRunner run(m, gridsort::RunMode::streaming, 49, 408);
//   for (each frame) if (run.push(input_part_rgb)) use(run.class_map());
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/gridsort/dataset.hpp"
#include "sortsim/gridsort/image_split.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sortsim::gridsort {

// One convolution: "same" padding, so a layer changes the size only by its stride. In the encoder a
// stride divides the size (Conv2d); in the decoder it multiplies it (ConvTranspose2d; Conv2d at
// stride 1). Every layer but the last 1x1 is followed by a ReLU.
struct LayerSpec {
  int out_channels = 0;
  int kernel = 3;
  int stride_rows = 1;
  int stride_cols = 1;
};

struct ModelSpec {
  std::string preset;
  int input_height_px = 0, input_width_px = 0;  // the network's input (resized input part)
  int input_channels = 3;                       // RGB
  std::vector<LayerSpec> encoder;
  int lstm_layers = 0, lstm_filters = 0, lstm_kernel = 0;
  std::vector<LayerSpec> decoder;
  int output_height_px = 0, output_width_px = 0;  // the network's output (before H_out x W_out)
  int classes = 3;                                // background + particle classes
};

// "paper": the paper's model, 132x408 -> 11x34x64 -> 4 ConvLSTM (5x5, 64) -> 88x408, 3,362,435
//   parameters with 3 classes (the encoder/decoder channels are not given in the paper; ours are the
//   one all-5x5 layout that gives its count exactly, see model_presets.cpp).
// "fast": sized for a 2-core CPU (half the resolution, two 32-filter ConvLSTM layers).
// Throws std::invalid_argument listing the valid names.
ModelSpec model_preset(const std::string& name, int classes = 3);
std::vector<std::string> model_preset_names();

// Feature map size after the encoder, and the decoder's output size; throws std::invalid_argument
// when the spec is inconsistent (a decoder that does not reach the output size, say).
struct SpecShapes {
  int feature_height = 0, feature_width = 0, feature_channels = 0;
  int decoder_height = 0, decoder_width = 0;
};
SpecShapes spec_shapes(const ModelSpec& spec);
// Trainable parameters, counted from the spec (equals what the built network holds).
long long parameter_count(const ModelSpec& spec);
long long lstm_parameter_count(const ModelSpec& spec);
// A table of the layers with their output shapes and parameter counts.
std::string describe(const ModelSpec& spec);

// What a model was trained on: what it expects of the camera to be used.
struct ModelGeometry {
  ImageGeometry image;  // the training camera's full image
  ImageSplit image_split;
  SplitRows rows;
  int input_frames = 10;    // N
  int horizon_frames = 10;  // P
  double frame_interval = 0.0;  // s
  double belt_speed = 0.0;      // m/s
  double mass_flow = 0.0;       // kg/s of the training feed (0: unknown, models before 2026-12-23)
  // kg/s: the lowest and highest feed the weights were trained on, through every --init before
  // (both mass_flow where a model records no range).
  double mass_flow_min = 0.0, mass_flow_max = 0.0;
  std::vector<std::string> class_names;
  std::vector<bool> class_eject;
  Standardisation standardisation;
  // Distance from the input part's downstream edge to the virtual nozzle line (m).
  double input_end_to_nozzle_m() const {
    return (rows.virtual_nozzle_row() - rows.input_end) * image.pixel_along();
  }
};
ModelGeometry model_geometry(const DatasetInfo& data);

enum class RunMode { window, streaming };
RunMode run_mode(const std::string& name);  // "window" | "streaming"; throws otherwise
const char* run_mode_name(RunMode m);

struct ModelInfo {
  ModelSpec spec;
  ModelGeometry geometry;
  RunMode trained_for = RunMode::window;
  int warmup_frames = 10;       // streaming: frames before the first forecast is used
  std::string training_json = "{}";  // how it was trained (data, epochs, seed, final accuracy)
};

// "cpu" or "cuda"; throws std::invalid_argument with the reason when CUDA is asked for but the
// LibTorch at hand has none (Debian's libtorch-dev is built without CUDA).
std::string check_device(const std::string& device);
bool cuda_available();

class Model {
 public:
  // Fresh weights from torch::manual_seed(seed).
  static Model create(const ModelInfo& info, std::uint64_t seed, const std::string& device = "cpu");
  // Throws std::runtime_error naming the file: not a model, truncated, weights not matching.
  static Model load(const std::string& path, const std::string& device = "cpu");
  void save(const std::string& path) const;  // atomically

  const ModelInfo& info() const;
  void set_info(const ModelInfo& info);  // metadata only; the spec must not change
  long long parameter_count() const;     // counted on the network itself
  const std::string& device() const;
  // Every weight, flattened in registration order (tests compare models with it).
  std::vector<float> flat_parameters() const;

  struct Impl;
  std::shared_ptr<Impl> impl() const { return impl_; }

 private:
  explicit Model(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

// The training path's forward pass over a whole sequence of input parts (trained rows x width,
// RGB) from zero state, batched as in training: the class probabilities (CV_32FC(classes), the
// network's output size) after every frame from `first_output` (0-based) on. Tests compare the
// frame-by-frame runner with it.
std::vector<cv::Mat> sequence_probabilities(const Model& model, const std::vector<cv::Mat>& inputs,
                                            int first_output);

// Runs a model on a camera, one frame at a time: the code path of the loop, the evaluation and the
// benchmarks alike.
//  window:    every forecast processes the last N frames from zero state (the paper's way); the
//             encoder output of each frame is kept, so a frame costs one encoder pass, N ConvLSTM
//             steps and the decoder.
//  streaming: h and c are carried from frame to frame; a frame costs one encoder pass, one ConvLSTM
//             step and the decoder. Forecasts are given after the model's warm-up frames.
// The arithmetic of inference. bfloat16 runs the network (weights, activations, the ConvLSTM state)
// in bfloat16, which oneDNN maps to the AVX512-BF16 instructions where the CPU has them; the
// probabilities are taken in float32. Training is always float32.
enum class Precision { float32, bfloat16 };
// Whether this CPU runs bfloat16 convolutions natively (AVX512-BF16); without, oneDNN emulates them.
bool cpu_has_native_bfloat16();
const char* precision_name(Precision p);
// "float32", "bfloat16", or "auto": bfloat16 where cpu_has_native_bfloat16(), else float32. Throws
// std::invalid_argument for anything else.
Precision precision_from_name(const std::string& name);

class ForecastRunner {
 public:
  // `output_height_px` x `output_width_px`: H_out x W_out, the size of class_map() (the class
  // probabilities are resized, then the most likely class taken, as in the paper). `threads`: OpenMP
  // threads for the network (0: leave as is); the caller's setting is restored after each call.
  // bfloat16 runs a converted copy of the weights; the model itself stays float32.
  ForecastRunner(Model model, RunMode mode, int output_height_px, int output_width_px,
                 int threads = 0, Precision precision = Precision::float32);
  ~ForecastRunner();
  ForecastRunner(ForecastRunner&&) noexcept;
  ForecastRunner& operator=(ForecastRunner&&) noexcept;

  // `input_rgb`: the input part of the newest frame, CV_8UC3 RGB, the trained rows x width.
  // Returns true when a forecast for P frames ahead is ready in class_map().
  bool push(const cv::Mat& input_rgb);
  const cv::Mat& class_map() const;      // CV_8UC1: 0 background, 1 + class index
  const cv::Mat& probabilities() const;  // CV_32FC(classes), same size
  void reset();                          // forget all frames (zero state)
  long long frames_seen() const;
  RunMode mode() const;
  Precision precision() const;
  const Model& model() const;

  // Exact state for checkpoints (the last N input parts, or h and c).
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortsim::gridsort
