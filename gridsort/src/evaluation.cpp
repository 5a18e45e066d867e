#include "sortsim/gridsort/evaluation.hpp"

#include "info_json.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/core/progress.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sortsim::gridsort {

namespace fs = std::filesystem;

Confusion Confusion::for_classes(const std::vector<std::string>& names,
                                 const std::vector<bool>& eject) {
  Confusion c;
  c.labels.push_back("background");
  c.eject.push_back(0);
  for (std::size_t i = 0; i < names.size(); ++i) {
    c.labels.push_back(names[i]);
    c.eject.push_back(i < eject.size() && eject[i] ? 1 : 0);
  }
  c.counts.assign(c.labels.size(), std::vector<long long>(c.labels.size(), 0));
  return c;
}

void Confusion::add(const cv::Mat& truth, const cv::Mat& forecast) {
  if (truth.size() != forecast.size() || truth.type() != CV_8UC1 || forecast.type() != CV_8UC1)
    throw std::invalid_argument("confusion: truth and forecast must be 8-bit maps of one size");
  const int C = static_cast<int>(labels.size());
  for (int y = 0; y < truth.rows; ++y) {
    const uchar* t = truth.ptr<uchar>(y);
    const uchar* f = forecast.ptr<uchar>(y);
    for (int x = 0; x < truth.cols; ++x)
      if (t[x] < C && f[x] < C) ++counts[t[x]][f[x]];
  }
}

long long Confusion::total() const {
  long long n = 0;
  for (const auto& r : counts)
    for (long long v : r) n += v;
  return n;
}

double Confusion::class_accuracy(int c) const {
  long long row = 0;
  for (long long v : counts[c]) row += v;
  return row ? static_cast<double>(counts[c][c]) / row : std::nan("");
}

double Confusion::pixel_accuracy() const {
  long long diag = 0;
  for (std::size_t c = 0; c < counts.size(); ++c) diag += counts[c][c];
  const long long n = total();
  return n ? static_cast<double>(diag) / n : std::nan("");
}

double Confusion::mean_class_accuracy() const {
  double s = 0.0;
  int n = 0;
  for (int c = 0; c < static_cast<int>(counts.size()); ++c) {
    const double a = class_accuracy(c);
    if (!std::isnan(a)) s += a, ++n;
  }
  return n ? s / n : std::nan("");
}

namespace {
std::vector<int> table_order(const Confusion& c) {
  std::vector<int> order;
  for (int v = 1; v < static_cast<int>(c.labels.size()); ++v)
    if (c.eject[v]) order.push_back(v);
  for (int v = 1; v < static_cast<int>(c.labels.size()); ++v)
    if (!c.eject[v]) order.push_back(v);
  order.push_back(0);
  return order;
}
}  // namespace

std::string Confusion::table() const {
  const auto order = table_order(*this);
  std::ostringstream o;
  char b[64];
  o << "Pixel-wise class accuracies (rows: actual, columns: predicted; each row sums to 1)\n";
  std::snprintf(b, sizeof b, "%-18s", "actual \\ predicted");
  o << b;
  for (int v : order) {
    std::snprintf(b, sizeof b, " %16s", labels[v].substr(0, 16).c_str());
    o << b;
  }
  o << "   pixels\n";
  for (int a : order) {
    long long row = 0;
    for (long long v : counts[a]) row += v;
    std::snprintf(b, sizeof b, "%-18s", labels[a].substr(0, 18).c_str());
    o << b;
    for (int p : order) {
      if (row)
        std::snprintf(b, sizeof b, " %16.4g", static_cast<double>(counts[a][p]) / row);
      else
        std::snprintf(b, sizeof b, " %16s", "-");
      o << b;
    }
    o << "   " << row << "\n";
  }
  std::snprintf(b, sizeof b, "pixel accuracy %.4f, mean class accuracy %.4f\n", pixel_accuracy(),
                mean_class_accuracy());
  o << b;
  return o.str();
}

std::string Confusion::json() const {
  nlohmann::json j;
  j["labels"] = labels;
  j["eject"] = eject;
  j["counts"] = counts;
  nlohmann::json norm = nlohmann::json::array(), acc = nlohmann::json::object();
  for (std::size_t a = 0; a < counts.size(); ++a) {
    long long row = 0;
    for (long long v : counts[a]) row += v;
    nlohmann::json r = nlohmann::json::array();
    for (long long v : counts[a]) r.push_back(row ? static_cast<double>(v) / row : 0.0);
    norm.push_back(r);
    const double ca = class_accuracy(static_cast<int>(a));
    acc[labels[a]] = std::isnan(ca) ? nlohmann::json(nullptr) : nlohmann::json(ca);
  }
  j["row_normalised"] = norm;
  j["class_accuracy"] = acc;
  j["pixel_accuracy"] = pixel_accuracy();
  j["mean_class_accuracy"] = mean_class_accuracy();
  // The paper's Table 1 (b), DEM data: diagonal brick 0.97, sand-lime brick 0.96, background 0.98.
  j["paper_table1_dem"] = {{"brick", 0.97}, {"sand_lime_brick", 0.96}, {"background", 0.98}};
  return j.dump(2);
}

void check_model_fits_data(const ModelInfo& m, const DatasetInfo& d) {
  const auto& g = m.geometry;
  std::string diff;
  auto differ = [&](const std::string& what, const std::string& model, const std::string& data) {
    diff += "\n  " + what + ": model " + model + ", data set " + data;
  };
  if (g.image.width_px != d.image.width_px || g.rows.input_rows() != d.rows.input_rows() ||
      g.rows.target_rows() != d.rows.target_rows())
    differ("input part x target part (px)",
           std::to_string(g.image.width_px) + "x" + std::to_string(g.rows.input_rows()) + " / " +
               std::to_string(g.rows.target_rows()),
           std::to_string(d.image.width_px) + "x" + std::to_string(d.rows.input_rows()) + " / " +
               std::to_string(d.rows.target_rows()));
  if (g.input_frames != d.input_frames || g.horizon_frames != d.horizon_frames)
    differ("N, P", std::to_string(g.input_frames) + ", " + std::to_string(g.horizon_frames),
           std::to_string(d.input_frames) + ", " + std::to_string(d.horizon_frames));
  if (g.class_names != d.class_names) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
      return "[" + s + "]";
    };
    differ("classes", join(g.class_names), join(d.class_names));
  }
  if (!diff.empty())
    throw std::invalid_argument("the model does not fit the data set:" + diff);
}

Confusion evaluate_split(const Model& model, const Dataset& data, Split split, RunMode mode,
                         int threads, long long max_frames, double* ms_per_frame,
                         const std::function<void(int, const ForecastRunner&)>& on_forecast,
                         Precision precision) {
  check_model_fits_data(model.info(), data.info());
  const auto& d = data.info();
  const int P = d.horizon_frames;
  Confusion conf = Confusion::for_classes(d.class_names, d.class_eject);
  ForecastRunner runner(model, mode, d.rows.target_rows(), d.image.width_px, threads, precision);
  long long forecasts = 0, pushes = 0;
  double seconds = 0.0;
  for (const auto& [begin, end] : data.runs(split)) {
    runner.reset();
    for (int p = begin; p + P < end; ++p) {
      const cv::Mat in = data.input_rgb(p);
      const auto t0 = std::chrono::steady_clock::now();
      const bool ready = runner.push(in);
      seconds += wall_seconds_since(t0);
      ++pushes;
      if (!ready) continue;
      conf.add(data.target_classes(p + P), runner.class_map());
      if (on_forecast) on_forecast(p, runner);
      if (max_frames > 0 && ++forecasts >= max_frames) break;
    }
    if (max_frames > 0 && forecasts >= max_frames) break;
  }
  if (ms_per_frame) *ms_per_frame = pushes ? 1e3 * seconds / pushes : 0.0;
  return conf;
}

cv::Vec3b class_colour(int value, const std::vector<std::string>& names) {
  if (value == 0) return {35, 35, 40};
  const std::string n = value - 1 < static_cast<int>(names.size()) ? names[value - 1] : "";
  if (n.find("sand") != std::string::npos || n.find("lime") != std::string::npos)
    return {225, 225, 215};
  if (n.find("brick") != std::string::npos) return {200, 70, 40};
  static const cv::Vec3b palette[] = {{60, 160, 220}, {90, 200, 90}, {230, 200, 50},
                                      {180, 90, 200}, {240, 140, 40}};
  return palette[(value - 1) % 5];
}

cv::Mat side_by_side(const cv::Mat& input_rgb, const SplitRows& rows, const cv::Mat& truth,
                     const cv::Mat& forecast, const std::vector<std::string>& names) {
  const int W = input_rgb.cols, gap = std::max(4, rows.gap_rows()), margin = 8, caption = 18;
  const int H = caption + input_rgb.rows + gap + truth.rows;
  cv::Mat out(H, 2 * W + margin, CV_8UC3, cv::Scalar(255, 255, 255));
  auto paint = [&](const cv::Mat& map, cv::Mat dst) {
    cv::Mat f;
    if (map.size() != cv::Size(W, truth.rows))
      cv::resize(map, f, cv::Size(W, truth.rows), 0, 0, cv::INTER_NEAREST);
    else
      f = map;
    for (int y = 0; y < f.rows; ++y)
      for (int x = 0; x < f.cols; ++x) dst.at<cv::Vec3b>(y, x) = class_colour(f.at<uchar>(y, x), names);
  };
  for (int side = 0; side < 2; ++side) {
    const int x0 = side * (W + margin);
    cv::putText(out, side == 0 ? "last input frame / gap / truth" : "last input frame / gap / forecast",
                cv::Point(x0 + 2, caption - 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    input_rgb.copyTo(out(cv::Rect(x0, caption, W, input_rgb.rows)));
    out(cv::Rect(x0, caption + input_rgb.rows, W, gap)).setTo(cv::Scalar(128, 128, 128));
    paint(side == 0 ? truth : forecast,
          out(cv::Rect(x0, caption + input_rgb.rows + gap, W, truth.rows)));
  }
  return out;
}

EvaluateReport evaluate(const EvaluateOptions& o) {
  if (o.model_path.empty()) throw std::invalid_argument("--model: the model file is required");
  if (o.data_dir.empty()) throw std::invalid_argument("--data: the data set folder is required");
  const Model model = Model::load(o.model_path, o.device);
  const Dataset data = Dataset::open(o.data_dir);
  check_model_fits_data(model.info(), data.info());
  EvaluateReport r;
  r.mode = o.mode.empty() ? model.info().trained_for : run_mode(o.mode);
  if (r.mode != model.info().trained_for)
    warn("evaluating a model trained for " + std::string(run_mode_name(model.info().trained_for)) +
         " in " + run_mode_name(r.mode) + " mode");
  if (!o.out_dir.empty()) io::prepare_output_dir(o.out_dir, o.force);

  // Which forecasts to draw: evenly spread over the split.
  long long expected = 0;
  const int P = data.info().horizon_frames;
  const int first = r.mode == RunMode::window ? data.info().input_frames : model.info().warmup_frames;
  for (const auto& [b, e] : data.runs(o.split)) expected += std::max(0, e - P - b - first + 1);
  if (o.max_frames > 0) expected = std::min(expected, o.max_frames);
  std::vector<long long> draw;
  for (int i = 0; i < o.images && expected > 0; ++i)
    draw.push_back((2 * i + 1) * expected / (2 * std::max(1, o.images)));
  long long k = 0;
  std::size_t next = 0;
  Progress progress("evaluate", static_cast<double>(expected));
  const auto& d = data.info();
  r.confusion = evaluate_split(
      model, data, o.split, r.mode, o.threads, o.max_frames, &r.ms_per_frame,
      [&](int p, const ForecastRunner& run) {
        if (next < draw.size() && k == draw[next] && !o.out_dir.empty()) {
          const cv::Mat img = side_by_side(data.input_rgb(p), d.rows, data.target_classes(p + P),
                                           run.class_map(), d.class_names);
          cv::Mat bgr;
          cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
          char name[64];
          std::snprintf(name, sizeof name, "forecast_%06lld.png", data.frame_index(p));
          const std::string path = (fs::path(o.out_dir) / name).string();
          if (!cv::imwrite(io::temporary_path_for(path) + ".png", bgr))
            throw std::runtime_error("cannot write '" + path + "'");
          fs::rename(io::temporary_path_for(path) + ".png", path);
          ++next;
        }
        ++k;
        progress.update(static_cast<double>(k));
      },
      o.precision);
  progress.finish();
  r.forecasts = k;
  nlohmann::json j = nlohmann::json::parse(r.confusion.json());
  j["model"] = o.model_path;
  j["data"] = o.data_dir;
  j["split"] = split_name(o.split);
  j["mode"] = run_mode_name(r.mode);
  j["forecasts"] = r.forecasts;
  j["ms_per_frame"] = r.ms_per_frame;
  j["device"] = model.device();
  j["precision"] = precision_name(o.precision);
  j["parameters"] = model.parameter_count();
  r.json = j.dump(2);
  if (!o.out_dir.empty())
    io::write_file_atomic((fs::path(o.out_dir) / "confusion.json").string(), r.json + "\n");
  return r;
}

}  // namespace sortsim::gridsort
