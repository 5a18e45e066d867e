#!/usr/bin/env bash
# The settings that were chosen on demo seed 7, re-checked on seeds 1-3 as TNR/TPR trade-offs: one
# `sortsim sweep` per setting over the demo (1 s of feed), each writing sweep.html and trade-off.svg
# into OUT/<setting>/. About 5-8 minutes per setting on 2 cores (-j 2, one thread per case).
#   scripts/trade-offs.sh OUT [SETTING...]   SETTING: splitter jet_width lead_time merge_gap eject_probability
set -euo pipefail
out="${1:?usage: scripts/trade-offs.sh OUT [SETTING...]}"
shift
exe="${SORTSIM_EXE:-build/sortsim}"
settings=("$@")
((${#settings[@]})) || settings=(splitter jet_width lead_time merge_gap eject_probability)
common=(scenarios/demo.yaml --seeds 3 --duration 1.0 --set drain_time=1.2 --set output.vtk_interval=0
        --set output.checkpoint_interval=0 -j 2)
for s in "${settings[@]}"; do
  case "$s" in
    splitter) grid=(--grid "sorter.splitter.tip_z=-0.025,-0.02,-0.015,-0.01") alg=predictive_tracking extra=() ;;
    jet_width) grid=(--grid "sorter.nozzle_array.jet.effective_diameter=0.005,0.006,0.007,0.008")
      alg=predictive_tracking extra=() ;;
    lead_time) grid=(--grid "algorithm.predictive_tracking.nozzle_rules.lead_time=0,0.0006,0.0012,0.002")
      alg=predictive_tracking extra=() ;;
    merge_gap) grid=(--grid "sorter.nozzle_array.valve.merge_gap=0,0.001,0.002,0.0035")
      alg=predictive_tracking extra=(--set sorter.nozzle_array.valve.command_rule=merge) ;;
    eject_probability) grid=(--grid "algorithm.gridsort.eject_probability=0.4,0.5,0.6,0.7,0.8") alg=gridsort extra=() ;;
    *) echo "trade-offs.sh: unknown setting '$s'" >&2; exit 2 ;;
  esac
  "$exe" sweep "${common[@]}" "${grid[@]}" --algorithms "$alg" "${extra[@]}" --out "$out/$s"
done
