// What a run records while it runs and writes at its end: per-particle decisions at the nozzle
// line, trajectories past the belt end, the nozzle commands, and the evaluation (TNR/TPR).
#pragma once

#include "simulation.hpp"

#include "sortsim/core/archive.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sortsim::sorter {

struct CommandRecord {
  double issued = 0.0;  // s
  int nozzle = 0;
  double start = 0.0, duration = 0.0;
  std::uint8_t status = 0;  // coupling::CommandStatus
};

struct TrajectorySample {
  std::uint64_t id;
  int class_index;
  double t, x, y, z;
};

// Per particle: when and where it crossed the nozzle line, and whether its nozzle was open then.
struct Crossing {
  double time = -1.0;
  double y = 0.0;
  double opening = 0.0;  // valve opening of the nearest nozzle at the crossing
};

class RunRecorder {
 public:
  explicit RunRecorder(const Simulation& sim);
  // At every camera sample: crossings of the nozzle line and trajectory samples.
  void sample(const Simulation& sim);
  void command(double now, const Activation& a, coupling::CommandStatus status);
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

  // Files at the end of the run.
  void write_particles_csv(const Simulation& sim, const std::string& path) const;
  void write_activations_csv(const std::string& path) const;
  void write_trajectories_csv(const std::string& path, const std::vector<std::string>& names) const;
  // counts, tnr/tpr with Wilson intervals
  nlohmann::ordered_json evaluation(const Simulation& sim) const;
  // Particles of a class to eject that reached the accept hopper, by cause (results.json).
  nlohmann::ordered_json missed_ejections(const Simulation& sim) const;

 private:
  std::vector<double> last_x_;       // by particle id: x at the previous sample
  std::vector<Crossing> crossings_;  // by particle id
  std::vector<CommandRecord> commands_;
  std::vector<TrajectorySample> trajectories_;
  double next_trajectory_ = 0.0;
};

}  // namespace sortsim::sorter
