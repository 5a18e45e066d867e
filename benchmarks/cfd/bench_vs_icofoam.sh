#!/usr/bin/env bash
# The air solver against OpenFOAM's icoFoam (Debian package openfoam, v1912; installed if missing)
# on the same grids, in the same run, interleaved (ours, icoFoam, ours with 2 threads). Prints JSON
# lines {"bench","metric","value","unit","peer","peer_value","ratio",...}; ratio = ours / icoFoam, so
# below 1 is faster for times and slower for rates.
#   cavity2d_re100_128  lid-driven cavity, 128 x 128, to steady state. icoFoam: dt 0.005 (Courant
#       0.64), stops when the initial residuals of U and p are below 1e-6 (the set-up of
#       openfoam/make_cases.sh). sortsim: tvd_van_leer, Courant 0.9, stops when max |du| / dt < 1e-5;
#       diffusion in Legendre stages (`air.diffusion: legendre`) on 1 and 2 threads, and implicit
#       (`cavity2d_re100_128_implicit_t1`, the setting of earlier runs). Equal accuracy: both
#       max |u - u_Ghia| are printed (Ghia et al. 1982).
#   jet3d_re100_64x41x41  round laminar jet in a box of 107,584 cells, both dt 0.008 to t = 8 (steady
#       to 1e-4): wall time, cell-steps/s, and the centreline velocities of both (their difference is
#       the accuracy check). icoFoam: central differences, GAMG to 1e-6 (relTol 0.05), 2 PISO
#       correctors; sortsim: tvd_van_leer, MGPCG to a relative divergence of 5e-9.
# icoFoam runs serially (np = 1) with glibc malloc tuned (MALLOC_TOP_PAD_, MALLOC_TRIM_THRESHOLD_: its
# best figure on this machine kind, measured when the peer was set up). Env: SORTSIM_BUILD_DIR
# (default build), WORK (scratch, default $SORTSIM_BUILD_DIR/bench-cfd-work), CASES ("cavity2d jet3d"),
# SORTSIM_BENCH_QUICK=1 (jet to t = 2 only).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../lib/paths.sh"
prog="$build/benchmarks/cfd/cfd_bench"
CASES="${CASES:-cavity2d jet3d}"
WORK="${WORK:-$build/bench-cfd-work}"
JET_END="$([[ "$quick" == 1 ]] && echo 2 || echo 8)"
# 0.008 s: below the stability limit sortsim checks for a fixed step (0.0097 s at the jet's peak
# speed, van Leer with explicit diffusion); 0.01 is refused. Both solvers take the same step.
JET_DT=0.008
[[ -x "$prog" ]] || { echo "bench_vs_icofoam: $prog not built (make cfd_bench)" >&2; exit 1; }
command -v jq > /dev/null || { echo "bench_vs_icofoam: jq missing (scripts/install-deps.sh)" >&2; exit 1; }

if ! command -v icoFoam > /dev/null 2>&1; then
  echo "bench_vs_icofoam: installing Debian package openfoam ..." >&2
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y --no-install-recommends openfoam >&2 ||
    { $SUDO apt-get update >&2 && $SUDO apt-get install -y --no-install-recommends openfoam >&2; }
fi
# Debian's OpenFOAM needs only WM_PROJECT_DIR (its etc/bashrc prints harmless noise).
set +u; source /usr/share/openfoam/etc/bashrc > /dev/null 2>&1 || true; set -u
export WM_PROJECT_DIR=/usr/share/openfoam
TUNE=(env MALLOC_TOP_PAD_=268435456 MALLOC_TRIM_THRESHOLD_=1000000000)
PEER="icoFoam (OpenFOAM $(dpkg-query -W -f='${Version}' openfoam 2> /dev/null || echo '?'), np=1)"
now() { date +%s.%N; }
mkdir -p "$WORK"

# line BENCH METRIC VALUE UNIT PEER_VALUE EXTRA_JSON: one figure, ratio = value / peer_value.
line() {
  jq -cn --arg b "$1" --arg m "$2" --argjson v "$3" --arg u "$4" --arg p "$PEER" --argjson pv "$5" \
    --argjson x "$6" '{bench: $b, metric: $m, value: $v, unit: $u, peer: $p, peer_value: $pv,
      ratio: (if $pv == null or $pv == 0 then null else ($v / $pv) end)} + $x'
}

for c in $CASES; do
case "$c" in
cavity2d)
  rm -rf "$WORK/cavity2d"; "$here/openfoam/make_cases.sh" "$WORK" cavity2d
  ours1="$(OMP_NUM_THREADS=1 "$prog" cavity --cells 128 --re 100 --diffusion legendre --cfl 0.9)"
  ours_implicit="$(OMP_NUM_THREADS=1 "$prog" cavity --cells 128 --re 100 --diffusion implicit --cfl 0.9)"
  ( cd "$WORK/cavity2d"
    blockMesh > log.blockMesh 2>&1
    t0=$(now); "${TUNE[@]}" icoFoam > log.icoFoam 2>&1; t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.3f\n", b-a}' > wall.txt
    postProcess -dict system/sampleGhia -fields '(U)' -latestTime > log.sample 2>&1 )
  ours2="$(OMP_NUM_THREADS=2 "$prog" cavity --cells 128 --re 100 --diffusion legendre --cfl 0.9)"
  d="$WORK/cavity2d"
  wall=$(cat "$d/wall.txt")
  steps=$(grep -c '^Time =' "$d/log.icoFoam")
  tend=$(grep '^Time =' "$d/log.icoFoam" | tail -1 | awk '{print $3}')
  # Ghia et al. (1982) Tables I/II at Re 100, the 15 interior points of each line.
  err=$(awk 'BEGIN{
      split("0.9766 0.9688 0.9609 0.9531 0.8516 0.7344 0.6172 0.5000 0.4531 0.2813 0.1719 0.1016 0.0703 0.0625 0.0547", yu, " ");
      split("0.84123 0.78871 0.73722 0.68717 0.23151 0.00332 -0.13641 -0.20581 -0.21090 -0.15662 -0.10150 -0.06434 -0.04775 -0.04192 -0.03717", gu, " ");
      split("0.9688 0.9609 0.9531 0.9453 0.9063 0.8594 0.8047 0.5000 0.2344 0.2266 0.1563 0.0938 0.0781 0.0703 0.0625", xv, " ");
      split("-0.05906 -0.07391 -0.08864 -0.10313 -0.16914 -0.22445 -0.24533 0.05454 0.17527 0.17507 0.16077 0.12317 0.10890 0.10091 0.09233", gv, " ");
      for (i = 1; i <= 15; i++) { U[sprintf("%.4f", yu[i])] = gu[i]; V[sprintf("%.4f", xv[i])] = gv[i] } }
    FNR == 1 { f++ }
    { k = sprintf("%.4f", $1 + 0)
      if (f == 1 && (k in U)) { e = $2 - U[k]; if (e < 0) e = -e; if (e > mu) mu = e }
      if (f == 2 && (k in V)) { e = $3 - V[k]; if (e < 0) e = -e; if (e > mv) mv = e } }
    END { printf "%.5f %.5f\n", mu, mv }' "$d"/postProcessing/sampleGhia/*/ghiaU_U.xy "$d"/postProcessing/sampleGhia/*/ghiaV_U.xy)
  read -r peer_eu peer_ev <<< "$err"
  peer_rate=$(awk -v s="$steps" -v w="$wall" 'BEGIN{print 16384*s/w}')
  for ours in "$ours1" "$ours2" "$ours_implicit"; do
    th=$(jq -r .threads <<< "$ours")
    name="cavity2d_re100_128_t$th"
    [[ "$(jq -r .diffusion <<< "$ours")" == implicit ]] && name="cavity2d_re100_128_implicit_t$th"
    x=$(jq -c --argjson ps "$steps" --argjson pt "$tend" --argjson pe "[$peer_eu,$peer_ev]" \
      '{threads, cells, steps, t_end_s, steady, cpu_s, max_abs_err_u_v: [.max_abs_err_u, .max_abs_err_v],
        peer_steps: $ps, peer_t_end_s: $pt, peer_max_abs_err_u_v: $pe, scheme, diffusion, cfl,
        criterion: "sortsim: max|du|/dt < 1e-5; icoFoam: initial residuals of U and p < 1e-6"}' <<< "$ours")
    line "$name" wall_to_steady_s "$(jq .wall_s <<< "$ours")" s "$wall" "$x"
    line "$name" cell_steps_per_s "$(jq .cell_steps_per_s <<< "$ours")" cell-steps/s "$peer_rate" "$x"
    line "$name" ghia_max_abs_err "$(jq '[.max_abs_err_u, .max_abs_err_v] | max' <<< "$ours")" \
      "lid velocity" "$(awk -v a="$peer_eu" -v b="$peer_ev" 'BEGIN{print (a>b)?a:b}')" "$x"
  done
  ;;
jet3d)
  rm -rf "$WORK/jet3d"; END="$JET_END" DT3D="$JET_DT" "$here/openfoam/make_cases.sh" "$WORK" jet3d
  ours1="$(OMP_NUM_THREADS=1 "$prog" jetbox --nx 64 --ny 41 --end "$JET_END" --dt "$JET_DT")"
  ( cd "$WORK/jet3d"
    blockMesh > log.blockMesh 2>&1 && topoSet > log.topoSet 2>&1 && createPatch -overwrite > log.createPatch 2>&1
    t0=$(now); "${TUNE[@]}" icoFoam > log.icoFoam 2>&1; t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.3f\n", b-a}' > wall.txt )
  ours2="$(OMP_NUM_THREADS=2 "$prog" jetbox --nx 64 --ny 41 --end "$JET_END" --dt "$JET_DT")"
  d="$WORK/jet3d"
  wall=$(cat "$d/wall.txt")
  cells=$(grep -m1 'nCells' "$d/log.blockMesh" | awk '{print $2}')
  steps=$(grep -c '^Time =' "$d/log.icoFoam")
  peer_uc=$(tail -1 "$d"/postProcessing/axis/0/U | tr -d '()' | awk '{printf "[%s,%s,%s]", $2, $5, $8}')
  peer_rate=$(awk -v c="$cells" -v s="$steps" -v w="$wall" 'BEGIN{print c*s/w}')
  inlet_faces=$(awk '/inlet/{f=1} f && /nFaces/{print $2+0; exit}' "$d/constant/polyMesh/boundary")
  for ours in "$ours1" "$ours2"; do
    th=$(jq -r .threads <<< "$ours")
    x=$(jq -c --argjson puc "$peer_uc" --argjson ps "$steps" --argjson pif "$inlet_faces" \
      '. as $o | {threads, cells, steps, t_end_s, cpu_s, uc, peer_uc: $puc, peer_steps: $ps,
        inlet_faces: $pif, uc_max_rel_diff_vs_peer: ([0, 1, 2] | map((($o.uc[.] - $puc[.]) / $puc[.]) | fabs) | max),
        uc_rel_change_last_unit, scheme, mean_pressure_iterations}' <<< "$ours")
    line "jet3d_re100_64x41x41_t$th" wall_s "$(jq .wall_s <<< "$ours")" s "$wall" "$x"
    line "jet3d_re100_64x41x41_t$th" cell_steps_per_s "$(jq .cell_steps_per_s <<< "$ours")" cell-steps/s "$peer_rate" "$x"
  done
  ;;
*) echo "bench_vs_icofoam: unknown case $c" >&2; exit 2 ;;
esac
done
