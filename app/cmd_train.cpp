// sortsim train --data DIR --model PRESET --out MODEL: train a GridSort model (gridsort/training.hpp).
#include "checks.hpp"
#include "command.hpp"

#include "sortsim/core/config.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/gridsort/training.hpp"

#include <cmath>
#include <cstdio>

namespace sortsim::app {
namespace {

void setup(CLI::App& sub) {
  static gridsort::TrainOptions o;
  static std::string mode = "window";
  static long long seed = 1;
  static std::vector<std::string> data_dirs;
  sub.add_option("--data", data_dirs,
                 "Data set folder (made by sortsim dataset); repeat it to train on several together "
                 "(e.g. a sparse and a dense feed: same camera, classes and belt speed; the first "
                 "gives the standardisation)")
      ->required()
      ->take_all();
  sub.add_option("--model", o.preset, "Model preset: fast (2-core CPU) or paper (the paper's)")
      ->capture_default_str()
      ->check(check::one_of({"fast", "paper"}));
  sub.add_option("--out", o.out_path,
                 "Model file to write (after every epoch); the checkpoint goes to OUT.checkpoint")
      ->required();
  sub.add_option("--mode", mode,
                 "window (the paper's: N frames from zero state, one output) or streaming (state "
                 "carried, an output at every step after the warm-up)")
      ->capture_default_str()
      ->check(check::one_of({"window", "streaming"}));
  sub.add_option("--epochs", o.epochs, "Epochs (paper: 50)")->capture_default_str()->check(check::range(1, 100000));
  sub.add_option("--batch", o.batch_size, "Samples per batch")->capture_default_str()->check(check::range(1, 4096));
  sub.add_option("--lr", o.learning_rate, "Adam learning rate (paper: 1e-4)")->capture_default_str()->check(check::positive());
  sub.add_option("--lr-decay", o.lr_decay, "Learning-rate factor per epoch (paper: 0.8)")
      ->capture_default_str()->check(check::range(1e-6, 1.0));
  sub.add_option("--warmup", o.warmup_frames, "streaming: frames before the first output (0: N)")
      ->capture_default_str()->check(check::non_negative());
  sub.add_option("--outputs", o.outputs_per_sequence, "streaming: output steps per training sequence")
      ->capture_default_str()->check(check::range(1, 1000));
  sub.add_option("--stride", o.sequence_stride,
                 "streaming: frames between the starts of training sequences (0: --outputs, each "
                 "frame an output once per epoch; smaller: overlapping sequences, more steps)")
      ->capture_default_str()->check(check::non_negative());
  sub.add_option("--init", o.init_path,
                 "Start from this model's weights (same preset) instead of fresh ones, e.g. to teach "
                 "a window-trained model to carry its state (--mode streaming)");
  sub.add_option("--standardisation", o.standardisation,
                 "The inputs' standardisation: data (the first --data's channel means and "
                 "variances) or init (the --init model's, which its first layer learnt)")
      ->capture_default_str()->check(check::one_of({"data", "init"}));
  sub.add_option("--seed", seed, "Seed of the initial weights and the data order")
      ->capture_default_str()->check(check::non_negative());
  sub.add_option("--threads", o.threads, "OpenMP threads (0: the default)")->check(check::non_negative());
  sub.add_option("--device", o.device, "cpu, or cuda when this LibTorch has it (Debian's has not)")
      ->capture_default_str()->check(check::one_of({"cpu", "cuda"}));
  sub.add_flag("--resume", o.resume, "Continue from OUT.checkpoint (its settings win; --epochs may grow)");
  sub.add_option("--max-batches", o.max_batches_per_epoch,
                 "Batches per epoch at most (0: every training sample once)")->check(check::non_negative());
  sub.add_option("--val-frames", o.validation_frames,
                 "Forecasts scored per validation (0: the whole validation split)")->check(check::non_negative());
  sub.callback([] {
    run_guarded("train", [] {
      o.data_dir = data_dirs.front();
      o.more_data_dirs.assign(data_dirs.begin() + 1, data_dirs.end());
      o.mode = gridsort::run_mode(mode);
      o.seed = static_cast<std::uint64_t>(seed);
      const gridsort::TrainReport r = gridsort::train(o);
      const auto& e = r.epochs.back();
      auto num = [](double x) { return std::isnan(x) ? std::string("null") : config::format_double(x); };
      std::printf("{\"model\": \"%s\", \"parameters\": %lld, \"paper_parameters\": 3362435, "
                  "\"epochs\": %zu, \"training_items\": %lld, \"loss\": %s, "
                  "\"validation_pixel_accuracy\": %s, \"validation_mean_class_accuracy\": %s, "
                  "\"seconds_per_batch\": %s}\n",
                  r.model_path.c_str(), r.parameters, r.epochs.size(), r.training_items,
                  num(e.mean_loss).c_str(), num(e.validation_pixel_accuracy).c_str(),
                  num(e.validation_mean_class_accuracy).c_str(), num(e.seconds_per_batch).c_str());
    });
  });
}

const bool registered = register_command(
    {"train",
     "Train a GridSort model on a data set: weighted cross-entropy (paper), Adam, learning-rate "
     "decay per epoch, checkpoint every epoch (--resume), progress with loss, validation accuracy "
     "and ETA",
     setup, 41});

}  // namespace
}  // namespace sortsim::app
