# One run's results.json as benchmark lines (benchmarks/sorter/bench_full_run.sh, bench_scaling.sh):
# wall time and real-time factor, the parts of results.json's wall_s and the DEM's phases (dem_parts,
# where the run has them), and the run's TNR/TPR and lost particles. $bench names the lines; $extra (an object) is added to each.
def line($metric; $value; $unit): {bench: $bench, metric: $metric, value: $value, unit: $unit,
  peer: null, peer_value: null, ratio: null} + $extra;
line("wall_s"; .wall_s.total; "s") + {simulated_s, particles: .particles_inserted},
line("real_time_factor"; (.wall_s.total / .simulated_s); "s/s"),
(.wall_s | to_entries[] | select(.key != "total" and .key != "before_resume") |
  line("wall_" + .key + "_s"; .value; "s")),
((.dem_parts // {}) | to_entries[] | select(.key | endswith("_s")) | line("dem_" + .key; .value; "s")),
(select(.dem_parts != null) | line("dem_rebuilds"; .dem_parts.rebuilds; "rebuilds") + {steps: .dem_parts.steps}),
line("tnr"; .tnr; "1"), line("tpr"; .tpr; "1"), line("lost"; .counts.lost; "particles")
