#include "sortsim/gridsort/deployment.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#ifndef SORTSIM_MODELS_DIR
#define SORTSIM_MODELS_DIR "models"
#endif

namespace sortsim::gridsort {

namespace fs = std::filesystem;
using config::Doc;
using config::Range;

GridsortSettings read_gridsort_settings(config::Section s,
                                        const std::vector<std::string>& class_names) {
  GridsortSettings g;
  g.model = s.get("model", g.model,
                  {"", "GridSort model file (made by `sortsim train`). A relative path is looked up "
                       "in the scenario's folder, then in the repository's models/ folder."});
  g.mode = s.choice("mode", g.mode, {"model", "window", "streaming"},
                    {"", "How the network runs: window (the paper's: each frame processes the last "
                         "N frames from zero state), streaming (the ConvLSTM state is carried from "
                         "frame to frame: one step per frame), or model (as it was trained)."});
  g.threads = s.get("threads", g.threads,
                    {"", "OpenMP threads for the network (0: the process's default). The setting of "
                         "the rest of the run is restored after each forecast.",
                     Range::non_negative()});
  g.device = s.choice("device", g.device, {"cpu", "cuda"},
                      {"", "Where the network runs; cuda needs a LibTorch built with CUDA (Debian's "
                           "libtorch-dev is CPU only)."});
  g.precision = s.choice(
      "precision", g.precision, {"auto", "float32", "bfloat16"},
      {"", "Arithmetic of the network in the loop: float32, bfloat16 (weights, activations and the "
           "ConvLSTM state; oneDNN runs it on AVX512-BF16 CPUs in 0.4-0.7 of float32's time, and "
           "emulates it more slowly on others), or auto: bfloat16 where the CPU has AVX512-BF16, "
           "else float32. Same Table-1 accuracy to 0.001 (docs/results.md). The model file stays "
           "float32."});
  g.output_height_px = s.get("output_height_px", g.output_height_px,
                             {"px", "H_out: rows of the forecast used for the nozzle activations "
                                    "(0: the target part's rows in the camera image).",
                              Range::non_negative()});
  g.output_width_px = s.get("output_width_px", g.output_width_px,
                            {"px", "W_out: columns of the forecast (0: the camera image's width).",
                             Range::non_negative()});
  g.average_speed = s.get("average_speed", g.average_speed,
                          {"m/s", "v_avg, the particle speed that converts forecast rows to time "
                                  "(paper: the belt speed; 0 takes sorter.belt.speed).",
                           Range::non_negative()});
  g.follow_belt_speed = s.get(
      "follow_belt_speed", g.follow_belt_speed,
      {"", "On a belt faster or slower than the model's training data, move the nozzle line in the "
           "forecast by (v - v_trained) P dt: the network carries each particle as far in P frames "
           "as it moved in training. false: the forecast is taken as it is (paper)."});
  g.eject_probability = s.get(
      "eject_probability", g.eject_probability,
      {"", "0: every forecast pixel takes its most likely class (paper, Sec. 3.1). Above 0: a pixel "
           "counts for a class to eject only when its forecast probability is at least this; a "
           "forecast that blurs particles wider than they are then fires on their cores.",
       Range::between(0, 1)});
  auto& a = g.activation;
  a.min_blob_area_px = s.get("min_blob_area_px", a.min_blob_area_px,
                             {"px", "Forecast blobs of classes to eject with fewer pixels (at H_out x "
                                    "W_out) are ignored.",
                              Range::at_least(1)});
  a.emit_band_frames = s.get(
      "emit_band_frames", a.emit_band_frames,
      {"frames", "A box is acted on from the forecast in which its centre lies within half this "
                 "band (in frames of travel) of the nozzle row, and a repeat on the same nozzle "
                 "only extends the window. 0: every box of every forecast is issued (the nozzle "
                 "controller merges them).",
       Range::between(0, 20)});
  const std::string rules = s.choice(
      "nozzle_rules", "paper", {"paper", "sorter"},
      {"", "paper: nozzles from the box's cross-belt edges, valve open for l / v_avg centred on the "
           "box centre's arrival (Sec. 3.2). sorter: the sorter's shared rules of "
           "sorter_rules (as predictive tracking uses), to compare algorithms on equal terms."});
  a.sorter_rules = rules == "sorter";
  a.rules = sorter::read_nozzle_rules(
      s.section("sorter_rules", "Nozzle rules used with nozzle_rules: sorter."));
  g.segmentation = tracking::read_segmentation(
      s.section("segmentation",
                "Colour segmentation (HSI) that turns the camera's RGB target part into training "
                "targets: used by `sortsim dataset --targets segmentation`."),
      class_names);
  return g;
}

std::string models_dir() { return SORTSIM_MODELS_DIR; }

std::string resolve_model_path(const std::string& name, const std::string& scenario_dir) {
  if (name.empty()) return "";
  const fs::path p(name);
  if (p.is_absolute()) return fs::exists(p) ? name : "";
  if (!scenario_dir.empty() && fs::exists(fs::path(scenario_dir) / p))
    return (fs::path(scenario_dir) / p).string();
  if (fs::exists(fs::path(models_dir()) / p)) return (fs::path(models_dir()) / p).string();
  if (fs::exists(p)) return name;
  return "";
}

namespace {
std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g mm", 1e3 * m);
  return b;
}
std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g ms", 1e3 * s);
  return b;
}
bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)); }
}  // namespace

std::string kinematics_mismatch(const ModelGeometry& t, double belt_speed, double mass_flow) {
  std::string d;
  char b[256];
  if (t.belt_speed > 0.0 && belt_speed > 0.0 && !close(t.belt_speed, belt_speed, 0.02)) {
    const double horizon = t.horizon_frames * t.frame_interval;
    const double off = (belt_speed - t.belt_speed) * horizon;
    std::snprintf(b, sizeof b,
                  "\n  belt speed: trained %.4g m/s, this scenario %.4g m/s (%+.1f %%): the %d-frame "
                  "forecast lands %.3g mm %s along the belt, %.3g ms %s at the nozzle line",
                  t.belt_speed, belt_speed, 100.0 * (belt_speed / t.belt_speed - 1.0), t.horizon_frames,
                  1e3 * std::abs(off), off > 0 ? "short" : "long", 1e3 * std::abs(off) / belt_speed,
                  off > 0 ? "late" : "early");
    d += b;
  }
  const double lo = t.mass_flow_min > 0.0 ? t.mass_flow_min : t.mass_flow,
               hi = t.mass_flow_max > 0.0 ? t.mass_flow_max : t.mass_flow;
  if (lo > 0.0 && mass_flow > 0.0 && (mass_flow > 1.25 * hi || mass_flow < lo / 1.25)) {
    const double ref = mass_flow > hi ? hi : lo;
    char trained[64];
    if (hi > lo * (1.0 + 1e-9))
      std::snprintf(trained, sizeof trained, "%.4g-%.4g g/s", 1e3 * lo, 1e3 * hi);
    else
      std::snprintf(trained, sizeof trained, "%.4g g/s", 1e3 * lo);
    std::snprintf(b, sizeof b,
                  "\n  mass flow: trained %s, this scenario %.4g g/s (%.2gx): particles touch "
                  "and hide one another %s often than in training",
                  trained, 1e3 * mass_flow, mass_flow / ref, mass_flow > hi ? "more" : "less");
    d += b;
  }
  return d;
}

std::string camera_mismatch(const ModelGeometry& t, const ImageGeometry& live,
                            double frame_interval, const std::vector<std::string>& class_names) {
  std::string d;
  auto item = [&](const std::string& what, const std::string& trained, const std::string& here) {
    d += "\n  " + what + ": trained " + trained + ", this camera " + here;
  };
  if (t.image.width_px != live.width_px)
    item("image width", std::to_string(t.image.width_px) + " px", std::to_string(live.width_px) + " px");
  // 0.2 %: a 408 px wide image then drifts by less than a pixel across the belt.
  if (!close(t.image.pixel_across(), live.pixel_across(), 2e-3))
    item("pixel size across the belt", mm(t.image.pixel_across()), mm(live.pixel_across()));
  if (!close(t.image.pixel_along(), live.pixel_along(), 2e-3))
    item("pixel size along the belt", mm(t.image.pixel_along()), mm(live.pixel_along()));
  if (std::abs(t.image.y_first - live.y_first) > 0.5 * live.pixel_across())
    item("cross-belt position of column 0", mm(t.image.y_first), mm(live.y_first));
  if (!close(t.frame_interval, frame_interval, 1e-6))
    item("frame interval", ms(t.frame_interval), ms(frame_interval));
  if (t.class_names != class_names) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
      return "[" + s + "]";
    };
    item("particle classes", join(t.class_names), join(class_names));
  }
  return d;
}

ForecastGeometry forecast_geometry(const ModelGeometry& t, const DeploymentRows& rows,
                                   const ImageGeometry& live, int out_h, int out_w,
                                   double average_speed, double frame_interval,
                                   double speed_lead_m) {
  ForecastGeometry g;
  const int target_rows = t.rows.target_rows();
  g.height_px = out_h > 0 ? out_h : target_rows;
  g.width_px = out_w > 0 ? out_w : t.image.width_px;
  g.row_length = t.image.pixel_along() * target_rows / g.height_px;
  g.column_width = live.pixel_across() * live.width_px / g.width_px;
  g.y_first = live.y_first;
  // The virtual nozzle line sits at the middle of the target part; a live input part that ends
  // shift_m further downstream than trained moves every forecast particle as far, so the real
  // nozzle line lies shift_m upstream of the virtual one in forecast coordinates.
  const double virtual_row = (t.rows.virtual_nozzle_row() - t.rows.target_begin) * g.height_px /
                             static_cast<double>(target_rows);
  g.nozzle_row = virtual_row - (rows.shift_m + speed_lead_m) / g.row_length;
  g.horizon_frames = t.horizon_frames;
  g.frame_interval = frame_interval;
  g.average_speed = average_speed;
  return g;
}

double speed_lead(const ModelGeometry& t, double belt_speed, double frame_interval) {
  if (!(t.belt_speed > 0.0) || !(belt_speed > 0.0)) return 0.0;
  return (belt_speed - t.belt_speed) * t.horizon_frames * frame_interval;
}

}  // namespace sortsim::gridsort
