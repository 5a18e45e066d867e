// The algorithm loop: a fixed processing latency holds an algorithm's commands back by exactly that
// much simulated time (and not at all at 0), the frame times are measured per frame, and a
// checkpoint carries the held commands and the times.
#include "sortsim/sorter/algorithm_loop.hpp"

#include "sortsim/coupling/nozzle_array.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <map>
#include <thread>

using namespace sortsim;
using namespace sortsim::sorter;

namespace {
// Fires nozzle (frame index) 20 ms after each frame, and takes `sleep_ms` of wall time per frame.
class Clockwork final : public SortingAlgorithm {
 public:
  explicit Clockwork(int sleep_ms) : sleep_ms_(sleep_ms) {}
  std::vector<Activation> on_frame(const Frame& f) override {
    if (sleep_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms_));
    return {{static_cast<int>(f.index), f.time + 0.02, 0.004}};
  }
  void save_state(ArchiveWriter&) const override {}
  void load_state(ArchiveReader&) override {}

 private:
  int sleep_ms_;
};

Frame frame(long long index, double dt) {
  Frame f;
  f.index = index;
  f.time = static_cast<double>(index) * dt;
  return f;
}
}  // namespace

TEST(SorterAlgorithmLoop, ZeroLatencyHandsCommandsOutAtOnce) {
  Clockwork alg(0);
  AlgorithmLoop loop(0.0, 0.005);
  loop.process(alg, frame(3, 0.005));
  const auto due = loop.due(0.015);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].nozzle, 3);
  EXPECT_DOUBLE_EQ(due[0].start_time, 0.035);
  EXPECT_EQ(loop.pending(), 0u);
}

TEST(SorterAlgorithmLoop, LatencyHoldsCommandsBackByExactlyThatMuch) {
  Clockwork alg(0);
  const double dt = 0.005, sample = 0.0005, latency = 0.0075;
  AlgorithmLoop loop(latency, dt);
  // Samples every 0.5 ms, frames every 10th sample, as in the scenarios: each command must come out
  // at the first sample at or after its frame's time + latency, never earlier, unchanged.
  std::vector<std::pair<double, Activation>> out;
  for (int s = 0; s <= 200; ++s) {
    const double now = s * sample;
    for (const auto& a : loop.due(now)) out.push_back({now, a});
    if (s % 10 == 0) loop.process(alg, frame(s / 10, dt));
  }
  ASSERT_GE(out.size(), 18u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& [when, a] = out[i];
    EXPECT_EQ(a.nozzle, static_cast<int>(i)) << "in the order made";
    const double frame_time = a.nozzle * dt;
    EXPECT_NEAR(when, frame_time + latency, 1e-12) << "nozzle " << a.nozzle;
    EXPECT_NEAR(a.start_time, frame_time + 0.02, 1e-12);
  }
  EXPECT_EQ(loop.pending(), 2u) << "the last frames' commands are not due yet";
}

TEST(SorterAlgorithmLoop, FrameTimesAndLateFrames) {
  Clockwork slow(8), fast(0);
  AlgorithmLoop loop(0.0, 0.005);
  for (int i = 0; i < 3; ++i) loop.process(slow, frame(i, 0.005));
  for (int i = 3; i < 100; ++i) loop.process(fast, frame(i, 0.005));
  EXPECT_EQ(loop.late_frames(), 3) << "8 ms of work on a 5 ms budget is late; none is otherwise";
  EXPECT_GE(loop.frame_ms_p99(), 7.5) << "3 of 100 frames took 8 ms: the 99th percentile is one";
  EXPECT_GT(loop.frame_ms_mean(), 0.2);
  EXPECT_LT(loop.frame_ms_mean(), 2.0);
  std::map<std::string, double> st;
  for (const auto& [k, v] : loop.statistics()) st[k] = v;
  for (const char* k : {"frame_ms_mean", "frame_ms_p50", "frame_ms_p90", "frame_ms_p99", "frame_ms_max",
                        "late_frames", "latency_ms"})
    EXPECT_TRUE(st.count(k)) << k;
  EXPECT_EQ(st["late_frames"], 3.0);
  EXPECT_LT(st["frame_ms_p90"], 7.5) << "90 of 100 frames were fast";
  EXPECT_LE(st["frame_ms_p50"], st["frame_ms_p90"]);
  // Every frame's time, in order: the three slow ones first, and in the CSV as recorded.
  const auto& ms = loop.frame_ms();
  ASSERT_EQ(ms.size(), 100u);
  for (int i = 0; i < 3; ++i) EXPECT_GE(ms[i], 7.5f) << i;
  const std::string path = ::testing::TempDir() + "/algorithm_frames.csv";
  write_frame_times_csv(ms, path);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,frame_ms");
  int rows = 0;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    EXPECT_EQ(std::stoi(line.substr(0, comma)), rows);
    EXPECT_NEAR(std::stod(line.substr(comma + 1)), ms[rows], 1e-3) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 100);
}

TEST(SorterAlgorithmLoop, PercentileIsNearestRank) {
  std::vector<float> v;
  for (int i = 1; i <= 200; ++i) v.push_back(static_cast<float>(i));
  EXPECT_EQ(percentile(v, 0.99), 198.0);
  EXPECT_EQ(percentile({5.0f}, 0.99), 5.0);
  EXPECT_EQ(percentile({}, 0.99), 0.0);
}

TEST(SorterAlgorithmLoop, CheckpointCarriesHeldCommandsAndTimes) {
  Clockwork alg(0);
  AlgorithmLoop a(0.01, 0.005);
  for (int i = 0; i < 4; ++i) a.process(alg, frame(i, 0.005));
  ArchiveWriter w;
  a.save_state(w);
  AlgorithmLoop b(0.01, 0.005);
  ArchiveReader r(w.bytes());
  b.load_state(r);
  EXPECT_EQ(b.pending(), 4u);
  EXPECT_EQ(b.frame_ms_mean(), a.frame_ms_mean());
  const auto da = a.due(0.02), db = b.due(0.02);
  ASSERT_EQ(da.size(), db.size());
  ASSERT_EQ(da.size(), 3u) << "frames at 0, 5 and 10 ms are due at 20 ms";
  for (std::size_t i = 0; i < da.size(); ++i) EXPECT_EQ(da[i].start_time, db[i].start_time);
}

namespace {
// Fires nozzle 0 in every frame for 2 ms starting 10 ms after the frame: with frames 5 ms apart the
// windows leave gaps of 3 ms, within the paper's blocking time of 3.5 ms.
class Repeater final : public SortingAlgorithm {
 public:
  std::vector<Activation> on_frame(const Frame& f) override { return {{0, f.time + 0.01, 0.002}}; }
  void save_state(ArchiveWriter&) const override {}
  void load_state(ArchiveReader&) override {}
};
}  // namespace

// Under the paper's rule the controller drops every second of those commands; planned around the
// blocking, each starts inside the one before and the controller joins them: none dropped, and the
// valve is commanded open from the first start to the last end.
TEST(SorterAlgorithmLoop, PlanningAroundTheBlockingJoinsWhatTheRuleWouldDrop) {
  coupling::ValveSettings v;  // block rule, 3.5 ms
  for (const bool plan : {false, true}) {
    Repeater alg;
    AlgorithmLoop loop(0.0, 0.005);
    if (plan) loop.plan_around_blocking(v.blocking_time);
    coupling::NozzleController c(1, v);
    long long blocked = 0;
    for (int i = 0; i < 10; ++i) {
      const Frame f = frame(i, 0.005);
      loop.process(alg, f);
      for (const Activation& a : loop.due(f.time))
        if (c.command({a.nozzle, a.start_time, a.duration}, f.time) == coupling::CommandStatus::blocked)
          ++blocked;
    }
    if (!plan) {
      EXPECT_EQ(blocked, 5) << "every second command falls 3 ms after the one accepted before";
      EXPECT_EQ(loop.windows_bridged(), 0);
    } else {
      EXPECT_EQ(blocked, 0);
      EXPECT_EQ(loop.windows_bridged(), 9);
      EXPECT_TRUE(c.commanded_open(0, 0.0101));
      EXPECT_TRUE(c.commanded_open(0, 0.031)) << "open across the former gaps";
      EXPECT_TRUE(c.commanded_open(0, 0.0569));
      EXPECT_FALSE(c.commanded_open(0, 0.0575));
    }
  }
}

TEST(SorterAlgorithmLoop, NegativeLatencyIsRefused) {
  EXPECT_THROW(AlgorithmLoop(-0.001, 0.005), std::invalid_argument);
}
