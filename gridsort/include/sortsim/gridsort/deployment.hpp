// GridSort in the loop: the scenario keys under algorithm.gridsort, the checks that a trained model
// fits the scenario's camera, where the input part lies in the live frame, and how the forecast maps
// to the nozzle array. The sorting algorithm itself is registered in gridsort_algorithm.cpp.
#pragma once

#include "sortsim/core/config.hpp"
#include "sortsim/gridsort/activation.hpp"
#include "sortsim/gridsort/image_split.hpp"
#include "sortsim/gridsort/model.hpp"
#include "sortsim/core/image_geometry.hpp"
#include "sortsim/tracking/segmentation.hpp"

#include <string>
#include <vector>

namespace sortsim::gridsort {

struct GridsortSettings {
  std::string model = "gridsort-fast-streaming.model";  // relative: scenario folder, then models/
  std::string mode = "model";                 // "model" (as trained), "window", "streaming"
  int threads = 0;                            // 0: the process's OpenMP default
  std::string device = "cpu";
  std::string precision = "auto";             // "auto" | "float32" | "bfloat16" (inference only)
  int output_height_px = 0, output_width_px = 0;  // H_out x W_out; 0: the target part's size
  double average_speed = 0.0;                 // m/s; 0: the belt speed (paper)
  // Correct the activation times for a belt faster or slower than in training (speed_lead).
  bool follow_belt_speed = true;
  // 0: each pixel takes its most likely class (paper). > 0: a pixel counts for a class to eject
  // only when the forecast gives that class at least this probability (narrows blurred blobs).
  double eject_probability = 0.0;
  ActivationSettings activation;              // eject_values filled by the algorithm
  tracking::SegmentationSettings segmentation;  // for `sortsim dataset --targets segmentation`
};

// Reads (or documents) algorithm.gridsort. `class_names`: the scenario's particle classes (for the
// segmentation's colour ranges).
GridsortSettings read_gridsort_settings(config::Section s,
                                        const std::vector<std::string>& class_names);

// The model file for `name`: as given if absolute; else in `scenario_dir` if there; else in the
// repository's models/ folder. Empty when none exists.
std::string resolve_model_path(const std::string& name, const std::string& scenario_dir);
std::string models_dir();

// Empty when the model fits the live camera; else what differs, one item per line (image width and
// pixel sizes, cross-belt origin, frame interval, classes). A model sees particles at the size and
// the motion per frame it was trained on, so these must agree.
std::string camera_mismatch(const ModelGeometry& trained, const ImageGeometry& live,
                            double frame_interval, const std::vector<std::string>& class_names);

// Empty when the feed a model runs on moves and loads as the one it was trained on; else what
// differs and by how much, one item per line. Belt speed: beyond 2 % the network's P-frame forecast
// carries each particle as far as it moved in training, so it lands off by (v - v_trained) P dt
// along the belt, which the item gives in mm and as time at the nozzle line. Mass flow: beyond a
// factor 1.25 either way (the forecast was learned at another density of touching particles).
// A recorded value of 0 (unknown, older models) is not compared.
std::string kinematics_mismatch(const ModelGeometry& trained, double belt_speed, double mass_flow);

// The forecast's geometry in the loop: H_out x W_out over the trained target part, with the nozzle
// row moved by the deployment shift (paper, Sec. 5.1: the virtual nozzle line coincides with x_N)
// and by `speed_lead_m`, how far downstream of its forecast a particle really is after the P
// frames (see speed_lead).
ForecastGeometry forecast_geometry(const ModelGeometry& trained, const DeploymentRows& rows,
                                   const ImageGeometry& live, int output_height_px,
                                   int output_width_px, double average_speed,
                                   double frame_interval, double speed_lead_m = 0.0);

// A network that learned to carry each particle v_trained P dt along the belt in its P-frame
// forecast places it (v - v_trained) P dt short when the belt runs at v: the lead that
// forecast_geometry corrects the timing for (0 when the trained speed is not recorded).
double speed_lead(const ModelGeometry& trained, double belt_speed, double frame_interval);

}  // namespace sortsim::gridsort
