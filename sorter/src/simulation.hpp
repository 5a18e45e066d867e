// The machine in motion: the DEM world among the machine's walls, the camera sampling it, the nozzle
// controller and valves, and (when enabled) the air. run.cpp and camera_stream.cpp drive it.
#pragma once

#include "sortsim/cfd/flow_solver.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/coupling/nozzle_array.hpp"
#include "sortsim/core/archive.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/dem/world.hpp"
#include "sortsim/render/camera.hpp"
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/sorter/scenario_settings.hpp"

#include <memory>
#include <vector>

namespace sortsim::sorter {

class Simulation {
 public:
  // Builds the machine, the DEM world (feeding until settings.duration), the camera and the nozzle
  // array. Raises config::Error for settings that cannot work together (camera sample period not a
  // whole number of DEM steps ...).
  Simulation(const ScenarioSettings& settings, WallTimers& timers);
  ~Simulation();

  const ScenarioSettings& settings() const { return settings_; }
  const Machine& machine() const { return machine_; }
  dem::World& world() { return *world_; }
  const dem::World& world() const { return *world_; }
  coupling::NozzleController& controller() { return *controller_; }
  const coupling::NozzleController& controller() const { return *controller_; }
  const coupling::ValveArray& valves() const { return *valves_; }
  const ImageGeometry& image() const { return image_; }
  // The air solver (null without `air:`) and the coupling (drag, jets; a plain DEM step when off).
  const cfd::FlowSolver* air() const { return air_.get(); }
  const coupling::CoupledSimulation& coupling() const { return *coupled_; }
  double frame_interval() const { return settings_.render.camera.frame_interval(); }
  double sample_interval() const { return steps_per_sample_ * world_->time_step(); }
  double time() const { return world_->time(); }

  // One DEM step (and the air when due). After it, at_sample() tells whether the camera samples.
  void step();
  bool at_sample() const { return world_->step_count() % steps_per_sample_ == 0; }
  long long sample_index() const { return world_->step_count() / steps_per_sample_; }
  bool at_frame() const { return at_sample() && settings_.render.camera.is_frame_sample(sample_index()); }
  long long frame_index() const { return settings_.render.camera.frame_index_of_sample(sample_index()); }

  // The camera's frame now (labels when asked).
  void render_frame(render::Frame& out, bool with_labels);
  // True state of every particle in the system (for the oracle and the evaluation).
  void truth(std::vector<TrueParticle>& out) const;
  // Advances the valves to now (the nozzle controller's commands take effect).
  void update_valves();
  // Feeding has stopped and no particle is left in the system (or the drain time is over).
  bool finished() const;
  double end_time() const { return settings_.duration + settings_.drain_time; }

  // Blow-up detection (settings.safety): empty when healthy, else what is wrong, where, when, and
  // the likely cause. Cheap enough for every settings.safety.check_interval.
  std::string check_health() const;

  // The air solver's VTK series (air.output.interval) and per-step log in `folder`; no-op without air.
  void open_air_output(const std::string& folder);

  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  ScenarioSettings settings_;
  WallTimers& timers_;
  Machine machine_;
  std::unique_ptr<dem::World> world_;
  std::unique_ptr<render::AreaScanCamera> camera_;
  std::unique_ptr<coupling::NozzleController> controller_;
  // The simulation's own view of the valve openings (outputs, camera); the coupling integrates the
  // same commands with its own ValveArray for the jets.
  std::unique_ptr<coupling::ValveArray> valves_;
  std::unique_ptr<cfd::FlowSolver> air_;
  std::unique_ptr<coupling::CoupledSimulation> coupled_;
  ImageGeometry image_;
  long long steps_per_sample_ = 1;
  render::Scene scene_;
  std::vector<dem::SphereState> spheres_;
};

}  // namespace sortsim::sorter
