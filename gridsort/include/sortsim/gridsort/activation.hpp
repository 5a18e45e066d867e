// From a forecast class map to nozzle activations (paper, Sec. 3.2): bounding boxes of the blobs of
// classes to eject; the nozzles from each box's cross-belt edges; the box centre's arrival at the
// nozzle line t = (chi_N - c_x) / v_avg + P + k and the duration dt = l / v_avg (frames, converted to
// seconds with the frame interval). The valve window is centred on the centre's arrival, so it opens
// when the box's leading edge reaches the nozzles and closes when its trailing edge has passed (the
// sorter's convention for every algorithm, sorter/nozzle_selection.hpp).
//
// A particle appears in the forecasts of several consecutive frames (the target part spans about four
// frames of travel). By default a box is acted on only from the forecast in which its centre is
// within half a band of the nozzle row (the most direct forecast), and a box whose window overlaps
// one already issued on the same nozzle is taken for the same particle and dropped.
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/sorter/machine.hpp"
#include "sortsim/sorter/nozzle_selection.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sortsim::gridsort {

// How the forecast image (H_out x W_out) maps to the machine.
struct ForecastGeometry {
  int height_px = 0, width_px = 0;  // H_out x W_out
  double nozzle_row = 0.0;          // chi_N: the nozzle line's row coordinate in the forecast
  double row_length = 0.0;          // m along the belt per forecast row
  double y_first = 0.0;             // m, cross-belt position of column 0's left edge
  double column_width = 0.0;        // m across the belt per forecast column
  int horizon_frames = 10;          // P
  double frame_interval = 0.0;      // s
  double average_speed = 0.0;       // m/s, v_avg (paper: the belt speed)
  // v_avg in forecast rows per frame.
  double rows_per_frame() const { return average_speed * frame_interval / row_length; }
};

struct ActivationSettings {
  std::vector<std::uint8_t> eject_values;  // map values (1 + class index) to eject
  int min_blob_area_px = 4;                // smaller blobs of the forecast are ignored
  // Band around the nozzle row, in frames of travel, in which a box's centre must lie to be acted
  // on; 0 acts on every box of every forecast (and leaves the merging to the nozzle controller).
  double emit_band_frames = 1.25;
  // "paper": nozzles from the box's edges, duration l / v_avg. "sorter": the sorter's shared rules
  // (nozzle nearest the box centre plus neighbours within half its width plus half a pitch,
  // quantised duration), for comparing algorithms on equal terms.
  bool sorter_rules = false;
  sorter::NozzleRules rules;  // for sorter_rules
};

// One box of the forecast, with what the paper computes from it.
struct ForecastBox {
  int row_begin = 0, row_end = 0, col_begin = 0, col_end = 0;  // [begin, end)
  int area_px = 0;
  std::uint8_t value = 0;          // majority map value among its pixels
  double centre_row = 0.0;         // c_x
  double arrival_frames = 0.0;     // t - k: (chi_N - c_x) / v_avg + P
  double duration_frames = 0.0;    // l / v_avg
  int nozzle_first = 0, nozzle_last = 0;  // inclusive
  bool emitted = false;
};

// `class_map` (CV_8UC1) into `out`, with the pixels of `eject_values` reset to background where
// `probabilities` (CV_32FC(classes), channel = map value) gives their class less than
// `min_probability`. 0 copies the map unchanged (the paper's most-likely class).
void keep_likely_ejects(const cv::Mat& class_map, const cv::Mat& probabilities,
                        const std::vector<std::uint8_t>& eject_values, double min_probability,
                        cv::Mat& out);

class ActivationExtractor {
 public:
  ActivationExtractor(const ForecastGeometry& geometry, const ActivationSettings& settings,
                      const sorter::Machine& machine);
  // `class_map`: the forecast made at frame time `frame_time` (CV_8UC1, H_out x W_out). Returns the
  // activations to issue now.
  std::vector<sorter::Activation> extract(const cv::Mat& class_map, double frame_time);
  const std::vector<ForecastBox>& boxes() const { return boxes_; }  // of the last forecast
  const ForecastGeometry& geometry() const { return geometry_; }
  long long suppressed() const { return suppressed_; }  // boxes taken for one already acted on

  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  ForecastGeometry geometry_;
  ActivationSettings settings_;
  const sorter::Machine* machine_;
  std::vector<ForecastBox> boxes_;
  std::vector<double> issued_until_;  // per nozzle: end of the last window issued (s)
  long long suppressed_ = 0;
  cv::Mat mask_, labels_, stats_, centroids_;
  std::vector<int> nozzle_buffer_;
};

}  // namespace sortsim::gridsort
