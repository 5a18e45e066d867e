// Every setting of a scenario, read once: the top-level keys (name, seed, duration, output) and each
// part's readers (machine, DEM, camera, air, coupling, algorithm). read_scenario_settings() is what a
// run does; document_scenario() runs the same readers in documenting mode for the scenario reference.
#pragma once

#include "sortsim/core/config.hpp"
#include "sortsim/cfd/settings.hpp"
#include "sortsim/coupling/coupled_simulation.hpp"
#include "sortsim/coupling/nozzle_array.hpp"
#include "sortsim/dem/settings.hpp"
#include "sortsim/render/settings.hpp"
#include "sortsim/sorter/machine.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sortsim::sorter {

struct OutputSettings {
  double vtk_interval = 0.02;         // s between VTK frames of the particles; 0: none
  double checkpoint_interval = 2.0;   // s of simulated time between checkpoints; 0: none
  double trajectory_interval = 0.002; // s between trajectory samples past the belt end
  int trajectory_every = 5;           // sample every n-th particle's trajectory
  int camera_samples = 4;             // camera frames kept in camera/samples/ for the report
  std::vector<double> steady_window;  // s: [start, end) of insertion times counted as steady (empty: none)
};

// Blow-up detection: bounds no healthy run comes near (the jets' effective exit velocity is ~100 m/s;
// a particle never outruns the air that carries it).
struct SafetySettings {
  double check_interval = 1e-3;       // s of simulated time between checks
  double max_particle_speed = 50.0;   // m/s
  double max_air_speed = 1000.0;      // m/s (the speed of sound is 343 m/s)
};

struct ScenarioSettings {
  std::string name;
  std::uint64_t seed = 1;
  double duration = 2.0;    // s of feeding
  double drain_time = 1.5;  // s after feeding stops, for the last particles to reach a hopper
  MachineSpec machine;
  dem::Settings dem;
  render::Settings render;
  std::vector<std::string> class_names;
  std::vector<bool> class_eject;
  std::string algorithm;
  double algorithm_latency = 0.0;    // s from a frame to its commands (algorithm.latency)
  bool algorithm_plan_blocking = false;  // algorithm.plan_blocking: bridge blocked gaps
  coupling::ValveSettings valves;
  coupling::JetSettings jet;          // sorter.nozzle_array.jet: the nozzles as air inlets
  std::optional<cfd::Settings> air;   // the scenario's `air:`; none: no air solver
  coupling::Settings coupling;        // enabled by default when there is air
  OutputSettings output;
  SafetySettings safety;
};

// Reads all keys but the chosen algorithm's own (its section is returned by algorithm_section()).
ScenarioSettings read_scenario_settings(config::Scenario& scenario);
config::Section algorithm_section(config::Scenario& scenario, const std::string& algorithm);
// Writes the reference of every key (all parts, all algorithms) as Markdown.
std::string scenario_reference_markdown();

}  // namespace sortsim::sorter
