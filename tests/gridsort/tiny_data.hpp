// Tiny synthetic data sets and models for the GridSort tests: discs moving down a 64 x 120 px image
// at 1 mm/px, so that a data set of a few hundred frames and a model of a few thousand parameters
// train in seconds.
#pragma once

#include "sortsim/gridsort/dataset.hpp"
#include "sortsim/gridsort/model.hpp"
#include "sortsim/gridsort/synthetic.hpp"

#include <string>

namespace sortsim::gridsort::tiny {

// N = 4, P = 4; the discs move 13.5 px per frame, which is the distance from the input part's end to
// the virtual nozzle line (54 px) in P frames.
SyntheticBeltSettings tiny_belt(std::uint64_t seed = 1);
DatasetInfo tiny_info();
// Writes `frames` frames of the tiny belt into `dir` (replacing what was there).
DatasetInfo write_tiny_dataset(const std::string& dir, int frames, std::uint64_t seed = 1,
                               double mass_flow = 0.0);  // kg/s recorded (0: unknown)
// A model small enough to train in seconds on the tiny data.
ModelSpec tiny_spec(int classes = 3);
ModelInfo tiny_model_info(const DatasetInfo& data, RunMode mode = RunMode::window);
// A fresh folder under the system's temporary directory.
std::string temp_dir(const std::string& name);

}  // namespace sortsim::gridsort::tiny
