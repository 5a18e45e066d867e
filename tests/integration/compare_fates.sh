#!/usr/bin/env bash
# scripts/compare-fates.sh on two hand-made runs: the rates, the pairing by the particle (the second
# run numbers two particles the other way round) and McNemar's exact p (b = 0, c = 5: 2 / 2^5).
set -euo pipefail
script=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/a" "$dir/b"
head='id,class,eject,mass_kg,diameter_m,inserted_s,fate,fate_s,crossing_s,crossing_y_m,decision'
{
  echo "$head"
  for i in 0 1 2 3 4 5 6 7; do echo "$i,brick,1,0.000$((i + 1)),0.006,0,accept_hopper,1,0.9,0,not_fired"; done
  echo "8,sand_lime_brick,0,0.0002,0.005,0,accept_hopper,1,0.9,0,not_fired"
  echo "9,sand_lime_brick,0,0.0003,0.005,0,lost,1,0.9,0,not_fired"
} > "$dir/a/particles.csv"
{
  echo "$head"
  echo "0,brick,1,0.0002,0.006,0,reject_hopper,1,0.9,0,fired"  # the particle numbered 1 in run a
  echo "1,brick,1,0.0001,0.006,0,accept_hopper,1,0.9,0,not_fired"
  for i in 2 3 4 5; do echo "$i,brick,1,0.000$((i + 1)),0.006,0,reject_hopper,1,0.9,0,fired"; done
  for i in 6 7; do echo "$i,brick,1,0.000$((i + 1)),0.006,0,accept_hopper,1,0.9,0,not_fired"; done
  echo "8,sand_lime_brick,0,0.0002,0.005,0,accept_hopper,1,0.9,0,not_fired"
} > "$dir/b/particles.csv"
out=$("$script" "$dir/a" "$dir/b")
echo "$out"
grep -q "a/particles.csv: TNR 0.000 \[0.000, 0.324\] of 8, TPR 1.000 \[0.207, 1.000\] of 1" <<< "$out"
grep -q "b/particles.csv: TNR 0.625 \[0.306, 0.863\] of 8, TPR 1.000" <<< "$out"
grep -q "paired: 9 particles in both; right only in the first 0, only in the second 5; McNemar p = 0.0625" <<< "$out"
if "$script" "$dir/a" "$dir/missing" 2> /dev/null; then echo "a missing run was accepted"; exit 1; fi
