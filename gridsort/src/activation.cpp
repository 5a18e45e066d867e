#include "sortsim/gridsort/activation.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace sortsim::gridsort {

void keep_likely_ejects(const cv::Mat& class_map, const cv::Mat& probabilities,
                        const std::vector<std::uint8_t>& eject_values, double min_probability,
                        cv::Mat& out) {
  class_map.copyTo(out);
  if (min_probability <= 0.0) return;
  if (probabilities.size() != class_map.size() || probabilities.depth() != CV_32F)
    throw std::invalid_argument("keep_likely_ejects: probabilities must be CV_32F of the map's size");
  bool eject[256] = {};
  for (const auto v : eject_values) eject[v] = true;
  const int C = probabilities.channels();
  for (int y = 0; y < out.rows; ++y) {
    uchar* c = out.ptr<uchar>(y);
    const float* q = probabilities.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x, q += C)
      if (eject[c[x]] && c[x] < C && q[c[x]] < min_probability) c[x] = 0;
  }
}

ActivationExtractor::ActivationExtractor(const ForecastGeometry& g, const ActivationSettings& s,
                                         const sorter::Machine& machine)
    : geometry_(g), settings_(s), machine_(&machine) {
  if (g.height_px < 1 || g.width_px < 1 || !(g.row_length > 0) || !(g.column_width > 0) ||
      !(g.frame_interval > 0) || !(g.average_speed > 0))
    throw std::invalid_argument(
        "GridSort forecast geometry: sizes, pixel lengths, frame interval and speed must be > 0");
  issued_until_.assign(machine.nozzles().size(), -1e300);
}

std::vector<sorter::Activation> ActivationExtractor::extract(const cv::Mat& map, double now) {
  const auto& g = geometry_;
  if (map.type() != CV_8UC1 || map.rows != g.height_px || map.cols != g.width_px)
    throw std::invalid_argument("GridSort forecast must be an 8-bit " + std::to_string(g.width_px) +
                                "x" + std::to_string(g.height_px) + " class map");
  boxes_.clear();
  std::vector<sorter::Activation> out;
  mask_.create(map.size(), CV_8UC1);
  for (int y = 0; y < map.rows; ++y) {
    const uchar* p = map.ptr<uchar>(y);
    uchar* m = mask_.ptr<uchar>(y);
    for (int x = 0; x < map.cols; ++x)
      m[x] = std::find(settings_.eject_values.begin(), settings_.eject_values.end(), p[x]) !=
                     settings_.eject_values.end()
                 ? 255
                 : 0;
  }
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  const double v = g.rows_per_frame();
  const double dt = g.frame_interval;
  for (int i = 1; i < n; ++i) {
    ForecastBox b;
    b.col_begin = stats_.at<int>(i, cv::CC_STAT_LEFT);
    b.row_begin = stats_.at<int>(i, cv::CC_STAT_TOP);
    b.col_end = b.col_begin + stats_.at<int>(i, cv::CC_STAT_WIDTH);
    b.row_end = b.row_begin + stats_.at<int>(i, cv::CC_STAT_HEIGHT);
    b.area_px = stats_.at<int>(i, cv::CC_STAT_AREA);
    if (b.area_px < settings_.min_blob_area_px) continue;
    // Majority class among the blob's pixels (matters only when several classes are ejected).
    int votes[256] = {0};
    for (int y = b.row_begin; y < b.row_end; ++y)
      for (int x = b.col_begin; x < b.col_end; ++x)
        if (labels_.at<int>(y, x) == i) ++votes[map.at<uchar>(y, x)];
    b.value = static_cast<std::uint8_t>(std::max_element(votes, votes + 256) - votes);
    // Paper, Sec. 3.2: t = (chi_N - c_x) / v_avg + P + k, dt = l / v_avg, in frames.
    b.centre_row = 0.5 * (b.row_begin + b.row_end);
    b.arrival_frames = (g.nozzle_row - b.centre_row) / v + g.horizon_frames;
    b.duration_frames = (b.row_end - b.row_begin) / v;
    const double y_lo = g.y_first + b.col_begin * g.column_width;
    const double y_hi = g.y_first + b.col_end * g.column_width;
    b.nozzle_first = machine_->nearest_nozzle(y_lo);
    b.nozzle_last = machine_->nearest_nozzle(y_hi);
    const double lead = b.arrival_frames - g.horizon_frames;  // frames from the forecast's time
    const double half_band = 0.5 * settings_.emit_band_frames;
    const bool band = settings_.emit_band_frames > 0;
    if (band && !(lead >= -half_band && lead < half_band)) {
      boxes_.push_back(b);
      continue;
    }
    std::vector<sorter::Activation> acts;
    const double centre_time = now + b.arrival_frames * dt;
    if (settings_.sorter_rules) {
      sorter::NozzlePrediction p;
      p.arrival_time = centre_time;
      p.y = 0.5 * (y_lo + y_hi);
      p.length = (b.row_end - b.row_begin) * g.row_length;
      p.width = y_hi - y_lo;
      sorter::append_activations(*machine_, settings_.rules, p, now, acts, nozzle_buffer_);
    } else {
      const double duration = b.duration_frames * dt;
      // The valve's opening delay (sorter_rules.lead_time) and the jets' forward lean (the particle
      // meets the blast past the nozzle line) apply whichever rule picks nozzles.
      const double at_jet = centre_time + sorter::window_centre_offset(*machine_, settings_.rules);
      const double start = std::max(now, at_jet - 0.5 * duration);
      const double end = at_jet + 0.5 * duration;
      for (int k = b.nozzle_first; k <= b.nozzle_last; ++k)
        acts.push_back({k, start, end - start});
    }
    bool any = false;
    for (auto a : acts) {
      double& until = issued_until_[a.nozzle];
      const double end = a.start_time + a.duration;
      if (band && a.start_time < until) {
        // Seen before (the previous frame's forecast of the same particle): issue only what
        // reaches beyond the window already asked for, so nothing is blown twice or left out.
        if (end <= until) continue;
        a.start_time = until;
        a.duration = end - until;
      }
      until = std::max(until, end);
      out.push_back(a);
      any = true;
    }
    if (!any) ++suppressed_;
    b.emitted = any;
    boxes_.push_back(b);
  }
  return out;
}

void ActivationExtractor::save_state(ArchiveWriter& out) const {
  out.tag("gridsort_activations");
  out.write(issued_until_);
  out.write<long long>(suppressed_);
}

void ActivationExtractor::load_state(ArchiveReader& in) {
  in.tag("gridsort_activations");
  std::vector<double> until;
  in.read(until);
  if (until.size() != issued_until_.size())
    throw std::runtime_error("GridSort checkpoint: the nozzle count differs from this machine's");
  issued_until_ = until;
  suppressed_ = in.read<long long>();
}

}  // namespace sortsim::gridsort
