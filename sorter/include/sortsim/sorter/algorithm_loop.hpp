// The algorithm as the machine sees it: every frame's processing timed on the wall clock, and its
// commands held back by a fixed processing latency (`algorithm.latency`) before they reach the
// valves. The latency is simulated time, not the measured wall time, so that a run stays
// deterministic; the wall time says whether a real machine of this speed would keep up.
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/sorter/algorithm.hpp"

#include <string>
#include <utility>
#include <vector>

namespace sortsim::sorter {

class AlgorithmLoop {
 public:
  // latency: s from a frame to its commands (>= 0); frame_interval: s between camera frames, the
  // budget of one frame's processing.
  AlgorithmLoop(double latency, double frame_interval);
  // algorithm.plan_blocking: from now on, a command that would open its nozzle again within
  // blocking_time after the end of the previous command made for that nozzle starts 0.1 ms inside
  // that one instead (the valve controller joins overlapping commands, so the valve stays open
  // across the gap rather than the second being dropped). blocking_time <= 0 turns it off.
  void plan_around_blocking(double blocking_time);
  long long windows_bridged() const { return bridged_; }

  // Runs the algorithm on one frame, timing it, and queues its commands for frame.time + latency.
  void process(SortingAlgorithm& algorithm, const Frame& frame);
  // The queued commands due at simulated time `now`, in the order they were made.
  std::vector<Activation> due(double now);
  std::size_t pending() const { return queue_.size() - next_; }

  double latency() const { return latency_; }
  double frame_ms_mean() const;
  double frame_ms_p99() const;  // nearest-rank 99th percentile
  long long late_frames() const { return late_frames_; }
  // Every processed frame's wall time, in frame order (what `algorithm_frames.csv` holds).
  const std::vector<float>& frame_ms() const { return frame_ms_; }
  // frame_ms_mean, frame_ms_p50, frame_ms_p90, frame_ms_p99, frame_ms_max, late_frames, latency_ms.
  std::vector<std::pair<std::string, double>> statistics() const;

  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  struct Held {
    double due = 0.0;
    Activation activation;
  };
  double latency_ = 0.0, frame_interval_ = 0.0;
  std::vector<Held> queue_;  // in order of making; due times never decrease
  std::size_t next_ = 0;     // first not yet handed out
  std::vector<float> frame_ms_;
  long long late_frames_ = 0;
  double blocking_time_ = 0.0;    // > 0: plan around the blocking
  std::vector<double> last_end_;  // per nozzle: end of the last command made for it (s)
  long long bridged_ = 0;
};

// Nearest-rank percentile (q in [0, 1]) of the values; 0 for none.
double percentile(std::vector<float> values, double q);

// frame,frame_ms: one line per processed frame (frame = its rank among the processed frames).
void write_frame_times_csv(const std::vector<float>& frame_ms, const std::string& path);

}  // namespace sortsim::sorter
