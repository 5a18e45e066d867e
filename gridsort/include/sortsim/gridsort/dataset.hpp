// GridSort data sets: camera frames cut by the virtual nozzle array, stored once, from which samples
// (N input frames, the target P frames after the last one) are built by index.
//
// On disk, a folder:
//   dataset.json   settings that made it, camera geometry, classes, split, standardisation
//                  statistics, class pixel counts; written last, so its presence means complete
//   frames.bin     the input part of every frame, PNG-encoded RGB, one after the other
//   targets.bin    the target part of every frame as a class map (PNG, 8 bit: 0 background,
//                  1 + class index)
//   index.bin      per frame: camera frame number, time, offsets and sizes in the two blobs
//   scenario.yaml  the resolved scenario (when made from one)
// PNG keeps the data lossless at roughly a third of the raw size for rendered frames, and the class
// maps at a few hundred bytes each.
#pragma once

#include "sortsim/gridsort/image_split.hpp"
#include "sortsim/core/image_geometry.hpp"
#include "sortsim/tracking/segmentation.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sortsim::gridsort {

enum class Split { train = 0, validation = 1, test = 2 };
const char* split_name(Split s);

// Per-channel statistics of the input parts over the whole data set (paper, Sec. 3.1: feature-wise
// standardisation with mean and variance of the data set), in 8-bit units, RGB order.
struct Standardisation {
  std::array<double, 3> mean{0.0, 0.0, 0.0};
  std::array<double, 3> variance{1.0, 1.0, 1.0};
};

struct DatasetInfo {
  int format_version = 1;
  std::string source;        // "scenario" or "images"
  std::string source_path;   // the scenario file or the image folder
  std::string targets;       // "labels" (renderer's exact labels) or "segmentation" (HSI colour)
  std::string command;       // the command line that made it
  int input_frames = 10;     // N
  int horizon_frames = 10;   // P: the target is P frames after the last input frame
  ImageSplit image_split;
  SplitRows rows;            // the cut of the camera image
  std::array<double, 3> split_fractions{0.8, 0.1, 0.1};  // train / validation / test
  int split_blocks = 5;      // time blocks, each divided train | validation | test
  ImageGeometry image;  // the full camera image (metres unknown for --from-images: 0)
  double frame_interval = 0.0;  // s between stored frames (0: unknown)
  double belt_speed = 0.0;      // m/s (0: unknown)
  double mass_flow = 0.0;       // kg/s of the feed, all classes (0: unknown)
  double nozzle_line_x = 0.0;   // m, the machine's x_N (information only)
  std::vector<std::string> class_names;  // class index order; map value = 1 + index
  std::vector<bool> class_eject;
  std::uint64_t seed = 0;
  // Filled when the data set is finished.
  long long frame_count = 0;
  Standardisation standardisation;
  std::vector<long long> target_pixels;  // per map value (0 = background), over all targets
  int classes() const { return 1 + static_cast<int>(class_names.size()); }  // incl. background
};

// Writes a data set. Frames go to the blobs as they arrive (nothing is held in memory but the
// index); dataset.json is written by finish(). A writer destroyed before finish() removes what it
// wrote, so a folder is either a complete data set or none.
class DatasetWriter {
 public:
  // Prepares `dir` (refused if not empty unless `force`). `info.rows` is computed from
  // info.image_split and info.image.height_px.
  DatasetWriter(const std::string& dir, DatasetInfo info, bool force);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // `rgb`: the full camera frame (CV_8UC3, RGB); `target_classes`: the class map of the target part
  // only (CV_8UC1, rows.target_rows() x width) or of the full frame (then cut here).
  void add(const cv::Mat& rgb, const cv::Mat& target_classes, long long frame_index, double time);
  long long frames() const;
  const DatasetInfo& info() const;
  // Stores the resolved scenario beside the data set.
  void set_scenario_yaml(const std::string& yaml);
  DatasetInfo finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a data set. Decoding is thread-safe (positioned reads, no shared stream).
class Dataset {
 public:
  // Throws std::runtime_error naming the folder and what is wrong (missing, incomplete, corrupt).
  static Dataset open(const std::string& dir);
  Dataset(Dataset&&) noexcept;
  Dataset& operator=(Dataset&&) noexcept;
  ~Dataset();

  const DatasetInfo& info() const;
  const std::string& dir() const;
  int frame_count() const;
  long long frame_index(int position) const;  // camera frame number of stored frame `position`
  double time(int position) const;
  cv::Mat input_rgb(int position) const;       // CV_8UC3, rows.input_rows() x width, RGB
  cv::Mat target_classes(int position) const;  // CV_8UC1, rows.target_rows() x width

  // Split of a stored frame: time blocks, each cut train | validation | test.
  Split split_of(int position) const;
  // Maximal runs [begin, end) of consecutive frames (no missing camera frame) within one split.
  std::vector<std::pair<int, int>> runs(Split s) const;
  // Window samples of a split: the positions of their last input frame j, such that frames
  // j - N + 1 .. j + P are consecutive and all in the split (so no test window overlaps a training
  // window, nor its target).
  std::vector<int> window_samples(Split s) const;
  // Streaming sequences of `length` input frames (warm-up + outputs) whose frames and targets lie
  // in the split: their first positions, `stride` apart within each run.
  std::vector<int> sequence_starts(Split s, int length, int stride) const;

 private:
  Dataset();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The class map of the target part of one camera frame: from the renderer's labels, or from HSI
// colour segmentation of the RGB target part (tracking::ColourSegmenter, what a user with a real camera
// has). The one place where GridSort segments images.
class TargetMaker {
 public:
  // `targets`: "labels" or "segmentation"; `segmentation`: the colour ranges (used for
  // "segmentation", and for spotting particles in the input part when there are no labels).
  TargetMaker(const std::string& targets, const SplitRows& rows,
              const tracking::SegmentationSettings& segmentation);
  ~TargetMaker();
  // `labels` may be empty for "segmentation".
  cv::Mat target(const cv::Mat& rgb, const cv::Mat& labels);
  // Whether any particle pixel is in the input part (to skip the empty belt at the start).
  bool input_has_particles(const cv::Mat& rgb, const cv::Mat& labels);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortsim::gridsort
