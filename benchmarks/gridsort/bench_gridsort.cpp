// GridSort speed on this machine: network time per camera frame for both presets, window and
// streaming, on 1 and 2 threads, in float32 and bfloat16 (metric names end in _bf16), and the time
// of one training step (batch 8). The frames are the
// synthetic belt at the default camera's 408 x 293 px, cut by the paper's split; the weights are
// fresh (speed does not depend on them). JSON lines (benchmarks/README.md); each line carries the
// process CPU seconds per frame and the load average, since the host's other work moves wall-clock
// figures.
//
//   bench_gridsort              all of it
//   SORTSIM_BENCH_QUICK=1       fewer frames, and no paper-preset training step
//   SORTSIM_BENCH_FILTER=TEXT   only the metrics whose name contains TEXT (e.g. fast_streaming_t2)
// Goal: streaming under 5 ms per frame on 2 cores (a 200 fps camera on a CPU). The paper:
// 58 ms per (window) call on an RTX 2080 Ti.
#include "sortsim/core/memory.hpp"
#include "sortsim/gridsort/dataset.hpp"
#include "sortsim/gridsort/model.hpp"
#include "sortsim/gridsort/synthetic.hpp"
#include "sortsim/gridsort/training.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace sortsim::gridsort;
namespace fs = std::filesystem;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double load_average() {
  double l = 0.0;
  std::ifstream("/proc/loadavg") >> l;
  return l;
}

DatasetInfo camera_info() {
  DatasetInfo i;
  SyntheticBeltSettings s;
  i.image = SyntheticBelt(s).geometry(0.015 - 0.0586);
  i.rows = split_rows(i.image_split, i.image.height_px);
  i.frame_interval = 0.005;
  i.belt_speed = 1.1;
  i.class_names = SyntheticBelt::class_names();
  i.class_eject = {false, true};
  i.source = "synthetic";
  i.targets = "labels";
  return i;
}

void print(const std::string& bench, const std::string& metric, double value, const char* unit,
           const std::string& extra) {
  std::printf("{\"bench\": \"%s\", \"metric\": \"%s\", \"value\": %.6g, \"unit\": \"%s\"%s}\n",
              bench.c_str(), metric.c_str(), value, unit, extra.c_str());
  std::fflush(stdout);
}

}  // namespace

int main() {
  sortsim::keep_freed_memory();  // as sortsim does: the loop's figures
  const bool quick = std::getenv("SORTSIM_BENCH_QUICK") != nullptr;
  const char* filter_env = std::getenv("SORTSIM_BENCH_FILTER");
  const std::string filter = filter_env ? filter_env : "";
  auto wanted = [&](const std::string& metric) {
    return filter.empty() || metric.find(filter) != std::string::npos;
  };
  const DatasetInfo info = camera_info();
  std::vector<cv::Mat> frames;
  {
    SyntheticBelt belt{SyntheticBeltSettings{}};
    cv::Mat rgb, labels;
    for (int i = 0; i < 40; ++i) {
      belt.next(rgb, labels);
      frames.push_back(rgb.rowRange(info.rows.input_begin, info.rows.input_end).clone());
    }
  }
  for (const std::string preset : {"fast", "paper"}) {
    ModelInfo mi;
    mi.spec = model_preset(preset, info.classes());
    mi.geometry = model_geometry(info);
    mi.warmup_frames = 10;
    const Model model = Model::create(mi, 1);
    for (Precision precision : {Precision::float32, Precision::bfloat16})
    for (int threads : {1, 2}) {
      for (RunMode mode : {RunMode::window, RunMode::streaming}) {
        const std::string metric = preset + "_" + run_mode_name(mode) + "_t" + std::to_string(threads) +
                                   "_ms_per_frame" + (precision == Precision::bfloat16 ? "_bf16" : "");
        if (!wanted(metric)) continue;
        ForecastRunner run(model, mode, info.rows.target_rows(), info.image.width_px, threads,
                           precision);
        for (int i = 0; i < 12; ++i) run.push(frames[i % frames.size()]);  // warm-up
        // The fast preset streams at 200 fps in the loop: enough frames for its 99th percentile.
        const int n = quick ? 10
                            : (preset == "paper" ? (mode == RunMode::window ? 20 : 60)
                                                 : (mode == RunMode::streaming ? 400 : 100));
        std::vector<double> each_ms;
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        for (int i = 0; i < n; ++i) {
          const auto f0 = std::chrono::steady_clock::now();
          run.push(frames[i % frames.size()]);
          each_ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count());
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double ms = 1e3 * wall / n;
        std::sort(each_ms.begin(), each_ms.end());
        const double p99 = each_ms[std::min<std::size_t>(each_ms.size() - 1, (99 * each_ms.size()) / 100)];
        const long late = std::count_if(each_ms.begin(), each_ms.end(), [&](double x) { return x > 1e3 * info.frame_interval; });
        char extra[400];
        std::snprintf(extra, sizeof extra,
                      ", \"preset\": \"%s\", \"mode\": \"%s\", \"precision\": \"%s\", "
                      "\"native_bfloat16\": %s, \"threads\": %d, \"frames\": %d, "
                      "\"p99_ms\": %.4g, \"late_frames\": %ld, "
                      "\"cpu_ms_per_frame\": %.4g, \"load_average\": %.2f, \"parameters\": %lld, "
                      "\"peer\": \"paper, RTX 2080 Ti, one window call\", \"peer_value\": 58, "
                      "\"ratio\": %.4g",
                      preset.c_str(), run_mode_name(mode), precision_name(precision),
                      cpu_has_native_bfloat16() ? "true" : "false", threads, n, p99, late,
                      1e3 * (cpu_seconds() - c0) / n, load_average(), model.parameter_count(), ms / 58.0);
        print("gridsort_inference", metric, ms, "ms/frame", extra);
      }
    }
  }

  if (!wanted("_s_per_step")) return 0;
  // Training step time, batch 8, on a small synthetic data set at the camera's size.
  const std::string dir = (fs::temp_directory_path() / "sortsim_bench_gridsort_data").string();
  {
    DatasetInfo di = info;
    di.split_blocks = 1;  // 160 training frames in one run: room for streaming sequences
    DatasetWriter w(dir, di, true);
    SyntheticBelt belt{SyntheticBeltSettings{}};
    cv::Mat rgb, labels;
    for (int i = 0; i < 200; ++i) {
      belt.next(rgb, labels);
      w.add(rgb, labels, belt.frame(), 0.005 * belt.frame());
    }
    w.finish();
  }
  struct Case {
    const char* preset;
    RunMode mode;
    int threads;
  };
  std::vector<Case> cases = {{"fast", RunMode::window, 1}, {"fast", RunMode::window, 2},
                             {"fast", RunMode::streaming, 2}};
  if (!quick) cases.push_back({"paper", RunMode::window, 2});
  for (const auto& c : cases) {
    TrainOptions o;
    o.data_dir = dir;
    o.out_path = dir + "/bench.model";
    o.preset = c.preset;
    o.mode = c.mode;
    o.epochs = 1;
    o.max_batches_per_epoch = quick ? 2 : 4;
    o.validation_frames = 1;
    o.threads = c.threads;
    const TrainReport r = train(o);
    char extra[200];
    std::snprintf(extra, sizeof extra,
                  ", \"preset\": \"%s\", \"mode\": \"%s\", \"threads\": %d, \"batch\": 8, "
                  "\"batches\": %lld, \"load_average\": %.2f",
                  c.preset, run_mode_name(c.mode), c.threads, r.epochs.back().batches, load_average());
    print("gridsort_training",
          std::string(c.preset) + "_" + run_mode_name(c.mode) + "_t" + std::to_string(c.threads) +
              "_s_per_step",
          r.epochs.back().seconds_per_batch, "s", extra);
  }
  fs::remove_all(dir);
  return 0;
}
