#include "tiny_data.hpp"

#include "sortsim/gridsort/deployment.hpp"
#include "sortsim/gridsort/evaluation.hpp"
#include "sortsim/gridsort/training.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using namespace sortsim;
using namespace sortsim::gridsort;

namespace {

TrainOptions tiny_options(const std::string& data, const std::string& out) {
  TrainOptions o;
  o.data_dir = data;
  o.out_path = out;
  o.preset = "";
  o.spec = tiny::tiny_spec();
  o.batch_size = 8;
  o.learning_rate = 3e-3;  // not the paper's 1e-4: a few dozen steps must show learning here
  o.lr_decay = 0.9;
  o.threads = 1;
  o.seed = 3;
  return o;
}

// A shared tiny data set: 600 frames, two time blocks.
const std::string& data_dir() {
  static const std::string dir = [] {
    const std::string d = tiny::temp_dir("train_data");
    tiny::write_tiny_dataset(d, 600, 11);
    return d;
  }();
  return dir;
}

}  // namespace

TEST(GridsortTraining, AFewStepsReduceTheLossAndBeatAlwaysBackground) {
  const std::string out = tiny::temp_dir("train_a") + ".model";
  TrainOptions o = tiny_options(data_dir(), out);
  o.epochs = 4;
  o.max_batches_per_epoch = 40;
  const TrainReport r = train(o);
  ASSERT_EQ(r.epochs.size(), 4u);
  EXPECT_LT(r.epochs.back().mean_loss, 0.7 * r.epochs.front().mean_loss);
  // Always-background scores 1 on the background and 0 on both particle classes: a mean class
  // accuracy of 1/3. The forecast must know where the discs of each class will be.
  const Dataset data = Dataset::open(data_dir());
  const Model m = Model::load(out);
  const Confusion c = evaluate_split(m, data, Split::test, RunMode::window, 1, 0);
  EXPECT_GT(c.mean_class_accuracy(), 0.5) << c.table();
  EXPECT_GT(c.class_accuracy(2), 0.3) << c.table();  // brick, the class to eject
  EXPECT_GT(c.class_accuracy(0), 0.5) << c.table();
  EXPECT_NEAR(r.epochs.back().validation_mean_class_accuracy,
              evaluate_split(m, data, Split::validation, RunMode::window, 1, 0).mean_class_accuracy(),
              1e-12);
  fs::remove(out);
  fs::remove(out + ".checkpoint");
}

TEST(GridsortTraining, SameSeedSameWeightsAndResumeEqualsOneRun) {
  const std::string a = tiny::temp_dir("train_b") + ".model";
  const std::string b = tiny::temp_dir("train_c") + ".model";
  TrainOptions o = tiny_options(data_dir(), a);
  o.mode = RunMode::streaming;
  o.outputs_per_sequence = 3;
  o.epochs = 2;
  o.max_batches_per_epoch = 3;
  o.validation_frames = 20;
  train(o);
  // The same run in two parts: one epoch, then --resume to two.
  TrainOptions o1 = o;
  o1.out_path = b;
  o1.epochs = 1;
  train(o1);
  TrainOptions o2 = o1;
  o2.epochs = 2;
  o2.resume = true;
  o2.learning_rate = 1.0;  // ignored on resume: the checkpoint's settings win
  const TrainReport r = train(o2);
  EXPECT_EQ(r.epochs.size(), 2u);
  const Model ma = Model::load(a), mb = Model::load(b);
  EXPECT_EQ(ma.flat_parameters(), mb.flat_parameters());
  EXPECT_EQ(ma.info().trained_for, RunMode::streaming);
  EXPECT_EQ(ma.info().warmup_frames, 4);
  for (const auto& p : {a, b}) {
    fs::remove(p);
    fs::remove(p + ".checkpoint");
  }
}

// --init: a fine-tune starts from the given model's weights (zero epochs' worth of change is not
// possible, so compare with the same steps from fresh weights: they must differ, and from the same
// init twice they must agree); a network of another shape is refused with both named. --stride
// below --outputs makes overlapping sequences: more training items per epoch.
TEST(GridsortTraining, FineTuningStartsFromTheGivenModelAndStrideSetsTheSequences) {
  const std::string base = tiny::temp_dir("train_init_base") + ".model";
  TrainOptions o = tiny_options(data_dir(), base);
  o.mode = RunMode::window;
  o.epochs = 1;
  o.max_batches_per_epoch = 3;
  o.validation_frames = 10;
  train(o);
  const std::string a = tiny::temp_dir("train_init_a") + ".model";
  const std::string b = tiny::temp_dir("train_init_b") + ".model";
  const std::string fresh = tiny::temp_dir("train_init_fresh") + ".model";
  TrainOptions f = tiny_options(data_dir(), a);
  f.mode = RunMode::streaming;
  f.outputs_per_sequence = 4;
  f.epochs = 1;
  f.max_batches_per_epoch = 2;
  f.validation_frames = 10;
  f.init_path = base;
  const TrainReport ra = train(f);
  f.out_path = b;
  train(f);
  EXPECT_EQ(Model::load(a).flat_parameters(), Model::load(b).flat_parameters());
  f.out_path = fresh;
  f.init_path.clear();
  const TrainReport rf = train(f);
  EXPECT_NE(Model::load(a).flat_parameters(), Model::load(fresh).flat_parameters());
  EXPECT_NE(Model::load(a).info().training_json.find(base), std::string::npos);
  EXPECT_EQ(ra.training_items, rf.training_items);
  f.sequence_stride = 1;
  f.out_path = b;
  const TrainReport rs = train(f);
  EXPECT_GT(rs.training_items, 3 * rf.training_items) << "stride 1 against 4";

  TrainOptions other = f;
  other.init_path = base;
  other.spec.lstm_filters += 2;
  try {
    train(other);
    ADD_FAILURE() << "a model of another shape was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--init"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("different network"), std::string::npos) << e.what();
  }
  for (const auto& p : {base, a, b, fresh}) {
    fs::remove(p);
    fs::remove(p + ".checkpoint");
  }
}

// A model fine-tuned on a denser feed records the feeds of both trainings, so that a run at either
// load is not warned about and one beyond both is.
TEST(GridsortTraining, FineTuningKeepsTheRangeOfFeedsTrainedOn) {
  const std::string sparse = tiny::temp_dir("train_feed_sparse"), dense = tiny::temp_dir("train_feed_dense");
  tiny::write_tiny_dataset(sparse, 300, 5, 0.1);
  tiny::write_tiny_dataset(dense, 300, 6, 0.4);
  const std::string base = tiny::temp_dir("train_feed_base") + ".model";
  const std::string tuned = tiny::temp_dir("train_feed_tuned") + ".model";
  TrainOptions o = tiny_options(sparse, base);
  o.mode = RunMode::window;
  o.epochs = 1;
  o.max_batches_per_epoch = 1;
  o.validation_frames = 10;
  train(o);
  const ModelGeometry g0 = Model::load(base).info().geometry;
  EXPECT_DOUBLE_EQ(g0.mass_flow_min, 0.1);
  EXPECT_DOUBLE_EQ(g0.mass_flow_max, 0.1);
  o.data_dir = dense;
  o.out_path = tuned;
  o.init_path = base;
  train(o);
  const ModelGeometry g = Model::load(tuned).info().geometry;
  EXPECT_DOUBLE_EQ(g.mass_flow, 0.4);
  EXPECT_DOUBLE_EQ(g.mass_flow_min, 0.1);
  EXPECT_DOUBLE_EQ(g.mass_flow_max, 0.4);
  EXPECT_EQ(kinematics_mismatch(g, 0.0, 0.1), "");
  EXPECT_EQ(kinematics_mismatch(g, 0.0, 0.5), "");
  EXPECT_NE(kinematics_mismatch(g, 0.0, 0.6).find("trained 100-400 g/s"), std::string::npos);
  // The inputs' standardisation: the data's unless the --init model's is asked for.
  const Standardisation s_dense = Dataset::open(dense).info().standardisation;
  const Standardisation s_base = g0.standardisation;
  ASSERT_NE(s_dense.mean, s_base.mean) << "the tiny feeds should differ in brightness";
  EXPECT_EQ(g.standardisation.mean, s_dense.mean);
  EXPECT_EQ(g.standardisation.variance, s_dense.variance);
  o.standardisation = "init";
  train(o);
  const ModelGeometry gi = Model::load(tuned).info().geometry;
  EXPECT_EQ(gi.standardisation.mean, s_base.mean);
  EXPECT_EQ(gi.standardisation.variance, s_base.variance);
  EXPECT_NE(Model::load(tuned).info().training_json.find("\"standardisation\":\"init\""),
            std::string::npos);
  // Trained afresh on the dense feed alone: that feed only; there is no model to keep it from.
  o.init_path.clear();
  EXPECT_THROW(train(o), std::invalid_argument);
  o.standardisation = "Init";  // a misspelt choice is refused, not taken as "data"
  EXPECT_THROW(train(o), std::invalid_argument);
  o.standardisation = "data";
  train(o);
  EXPECT_DOUBLE_EQ(Model::load(tuned).info().geometry.mass_flow_min, 0.4);
  for (const auto& p : {base, tuned}) {
    fs::remove(p);
    fs::remove(p + ".checkpoint");
  }
  fs::remove_all(sparse);
  fs::remove_all(dense);
}

// Two data sets trained on together (a sparse and a dense feed): every item of both is drawn once
// per epoch, the model serves the range of both feeds, and a set that would feed the network
// differently is refused with what differs.
TEST(GridsortTraining, SeveralDataSetsAreTrainedOnTogether) {
  const std::string sparse = tiny::temp_dir("train_mix_sparse"), dense = tiny::temp_dir("train_mix_dense");
  tiny::write_tiny_dataset(sparse, 300, 5, 0.1);
  tiny::write_tiny_dataset(dense, 200, 6, 0.4);
  const std::string out = tiny::temp_dir("train_mix") + ".model";
  TrainOptions o = tiny_options(sparse, out);
  o.epochs = 1;
  o.max_batches_per_epoch = 2;
  o.validation_frames = 10;
  const long long alone_sparse = train(o).training_items;
  o.data_dir = dense;
  const long long alone_dense = train(o).training_items;
  o.data_dir = sparse;
  o.more_data_dirs = {dense};
  const TrainReport r = train(o);
  EXPECT_EQ(r.training_items, alone_sparse + alone_dense);
  const ModelGeometry g = Model::load(out).info().geometry;
  EXPECT_DOUBLE_EQ(g.mass_flow, 0.1);  // the first set's
  EXPECT_DOUBLE_EQ(g.mass_flow_min, 0.1);
  EXPECT_DOUBLE_EQ(g.mass_flow_max, 0.4);
  EXPECT_EQ(kinematics_mismatch(g, 0.0, 0.4), "");

  const std::string other = tiny::temp_dir("train_mix_other");
  {
    DatasetInfo info = tiny::tiny_info();
    info.input_frames = 5;
    DatasetWriter w(other, info, true);
    SyntheticBelt belt(tiny::tiny_belt(7));
    cv::Mat rgb, labels;
    for (int f = 0; f < 100; ++f) {
      belt.next(rgb, labels);
      w.add(rgb, labels, belt.frame(), belt.frame() * 0.005);
    }
    w.finish();
  }
  o.more_data_dirs = {other};
  try {
    train(o);
    ADD_FAILURE() << "a data set of other input_frames was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(other), std::string::npos) << m;
    EXPECT_NE(m.find("input_frames is 5, expected 4"), std::string::npos) << m;
  }
  fs::remove(out);
  fs::remove(out + ".checkpoint");
  for (const auto& d : {sparse, dense, other}) fs::remove_all(d);
}

TEST(GridsortTraining, BadOptionsAreRefused) {
  TrainOptions o = tiny_options(data_dir(), tiny::temp_dir("train_d") + ".model");
  o.epochs = 0;
  EXPECT_THROW(train(o), std::invalid_argument);
  o.epochs = 1;
  o.resume = true;
  EXPECT_THROW(train(o), std::invalid_argument);  // no checkpoint
  o.resume = false;
  o.data_dir = tiny::temp_dir("no_data");
  EXPECT_THROW(train(o), std::runtime_error);
}

TEST(GridsortEvaluation, ConfusionTableInThePapersOrder) {
  Confusion c = Confusion::for_classes({"sand_lime_brick", "brick"}, {false, true});
  cv::Mat truth(2, 4, CV_8UC1), forecast(2, 4, CV_8UC1);
  truth.setTo(0);
  forecast.setTo(0);
  truth.at<uchar>(0, 0) = 2, forecast.at<uchar>(0, 0) = 2;  // brick right
  truth.at<uchar>(0, 1) = 2, forecast.at<uchar>(0, 1) = 0;  // brick missed
  truth.at<uchar>(1, 0) = 1, forecast.at<uchar>(1, 0) = 1;  // sand-lime right
  forecast.at<uchar>(1, 3) = 1;                             // background taken for sand-lime
  c.add(truth, forecast);
  EXPECT_DOUBLE_EQ(c.class_accuracy(2), 0.5);
  EXPECT_DOUBLE_EQ(c.class_accuracy(1), 1.0);
  EXPECT_DOUBLE_EQ(c.class_accuracy(0), 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(c.pixel_accuracy(), 6.0 / 8.0);
  const std::string t = c.table();
  // Brick (to eject) first, then sand-lime brick, background last, as in Table 1.
  EXPECT_LT(t.find("\nbrick"), t.find("\nsand_lime_brick"));
  EXPECT_LT(t.find("\nsand_lime_brick"), t.find("\nbackground"));
  EXPECT_NE(c.json().find("\"pixel_accuracy\": 0.75"), std::string::npos) << c.json();
}
