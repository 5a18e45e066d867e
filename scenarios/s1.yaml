# S1 of the GridSort paper (Reith-Braun et al. 2023, IFAC-PapersOnLine, Sec. 6.2): the DEM data
# set's feed, 70 g/s sand-lime brick + 30 g/s brick, 30 s; brick is ejected. Numbers the paper gives
# are marked "paper" (sources in docs/references.md); the others are chosen, physically sound values
# with the reason beside them, and what was measured with them is in docs/results.md. Every other
# key takes its documented default (docs/scenario-reference.md); the run writes them all into
# OUT/scenario.resolved.yaml.
name: s1
seed: 1
duration: 30.0            # s of feeding (paper)
drain_time: 1.5           # s: belt 0.6 m at 1.1 m/s plus the fall to the hoppers is ~0.9 s

particle_classes:         # class order = class index; the camera labels them index + 1
  sand_lime_brick:        # accept (the paper's positives)
    eject: false
    feed_fraction: 0.7    # paper: 70 of 100 g/s
    material:
      density: 1900.0     # kg/m^3, solid sand-lime brick ~1.8-2.0 g/cm^3 (chosen: the paper gives none)
      youngs_modulus: 5.0e6   # Pa, softened (real ~1e10): keeps the Rayleigh step ~5e-5 s
      poisson_ratio: 0.25
    shape:                # crushed particles, equivalent diameters 4-8 mm (paper)
      min_diameter: 0.004
      max_diameter: 0.008
  brick:                  # reject (ejected: the paper's negatives)
    eject: true
    feed_fraction: 0.3    # paper: 30 of 100 g/s
    material:
      density: 1800.0     # kg/m^3, fired clay brick ~1.7-1.9 g/cm^3
      youngs_modulus: 5.0e6
      poisson_ratio: 0.25
    shape:
      min_diameter: 0.004
      max_diameter: 0.008

feeder:
  mass_flow: 0.1          # kg/s = 100 g/s (paper)

dem:
  time_step: 1.6666666666666667e-5  # s = 1/60000: 30 steps per camera sample, 0.20 of the Rayleigh step
                          # of the smallest sphere (8.2e-5 s, r = 0.77 mm; refused above 0.25); a contact of
                          # whole 4-8 mm clusters takes 30 or more steps (dem validation: restitution and
                          # Hertz duration of 6 mm spheres at this step); was 1.25e-5 (1e-5 before); the
                          # fates at both steps: docs/performance.md
  default_interaction:    # brick on brick: restitution 0.3-0.6, friction 0.5-0.7 (chosen, typical)
    restitution: 0.5
    friction: 0.6
    rolling_friction: 0.05  # low: the heap stands a little below crushed stone's 30-45 deg with it,
                          # but with 0.3 fired-at bricks were not carried over the splitter (an open
                          # question of the machine set-up; docs/results.md)
  interactions:
    - {a: sand_lime_brick, b: belt, restitution: 0.4, friction: 0.7, rolling_friction: 0.05}
    - {a: brick, b: belt, restitution: 0.4, friction: 0.7, rolling_friction: 0.05}  # rubber grips

sorter:
  nozzle_array:
    valve:
      command_rule: block # the paper's rule (Sec. 6.2): a command that would open the valve again within
                          # the 3.5 ms blocking time of another activation is dropped (one that
                          # overlaps an open valve keeps it open); `command_rule: merge` with
                          # `merge_gap: 0.0035` joins those too (both measured: docs/results.md)
  belt:
    speed: 1.1            # m/s (paper: "approximately 1.1 m/s")
    width: 0.18           # m (paper's DEM set-up)
  camera_view:
    end_to_nozzle: 0.0586 # m (paper: end of the camera's view to the nozzle array)

air:                      # the air around the nozzle array and the flight to the splitter
  domain:                 # x: belt end to past the splitter; y: the whole nozzle row (175 mm)
    min: [0.0, -0.096, -0.068]   # m; z: below the nozzle exits (-12 mm) to the splitter tip region
    max: [0.132, 0.096, 0.036]   # m; above the flight path of blown particles
  grid:
    cell_size: 0.004      # m: 33 x 48 x 26 cells; the 8 mm jets are two cells across
  convection: semi_lagrangian   # unconditionally stable: the air step follows the coupling interval
  time_step:
    cfl: 10.5             # semi-Lagrangian: stable at any Courant number; the same as jet_courant
    advection_cfl: 3.5    # ... but convected in sub-steps of Courant 3.5 (three per jet step), the jets'
                          # sources in each: the jet keeps its core (half-velocity radius 2.5 mm on this
                          # grid, 3.0 mm on 2 mm cells, against 2.8 and 3.0 at one step of 4.5 and 3.5 mm
                          # at one step of 9), for about half the cost of three steps (docs/results.md)
    local_substeps: true  # ... only where the air is fast (the jets' cores, the reach of a jet opening in the
                          # step, 5 cells around them: a quarter of the faces on S1); elsewhere the
                          # Courant number is below 3.5 over the whole step, which convects once
                          # (docs/performance.md)
    max: 0.005            # s: only while the air is idle (coupling.idle_interval)
  pressure:
    tolerance: 3.0e-5     # largest |div u| h / U_ref after the projection: 4 mm/s of velocity error at
                          # the jets' 127 m/s. S1's first 4 s (seeds 1, 2): every particle meets the
                          # same fate as at 1e-5; S2's first 5 s: the same TNR/TPR within their
                          # intervals (McNemar p = 0.93), 17 % fewer iterations (docs/performance.md)
  open_boundary_inflow: total_pressure  # air drawn in through an open face starts from rest
                          # (p = -rho u^2 / 2 there). With the static pressure held at 0 instead,
                          # a through-flow between open faces costs nothing and grows into a cross
                          # wind over the flight region that carries particles sideways
                          # (docs/results.md, "The air's open faces")
  boundaries:             # all faces open (the real machine is open around the nozzle bar)
    x_min: {type: outlet}
    x_max: {type: outlet}
    y_min: {type: outlet}
    y_max: {type: outlet}
    z_min: {type: outlet}
    z_max: {type: outlet}

coupling:
  drag_model: gidaspow    # dilute stream: Wen-Yu / Schiller-Naumann (void fraction > 0.8)
  jet_courant: 10.5       # air steps while a jet blows: the jet crosses 10.5 cells per step (26 DEM
                          # steps), in three convection sub-steps of 3.5 (air.time_step.advection_cfl).
                          # One step of 8 without sub-steps widened the jet and blew more neighbours
                          # (docs/results.md)
  idle_interval: 0.005    # s: while no particle is in the air's domain and no valve is about to open
                          # (the start of a run, gaps in a thin feed) the air only answers the belt

camera:
  resolution_px: [408, 293]  # 0.44 mm/px over 180 x 129 mm (derived; paper: 408 px across)
  sample_rate: 2000.0     # Hz, the DEM recording rate (paper)
  frame_every: 10         # every 10th sample: 200 fps (paper)

algorithm:
  name: predictive_tracking
  gridsort:                 # with --algorithm gridsort
    eject_probability: 0.7  # brick pixels only where the forecast is >= 70 % sure: the forecast
                            # blobs are wider than the particles, and a surer pixel blows fewer
                            # neighbours. Streaming default model, demo seeds 1, 2, 7 and full S1:
                            # 0.7 above 0.6 in TPR at the same TNR (docs/results.md, 2026-12-24)
                            # Stage 5 of the default: 0.6, 0.7, 0.8 the same within the noise of
                            # three demo seeds (docs/results.md, 2026-12-25)

output:
  vtk_interval: 0.1       # s: 300 frames over the run is enough to watch it in ParaView
  checkpoint_interval: 2.0
