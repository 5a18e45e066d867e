#!/usr/bin/env bash
# Compares the sorting of two runs of the same scenario and seed (two codes, two settings):
# TNR (share of the reject class ejected) and TPR (share of the rest kept) with Wilson 95 % intervals,
# and the paired exact McNemar test over the particles both runs counted, in all and per class.
# Particles are paired by class, mass and size, not by their number: at high load the feeder
# numbers the same particles in another order once two runs part.
#
#   scripts/compare-fates.sh RUN_A RUN_B      (folders with particles.csv)
set -euo pipefail
if [[ $# -ne 2 || ! -f "$1/particles.csv" || ! -f "$2/particles.csv" ]]; then
  echo "usage: $0 RUN_A RUN_B   (each a run folder with particles.csv)" >&2
  exit 2
fi
awk -F, '
  FNR == 1 {
    run++
    for (i = 1; i <= NF; ++i) col[$i] = i
    for (k in need) if (!(k in col)) { printf "%s: no column %s\n", FILENAME, k > "/dev/stderr"; exit 2 }
    next
  }
  BEGIN { need["class"]; need["eject"]; need["mass_kg"]; need["diameter_m"]; need["fate"] }
  {
    fate = $col["fate"]
    if (fate != "accept_hopper" && fate != "reject_hopper") next
    key = $col["class"] SUBSEP $col["mass_kg"] SUBSEP $col["diameter_m"]
    target[key] = $col["eject"] == 1
    right[run, key] = (fate == "reject_hopper") == target[key]
    seen[run, key] = 1
    n[run, target[key]]++
    ok[run, target[key]] += right[run, key]
  }
  function wilson(k, m,   p, d, c, h) {
    if (m == 0) return "-"
    p = k / m; d = 1 + 3.8416 / m; c = (p + 1.9208 / m) / d
    h = 1.96 * sqrt(p * (1 - p) / m + 0.9604 / (m * m)) / d
    return sprintf("%.3f [%.3f, %.3f] of %d", p, c - h, c + h, m)
  }
  # Two-sided exact McNemar: 2 P(X <= min(b, c)), X ~ Binomial(b + c, 1/2), in logs.
  function mcnemar(b, c,   m, lo, i, s, lc) {
    m = b + c; if (m == 0) return 1
    lo = b < c ? b : c; s = 0; lc = 0
    for (i = 0; i <= lo; ++i) {
      if (i > 0) lc += log(m - i + 1) - log(i)
      s += exp(lc - m * log(2))
    }
    return s * 2 > 1 ? 1 : s * 2
  }
  END {
    for (r = 1; r <= 2; ++r)
      printf "%s: TNR %s, TPR %s\n", ARGV[r], wilson(ok[r, 1], n[r, 1]), wilson(ok[r, 0], n[r, 0])
    for (key in target) {
      if (!((1, key) in seen) || !((2, key) in seen)) continue
      both++
      t = target[key]
      if (right[1, key] && !right[2, key]) { b[t]++; B++ }
      if (right[2, key] && !right[1, key]) { c[t]++; C++ }
    }
    printf "paired: %d particles in both; right only in the first %d, only in the second %d; McNemar p = %.3g\n",
           both, B, C, mcnemar(B, C)
    printf "  reject class: %d / %d, p = %.3g; the rest: %d / %d, p = %.3g\n",
           b[1], c[1], mcnemar(b[1], c[1]), b[0], c[0], mcnemar(b[0], c[0])
  }
' "$1/particles.csv" "$2/particles.csv"
