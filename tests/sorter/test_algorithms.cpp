// The sorting algorithms end to end on synthetic frames: particles moving through the view at
// about belt speed; each reject particle must get exactly the nozzles the rules give for its true
// state at the nozzle line, at the right time; accept particles get none.
#include "stream_check.hpp"

#include "sortsim/coupling/nozzle_array.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

using namespace sortsim;
using namespace sortsim::sorter;

using test::kFrameInterval;
using test::make;
using test::particle_stream;
using test::run_frames;
using test::check_activations;

TEST(SorterNozzleRules, SelectionAndDuration) {
  const Machine m = test::default_machine();
  std::vector<int> n;
  // On a nozzle centre, a 4 mm particle: reach 2 + 2.5 = 4.5 mm < 5 mm pitch: one nozzle.
  const double y17 = m.nozzles()[17].y;
  select_nozzles(m, y17, 0.004, n);
  EXPECT_EQ(n, std::vector<int>({17}));
  // 6 mm: reach 5.5 mm: both neighbours (5 mm away) too.
  select_nozzles(m, y17, 0.006, n);
  EXPECT_EQ(n, std::vector<int>({16, 17, 18}));
  // Between two nozzles (2.5 mm from each), 1 mm wide: reach 3 mm: both.
  select_nozzles(m, y17 + 0.0025, 0.001, n);
  EXPECT_EQ(n, std::vector<int>({17, 18}));
  // Beyond the array: the edge nozzle.
  select_nozzles(m, 1.0, 0.004, n);
  EXPECT_EQ(n, std::vector<int>({int(m.nozzles().size()) - 1}));
  const NozzleRules r;
  EXPECT_NEAR(activation_duration(r, 0.004), 0.0048 + 0.0033, 1e-12);
  EXPECT_NEAR(activation_duration(r, 0.0048), 0.0048 + 0.0033, 1e-12);
  EXPECT_NEAR(activation_duration(r, 0.0049), 0.0096 + 0.0033, 1e-12);
  std::vector<Activation> acts;
  append_activations(m, r, {0.1, y17, 0.006, 0.004}, 0.0, acts, n);
  ASSERT_EQ(acts.size(), 1u);
  const double shift = window_centre_offset(m, r);
  EXPECT_GT(shift, 0.0);  // the forward-leaning jets meet a particle after the nozzle line
  EXPECT_NEAR(shift, (m.jet_crossing_x() - m.nozzle_line_x()) / m.belt_speed() - r.lead_time, 1e-15);
  EXPECT_NEAR(acts[0].start_time, 0.1 + shift - 0.5 * (0.0096 + 0.0033), 1e-12);
  // Too late to open early: opens now and keeps its closing time.
  acts.clear();
  append_activations(m, r, {0.1, y17, 0.006, 0.004}, 0.097 + shift, acts, n);
  ASSERT_EQ(acts.size(), 1u);
  EXPECT_NEAR(acts[0].start_time, 0.097 + shift, 1e-12);
  EXPECT_NEAR(acts[0].start_time + acts[0].duration, 0.1 + shift + 0.5 * (0.0096 + 0.0033), 1e-12);
}

TEST(SorterNozzleRules, ExtentRuleIsTighterAndChosenByName) {
  const Machine m = test::default_machine();
  const double y17 = m.nozzles()[17].y;
  NozzleRules kit, ext;
  ext.rule = "extent";
  auto fired = [&](const NozzleRules& r, double y, double width) {
    std::vector<Activation> acts;
    std::vector<int> buf;
    append_activations(m, r, {0.1, y, 0.006, width, 1.1}, 0.0, acts, buf);
    std::vector<int> n;
    for (const auto& a : acts) n.push_back(a.nozzle);
    return n;
  };
  // 6 mm on a nozzle: it covers 0.5 mm of each neighbour's 5 mm strip (10 %): kit fires both
  // neighbours (reach 5.5 mm > 5 mm), extent only the nozzle under it.
  EXPECT_EQ(fired(kit, y17, 0.006), std::vector<int>({16, 17, 18}));
  EXPECT_EQ(fired(ext, y17, 0.006), std::vector<int>({17}));
  // 8 mm: 1.5 mm (30 %) into each neighbour's strip: both rules fire them.
  EXPECT_EQ(fired(ext, y17, 0.008), std::vector<int>({16, 17, 18}));
  // Open for the passage (6 mm at 1.1 m/s) plus the margin, not KIT's 9.6 + 3.3 ms.
  std::vector<Activation> acts;
  std::vector<int> buf;
  append_activations(m, ext, {0.1, y17, 0.006, 0.006, 1.1}, 0.0, acts, buf);
  ASSERT_EQ(acts.size(), 1u);
  EXPECT_NEAR(acts[0].duration, 0.006 / 1.1 + ext.margin, 1e-12);
  // By name in a scenario, with its keys; an unknown rule lists the valid ones.
  auto sc = config::Scenario::from_string("rules:\n  rule: extent\n  min_overlap: 0.5\n", "t.yaml");
  const NozzleRules read = read_nozzle_rules(sc.root().section("rules", ""));
  EXPECT_EQ(read.rule, "extent");
  EXPECT_DOUBLE_EQ(read.min_overlap, 0.5);
  auto bad = config::Scenario::from_string("rules:\n  rule: widest\n", "t.yaml");
  EXPECT_THROW(read_nozzle_rules(bad.root().section("rules", "")), config::Error);
  // The reach table: one reach per width, widths increasing; the error names the key.
  for (const char* yaml : {"rules:\n  reach: [0.003, 0.002]\n",
                           "rules:\n  reach_widths: [0.006, 0.004, 0.008]\n",
                           "rules:\n  min_overlap: 1.5\n", "rules:\n  margin: -0.001\n"}) {
    auto sc2 = config::Scenario::from_string(yaml, "t.yaml");
    try {
      read_nozzle_rules(sc2.root().section("rules", ""));
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const config::Error& e) {
      EXPECT_NE(std::string(e.what()).find("rules."), std::string::npos) << e.what();
    }
  }
}

TEST(SorterAlgorithms, AllRegisteredAndDocumented) {
  for (const char* name : {"none", "oracle", "line-scan", "predictive-tracking"}) {
    ASSERT_NO_THROW(AlgorithmRegistry::get(name)) << name;
    config::Documenter doc;
    auto root = doc.root();
    AlgorithmRegistry::get(name).keys(
        root.section("algorithm", "").section(algorithm_section_key(name), ""));
    if (std::string(name) != "none") {
      EXPECT_GT(doc.entries().size(), 4u) << name;
    }
  }
  config::Documenter doc;
  auto root = doc.root();
  AlgorithmRegistry::get("predictive-tracking").keys(root.section("algorithm", "").section("predictive_tracking", ""));
  const std::string md = doc.markdown();
  for (const char* key : {"tracking.gate", "tracking.score_hit", "detection.split_neck_ratio",
                          "detection.segmentation.classes", "nozzle_rules.extra_time",
                          "line_to_view_end"})
    EXPECT_NE(md.find(key), std::string::npos) << key;
}

TEST(SorterAlgorithms, BadSettingsNameTheKey) {
  const Machine m = test::default_machine();
  const auto ctx = test::context(m, test::camera_image(m), kFrameInterval);
  try {
    make("predictive-tracking", ctx,
         "algorithm:\n  predictive_tracking:\n    tracking:\n      gate: -1\n");
    FAIL();
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("algorithm.predictive_tracking.tracking.gate"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(make("line-scan", ctx, "algorithm:\n  line_scan:\n    min_area: 3\n"), config::Error);
  EXPECT_THROW(make("oracle", ctx,
                    "algorithm:\n  oracle:\n    nozzle_rules:\n      extra_time: -0.001\n"),
               config::Error);
}

TEST(SorterAlgorithms, NoneNeverFires) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  auto a = make("none", test::context(m, g, kFrameInterval));
  const auto discs = particle_stream(m, g, 0.2, 1, 20);
  EXPECT_TRUE(run_frames(*a, discs, g, 0, 60).activations.empty());
}

TEST(SorterAlgorithms, OracleFiresExactlyForRejectParticles) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  auto a = make("oracle", test::context(m, g, kFrameInterval));
  ASSERT_TRUE(a->needs_truth());
  const auto discs = particle_stream(m, g, 0.5, 2, 60);
  const auto run = run_frames(*a, discs, g, 0, 170);
  // True states, constant velocity: the prediction is exact up to rounding.
  const double worst = check_activations(m, discs, run.activations, 170 * kFrameInterval, 1e-9);
  EXPECT_LT(worst, 1e-9);
}

// The rule of a lone particle: never a nozzle for an accept particle; for a brick the nearest
// nozzle, and its neighbour on the brick's side only where the brick is further from the nearest
// than the jet's measured reach for its width; open for its passage plus the margin.
TEST(SorterAlgorithms, IdealNeverFiresAtAcceptParticlesAndBlowsEachBrickMinimally) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  const auto ctx = test::context(m, g, kFrameInterval);
  const auto all = particle_stream(m, g, 0.5, 2, 60);
  std::vector<test::MovingDisc> accept, reject;
  for (const auto& d : all) (ctx.class_eject[d.class_index] ? reject : accept).push_back(d);
  ASSERT_GT(accept.size(), 10u);
  ASSERT_GT(reject.size(), 10u);
  // A reach table of its own, so that the check does not follow the measured defaults.
  const std::string table = "algorithm:\n  ideal:\n    nozzle_rules:\n      reach: [0.0035, 0.002, 0.0]\n";
  auto a = make("ideal", ctx, table);
  ASSERT_TRUE(a->needs_truth());
  EXPECT_TRUE(run_frames(*a, accept, g, 0, 170).activations.empty());
  auto b = make("ideal", ctx, table);
  const auto run = run_frames(*b, reject, g, 0, 170);
  NozzleRules rules;
  rules.rule = "reach";
  std::size_t matched = 0;
  int two = 0;
  for (const auto& d : reject) {
    const double t = d.time_at(m.nozzle_line_x());
    if (t > 170 * kFrameInterval) continue;
    const double y = d.y(t), centre = t + window_centre_offset(m, rules);
    std::vector<int> nozzles;
    for (const auto& act : run.activations) {
      if (std::fabs(act.start_time + 0.5 * act.duration - centre) > 1e-9) continue;
      nozzles.push_back(act.nozzle);
      EXPECT_NEAR(act.duration, d.diameter / d.vx + rules.margin, 1e-9) << d.id;
    }
    matched += nozzles.size();
    const int nearest = m.nearest_nozzle(y);
    const double off = y - m.nozzles()[nearest].y;
    // The table at the disc's width, linear between 4, 6 and 8 mm.
    const double w = d.diameter, reach = w <= 0.006 ? 0.0035 + (0.002 - 0.0035) * (w - 0.004) / 0.002
                                                    : 0.002 + (0.0 - 0.002) * (w - 0.006) / 0.002;
    std::vector<int> want{nearest};
    if (std::fabs(off) >= reach) want.push_back(nearest + (off > 0 ? 1 : -1));
    std::sort(want.begin(), want.end());
    std::sort(nozzles.begin(), nozzles.end());
    EXPECT_EQ(nozzles, want) << d.id << " width " << w << " offset " << off;
    two += want.size() == 2;
  }
  EXPECT_EQ(matched, run.activations.size());
  EXPECT_GT(two, 0);  // the neighbour does fire where the nearest alone does not reach
}

// Two bricks on one nozzle whose windows are 2 ms apart: under the paper's blocking rule (3.5 ms)
// the controller drops the second window of a plain plan; `ideal`, told the blocking time, starts it
// inside the first, so that the valve stays open for both and nothing is dropped.
TEST(SorterAlgorithms, IdealPlansAroundTheValvesBlocking) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  const double y = m.nozzles()[17].y, d = 0.005, v = 1.1;
  const NozzleRules rules;  // margin 2 ms: each window d / v + 2 ms
  const double window = d / v + rules.margin, gap = 0.002;
  std::vector<test::MovingDisc> discs(2);
  for (int i = 0; i < 2; ++i) {
    discs[i].id = i;
    discs[i].class_index = 0;  // brick
    discs[i].diameter = d;
    discs[i].vx = v;
    discs[i].y0 = y;
    discs[i].x0 = m.fov_start_x() + 0.01 - i * (window + gap) * v;
  }
  auto blocked_of = [&](double blocking_time, long long& merged) {
    auto ctx = test::context(m, g, kFrameInterval);
    ctx.blocking_time = blocking_time;
    auto a = make("ideal", ctx);
    const auto run = run_frames(*a, discs, g, 0, 80);
    EXPECT_EQ(run.activations.size(), 2u);
    coupling::NozzleController controller(static_cast<int>(m.nozzles().size()), coupling::ValveSettings{});
    for (const auto& act : run.activations) controller.command({act.nozzle, act.start_time, act.duration}, 0.0);
    merged = controller.counts().merged;
    return controller.counts().blocked;
  };
  long long merged = 0;
  EXPECT_EQ(blocked_of(0.0, merged), 1);  // not planned: the second brick's window is dropped
  EXPECT_EQ(merged, 0);
  EXPECT_EQ(blocked_of(coupling::ValveSettings{}.blocking_time, merged), 0);
  EXPECT_EQ(merged, 1);  // joined to the first: the valve open across the gap
}

// Predictive tracking on rendered discs: nozzles exact; start within 0.5 ms (0.55 mm of belt
// travel: the filter's position error after ~15 measurements of ~0.1 px centroid noise, plus the
// velocity error over the 58.6 mm prediction distance).
TEST(SorterAlgorithms, PredictiveTrackingHitsEveryRejectParticle) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  auto a = make("predictive-tracking", test::context(m, g, kFrameInterval));
  const auto discs = particle_stream(m, g, 0.5, 3, 60);
  const auto run = run_frames(*a, discs, g, 0, 170);
  const double worst = check_activations(m, discs, run.activations, 170 * kFrameInterval, 5e-4);
  RecordProperty("worst_start_error_ms", std::to_string(1e3 * worst));
  std::map<std::string, double> stats;
  for (const auto& [k, v] : a->statistics()) stats[k] = v;
  EXPECT_GT(stats["tracks_confirmed"], 30);
  // No spurious tracks: the only unconfirmed ones are particles that entered in the last frames.
  EXPECT_LE(stats["tracks_started"] - stats["tracks_confirmed"], 3);
}

// Line scan: nozzles exact for particles without cross-belt motion; start within one scan line of
// belt travel plus the seam (0.5 ms), since it assumes the belt speed, the particles move at 1.1.
TEST(SorterAlgorithms, LineScanFiresAfterTheFixedDelay) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  auto a = make("line-scan", test::context(m, g, kFrameInterval));
  const auto discs = particle_stream(m, g, 0.5, 4, 60, true);
  const auto run = run_frames(*a, discs, g, 0, 170);
  check_activations(m, discs, run.activations, 170 * kFrameInterval, 5e-4);
}

// A checkpoint in the middle of the stream: the resumed algorithm gives bit-identical activations
// and the same state as the one that ran through.
TEST(SorterAlgorithms, SaveLoadRoundTripIsExact) {
  const Machine m = test::default_machine();
  const ImageGeometry g = test::camera_image(m);
  const auto ctx = test::context(m, g, kFrameInterval);
  const auto discs = particle_stream(m, g, 0.4, 5, 50);
  for (const char* name : {"none", "oracle", "ideal", "line-scan", "predictive-tracking"}) {
    auto through = make(name, ctx);
    const auto all = run_frames(*through, discs, g, 0, 120);
    auto first = make(name, ctx);
    run_frames(*first, discs, g, 0, 57);
    ArchiveWriter w;
    first->save_state(w);
    auto resumed = make(name, ctx);
    ArchiveReader rd(w.bytes());
    resumed->load_state(rd);
    EXPECT_TRUE(rd.at_end()) << name;
    const auto rest = run_frames(*resumed, discs, g, 57, 120);
    ASSERT_EQ(rest.per_frame.size(), 63u);
    for (std::size_t k = 0; k < rest.per_frame.size(); ++k) {
      const auto& x = rest.per_frame[k];
      const auto& y = all.per_frame[57 + k];
      ASSERT_EQ(x.size(), y.size()) << name << " frame " << 57 + k;
      for (std::size_t i = 0; i < x.size(); ++i) {
        EXPECT_EQ(x[i].nozzle, y[i].nozzle);
        EXPECT_EQ(x[i].start_time, y[i].start_time);  // bit for bit
        EXPECT_EQ(x[i].duration, y[i].duration);
      }
    }
    if (std::string(name) != "none") {
      EXPECT_FALSE(all.activations.empty()) << name;
    }
    // The same state afterwards, byte for byte.
    ArchiveWriter a1, a2;
    through->save_state(a1);
    resumed->save_state(a2);
    EXPECT_EQ(a1.bytes(), a2.bytes()) << name;
  }
}

TEST(SorterAlgorithms, CorruptCheckpointIsRefused) {
  const Machine m = test::default_machine();
  const auto ctx = test::context(m, test::camera_image(m), kFrameInterval);
  auto a = make("predictive-tracking", ctx);
  ArchiveWriter w;
  make("line-scan", ctx)->save_state(w);
  ArchiveReader rd(w.bytes());
  EXPECT_THROW(a->load_state(rd), std::runtime_error);
}
