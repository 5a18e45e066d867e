#include "tiny_data.hpp"

#include <unistd.h>

#include <filesystem>

namespace sortsim::gridsort::tiny {

namespace fs = std::filesystem;

SyntheticBeltSettings tiny_belt(std::uint64_t seed) {
  SyntheticBeltSettings s;
  s.width_px = 64;
  s.height_px = 120;
  s.pixel_size = 0.001;
  s.speed_px_per_frame = 13.5;
  s.speed_spread = 0.0;
  s.discs_per_frame = 0.35;
  s.radius_min_px = 4.0;
  s.radius_max_px = 6.0;
  s.noise_sd = 3.0;
  s.seed = seed;
  return s;
}

DatasetInfo tiny_info() {
  DatasetInfo i;
  i.source = "synthetic";
  i.source_path = "tests";
  i.targets = "labels";
  i.input_frames = 4;
  i.horizon_frames = 4;
  i.image = SyntheticBelt(tiny_belt()).geometry(-0.05);
  i.frame_interval = 0.005;
  i.belt_speed = 13.5 * 0.001 / 0.005;  // 2.7 m/s: 13.5 px per frame
  i.nozzle_line_x = 0.015;
  i.class_names = SyntheticBelt::class_names();
  i.class_eject = {false, true};
  i.split_blocks = 2;
  i.rows = split_rows(i.image_split, i.image.height_px);
  return i;
}

std::string temp_dir(const std::string& name) {
  // The process id keeps tests that ctest runs side by side (-j) out of each other's files.
  const fs::path p = fs::temp_directory_path() /
                     ("sortsim_gridsort_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p.string();
}

DatasetInfo write_tiny_dataset(const std::string& dir, int frames, std::uint64_t seed, double mass_flow) {
  DatasetInfo info = tiny_info();
  info.mass_flow = mass_flow;
  DatasetWriter w(dir, info, true);
  SyntheticBelt belt(tiny_belt(seed));
  cv::Mat rgb, labels;
  for (int f = 0; f < frames; ++f) {
    belt.next(rgb, labels);
    w.add(rgb, labels, belt.frame(), belt.frame() * 0.005);
  }
  return w.finish();
}

ModelSpec tiny_spec(int classes) {
  ModelSpec s;
  s.preset = "tiny-test";
  s.input_height_px = 28;
  s.input_width_px = 32;
  s.encoder = {{8, 3, 2, 2}, {16, 3, 2, 2}};
  s.lstm_layers = 2;
  s.lstm_filters = 16;
  s.lstm_kernel = 5;
  s.decoder = {{8, 3, 2, 2}, {8, 3, 1, 2}};
  s.output_height_px = 14;
  s.output_width_px = 32;
  s.classes = classes;
  return s;
}

ModelInfo tiny_model_info(const DatasetInfo& data, RunMode mode) {
  ModelInfo m;
  m.spec = tiny_spec(data.classes());
  m.geometry = model_geometry(data);
  m.trained_for = mode;
  m.warmup_frames = data.input_frames;
  return m;
}

}  // namespace sortsim::gridsort::tiny
