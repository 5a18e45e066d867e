#!/usr/bin/env bash
# What a characteristic sweep costs: wall seconds per case and per simulated second, by mass flow,
# with the parts' shares (results.json's wall_s: dem, cfd, coupling, render, sorter) and the cases'
# threads. JSON lines (benchmarks/README.md).
#
# Default: a small sweep of its own (S1's machine, 50 and 200 g/s, reject fraction 0.3, predictive
# tracking, 0.4 s of feed; 0.2 s with SORTSIM_BENCH_QUICK=1), two cases at a time on one thread each.
# SORTSIM_BENCH_SWEEP=DIR: report a sweep made earlier (its folder, holding sweep_plan.json and runs/)
# instead of running one, e.g. the characteristic sweep of docs/results.md. Its wall times include
# whatever else the machine did meanwhile.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
exe="${SORTSIM_EXE:-$root/build/sortsim}"
quick="${SORTSIM_BENCH_QUICK:-0}"
command -v jq > /dev/null || { echo "bench_sweep_cost: jq missing (scripts/install-deps.sh)" >&2; exit 1; }

dir="${SORTSIM_BENCH_SWEEP:-}"
name=sweep_cost
if [[ -z "$dir" ]]; then
  [[ -x "$exe" ]] || { echo "bench_sweep_cost: $exe not built" >&2; exit 1; }
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  dir="$work/sweep"
  feed=$([[ "$quick" == 1 ]] && echo 0.2 || echo 0.4)
  "$exe" -q sweep "$root/scenarios/s1.yaml" --grid feeder.mass_flow=0.05,0.2 --grid feeder.reject_fraction=0.3 \
    --algorithms predictive_tracking --duration "$feed" --set drain_time=1.2 --set output.vtk_interval=0 \
    --set output.checkpoint_interval=0 -j 2 --out "$dir" >&2
  name="sweep_cost_feed${feed}s"
else
  name="sweep_cost_$(basename "$dir")"
fi
[[ -r "$dir/sweep_plan.json" ]] || { echo "bench_sweep_cost: $dir/sweep_plan.json not readable" >&2; exit 1; }

# One object per finished case: mass flow (g/s), wall, simulated, parts.
cases=$(jq -c '.cases[] | {dir, flow: ((.overrides[] | select(startswith("feeder.mass_flow=")) | sub("feeder.mass_flow="; "") | tonumber * 1000 + 0.5 | floor) // null)}' \
  "$dir/sweep_plan.json" | while read -r c; do
    d="$dir/$(jq -r .dir <<< "$c")"
    [[ -r "$d/results.json" ]] || continue
    jq -c --argjson c "$c" '{flow: $c.flow, wall: .wall_s.total, sim: .simulated_s, dem: .wall_s.dem, cfd: .wall_s.cfd,
      coupling: .wall_s.coupling, render: .wall_s.render, sorter: .wall_s.sorter, particles: .particles_inserted}' "$d/results.json"
  done)
[[ -n "$cases" ]] || { echo "bench_sweep_cost: no finished case in $dir" >&2; exit 1; }
jq -s -c --arg bench "$name" '
  def line($metric; $value; $unit): {bench: $bench, metric: $metric, value: $value, unit: $unit, peer: null,
    peer_value: null, ratio: null};
  (line("cases"; length; "cases") + {simulated_s: (map(.sim) | add), wall_s: (map(.wall) | add)}),
  (group_by(.flow)[] | . as $g | ($g | map(.wall) | add) as $w |
    line("wall_per_case_s_at_" + ($g[0].flow | tostring) + "_g_s"; $w / ($g | length); "s") +
    {cases: ($g | length), s_per_simulated_s: ($w / ($g | map(.sim) | add)),
     particles_per_case: (($g | map(.particles) | add) / ($g | length)),
     share: {air: (($g | map(.cfd) | add) / $w), dem: (($g | map(.dem) | add) / $w),
             coupling: (($g | map(.coupling) | add) / $w), camera: (($g | map(.render) | add) / $w),
             algorithm: (($g | map(.sorter) | add) / $w)}})' <<< "$cases"
