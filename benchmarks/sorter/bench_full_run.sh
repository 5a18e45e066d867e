#!/usr/bin/env bash
# The sorter in the loop end to end: wall time and real-time factor of `sortsim run`,
# broken down by part (results.json's wall_s: dem, cfd, coupling, render, sorter, output) and the
# DEM by phase (dem_parts: neighbour lists, pair and wall forces, integration, feeder, rebuilds), with
# the run's TNR/TPR (deterministic for a scenario, seed and thread count: a change there is a change of
# results, not noise).
#
# Default: S1 with predictive tracking for FEED_S seconds of feeding (1 s; 0.3 s with
# SORTSIM_BENCH_QUICK=1), drain included, THREADS OpenMP threads (1).
# SORTSIM_BENCH_FULL=1: the figures of the speed goals, `full_s1` (the whole of S1, 30 s of feed)
# and `s2_5s` (S2's first 5 s of feed), on THREADS threads (2 there). That takes ~25 min on this
# 2-core machine, so it is opt-in, and benchmarks/run needs --timeout 3600.
# SORTSIM_BENCH_RESULTS=DIR[:DIR...]: report runs made earlier (the folders holding their
# results.json) instead of running anything, e.g. full runs made in the background. Their wall
# times include whatever else the machine did meanwhile (and any time the run was stopped with
# SIGSTOP), so compare them with care; the part shares hold better than the totals.
# Env: SORTSIM_EXE (default build/sortsim), ALGORITHM (predictive_tracking), THREADS (1).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
exe="${SORTSIM_EXE:-$root/build/sortsim}"
quick="${SORTSIM_BENCH_QUICK:-0}"
full="${SORTSIM_BENCH_FULL:-0}"
FEED_S="${FEED_S:-$([[ "$quick" == 1 ]] && echo 0.3 || echo 1)}"
ALGORITHM="${ALGORITHM:-predictive_tracking}"
THREADS="${THREADS:-$([[ "$full" == 1 ]] && echo 2 || echo 1)}"
command -v jq > /dev/null || { echo "bench_full_run: jq missing (scripts/install-deps.sh)" >&2; exit 1; }

# One results.json -> JSON lines. $2: the benchmark's name.
report() {
  jq -c --arg bench "$2" --argjson extra '{}' -f "$root/benchmarks/lib/run_figures.jq" "$1/results.json"
}

if [[ -n "${SORTSIM_BENCH_RESULTS:-}" ]]; then
  IFS=: read -r -a dirs <<< "$SORTSIM_BENCH_RESULTS"
  for d in "${dirs[@]}"; do
    [[ -r "$d/results.json" ]] || { echo "bench_full_run: $d/results.json not readable" >&2; exit 1; }
    name="$(jq -r '"run_" + .scenario + "_" + .algorithm + "_seed" + (.seed | tostring)' "$d/results.json")"
    report "$d" "$name"
  done
  exit 0
fi

[[ -x "$exe" ]] || { echo "bench_full_run: $exe not built (make sortsim)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# scenario:feed seconds (empty: the whole feed):bench name (empty: from the case)
if [[ "$full" == 1 ]]; then
  cases=("s1::full_s1" "s2:5:s2_5s")
else
  cases=("s1:$FEED_S:")
fi
for c in "${cases[@]}"; do
  IFS=: read -r scenario feed name <<< "$c"
  args=(run "$root/scenarios/$scenario.yaml" --algorithm "$ALGORITHM" --seed 1 --out "$work/$scenario" -q)
  if [[ -z "$name" ]]; then
    name="run_${scenario}_${ALGORITHM}_t${THREADS}"
    [[ -n "$feed" ]] && name+="_feed${feed}s"
  else
    name+="_${ALGORITHM}_t${THREADS}"
  fi
  [[ -n "$feed" ]] && args+=(--duration "$feed")
  OMP_NUM_THREADS="$THREADS" "$exe" "${args[@]}" >&2
  report "$work/$scenario" "$name"
done
