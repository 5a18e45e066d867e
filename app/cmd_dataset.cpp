// sortsim dataset SCENARIO --out DIR | sortsim dataset --from-images FOLDER --out DIR:
// GridSort training data, cut by the virtual nozzle array (gridsort/dataset.hpp).
#include "checks.hpp"
#include "command.hpp"

#include "sortsim/core/config.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/dem/settings.hpp"
#include "sortsim/gridsort/dataset.hpp"
#include "sortsim/gridsort/deployment.hpp"
#include "sortsim/sorter/camera_stream.hpp"
#include "sortsim/sorter/machine.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace sortsim::app {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string scenario, from_images, out;
  std::vector<std::string> overrides;
  double duration = -1.0;
  long long seed = -1;
  int input_frames = 10, horizon = 10, split_blocks = 5;
  std::vector<double> split{0.8, 0.1, 0.1};
  std::vector<double> parts{0.46, 0.37, 1.0 / 6.0};
  std::string targets;  // default: labels for a scenario, segmentation for images
  bool keep_empty_start = false, force = false;
  // --from-images
  std::string classes = "sand_lime_brick,brick", eject = "brick", segmentation_file;
  double pixel_size = 0.0, fps = 0.0, belt_speed = 0.0;
  long long max_frames = 0;
  std::string command_line;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

gridsort::DatasetInfo base_info(const Options& o) {
  gridsort::DatasetInfo i;
  if (o.split.size() != 3 || o.parts.size() != 3)
    throw std::invalid_argument("--split and --parts take three numbers each");
  i.command = o.command_line;
  i.input_frames = o.input_frames;
  i.horizon_frames = o.horizon;
  i.split_fractions = {o.split[0], o.split[1], o.split[2]};
  i.split_blocks = o.split_blocks;
  i.image_split = {o.parts[0], o.parts[1], o.parts[2]};
  return i;
}

void from_scenario(const Options& o) {
  if (o.targets != "labels" && o.targets != "segmentation")
    throw std::invalid_argument("--targets must be labels or segmentation, found '" + o.targets + "'");
  config::Scenario scenario = config::Scenario::load(o.scenario);
  for (const auto& a : o.overrides) scenario.set(a);
  if (o.seed >= 0) scenario.set("seed=" + std::to_string(o.seed));
  // The machine's numbers for the record (belt speed, nozzle line); read from a copy, so that the
  // run's own readers see the scenario untouched.
  config::Scenario copy = scenario;
  const sorter::MachineSpec machine = sorter::read_machine(copy.root());
  config::Scenario copy2 = scenario;
  const double mass_flow = dem::read_settings(copy2.root()).feeder.mass_flow;
  std::unique_ptr<gridsort::DatasetWriter> writer;
  std::unique_ptr<gridsort::TargetMaker> maker;
  bool started = o.keep_empty_start;
  long long skipped = 0;
  sorter::run_camera_stream(
      scenario, o.duration,
      [&](const sorter::CameraStreamInfo& cam) {
        gridsort::DatasetInfo i = base_info(o);
        i.source = "scenario";
        i.source_path = o.scenario;
        i.targets = o.targets;
        i.image = cam.image;
        i.frame_interval = cam.frame_interval;
        i.belt_speed = machine.belt.speed;
        i.mass_flow = mass_flow;
        i.nozzle_line_x = machine.nozzles.x;
        i.class_names = cam.class_names;
        i.class_eject = cam.class_eject;
        i.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : 0;
        config::Scenario seg_copy = scenario;
        const auto seg = gridsort::read_gridsort_settings(
            seg_copy.root().section("algorithm", "").section("gridsort", ""), cam.class_names);
        writer = std::make_unique<gridsort::DatasetWriter>(o.out, i, o.force);
        writer->set_scenario_yaml(scenario.to_yaml());
        maker = std::make_unique<gridsort::TargetMaker>(o.targets, writer->info().rows,
                                                        seg.segmentation);
        const auto& r = writer->info().rows;
        info("dataset: " + std::to_string(cam.image.width_px) + "x" +
             std::to_string(cam.image.height_px) + " px frames every " +
             config::format_double(1e3 * cam.frame_interval) + " ms; input rows [" +
             std::to_string(r.input_begin) + ", " + std::to_string(r.input_end) +
             "), target rows [" + std::to_string(r.target_begin) + ", " +
             std::to_string(r.target_end) + "), targets from " + o.targets);
      },
      [&](const sorter::CameraFrame& f) {
        // The belt is empty until the first particles reach the camera: those frames teach nothing.
        if (!started && !maker->input_has_particles(f.rgb, f.class_labels)) {
          ++skipped;
          return true;
        }
        started = true;
        writer->add(f.rgb, maker->target(f.rgb, f.class_labels), f.index, f.time);
        return o.max_frames <= 0 || writer->frames() < o.max_frames;
      });
  if (!writer) throw std::runtime_error("the scenario gave no camera frames");
  const auto d = writer->finish();
  if (skipped) info("dataset: skipped " + std::to_string(skipped) + " frames of empty belt");
  std::printf("{\"dataset\": \"%s\", \"frames\": %lld, \"mean_rgb\": [%.3f, %.3f, %.3f]}\n",
              o.out.c_str(), d.frame_count, d.standardisation.mean[0], d.standardisation.mean[1],
              d.standardisation.mean[2]);
}

void from_images(const Options& o) {
  const std::string targets = o.targets.empty() ? "segmentation" : o.targets;
  if (targets != "segmentation")
    throw std::invalid_argument("--from-images: camera images have no labels; use --targets "
                                "segmentation (the default)");
  if (!fs::is_directory(o.from_images))
    throw std::invalid_argument("--from-images: '" + o.from_images + "' is not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(o.from_images)) {
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg"))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());  // name order: frames numbered with leading zeros
  if (files.empty())
    throw std::invalid_argument("--from-images: no PNG or JPEG files in '" + o.from_images + "'");
  if (o.max_frames > 0 && static_cast<long long>(files.size()) > o.max_frames)
    files.resize(o.max_frames);

  gridsort::DatasetInfo i = base_info(o);
  i.source = "images";
  i.source_path = o.from_images;
  i.targets = targets;
  i.class_names = split_list(o.classes);
  const auto ejected = split_list(o.eject);
  for (const auto& n : ejected)
    if (std::find(i.class_names.begin(), i.class_names.end(), n) == i.class_names.end())
      throw std::invalid_argument("--eject: '" + n + "' is not one of --classes " + o.classes);
  for (const auto& n : i.class_names)
    i.class_eject.push_back(std::find(ejected.begin(), ejected.end(), n) != ejected.end());
  const cv::Mat first = cv::imread(files[0], cv::IMREAD_COLOR);
  if (first.empty()) throw std::runtime_error("cannot read image '" + files[0] + "'");
  // Rows run along the belt, row 0 upstream, as the simulated camera's; a real camera's frames may
  // need rotating before they come here.
  i.image.width_px = first.cols;
  i.image.height_px = first.rows;
  i.image.x_first = 0.0;
  i.image.x_last = o.pixel_size * first.rows;
  i.image.y_first = -0.5 * o.pixel_size * first.cols;
  i.image.y_last = 0.5 * o.pixel_size * first.cols;
  i.frame_interval = o.fps > 0 ? 1.0 / o.fps : 0.0;
  i.belt_speed = o.belt_speed;

  tracking::SegmentationSettings seg;
  if (!o.segmentation_file.empty()) {
    config::Scenario s = config::Scenario::load(o.segmentation_file);
    seg = tracking::read_segmentation(s.root(), i.class_names);
    s.check_unknown_keys();
  } else {
    config::Scenario s = config::Scenario::from_string("{}", "defaults");
    seg = tracking::read_segmentation(s.root(), i.class_names);  // built-in colour ranges
  }
  gridsort::DatasetWriter writer(o.out, i, o.force);
  gridsort::TargetMaker maker(targets, writer.info().rows, seg);
  Progress progress("dataset", static_cast<double>(files.size()));
  bool started = o.keep_empty_start;
  for (std::size_t k = 0; k < files.size(); ++k) {
    const cv::Mat bgr = cv::imread(files[k], cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("cannot read image '" + files[k] + "'");
    if (bgr.size() != first.size())
      throw std::runtime_error("image '" + files[k] + "' is " + std::to_string(bgr.cols) + "x" +
                               std::to_string(bgr.rows) + ", the first one " +
                               std::to_string(first.cols) + "x" + std::to_string(first.rows));
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    progress.update(static_cast<double>(k + 1));
    if (!started && !maker.input_has_particles(rgb, cv::Mat())) continue;
    started = true;
    writer.add(rgb, maker.target(rgb, cv::Mat()), static_cast<long long>(k),
               static_cast<double>(k) * i.frame_interval);
  }
  progress.finish();
  const auto d = writer.finish();
  std::printf("{\"dataset\": \"%s\", \"frames\": %lld, \"images\": %zu}\n", o.out.c_str(),
              d.frame_count, files.size());
}

// The settings that made a data set, as a command line (stored in dataset.json).
std::string command_line(const Options& o) {
  auto list = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ",") + config::format_double(x);
    return s;
  };
  std::string c = "sortsim dataset " +
                  (o.scenario.empty() ? "--from-images " + o.from_images : o.scenario) +
                  " --out " + o.out + " --input-frames " + std::to_string(o.input_frames) +
                  " --horizon " + std::to_string(o.horizon) + " --split " + list(o.split) +
                  " --split-blocks " + std::to_string(o.split_blocks) + " --parts " +
                  list(o.parts);
  if (!o.targets.empty()) c += " --targets " + o.targets;
  if (o.duration > 0) c += " --duration " + config::format_double(o.duration);
  if (o.seed >= 0) c += " --seed " + std::to_string(o.seed);
  for (const auto& a : o.overrides) c += " --set " + a;
  if (o.max_frames > 0) c += " --max-frames " + std::to_string(o.max_frames);
  if (o.keep_empty_start) c += " --keep-empty-start";
  return c;
}

void setup(CLI::App& sub) {
  static Options o;
  sub.add_option("scenario", o.scenario, "Scenario to run (DEM and camera; no air, no sorting)");
  sub.add_option("--from-images", o.from_images,
                 "Build from a real camera's image sequence instead: a folder of PNG/JPEG frames "
                 "in name order, rows along the belt (row 0 upstream), targets by HSI segmentation");
  sub.add_option("--out", o.out, "Output folder of the data set")->required();
  sub.add_option("--input-frames", o.input_frames, "N: input frames per sample")
      ->capture_default_str()->check(check::range(1, 100));
  sub.add_option("--horizon", o.horizon, "P: frames from the last input frame to the target")
      ->capture_default_str()->check(check::range(1, 100));
  sub.add_option("--split", o.split, "Train, validation, test fractions (by time blocks)")
      ->delimiter(',')->expected(3)->capture_default_str();
  sub.add_option("--split-blocks", o.split_blocks,
                 "Time blocks, each cut train | validation | test")
      ->capture_default_str()->check(check::range(1, 1000));
  sub.add_option("--parts", o.parts,
                 "Input, prediction gap and target fractions of the image height (paper: 0.46, "
                 "0.37, 1/6)")
      ->delimiter(',')->expected(3);
  sub.add_option("--targets", o.targets,
                 "labels (the renderer's exact class labels; default for a scenario) or "
                 "segmentation (HSI colour segmentation of the RGB target part, as for a real "
                 "camera; colour ranges from algorithm.gridsort.segmentation)")
      ->check(check::one_of({"labels", "segmentation"}));
  sub.add_option("--duration", o.duration, "Simulated seconds (default: the scenario's duration)")
      ->check(check::positive());
  sub.add_option("--seed", o.seed, "Random seed (overrides the scenario's seed)")
      ->check(check::non_negative());
  sub.add_option("--set", o.overrides, "Override a scenario value: --set camera.frame_every=10");
  sub.add_option("--max-frames", o.max_frames, "Stop after this many stored frames (0: no limit)")
      ->check(check::non_negative());
  sub.add_flag("--keep-empty-start", o.keep_empty_start,
               "Keep the frames before the first particle reaches the input part");
  sub.add_option("--classes", o.classes, "--from-images: particle classes in map order")
      ->capture_default_str();
  sub.add_option("--eject", o.eject, "--from-images: the classes to eject")->capture_default_str();
  sub.add_option("--segmentation", o.segmentation_file,
                 "--from-images: YAML file with the HSI colour ranges (classes.<name>.{hue_deg, "
                 "saturation, intensity}); default: the built-in brick and sand-lime brick ranges");
  sub.add_option("--pixel-size", o.pixel_size, "--from-images: metres per pixel on the belt")
      ->check(check::non_negative());
  sub.add_option("--fps", o.fps, "--from-images: camera frame rate (Hz)")
      ->check(check::non_negative());
  sub.add_option("--belt-speed", o.belt_speed, "--from-images: belt speed (m/s)")
      ->check(check::non_negative());
  sub.add_flag("--force", o.force, "Replace an existing data set in --out");
  sub.callback([] {
    run_guarded("dataset", [] {
      o.command_line = command_line(o);
      if (o.scenario.empty() == o.from_images.empty())
        throw std::invalid_argument("give either a SCENARIO or --from-images FOLDER");
      if (!o.scenario.empty()) {
        if (o.targets.empty()) o.targets = "labels";
        from_scenario(o);
      } else {
        from_images(o);
      }
      info("data set in " + o.out);
    });
  });
}

const bool registered = register_command(
    {"dataset",
     "Make GridSort training data: run a scenario's camera (or read a real camera's images), cut "
     "each frame into input part, prediction gap and target part (virtual nozzle array), store "
     "frames once with an index, class targets and standardisation statistics",
     setup, 40});

}  // namespace
}  // namespace sortsim::app
