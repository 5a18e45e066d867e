// sortsim evaluate --model MODEL --data DIR: the pixel-wise confusion matrix on the test split
// (gridsort/evaluation.hpp).
#include "checks.hpp"
#include "command.hpp"

#include "sortsim/core/progress.hpp"
#include "sortsim/gridsort/evaluation.hpp"

#include <cstdio>

namespace sortsim::app {
namespace {

void setup(CLI::App& sub) {
  static gridsort::EvaluateOptions o;
  static std::string split = "test";
  static std::string precision = "auto";
  sub.add_option("--model", o.model_path, "Model file (made by sortsim train)")->required();
  sub.add_option("--data", o.data_dir, "Data set folder (made by sortsim dataset)")->required();
  sub.add_option("--out", o.out_dir,
                 "Folder for confusion.json and the PNGs (default: MODEL.evaluation)");
  sub.add_option("--mode", o.mode, "window or streaming (default: what the model was trained for)")
      ->check(check::one_of({"window", "streaming"}));
  sub.add_option("--split", split, "Split to score")
      ->capture_default_str()
      ->check(check::one_of({"test", "validation", "train"}));
  sub.add_option("--images", o.images, "PNGs of inputs, forecast and truth side by side")
      ->capture_default_str()->check(check::range(0, 10000));
  sub.add_option("--threads", o.threads, "OpenMP threads (0: the default)")->check(check::non_negative());
  sub.add_option("--device", o.device, "cpu, or cuda when this LibTorch has it")
      ->capture_default_str()->check(check::one_of({"cpu", "cuda"}));
  sub.add_option("--precision", precision,
                 "Arithmetic of the network: float32, bfloat16 (the weights converted, the model "
                 "file unchanged), or auto: bfloat16 where the CPU has AVX512-BF16")
      ->capture_default_str()->check(check::one_of({"auto", "float32", "bfloat16"}));
  sub.add_option("--max-frames", o.max_frames, "Forecasts scored at most (0: the whole split)")
      ->check(check::non_negative());
  sub.add_flag("--force", o.force, "Write into an existing, non-empty --out");
  sub.callback([] {
    run_guarded("evaluate", [] {
      o.split = split == "test"         ? gridsort::Split::test
                : split == "validation" ? gridsort::Split::validation
                                        : gridsort::Split::train;
      if (o.out_dir.empty()) o.out_dir = o.model_path + ".evaluation";
      o.precision = gridsort::precision_from_name(precision);
      const gridsort::EvaluateReport r = gridsort::evaluate(o);
      std::printf("%s", r.confusion.table().c_str());
      std::printf("%lld forecasts in %s mode, %.3g ms per frame (network, %s, %s)\n", r.forecasts,
                  gridsort::run_mode_name(r.mode), r.ms_per_frame, o.device.c_str(),
                  gridsort::precision_name(o.precision));
      std::printf("paper, Table 1 (b), DEM data: brick 0.97, sand-lime brick 0.96, background 0.98\n");
      info("confusion.json and images in " + o.out_dir);
    });
  });
}

const bool registered = register_command(
    {"evaluate",
     "Score a GridSort model on a data set's test split: pixel-wise confusion matrix (as the "
     "paper's Table 1) to stdout and confusion.json, PNGs of inputs, forecast and truth",
     setup, 42});

}  // namespace
}  // namespace sortsim::app
