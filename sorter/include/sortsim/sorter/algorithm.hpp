// Sorting algorithms: what runs in the loop. Each gets every camera frame and returns nozzle
// activation commands; the nozzle controller (valve blocking, merging) executes what it can.
//
// An algorithm is a small class registered by name in its own file:
//   static const bool registered = sorter::AlgorithmRegistry::add(
//       {"line_scan", "what it is", "where it comes from", create, keys});
// and chosen in the scenario with `algorithm.name` (or `sortsim run --algorithm NAME`). Its own
// settings live under `algorithm.<name>` (e.g. algorithm.predictive_tracking).
#pragma once

#include "sortsim/core/archive.hpp"
#include "sortsim/core/config.hpp"
#include "sortsim/core/image_geometry.hpp"
#include "sortsim/core/registry.hpp"
#include "sortsim/sorter/machine.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sortsim::sorter {

// What is true of a particle at frame time (for the oracle, and for evaluation); algorithms that
// work from images never see it.
struct TrueParticle {
  long long id = 0;
  int class_index = 0;      // index into the scenario's particle_classes
  bool eject = false;       // of a class to be ejected
  Eigen::Vector3d position; // centre of mass
  Eigen::Vector3d velocity;
  Eigen::Vector3d extent_lo, extent_hi;  // world bounding box of its spheres
};

struct Frame {
  cv::Mat rgb;            // CV_8UC3, RGB order, height_px x width_px; the buffer is reused for the
                          // next frame once on_frame returns: clone what you keep
  double time = 0.0;      // s, simulated time at which it was taken (end of exposure)
  long long index = 0;    // frame number since the start
  const std::vector<TrueParticle>* truth = nullptr;  // only for algorithms that ask for it
};

struct Activation {
  int nozzle = 0;          // index in the nozzle array (0 = most negative y)
  double start_time = 0.0; // s, simulated time at which the valve is to open
  double duration = 0.0;   // s
};

// What an algorithm knows of the machine when it is made.
struct AlgorithmContext {
  const Machine* machine = nullptr;
  ImageGeometry image;
  double frame_interval = 0.0;  // s between the frames it is given
  double mass_flow = 0.0;       // kg/s of the feed (all classes)
  std::string scenario_dir;     // folder of the scenario file (relative model paths resolve here)
  std::vector<bool> class_eject;  // per particle class: to be ejected
  std::vector<std::string> class_names;
  // The valves' blocking (sorter.nozzle_array.valve), for an algorithm that plans around it: a
  // command within blocking_time of another activation of its nozzle is dropped unless it overlaps
  // it (then the two are joined); with overlap_joins false (command_rule drop) overlapping ones are
  // dropped too. 0: no blocking.
  double blocking_time = 0.0;  // s
  bool overlap_joins = true;
};

class SortingAlgorithm {
 public:
  virtual ~SortingAlgorithm() = default;
  // Called for every camera frame, in order. Returns new activation commands (may be empty).
  virtual std::vector<Activation> on_frame(const Frame& frame) = 0;
  // Whether on_frame needs Frame::truth (the oracle).
  virtual bool needs_truth() const { return false; }
  // Figures worth reporting (tracks confirmed, mean assignment time ...), as name -> value.
  virtual std::vector<std::pair<std::string, double>> statistics() const { return {}; }
  // Exact state for checkpoints.
  virtual void save_state(ArchiveWriter& out) const = 0;
  virtual void load_state(ArchiveReader& in) = 0;
};

// `create` makes the algorithm from its section; `keys` reads (or, in documenting mode, documents)
// the algorithm's keys from it.
struct SortingAlgorithms {
  static constexpr const char* kind = "sorting algorithm";
  using Factory = std::unique_ptr<SortingAlgorithm>(const AlgorithmContext&, config::Section settings);
  using Keys = void(config::Section settings);
};
using AlgorithmRegistry = Registry<SortingAlgorithms>;

// The section of an algorithm's own keys: algorithm.<name> (a '-' in the name read as '_').
std::string algorithm_section_key(const std::string& name);

}  // namespace sortsim::sorter
