#!/usr/bin/env bash
# The memory side of the air step's roofline (docs/performance.md): STREAM triad bandwidth (cfd_bench
# stream) on one and two threads for a working set like one air field set of the 4 mm sorter box
# (1.5 MiB), one that fits the last-level cache (16 MiB) and one that does not (256 MiB).
# JSON lines; Env: SORTSIM_BUILD_DIR (default build).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../lib/paths.sh"
prog="$build/benchmarks/cfd/cfd_bench"
[[ -x "$prog" ]] || { echo "bench_stream: $prog not built (make cfd_bench)" >&2; exit 1; }
command -v jq > /dev/null || { echo "bench_stream: jq missing (scripts/install-deps.sh)" >&2; exit 1; }
for kib in 1536 16384 262144; do
  for t in 1 2; do
    OMP_NUM_THREADS=$t OMP_PROC_BIND=spread "$prog" stream --kib "$kib" | jq -c --argjson t "$t" \
      '{bench: ("stream_triad_" + (.kib | tostring) + "kib_t" + ($t | tostring)), metric: "bandwidth",
        value: (.bytes_per_s / 1e9), unit: "GB/s", peer: null, peer_value: null, ratio: null, kib, threads: $t}'
  done
done
