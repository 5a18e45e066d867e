// Per-frame cost of the classical sorting algorithms at the paper's 408 x 293 px: predictive
// tracking (detection, then tracking and prediction) and line-scan, on frames of separate discs of
// 4-7 mm drawn on a dark belt with about 100 and 300 particles in view (S1 holds ~100 at a time,
// S2 a few hundred). Frames are drawn before timing. value: wall ms per frame; cpu_ms: process CPU
// time per frame (OpenCV's worker threads included), the steadier figure on a shared machine.
// JSON lines; SORTSIM_BENCH_QUICK=1: fewer frames.
#include "synthetic.hpp"

#include "sortsim/core/rng.hpp"
#include "sortsim/tracking/detection.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

using namespace sortsim;
using namespace sortsim::sorter;
using namespace sortsim::tracking;

namespace {

using Clock = std::chrono::steady_clock;
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The load is part of the metric's name: benchmarks/run takes the median per (bench, metric).
void line(const char* metric, int particles, double value, const char* unit,
          const std::string& extra = "") {
  const std::string named = std::string(metric) + "_p" + std::to_string(particles);
  metric = named.c_str();
  std::printf(
      "{\"bench\": \"sorter_frame_408x293\", \"metric\": \"%s\", \"value\": %.6g, \"unit\": \"%s\", "
      "\"peer\": null, \"peer_value\": null, \"ratio\": null, \"particles_in_view\": %d%s}\n",
      metric, value, unit, particles, extra.c_str());
  std::fflush(stdout);
}

// Discs on a belt strip long enough for the run, at `per_view` particles per view area, moving at
// belt speed (no overtaking, so separate discs stay separate), 30 % brick.
std::vector<test::MovingDisc> belt_of_discs(const ImageGeometry& g, int per_view, double duration) {
  Rng rng(77, 4);
  const double view = g.x_last - g.x_first, length = view + 1.1 * duration + 0.01;
  const int count = int(per_view * length / view);
  std::vector<test::MovingDisc> out;
  // Bins of 10 mm along the strip keep the overlap test local.
  const double bin = 0.01;
  std::vector<std::vector<int>> bins(int(length / bin) + 2);
  int tries = 0;
  while (int(out.size()) < count && tries++ < 50 * count) {
    test::MovingDisc d;
    d.id = long(out.size());
    d.class_index = rng.uniform() < 0.3 ? 0 : 1;
    d.diameter = rng.uniform(0.004, 0.007);
    d.vx = 1.1;
    d.vy = 0.0;
    const double s = rng.uniform(0.0, length);
    d.x0 = g.x_last - s;
    d.y0 = rng.uniform(-0.086, 0.086);
    const int b = int(s / bin);
    bool clear = true;
    for (int k = std::max(0, b - 1); k <= std::min(int(bins.size()) - 1, b + 1) && clear; ++k)
      for (int o : bins[k])
        if (std::hypot(out[o].x0 - d.x0, out[o].y0 - d.y0) < 0.5 * (out[o].diameter + d.diameter) + 0.0008)
          clear = false;
    if (!clear) continue;
    bins[b].push_back(int(out.size()));
    out.push_back(d);
  }
  return out;
}

}  // namespace

int main() {
  const bool quick = std::getenv("SORTSIM_BENCH_QUICK") != nullptr;
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  const double T = 0.005;
  const int frames = quick ? 40 : 200;
  for (int per_view : {100, 300}) {
    const auto discs = belt_of_discs(g, per_view, frames * T);
    std::vector<cv::Mat> rgb(frames);
    for (int k = 0; k < frames; ++k) test::draw_frame(discs, k * T, g, rgb[k]);
    const auto ctx = test::context(m, g, T);
    for (const char* name : {"predictive-tracking", "line-scan"}) {
      auto sc = config::Scenario::from_string("{}", "bench.yaml");
      auto a = AlgorithmRegistry::get(name).create(ctx, sc.root().section("a", ""));
      std::vector<double> ms;
      long long activations = 0;
      // Steady state only: the first 30 frames fill the view with tracks.
      const int first = std::min<int>(30, frames / 2);
      double cpu = 0.0;
      for (int k = 0; k < frames; ++k) {
        Frame f;
        f.rgb = rgb[k];
        f.time = k * T;
        f.index = k;
        const auto t0 = Clock::now();
        const double c0 = cpu_seconds();
        activations += static_cast<long long>(a->on_frame(f).size());
        if (k >= first) cpu += cpu_seconds() - c0;
        ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
      }
      std::vector<double> steady(ms.begin() + first, ms.end());
      double mean = 0.0;
      for (double x : steady) mean += x / steady.size();
      std::sort(steady.begin(), steady.end());
      std::string extra = ", \"algorithm\": \"" + std::string(name) +
                          "\", \"cpu_ms\": " + std::to_string(1e3 * cpu / steady.size()) +
                          ", \"activations\": " + std::to_string(activations);
      for (const auto& [k, v] : a->statistics())
        if (k == "detections_per_frame" || k == "detection_ms_mean" || k == "assignment_ms_mean" ||
            k == "max_simultaneous_tracks")
          extra += ", \"" + k + "\": " + std::to_string(v);
      const std::string metric = std::string(name) + "_ms_per_frame";
      line(metric.c_str(), per_view, mean, "ms", extra);
      line((std::string(name) + "_ms_per_frame_median").c_str(), per_view,
           steady[steady.size() / 2], "ms");
    }
    // Detection alone (segmentation, labelling, splitting, measuring).
    auto sc = config::Scenario::from_string("{}", "bench.yaml");
    ParticleDetector det(read_detection(sc.root(), test::class_names()), g);
    double total = 0.0, cpu = 0.0, found = 0.0;
    for (int k = 0; k < frames; ++k) {
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds();
      found += double(det.detect(rgb[k]).size()) / frames;
      cpu += cpu_seconds() - c0;
      total += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    line("detection_ms_per_frame", per_view, 1e3 * total / frames, "ms",
         ", \"cpu_ms\": " + std::to_string(1e3 * cpu / frames) +
             ", \"detections_per_frame\": " + std::to_string(found));
  }
  return 0;
}
