// Readers of the coupling's scenario keys: `coupling:` and the jet physics under the machine's
// `sorter.nozzle_array.jet` (the section is handed over by the caller, who owns the nozzle geometry).
#include "sortsim/coupling/coupled_simulation.hpp"

namespace sortsim::coupling {

using config::Doc;
using config::Range;

Settings read_settings(config::Section root) {
  Settings s;
  const bool has_air = root.has("air");
  auto c = root.section("coupling",
                        "Two-way drag coupling of particles and air (coupling/): void fraction, "
                        "drag law, coupling interval.");
  s.enabled = c.get("enabled", has_air,
                    {"", "Couple particles and air. Default: true when the scenario has an `air:` "
                         "section. Without an air solver but enabled, particles feel still air.",
                     {}});
  s.drag_model = c.choice(
      "drag_model", s.drag_model, drag_model_names(),
      {"", "Drag law: gidaspow (Ergun below void fraction 0.8, Wen-Yu/Schiller-Naumann above: "
           "dense beds and single particles), di_felice, beetstra (dense arrays, Re < 1000), "
           "schiller_naumann (single sphere, no crowding)."});
  s.pressure_gradient_force = c.get(
      "pressure_gradient_force", s.pressure_gradient_force,
      {"", "Add the pressure-gradient force -V (grad p + rho_air g) (buoyancy in still air).", {}});
  s.still_air_drag = c.get(
      "still_air_drag", s.still_air_drag,
      {"", "Particles outside the air domain feel drag and buoyancy of still air (no counterpart "
           "in the air, which is not modelled there).",
       {}});
  s.blockage_correction = c.get(
      "blockage_correction", s.blockage_correction,
      {"", "Scale the air velocity at a sphere by eps / eps_others so that a particle does not see "
           "the speed-up its own smeared volume causes (coupled_simulation.hpp).",
       {}});
  auto k = c.section("kernel", "Smoothing kernel that spreads each particle over the air cells.");
  s.kernel_cells = k.get(
      "width_cells", s.kernel_cells,
      {"", "Gaussian full width at half maximum, at least this many cells (the largest width "
           "of the cell at the particle).",
       Range::at_least(1.0)});
  s.kernel_diameters = k.get(
      "width_diameters", s.kernel_diameters,
      {"", "... and at least this many equivalent diameters of the particle. Wider kernels reduce "
           "the particle's own wake in the air it samples: a 6 mm sphere in a 20 m/s stream gets "
           "5 % too little acceleration at 2 diameters, 0.7 % at 4, 0.03 % at 6 (coupling "
           "validation); Sun & Xiao 2015 find a few diameters grid-independent.",
       Range::at_least(0.5)});
  s.min_void_fraction = c.get(
      "min_void_fraction", s.min_void_fraction,
      {"", "Floor of the void fraction given to the air (random close packing leaves 0.36; the "
           "smoothed field of a packed bed stays above ~0.35). Cells raised to it are counted.",
       Range{0.05, 1.0, false, true}});
  s.max_interval = c.get(
      "max_interval", s.max_interval,
      {"s", "Longest coupling interval (= air step), a whole number of DEM steps.",
       Range::positive()});
  s.idle_interval = c.get(
      "idle_interval", s.idle_interval,
      {"s", "Longest coupling interval while no particle is in the air's domain and no valve is open "
            "or about to open (0: max_interval). The air then only answers its boundaries, slowly; the "
            "air's own adaptive limit (air.time_step.max) still applies.",
       Range::non_negative()});
  s.response_fraction = c.get(
      "response_fraction", s.response_fraction,
      {"", "The interval stays below this fraction of the shortest drag response time, of a "
           "particle (rho_p / beta) and of the air in its cell (eps rho_air / ((1 - eps) beta)); "
           "the held drag is explicit and unstable beyond 2.",
       Range{0.0, 1.0, true, false}});
  s.jet_courant = c.get(
      "jet_courant", s.jet_courant,
      {"", "While a valve is open or about to open, interval x effective exit velocity / smallest "
           "cell stays below this (the semi-Lagrangian air schemes are stable beyond 1; accuracy "
           "of the jet sets it).",
       Range::positive()});
  return s;
}

JetSettings read_jet_settings(config::Section nozzle_array) {
  JetSettings j;
  j.location = nozzle_array.location();
  j.section_path = nozzle_array.path();
  auto s = nozzle_array.section(
      "jet", "Compressed-air jet of each nozzle as the air solver sees it (coupling/).");
  j.supply_pressure = s.get(
      "supply_pressure", j.supply_pressure,
      {"Pa", "Absolute pressure before the valve. Chosen 2 bar (1 bar gauge): just choked; with the "
             "default nozzle it carries 4-8 mm brick over the splitter with margin while a closed "
             "neighbour's particle is not ejected (see the coupling's validation).",
       Range::above(0.0)});
  j.discharge_coefficient = s.get(
      "discharge_coefficient", j.discharge_coefficient,
      {"", "Effective / geometric exit area of the real nozzle (short sorting nozzles: 0.8-0.9).",
       Range{0.0, 1.0, true, false}});
  j.effective_diameter = s.get(
      "effective_diameter", j.effective_diameter,
      {"m", "Diameter of the incompressible inlet that carries the jet's thrust: the width of the "
            "real jet where particles cross it, ~12 mm from the exit (round jet: velocity "
            "half-width 0.094 x, Pope, Turbulent Flows, 2000, sec. 5.1, on both sides of the 2 mm "
            "exit: 4.3 mm; 5 mm chosen). Demo, seeds 1-3: 5-7 mm sort alike; 8 mm (the same thrust, "
            "slower) carries 0.055 fewer bricks over the splitter (docs/results.md). Raised to cells_across cells on coarser grids (with a "
            "warning); 0: cells_across cells.",
       Range::non_negative()});
  j.cells_across = s.get("cells_across", j.cells_across,
                         {"", "Fewest cells across the effective inlet (1.25: the 5 mm jet on the 4 mm grid; the "
                               "volume source spreads its momentum over the cells around the exit "
                               "with the exit's own width, validation machine_jet_reach compares it "
                               "with a free jet and machine_jet_grid_check the lift with a 2 mm grid).",
                          Range::at_least(1.0)});
  j.ambient_pressure = s.get("ambient_pressure", j.ambient_pressure,
                             {"Pa", "Pressure the jet exhausts into.", Range::positive()});
  j.supply_temperature = s.get("supply_temperature", j.supply_temperature,
                               {"K", "Stagnation temperature of the supply air.", Range::positive()});
  s.check(j.supply_pressure > j.ambient_pressure, "supply_pressure",
          "above ambient_pressure (" + config::format_double(j.ambient_pressure) + " Pa)",
          config::format_double(j.supply_pressure) + " Pa");
  return j;
}

}  // namespace sortsim::coupling
