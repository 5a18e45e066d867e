#include "tiny_data.hpp"

#include "sortsim/gridsort/activation.hpp"
#include "sortsim/gridsort/deployment.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace fs = std::filesystem;
using namespace sortsim;
using namespace sortsim::gridsort;

namespace {

// A 30 x 64 forecast at 1 mm per pixel, nozzle row 15, v_avg 2.4 m/s = 12 rows per 5 ms frame,
// P = 4; column 0 starts at y = -32 mm. The default machine: 36 nozzles at 5 mm pitch centred on
// y = 0 (nozzle i at y = (i - 17.5) * 5 mm).
ForecastGeometry hand_geometry() {
  ForecastGeometry g;
  g.height_px = 30;
  g.width_px = 64;
  g.nozzle_row = 15.0;
  g.row_length = 0.001;
  g.y_first = -0.032;
  g.column_width = 0.001;
  g.horizon_frames = 4;
  g.frame_interval = 0.005;
  g.average_speed = 2.4;
  return g;
}

ActivationSettings brick_only() {
  ActivationSettings s;
  s.eject_values = {2};
  s.min_blob_area_px = 4;
  return s;
}

const ForecastBox* box_at(const std::vector<ForecastBox>& boxes, int col_begin) {
  for (const auto& b : boxes)
    if (b.col_begin == col_begin) return &b;
  return nullptr;
}

}  // namespace

TEST(GridsortActivation, HandMadeForecastGivesThePapersNozzlesTimesAndDurations) {
  const sorter::Machine machine{sorter::MachineSpec{}};
  ActivationExtractor ex(hand_geometry(), brick_only(), machine);
  EXPECT_DOUBLE_EQ(ex.geometry().rows_per_frame(), 12.0);
  cv::Mat map(30, 64, CV_8UC1, cv::Scalar(0));
  map(cv::Rect(10, 6, 10, 8)).setTo(2);   // brick, rows [6, 14): centre 10, 5 rows before chi_N
  map(cv::Rect(40, 5, 8, 8)).setTo(1);    // sand-lime brick: never ejected
  map(cv::Rect(50, 0, 6, 2)).setTo(2);    // brick, centre row 1: 14 rows = 1.17 frames early
  map(cv::Rect(30, 27, 1, 2)).setTo(2);   // 2 px: too small to count
  const double now = 1.0;
  const auto acts = ex.extract(map, now);
  // Edges y = -32 + 10 = -22 mm and -32 + 20 = -12 mm: nearest nozzles round(-4.4 + 17.5) = 13 and
  // round(-2.4 + 17.5) = 15.
  ASSERT_EQ(acts.size(), 3u);
  // t - k = (chi_N - c_x) / v + P = 5 / 12 + 4 frames; the valve is open l / v = 8 / 12 frames,
  // centred on the centre's arrival.
  // Shifted as every valve window: later by the jets' lean, earlier by the valve delay.
  const double centre = now + (5.0 / 12.0 + 4.0) * 0.005 + sorter::window_centre_offset(machine, brick_only().rules);
  const double duration = 8.0 / 12.0 * 0.005;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(acts[i].nozzle, 13 + i);
    EXPECT_NEAR(acts[i].duration, duration, 1e-12);
    EXPECT_NEAR(acts[i].start_time, centre - 0.5 * duration, 1e-12);
  }
  ASSERT_EQ(ex.boxes().size(), 2u);  // the 2-pixel blob is dropped, sand-lime is not a box
  const ForecastBox* b = box_at(ex.boxes(), 10);
  ASSERT_TRUE(b);
  EXPECT_DOUBLE_EQ(b->centre_row, 10.0);
  EXPECT_DOUBLE_EQ(b->arrival_frames, 5.0 / 12.0 + 4.0);
  EXPECT_DOUBLE_EQ(b->duration_frames, 8.0 / 12.0);
  EXPECT_EQ(b->nozzle_first, 13);
  EXPECT_EQ(b->nozzle_last, 15);
  EXPECT_TRUE(b->emitted);
  const ForecastBox* far = box_at(ex.boxes(), 50);
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->arrival_frames, 14.0 / 12.0 + 4.0, 1e-12);
  EXPECT_FALSE(far->emitted);  // outside the +-0.625-frame band: a later forecast acts on it

  // The next frame's forecast of the same particle, 12 rows on: inside the band again (7 rows past
  // chi_N), with the same arrival time: nothing new is issued.
  cv::Mat next(30, 64, CV_8UC1, cv::Scalar(0));
  next(cv::Rect(10, 18, 10, 8)).setTo(2);
  EXPECT_TRUE(ex.extract(next, now + 0.005).empty());
  EXPECT_EQ(ex.suppressed(), 1);
  // A forecast that puts it a row further upstream (arrives 1/12 frame later) only extends the
  // window already issued, from its end.
  cv::Mat late(30, 64, CV_8UC1, cv::Scalar(0));
  late(cv::Rect(10, 17, 10, 8)).setTo(2);
  const auto ext = ex.extract(late, now + 0.005);
  ASSERT_EQ(ext.size(), 3u);
  for (const auto& a : ext) {
    EXPECT_NEAR(a.start_time, centre + 0.5 * duration, 1e-12);
    EXPECT_NEAR(a.start_time + a.duration, centre + 0.005 / 12.0 + 0.5 * duration, 1e-12);
  }
}

TEST(GridsortActivation, BandZeroIssuesEveryBoxAndSorterRulesAreOffered) {
  const sorter::Machine machine{sorter::MachineSpec{}};
  ActivationSettings s = brick_only();
  s.emit_band_frames = 0;
  ActivationExtractor ex(hand_geometry(), s, machine);
  cv::Mat map(30, 64, CV_8UC1, cv::Scalar(0));
  map(cv::Rect(50, 0, 6, 2)).setTo(2);
  const auto acts = ex.extract(map, 0.0);
  ASSERT_FALSE(acts.empty());
  // Centre row 1: t - k = (15 - 1) / 12 + 4 frames.
  const double shift = sorter::window_centre_offset(machine, s.rules);
  const double centre = (14.0 / 12.0 + 4.0) * 0.005 + shift;
  EXPECT_NEAR(acts[0].start_time + 0.5 * acts[0].duration, centre, 1e-12);
  EXPECT_TRUE(ex.extract(map, 0.0).size() == acts.size());  // issued again: no merging here

  s.emit_band_frames = 1.25;
  s.sorter_rules = true;
  ActivationExtractor sx(hand_geometry(), s, machine);
  cv::Mat m2(30, 64, CV_8UC1, cv::Scalar(0));
  m2(cv::Rect(10, 11, 10, 8)).setTo(2);  // centre row 15 = chi_N
  const auto sa = sx.extract(m2, 1.0);
  ASSERT_FALSE(sa.empty());
  // The sorter's duration rule: ceil(8 mm / 4.8 mm) * 4.8 ms + 3.3 ms = 12.9 ms, centred on the
  // centre's arrival at now + 20 ms.
  EXPECT_NEAR(sa[0].duration, 0.0129, 1e-9);
  EXPECT_NEAR(sa[0].start_time + 0.5 * sa[0].duration, 1.020 + shift, 1e-9);
}

// The default camera's trained geometry: 408 x 293 px over 180 x 129 mm, its view ending 58.6 mm
// before a nozzle line at x = 15 mm, the paper's split, P = 10.
static ModelGeometry s1_camera_model() {
  ModelGeometry t;
  t.image.width_px = 408;
  t.image.height_px = 293;
  t.image.x_last = 0.015 - 0.0586;
  t.image.x_first = t.image.x_last - 0.129;
  t.image.y_first = -0.09;
  t.image.y_last = 0.09;
  t.rows = split_rows(ImageSplit{}, 293);
  t.horizon_frames = 10;
  return t;
}

TEST(GridsortActivation, ForecastGeometryFollowsTheDeploymentShift) {
  ModelGeometry t = s1_camera_model();
  const DeploymentRows dep = deployment_rows(t.image, t.rows.input_rows(),
                                             t.input_end_to_nozzle_m(), 0.015);
  const ForecastGeometry g = forecast_geometry(t, dep, t.image, 0, 0, 1.1, 0.005);
  EXPECT_EQ(g.height_px, 49);
  EXPECT_EQ(g.width_px, 408);
  EXPECT_NEAR(g.row_length, 0.129 / 293, 1e-15);
  // Virtual nozzle at the middle of the 49 target rows (24.5); the live input ends 0.26 mm
  // upstream of the ideal end, so the real nozzle line is 0.6 rows further downstream.
  EXPECT_NEAR(g.nozzle_row, 24.5 - dep.shift_m / g.row_length, 1e-12);
  EXPECT_GT(g.nozzle_row, 24.5);
  const ForecastGeometry half = forecast_geometry(t, dep, t.image, 98, 204, 1.1, 0.005);
  EXPECT_NEAR(half.nozzle_row, 2 * g.nozzle_row, 1e-9);
  EXPECT_NEAR(half.column_width, 2 * g.column_width, 1e-15);
  EXPECT_NEAR(g.rows_per_frame(), 1.1 * 0.005 / (0.129 / 293), 1e-12);
}

TEST(GridsortAlgorithm, AModelForAnotherCameraIsAClearError) {
  const DatasetInfo data = tiny::tiny_info();
  const std::string dir = tiny::temp_dir("algo");
  fs::create_directories(dir);
  Model::create(tiny::tiny_model_info(data), 1).save(dir + "/tiny.model");
  const sorter::Machine machine{sorter::MachineSpec{}};
  sorter::AlgorithmContext ctx;
  ctx.machine = &machine;
  ctx.image = data.image;
  ctx.image.width_px = 80;  // wider frames at the same field of view: smaller pixels across
  ctx.frame_interval = 0.0025;
  ctx.scenario_dir = dir;
  ctx.class_names = data.class_names;
  ctx.class_eject = data.class_eject;
  auto sc = config::Scenario::from_string("algorithm:\n  gridsort:\n    model: tiny.model\n",
                                          dir + "/s.yaml");
  auto section = sc.root().section("algorithm", "").section("gridsort", "");
  try {
    sorter::AlgorithmRegistry::get("gridsort").create(ctx, section);
    FAIL() << "no error";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("algorithm.gridsort.model"), std::string::npos) << m;
    EXPECT_NE(m.find("image width: trained 64 px, this camera 80 px"), std::string::npos) << m;
    EXPECT_NE(m.find("frame interval: trained 5 ms, this camera 2.5 ms"), std::string::npos) << m;
  }
  // A model that is not there names both places looked in.
  auto sc2 = config::Scenario::from_string("algorithm:\n  gridsort:\n    model: none.model\n",
                                           dir + "/s.yaml");
  try {
    sorter::AlgorithmRegistry::get("gridsort").create(ctx, sc2.root().section("algorithm", "").section("gridsort", ""));
    FAIL() << "no error";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("neither in"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(GridsortAlgorithm, RunsInTheLoopOnAMatchingCamera) {
  // The tiny model on a tiny camera whose nozzle line is where the virtual one was: frames go in,
  // forecasts come out, and every activation is for a nozzle of the machine and in the future.
  const DatasetInfo data = tiny::tiny_info();
  const std::string dir = tiny::temp_dir("algo_run");
  fs::create_directories(dir);
  Model::create(tiny::tiny_model_info(data, RunMode::streaming), 2).save(dir + "/tiny.model");
  sorter::MachineSpec ms;
  ms.belt.speed = data.belt_speed;  // the tiny belt's 2.7 m/s
  const sorter::Machine machine{ms};
  sorter::AlgorithmContext ctx;
  ctx.machine = &machine;
  ctx.image = data.image;
  // Put the live camera so that x_N lies where the virtual nozzle line was in training.
  const double shift = machine.nozzle_line_x() -
                       data.image.x_of_row(data.rows.virtual_nozzle_row());
  ctx.image.x_first += shift;
  ctx.image.x_last += shift;
  ctx.frame_interval = data.frame_interval;
  ctx.scenario_dir = dir;
  ctx.class_names = data.class_names;
  ctx.class_eject = data.class_eject;
  auto sc = config::Scenario::from_string(
      "algorithm:\n  gridsort:\n    model: tiny.model\n    threads: 1\n    emit_band_frames: 0\n",
      dir + "/s.yaml");
  auto algo = sorter::AlgorithmRegistry::get("gridsort").create(
      ctx, sc.root().section("algorithm", "").section("gridsort", ""));
  SyntheticBelt belt(tiny::tiny_belt(4));
  cv::Mat rgb, labels;
  long long n = 0;
  for (int f = 0; f < 30; ++f) {
    belt.next(rgb, labels);
    sorter::Frame frame;
    frame.rgb = rgb;
    frame.time = 0.005 * f;
    frame.index = f;
    for (const auto& a : algo->on_frame(frame)) {
      EXPECT_GE(a.nozzle, 0);
      EXPECT_LT(a.nozzle, ms.nozzles.count);
      EXPECT_GE(a.start_time, frame.time);
      EXPECT_GT(a.duration, 0.0);
      ++n;
    }
  }
  double forecasts = -1;
  for (const auto& [k, v] : algo->statistics())
    if (k == "forecasts") forecasts = v;
  EXPECT_EQ(forecasts, 30 - 4 + 1);
  (void)n;  // an untrained model may or may not forecast bricks
  fs::remove_all(dir);
}

// eject_probability: pixels of a class to eject that the forecast gives less than the threshold
// fall back to background; other classes and likely pixels are kept; 0 keeps the paper's map.
TEST(GridsortKeepLikelyEjects, ResetsUnlikelyEjectPixelsOnly) {
  cv::Mat map(1, 4, CV_8UC1), prob(1, 4, CV_32FC3);
  const uchar values[4] = {1, 1, 2, 0};
  const float p[4][3] = {{0.1f, 0.8f, 0.1f}, {0.45f, 0.5f, 0.05f}, {0.3f, 0.2f, 0.5f}, {0.9f, 0.05f, 0.05f}};
  for (int x = 0; x < 4; ++x) {
    map.at<uchar>(0, x) = values[x];
    for (int k = 0; k < 3; ++k) prob.at<cv::Vec3f>(0, x)[k] = p[x][k];
  }
  cv::Mat out;
  keep_likely_ejects(map, prob, {1}, 0.7, out);
  EXPECT_EQ(out.at<uchar>(0, 0), 1);  // 0.8 >= 0.7
  EXPECT_EQ(out.at<uchar>(0, 1), 0);  // most likely, but only 0.5
  EXPECT_EQ(out.at<uchar>(0, 2), 2);  // not a class to eject: as forecast
  EXPECT_EQ(out.at<uchar>(0, 3), 0);
  keep_likely_ejects(map, prob, {1}, 0.0, out);
  EXPECT_EQ(cv::countNonZero(out != map), 0);
}

// A model trained at 1.1 m/s and 100 g/s: another belt speed is named with how far and how late the
// forecast lands (P = 10 frames of 5 ms: 0.2 m/s more is 10 mm, 7.7 ms at 1.3 m/s), another load
// beyond a factor 1.25 with the factor; within the tolerances, and for unknown values, nothing.
TEST(GridsortAlgorithm, AnotherFeedIsNamedWithHowMuchItDiffers) {
  ModelGeometry t;
  t.horizon_frames = 10;
  t.frame_interval = 0.005;
  t.belt_speed = 1.1;
  t.mass_flow = 0.1;
  EXPECT_EQ(kinematics_mismatch(t, 1.1, 0.1), "");
  EXPECT_EQ(kinematics_mismatch(t, 1.11, 0.12), "") << "within 2 % and a factor 1.25";
  const std::string fast = kinematics_mismatch(t, 1.3, 0.1);
  EXPECT_NE(fast.find("belt speed: trained 1.1 m/s, this scenario 1.3 m/s (+18.2 %)"), std::string::npos) << fast;
  EXPECT_NE(fast.find("10 mm short"), std::string::npos) << fast;
  EXPECT_NE(fast.find("7.69 ms late"), std::string::npos) << fast;
  EXPECT_EQ(fast.find("mass flow"), std::string::npos) << fast;
  const std::string loaded = kinematics_mismatch(t, 1.1, 0.5);
  EXPECT_NE(loaded.find("mass flow: trained 100 g/s, this scenario 500 g/s (5x)"), std::string::npos) << loaded;
  EXPECT_EQ(loaded.find("belt speed"), std::string::npos) << loaded;
  t.mass_flow = 0.0;  // a model that does not record it
  EXPECT_EQ(kinematics_mismatch(t, 1.1, 0.5), "");
  // A model fine-tuned (--init) on a denser feed serves the range of both, and 1.25x beyond.
  t.mass_flow = 0.4;
  t.mass_flow_min = 0.1;
  t.mass_flow_max = 0.4;
  EXPECT_EQ(kinematics_mismatch(t, 1.1, 0.1), "");
  EXPECT_EQ(kinematics_mismatch(t, 1.1, 0.25), "");
  EXPECT_EQ(kinematics_mismatch(t, 1.1, 0.5), "");
  const std::string above = kinematics_mismatch(t, 1.1, 0.6);
  EXPECT_NE(above.find("mass flow: trained 100-400 g/s, this scenario 600 g/s (1.5x)"), std::string::npos) << above;
  const std::string below = kinematics_mismatch(t, 1.1, 0.05);
  EXPECT_NE(below.find("trained 100-400 g/s, this scenario 50 g/s (0.5x)"), std::string::npos) << below;
  EXPECT_NE(below.find("less often"), std::string::npos) << below;
}

// The belt-speed correction: at 1.3 m/s a model trained at 1.1 places each particle
// (1.3 - 1.1) m/s x 10 x 5 ms = 10 mm short after its P frames, so the nozzle line moves 10 mm
// upstream in the forecast's rows (earlier activations); the same speed, or no recorded speed, moves
// nothing.
TEST(GridsortAlgorithm, AFasterBeltMovesTheNozzleLineByTheForecastsShortfall) {
  ModelGeometry t = s1_camera_model();
  t.frame_interval = 0.005;
  t.belt_speed = 1.1;
  EXPECT_NEAR(speed_lead(t, 1.3, 0.005), 0.010, 1e-12);
  EXPECT_NEAR(speed_lead(t, 0.9, 0.005), -0.010, 1e-12);
  EXPECT_EQ(speed_lead(t, 1.1, 0.005), 0.0);
  const DeploymentRows dep = deployment_rows(t.image, t.rows.input_rows(),
                                             t.input_end_to_nozzle_m(), 0.015);
  const ForecastGeometry same = forecast_geometry(t, dep, t.image, 0, 0, 1.3, 0.005);
  const ForecastGeometry fast =
      forecast_geometry(t, dep, t.image, 0, 0, 1.3, 0.005, speed_lead(t, 1.3, 0.005));
  EXPECT_NEAR(same.nozzle_row - fast.nozzle_row, 0.010 / same.row_length, 1e-9);
  t.belt_speed = 0.0;  // not recorded: no correction
  EXPECT_EQ(speed_lead(t, 1.3, 0.005), 0.0);
}

// The model the loop uses by default is in models/, streams (one step per frame: the real-time
// choice), and records the feed it was trained on, so that another belt speed or load is named.
TEST(GridsortAlgorithm, TheDefaultModelIsThereStreamsAndRecordsItsFeed) {
  const std::string path = resolve_model_path(GridsortSettings{}.model, "");
  ASSERT_FALSE(path.empty()) << GridsortSettings{}.model << " not in " << models_dir();
  const Model m = Model::load(path);
  EXPECT_EQ(m.info().trained_for, RunMode::streaming);
  EXPECT_EQ(m.info().spec.preset, "fast");
  EXPECT_NEAR(m.info().geometry.belt_speed, 1.1, 1e-9);     // scenarios/training.yaml (S1's belt)
  // Trained at 100 g/s (scenarios/training.yaml), fine-tuned at 400 (training-dense.yaml).
  EXPECT_NEAR(m.info().geometry.mass_flow_min, 0.1, 1e-9);
  EXPECT_NEAR(m.info().geometry.mass_flow_max, 0.4, 1e-9);
  EXPECT_NEAR(m.info().geometry.frame_interval, 0.005, 1e-12);
  EXPECT_EQ(kinematics_mismatch(m.info().geometry, 1.1, 0.1), "");  // S1
  EXPECT_EQ(kinematics_mismatch(m.info().geometry, 1.1, 0.5), "");  // S2
  EXPECT_NE(kinematics_mismatch(m.info().geometry, 1.1, 0.7).find("mass flow"), std::string::npos);
  EXPECT_NE(kinematics_mismatch(m.info().geometry, 1.1, 0.05).find("mass flow"), std::string::npos);
}
