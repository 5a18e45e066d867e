#include "sortsim/sorter/algorithm_loop.hpp"

#include "sortsim/core/io.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace sortsim::sorter {

AlgorithmLoop::AlgorithmLoop(double latency, double frame_interval)
    : latency_(latency), frame_interval_(frame_interval) {
  if (!(latency >= 0.0) || !std::isfinite(latency))
    throw std::invalid_argument("AlgorithmLoop: the latency must be a finite number >= 0");
}

void AlgorithmLoop::plan_around_blocking(double blocking_time) {
  blocking_time_ = blocking_time > 0.0 ? blocking_time : 0.0;
}

void AlgorithmLoop::process(SortingAlgorithm& algorithm, const Frame& frame) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Activation> made = algorithm.on_frame(frame);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (blocking_time_ > 0.0) {
    for (Activation& a : made) {
      if (a.nozzle < 0 || !(a.duration > 0.0)) continue;  // the controller refuses it
      if (bridge_blocked_window(a, blocking_time_, last_end_)) ++bridged_;
    }
  }
  frame_ms_.push_back(static_cast<float>(1e3 * seconds));
  if (frame_interval_ > 0.0 && seconds > frame_interval_) ++late_frames_;
  // Handed-out entries are dropped once they are the larger part, so the queue stays short.
  if (next_ > 64 && next_ * 2 > queue_.size()) {
    queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(next_));
    next_ = 0;
  }
  for (const Activation& a : made) queue_.push_back({frame.time + latency_, a});
}

std::vector<Activation> AlgorithmLoop::due(double now) {
  std::vector<Activation> out;
  // The tolerance keeps a due time that is a sum of frame times from missing its own sample.
  while (next_ < queue_.size() && (latency_ == 0.0 || queue_[next_].due <= now + 1e-9))
    out.push_back(queue_[next_++].activation);
  return out;
}

double percentile(std::vector<float> values, double q) {
  if (values.empty()) return 0.0;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  const std::size_t k = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

double AlgorithmLoop::frame_ms_mean() const {
  if (frame_ms_.empty()) return 0.0;
  return std::accumulate(frame_ms_.begin(), frame_ms_.end(), 0.0) / static_cast<double>(frame_ms_.size());
}

double AlgorithmLoop::frame_ms_p99() const { return percentile(frame_ms_, 0.99); }

std::vector<std::pair<std::string, double>> AlgorithmLoop::statistics() const {
  const double max = frame_ms_.empty() ? 0.0 : *std::max_element(frame_ms_.begin(), frame_ms_.end());
  return {{"frame_ms_mean", frame_ms_mean()},
          {"frame_ms_p50", percentile(frame_ms_, 0.50)},
          {"frame_ms_p90", percentile(frame_ms_, 0.90)},
          {"frame_ms_p99", frame_ms_p99()},
          {"frame_ms_max", max},
          {"late_frames", static_cast<double>(late_frames_)},
          {"frame_budget_ms", 1e3 * frame_interval_},
          {"latency_ms", 1e3 * latency_},
          {"windows_bridged", static_cast<double>(bridged_)}};
}

void write_frame_times_csv(const std::vector<float>& frame_ms, const std::string& path) {
  std::string text = "frame,frame_ms\n";
  text.reserve(text.size() + 16 * frame_ms.size());
  char line[48];
  for (std::size_t i = 0; i < frame_ms.size(); ++i) {
    std::snprintf(line, sizeof line, "%zu,%.4f\n", i, static_cast<double>(frame_ms[i]));
    text += line;
  }
  io::write_file_atomic(path, text);
}

void AlgorithmLoop::save_state(ArchiveWriter& out) const {
  out.tag("algorithm_loop 2");
  out.write<std::uint64_t>(queue_.size() - next_);
  for (std::size_t i = next_; i < queue_.size(); ++i) {
    out.write(queue_[i].due);
    out.write<std::int32_t>(queue_[i].activation.nozzle);
    out.write(queue_[i].activation.start_time);
    out.write(queue_[i].activation.duration);
  }
  out.write(frame_ms_);
  out.write(late_frames_);
  out.write(last_end_);
  out.write(bridged_);
}

void AlgorithmLoop::load_state(ArchiveReader& in) {
  in.tag("algorithm_loop 2");
  queue_.clear();
  next_ = 0;
  const auto n = in.read<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    Held h;
    in.read(h.due);
    h.activation.nozzle = in.read<std::int32_t>();
    in.read(h.activation.start_time);
    in.read(h.activation.duration);
    queue_.push_back(h);
  }
  in.read(frame_ms_);
  in.read(late_frames_);
  in.read(last_end_);
  in.read(bridged_);
}

}  // namespace sortsim::sorter
