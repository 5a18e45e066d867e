#!/usr/bin/env bash
# How a run's wall time grows with the load and with threads, so that a sweep can be planned: S1's
# machine fed at each mass flow for FEED_S seconds (the drain included), predictive tracking, seed 1.
# One JSON line per run and figure (wall_s and its parts dem/cfd/coupling/render/sorter, the
# real-time factor, the particles fed, TNR/TPR), bench "scaling_<flow>g_s_t<threads>"; then, per mass flow run
# on both thread counts, "scaling_<flow>g_s_threads" with the speed-up of two threads over one for the
# whole run and for the air, the DEM and the coupling.
#
# Default (inside benchmarks/run): 50 and 500 g/s, 0.3 s of feed, one and two threads (~4 min).
# SORTSIM_BENCH_SCALING=1: the table of docs/performance.md: 25, 50, 100, 200, 350 and 500 g/s for 3 s
# of feed on two threads, and 25, 100 and 500 g/s on one thread as well (~35 min on 2 cores).
# MARKDOWN=FILE also writes the table as Markdown. Time it on an otherwise idle machine: a second job
# on the cores stalls the OpenMP team at its barriers (docs/performance.md).
# Env: SORTSIM_EXE (default build/sortsim), FLOWS (kg/s, space-separated), FEED_S, THREADS ("2"),
# ONE_THREAD_FLOWS (the flows also run on one thread), ALGORITHM (predictive_tracking).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
exe="${SORTSIM_EXE:-$root/build/sortsim}"
quick="${SORTSIM_BENCH_QUICK:-0}"
full="${SORTSIM_BENCH_SCALING:-0}"
if [[ "$full" == 1 ]]; then
  FLOWS="${FLOWS:-0.025 0.05 0.1 0.2 0.35 0.5}" FEED_S="${FEED_S:-3}" ONE_THREAD_FLOWS="${ONE_THREAD_FLOWS-0.025 0.1 0.5}"
else
  FLOWS="${FLOWS:-0.05 0.5}" FEED_S="${FEED_S:-0.3}" ONE_THREAD_FLOWS="${ONE_THREAD_FLOWS-0.05 0.5}"
fi
THREADS="${THREADS:-2}"
ALGORITHM="${ALGORITHM:-predictive_tracking}"
command -v jq > /dev/null || { echo "bench_scaling: jq missing (scripts/install-deps.sh)" >&2; exit 1; }
[[ -x "$exe" ]] || { echo "bench_scaling: $exe not built (make sortsim)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

g_s() { awk -v f="$1" 'BEGIN { printf "%d", f * 1000 + 0.5 }'; }
lines="$work/lines.jsonl"
: > "$lines"
# Runs in order of load, two threads before one, so that a slow stretch of the host shows as a
# break in a smooth curve.
for f in $FLOWS; do
  threads="$THREADS"
  [[ " $ONE_THREAD_FLOWS " == *" $f "* && "$THREADS" != 1 ]] && threads+=" 1"
  for t in $threads; do
    out="$work/f${f}_t$t"
    echo "bench_scaling: $(g_s "$f") g/s, $FEED_S s of feed, $t thread(s) ..." >&2
    OMP_NUM_THREADS="$t" "$exe" -q run "$root/scenarios/s1.yaml" --algorithm "$ALGORITHM" --seed 1 \
      --duration "$FEED_S" --set feeder.mass_flow="$f" --set output.vtk_interval=0 \
      --set output.checkpoint_interval=0 --out "$out" >&2
    jq -c --arg bench "scaling_$(g_s "$f")g_s_t$t" \
      --argjson extra "{\"mass_flow_g_s\": $(g_s "$f"), \"threads\": $t, \"feed_s\": $FEED_S}" \
      -f "$root/benchmarks/lib/run_figures.jq" "$out/results.json" | tee -a "$lines"
  done
done

# Two threads over one, where both ran.
jq -s -c '
  map(select(.metric | test("^wall_(s|cfd_s|dem_s|coupling_s)$"))) | group_by(.mass_flow_g_s)[] |
  select((map(.threads) | unique | length) > 1) | . as $g |
  def v($m; $t): ($g | map(select(.metric == $m and .threads == $t)) | .[0].value);
  ($g | map(.threads) | max) as $tn |
  ["wall_s", "wall_cfd_s", "wall_dem_s", "wall_coupling_s"][] as $m |
  {bench: ("scaling_" + ($g[0].mass_flow_g_s | tostring) + "g_s_threads"),
   metric: ("speedup_" + ($m | sub("^wall_"; "") | sub("_s$"; "") | sub("^s$"; "total"))),
   value: (v($m; 1) / v($m; $tn)), unit: "x", peer: null, peer_value: null, ratio: null,
   mass_flow_g_s: $g[0].mass_flow_g_s, threads: $tn}' "$lines"

if [[ -n "${MARKDOWN:-}" ]]; then
  jq -s -r --arg feed "$FEED_S" '
    def r1: . * 10 | round / 10;
    def row($t): map(select(.threads == $t)) | if length == 0 then null else
      (map({(.metric): .value}) | add) + {flow: .[0].mass_flow_g_s, particles: (map(select(.metric == "wall_s")) | .[0].particles),
       sim: (map(select(.metric == "wall_s")) | .[0].simulated_s)} end;
    "| mass flow | threads | particles | simulated | wall | s per simulated s | air | DEM | coupling | camera | algorithm |",
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    (group_by(.mass_flow_g_s)[] | group_by(.threads) | reverse[] | row(.[0].threads) as $r | select($r) |
      "| \($r.flow) g/s | \(.[0].threads) | \($r.particles) | \($r.sim | r1) s | \($r.wall_s | r1) s | \($r.real_time_factor | r1) | \($r.wall_cfd_s | r1) s | \($r.wall_dem_s | r1) s | \($r.wall_coupling_s | r1) s | \($r.wall_render_s | r1) s | \($r.wall_sorter_s | r1) s |")' \
    "$lines" > "$MARKDOWN"
  echo "bench_scaling: table in $MARKDOWN ($FEED_S s of feed)" >&2
fi
