// Training a GridSort model (paper, Sec. 5.2): categorical cross-entropy with per-pixel weights
// C / (pixels of that class in the target image), Adam, exponential learning-rate decay per epoch,
// the data set's time-block split; a checkpoint after every epoch, --resume continues bit for bit.
//
//   gridsort::TrainOptions o;  o.data_dir = "data/s1";  o.out_path = "models/my.model";
//   gridsort::TrainReport r = gridsort::train(o);
#pragma once

#include "sortsim/gridsort/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace sortsim::gridsort {

struct TrainOptions {
  std::string data_dir;
  // Further data sets trained on together with data_dir (the same camera, classes, frame counts
  // and belt speed), e.g. a sparse and a dense feed: their windows or sequences are drawn in one
  // shuffled order, validation is summed over all; the model keeps data_dir's standardisation and
  // records the range of their mass flows.
  std::vector<std::string> more_data_dirs;
  std::string out_path;          // model file; the checkpoint is out_path + ".checkpoint"
  std::string preset = "fast";   // "fast" | "paper"; empty: `spec` (experiments, tests)
  ModelSpec spec;                // used when preset is empty (its classes are set from the data)
  RunMode mode = RunMode::window;
  int epochs = 50;               // paper: 50
  int batch_size = 8;
  double learning_rate = 1e-4;   // paper: Adam at 1e-4
  double lr_decay = 0.8;         // paper: x 0.8 per epoch
  int warmup_frames = 0;         // streaming: frames before the first output (0: N)
  int outputs_per_sequence = 10; // streaming: output steps per training sequence
  int sequence_stride = 0;       // streaming: frames between sequence starts (0: outputs_per_sequence)
  // Initial weights from this model file instead of fresh ones (fine-tuning, e.g. a window-trained
  // model taught to carry its state); its architecture must be the preset's.
  std::string init_path;
  // The inputs' standardisation: "data" (data_dir's) or "init" (the --init model's, which its
  // first layer learnt; for fine-tuning on a feed of other brightness, e.g. a denser one).
  std::string standardisation = "data";
  std::uint64_t seed = 1;        // weights (torch::manual_seed) and data order
  int threads = 0;               // 0: the OpenMP default
  std::string device = "cpu";
  bool resume = false;           // continue from out_path + ".checkpoint"
  long long max_batches_per_epoch = 0;  // 0: every training sample once per epoch
  long long validation_frames = 0;      // forecasts scored per validation (0: the whole split)
};

struct EpochReport {
  int epoch = 0;               // 1-based
  double mean_loss = 0.0;
  double learning_rate = 0.0;
  long long batches = 0;
  double seconds = 0.0;        // training only
  double seconds_per_batch = 0.0;
  double validation_pixel_accuracy = 0.0;
  double validation_mean_class_accuracy = 0.0;
  std::vector<double> validation_class_accuracy;  // per map value (0 = background)
};

struct TrainReport {
  std::vector<EpochReport> epochs;  // all completed epochs, resumed ones included
  long long parameters = 0;
  long long training_items = 0;     // windows or sequences per epoch
  std::string model_path, checkpoint_path;
};

// Throws std::invalid_argument for bad options and std::runtime_error for bad data.
TrainReport train(const TrainOptions& options);

}  // namespace sortsim::gridsort
