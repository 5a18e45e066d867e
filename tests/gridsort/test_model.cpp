#include "tiny_data.hpp"

#include "sortsim/gridsort/model.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace sortsim;
using namespace sortsim::gridsort;

namespace {

std::vector<cv::Mat> tiny_inputs(const DatasetInfo& info, int n, std::uint64_t seed = 5) {
  SyntheticBelt belt(tiny::tiny_belt(seed));
  std::vector<cv::Mat> out;
  cv::Mat rgb, labels;
  for (int i = 0; i < n; ++i) {
    belt.next(rgb, labels);
    out.push_back(rgb.rowRange(info.rows.input_begin, info.rows.input_end).clone());
  }
  return out;
}

double max_abs_diff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// A runner restored from another's checkpoint after 6 frames gives the same next 4 forecasts, bit
// for bit, in both modes.
void expect_checkpoint_resumes_exactly(const Model& m, const std::vector<cv::Mat>& inputs,
                                       Precision precision) {
  for (RunMode mode : {RunMode::window, RunMode::streaming}) {
    ForecastRunner a(m, mode, 20, 64, 1, precision), b(m, mode, 20, 64, 1, precision);
    for (int i = 0; i < 6; ++i) a.push(inputs[i]);
    ArchiveWriter w;
    a.save_state(w);
    ArchiveReader r(w.bytes());
    b.load_state(r);
    for (int i = 6; i < 10; ++i) {
      ASSERT_TRUE(a.push(inputs[i]));
      ASSERT_TRUE(b.push(inputs[i]));
      EXPECT_TRUE(identical(a.probabilities(), b.probabilities()))
          << run_mode_name(mode) << ", " << precision_name(precision);
    }
  }
}

}  // namespace

TEST(GridsortModel, PaperPresetShapesAndParameterCount) {
  const ModelSpec s = model_preset("paper", 3);
  const SpecShapes sh = spec_shapes(s);
  // Paper, Sec. 3.1: 132x408 in, 11x34x64 after the encoder, 88x408 out, 3,362,435 parameters;
  // the four 64-filter 5x5 ConvLSTM layers hold 3,277,824 of them.
  EXPECT_EQ(s.input_height_px, 132);
  EXPECT_EQ(s.input_width_px, 408);
  EXPECT_EQ(sh.feature_height, 11);
  EXPECT_EQ(sh.feature_width, 34);
  EXPECT_EQ(sh.feature_channels, 64);
  EXPECT_EQ(sh.decoder_height, 88);
  EXPECT_EQ(sh.decoder_width, 408);
  EXPECT_EQ(s.encoder.size(), 3u);
  EXPECT_EQ(s.decoder.size(), 3u);
  EXPECT_EQ(s.lstm_layers, 4);
  EXPECT_EQ(lstm_parameter_count(s), 3277824);
  EXPECT_EQ(parameter_count(s), 3362435);
  // The built network holds exactly what the spec counts.
  ModelInfo info;
  info.spec = s;
  info.geometry.rows = split_rows(ImageSplit{}, 293);
  info.geometry.image.width_px = 408;
  const Model m = Model::create(info, 1);
  EXPECT_EQ(m.parameter_count(), 3362435);
  EXPECT_NE(describe(s).find("3362435"), std::string::npos);
}

TEST(GridsortModel, FastPresetShapesAndParameterCount) {
  const ModelSpec s = model_preset("fast", 3);
  const SpecShapes sh = spec_shapes(s);
  EXPECT_EQ(sh.feature_height, 11);
  EXPECT_EQ(sh.feature_width, 34);
  EXPECT_EQ(sh.decoder_height, 44);
  EXPECT_EQ(sh.decoder_width, 204);
  ModelInfo info;
  info.spec = s;
  info.geometry.rows = split_rows(ImageSplit{}, 293);
  info.geometry.image.width_px = 408;
  const Model m = Model::create(info, 1);
  EXPECT_EQ(m.parameter_count(), parameter_count(s));
  EXPECT_LT(parameter_count(s), parameter_count(model_preset("paper", 3)) / 5);
  EXPECT_THROW(model_preset("huge"), std::invalid_argument);
}

TEST(GridsortModel, InconsistentSpecsAreRefused) {
  ModelSpec s = tiny::tiny_spec();
  s.output_height_px = 15;
  try {
    spec_shapes(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("decoder ends at 14x32"), std::string::npos) << e.what();
  }
  s = tiny::tiny_spec();
  s.encoder[0].kernel = 4;
  EXPECT_THROW(spec_shapes(s), std::invalid_argument);
}

TEST(GridsortModel, StreamingEqualsTheBatchedSequence) {
  const DatasetInfo data = tiny::tiny_info();
  const Model m = Model::create(tiny::tiny_model_info(data, RunMode::streaming), 7);
  const auto inputs = tiny_inputs(data, 12);
  const int W = m.info().warmup_frames;
  const auto batched = sequence_probabilities(m, inputs, W - 1);
  ASSERT_EQ(batched.size(), inputs.size() - W + 1);
  ForecastRunner run(m, RunMode::streaming, m.info().spec.output_height_px,
                     m.info().spec.output_width_px, 1);
  std::size_t k = 0;
  for (const auto& in : inputs) {
    if (!run.push(in)) continue;
    // Same arithmetic up to the encoder's batch blocking: equal to float rounding.
    EXPECT_LT(max_abs_diff(run.probabilities(), batched[k]), 1e-5) << "step " << k;
    ++k;
  }
  EXPECT_EQ(k, batched.size());
}

TEST(GridsortModel, WindowRunnerEqualsTheWindowFromZeroState) {
  const DatasetInfo data = tiny::tiny_info();
  const Model m = Model::create(tiny::tiny_model_info(data, RunMode::window), 8);
  const auto inputs = tiny_inputs(data, 9);
  const int N = data.input_frames;
  ForecastRunner run(m, RunMode::window, m.info().spec.output_height_px,
                     m.info().spec.output_width_px, 1);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const bool ready = run.push(inputs[i]);
    ASSERT_EQ(ready, static_cast<int>(i) >= N - 1);
    if (!ready) continue;
    const std::vector<cv::Mat> window(inputs.begin() + (i + 1 - N), inputs.begin() + i + 1);
    const auto p = sequence_probabilities(m, window, N - 1);
    ASSERT_EQ(p.size(), 1u);
    EXPECT_LT(max_abs_diff(run.probabilities(), p[0]), 1e-5) << "frame " << i;
  }
}

TEST(GridsortModel, SavedModelGivesIdenticalOutputsAndState) {
  const DatasetInfo data = tiny::tiny_info();
  const Model m = Model::create(tiny::tiny_model_info(data, RunMode::streaming), 9);
  const std::string dir = tiny::temp_dir("model_io");
  fs::create_directories(dir);
  const std::string path = dir + "/tiny.model";
  m.save(path);
  const Model loaded = Model::load(path);
  EXPECT_EQ(loaded.flat_parameters(), m.flat_parameters());
  EXPECT_EQ(loaded.info().geometry.rows.input_rows(), data.rows.input_rows());
  EXPECT_EQ(loaded.info().geometry.class_names, data.class_names);
  EXPECT_EQ(loaded.info().trained_for, RunMode::streaming);
  const auto inputs = tiny_inputs(data, 10);
  for (RunMode mode : {RunMode::window, RunMode::streaming}) {
    ForecastRunner a(m, mode, 20, 64, 1), b(loaded, mode, 20, 64, 1);
    for (const auto& in : inputs) {
      ASSERT_EQ(a.push(in), b.push(in));
      if (a.frames_seen() < 4) continue;
      EXPECT_TRUE(identical(a.probabilities(), b.probabilities()));
      EXPECT_TRUE(identical(a.class_map(), b.class_map()));
    }
    EXPECT_EQ(a.class_map().rows, 20);
    EXPECT_EQ(a.class_map().cols, 64);
  }
  // A runner restored from a checkpoint continues exactly.
  expect_checkpoint_resumes_exactly(m, inputs, Precision::float32);
  fs::remove_all(dir);
}

// bfloat16 keeps 8 bits of mantissa (relative rounding 2^-9 = 0.002 per op): the probabilities
// follow float32's to a few hundredths, the model's own weights stay float32, and a checkpoint
// (written as float32, which holds every bfloat16 exactly) resumes bit for bit.
TEST(GridsortModel, BfloatRunnerFollowsTheFloatOneAndResumesExactly) {
  EXPECT_EQ(precision_from_name("float32"), Precision::float32);
  EXPECT_EQ(precision_from_name("bfloat16"), Precision::bfloat16);
  EXPECT_EQ(precision_from_name("auto"),
            cpu_has_native_bfloat16() ? Precision::bfloat16 : Precision::float32);
  EXPECT_THROW(precision_from_name("float16"), std::invalid_argument);
  const DatasetInfo data = tiny::tiny_info();
  const Model m = Model::create(tiny::tiny_model_info(data, RunMode::streaming), 11);
  const std::vector<float> weights = m.flat_parameters();
  const auto inputs = tiny_inputs(data, 12);
  for (RunMode mode : {RunMode::window, RunMode::streaming}) {
    ForecastRunner f(m, mode, 20, 64, 1), b(m, mode, 20, 64, 1, Precision::bfloat16);
    EXPECT_EQ(b.precision(), Precision::bfloat16);
    double worst = 0.0;
    int forecasts = 0;
    for (const auto& in : inputs) {
      const bool ready = f.push(in);
      ASSERT_EQ(ready, b.push(in));
      if (!ready) continue;
      ASSERT_EQ(b.probabilities().type(), CV_32FC(data.classes()));
      worst = std::max(worst, max_abs_diff(f.probabilities(), b.probabilities()));
      ++forecasts;
    }
    EXPECT_GT(forecasts, 2);
    EXPECT_LT(worst, 0.03) << run_mode_name(mode);
    EXPECT_GT(worst, 0.0) << run_mode_name(mode) << ": bfloat16 ran as float32";
  }
  EXPECT_EQ(m.flat_parameters(), weights);
  expect_checkpoint_resumes_exactly(m, inputs, Precision::bfloat16);
}

TEST(GridsortModel, BadModelFilesGiveClearErrors) {
  const std::string dir = tiny::temp_dir("model_bad");
  fs::create_directories(dir);
  const std::string path = dir + "/x.model";
  std::ofstream(path) << "not a model";
  try {
    Model::load(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a GridSort model file"), std::string::npos);
  }
  const DatasetInfo data = tiny::tiny_info();
  Model::create(tiny::tiny_model_info(data), 1).save(path);
  fs::resize_file(path, fs::file_size(path) - 100);
  EXPECT_THROW(Model::load(path), std::runtime_error);
  EXPECT_THROW(Model::load(dir + "/missing.model"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(GridsortModel, WrongInputPartIsRefused) {
  const DatasetInfo data = tiny::tiny_info();
  ForecastRunner run(Model::create(tiny::tiny_model_info(data), 1), RunMode::window, 20, 64);
  try {
    run.push(cv::Mat(50, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 64x55 RGB"), std::string::npos) << e.what();
  }
}

TEST(GridsortModel, CudaIsRefusedClearlyWithoutIt) {
  if (cuda_available()) GTEST_SKIP() << "this LibTorch has CUDA";
  try {
    check_device("cuda");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no CUDA"), std::string::npos);
  }
  EXPECT_EQ(check_device("cpu"), "cpu");
}
