#!/usr/bin/env bash
# benchmarks/run on fake benchmarks with known figures: discovery by name, the median over
# interleaved repeats, failures reported, and the baseline comparison's flags.
set -euo pipefail
run="${1:?usage: test_benchmarks_run.sh path/to/benchmarks/run}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/sortsim-benchtest.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
fails=0 passes=0
check() {  # check "what" expected actual
  if [[ "$2" == "$3" ]]; then echo "ok: $1"; passes=$((passes + 1)); else echo "FAIL: $1: expected '$2', got '$3'"; fails=$((fails + 1)); fi
}

mkdir -p "$tmp/fake" "$tmp/good"
# A timed figure that differs per repeat (9, 12, 10 ms: median 10), a rate, an exact figure.
cat > "$tmp/fake/bench_assign.sh" << EOF
#!/usr/bin/env bash
n=\$(cat "$tmp/count" 2> /dev/null || echo 0); n=\$((n + 1)); echo \$n > "$tmp/count"
v=(0 9 12 10)
echo "warming up (not JSON)"
echo "{\"bench\": \"assignment\", \"metric\": \"n400\", \"value\": \${v[\$n]}, \"unit\": \"ms\", \"peer\": \"paper\", \"peer_value\": 3, \"ratio\": 0.3}"
echo "{\"bench\": \"assignment\", \"metric\": \"rate\", \"value\": 1000, \"unit\": \"tracks/s\"}"
echo "{\"bench\": \"assignment\", \"metric\": \"params\", \"value\": 42, \"unit\": \"\"}"
echo "[SORTSIM_BENCH_QUICK=\${SORTSIM_BENCH_QUICK:-0}]" >&2
EOF
printf '#!/usr/bin/env bash\necho broken >&2\nexit 4\n' > "$tmp/fake/bench_broken.sh"
printf '#!/usr/bin/env bash\ntouch "%s/helper-ran"\n' "$tmp" > "$tmp/fake/make_cases.sh"
chmod +x "$tmp/fake/"*.sh

set +e
"$run" --bench-dir "$tmp/fake" --build-dir "$tmp/nobuild" --repeats 3 --save "$tmp/first.jsonl" > "$tmp/out1" 2> "$tmp/err1"
rc=$?
set -e
check "exit 1 when a benchmark fails" 1 "$rc"
check "helper scripts not named bench* are not run" no "$([[ -e $tmp/helper-ran ]] && echo yes || echo no)"
check "three interleaved repeats" 3 "$(cat "$tmp/count")"
check "median of 9, 12, 10" 10 "$(jq -r 'select(.metric == "n400") | .value' "$tmp/out1")"
check "min and max kept" "9 12" "$(jq -r 'select(.metric == "n400") | "\(.min) \(.max)"' "$tmp/out1")"
check "peer passed through" "paper 3" "$(jq -r 'select(.metric == "n400") | "\(.peer) \(.peer_value)"' "$tmp/out1")"
check "part from the folder" fake "$(jq -r 'select(.metric == "n400") | .part' "$tmp/out1")"
check "the failure is a line" "exit code 4" "$(jq -r 'select(.bench == "fake/bench_broken.sh") | .error' "$tmp/out1")"
check "every line has the contract's keys" 0 "$(jq -c 'select((has("bench") and has("metric") and has("value") and has("unit") and has("peer") and has("peer_value") and has("ratio")) | not)' "$tmp/out1" | wc -l)"
check "--save wrote the same lines" "$(cat "$tmp/out1")" "$(cat "$tmp/first.jsonl")"

# Baseline: n400 was 5 ms (now 10: slower beyond the band), rate equal, params was 41 (changed),
# and a figure that no longer exists (missing).
cat > "$tmp/base.jsonl" << 'EOF'
{"bench": "assignment", "metric": "n400", "value": 5, "unit": "ms", "repeats": 3, "min": 4.8, "max": 5.3}
{"bench": "assignment", "metric": "rate", "value": 1100, "unit": "tracks/s", "repeats": 3, "min": 1000, "max": 1150}
{"bench": "assignment", "metric": "params", "value": 41, "unit": ""}
{"bench": "assignment", "metric": "gone", "value": 1, "unit": "ms"}
EOF
cp "$tmp/fake/bench_assign.sh" "$tmp/good/"
echo 0 > "$tmp/count"
set +e
"$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --repeats 3 --baseline "$tmp/base.jsonl" > "$tmp/out2" 2> "$tmp/err2"
rc=$?
set -e
check "exit 0 without --strict" 0 "$rc"
status() { jq -r "select(.metric == \"$1\") | .status" "$tmp/out2"; }
check "2x slower is flagged" slower "$(status n400)"
check "within the band is ok" ok "$(status rate)"
check "an exact figure that moved is flagged" changed "$(status params)"
check "a vanished figure is flagged" missing "$(status gone)"
check "noise band from the spread of repeats" 1.3333333333333333 "$(jq -r 'select(.metric == "n400") | .noise_band' "$tmp/out2")"
check "summary on stderr" 1 "$(grep -c 'slower: assignment n400 5 -> 10 ms' "$tmp/err2")"

# One repeat: the band is the host's documented 1.6x slowdown, so 1.5x is not flagged.
echo '{"bench": "assignment", "metric": "n400", "value": 6, "unit": "ms", "repeats": 1}' > "$tmp/base1.jsonl"
echo 0 > "$tmp/count"
"$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --quick --baseline "$tmp/base1.jsonl" > "$tmp/out3" 2> /dev/null
check "quick: one repeat" 1 "$(jq -r 'select(.metric == "n400") | .repeats' "$tmp/out3")"
check "quick: band 1.6" 1.6 "$(jq -r 'select(.metric == "n400") | .noise_band' "$tmp/out3")"
check "quick: 9/6 = 1.5x within 1.6" ok "$(jq -r 'select(.metric == "n400") | .status' "$tmp/out3")"
set +e
"$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --repeats 3 --baseline "$tmp/base.jsonl" --strict > /dev/null 2>&1
rc=$?
"$run" --bench-dir "$tmp/good" --baseline "$tmp/nonexistent" > /dev/null 2>&1
rc_bad=$?
"$run" --repeats zero > /dev/null 2>&1
rc_rep=$?
set -e
check "--strict exits 3 on flags" 3 "$rc"
check "unreadable baseline is refused" 2 "$rc_bad"
check "bad --repeats is refused" 2 "$rc_rep"
check "--list shows discovered benchmarks" "good $tmp/good/bench_assign.sh" "$("$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --list)"

# The host is on every line; a timed figure from another host is not judged, an exact one still is.
check "host on every line" 0 "$(jq -c 'select((.host | type) != "string" or .host == "")' "$tmp/out1" | wc -l)"
cat > "$tmp/base_other.jsonl" << 'EOF'
{"bench": "assignment", "metric": "n400", "value": 5, "unit": "ms", "repeats": 3, "min": 4.8, "max": 5.3, "host": "other cpu, 2 cores"}
{"bench": "assignment", "metric": "params", "value": 41, "unit": "", "host": "other cpu, 2 cores"}
EOF
echo 0 > "$tmp/count"
set +e
SORTSIM_BENCH_HOST="this cpu, 2 cores" "$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --repeats 3 \
  --baseline "$tmp/base_other.jsonl" > "$tmp/out4" 2> /dev/null
set -e
check "SORTSIM_BENCH_HOST names the host" "this cpu, 2 cores" "$(jq -r 'select(.metric == "n400") | .host' "$tmp/out4")"
check "2x slower on another host is not judged" other-host "$(jq -r 'select(.metric == "n400") | .status' "$tmp/out4")"
check "an exact figure is judged across hosts" changed "$(jq -r 'select(.metric == "params") | .status' "$tmp/out4")"
echo 0 > "$tmp/count"
SORTSIM_BENCH_HOST="other cpu, 2 cores" "$run" --bench-dir "$tmp/good" --build-dir "$tmp/nobuild" --repeats 3 \
  --baseline "$tmp/base_other.jsonl" > "$tmp/out5" 2> /dev/null || true
check "the same host is judged" slower "$(jq -r 'select(.metric == "n400") | .status' "$tmp/out5")"

# benchmarks/table: a saved run as one Markdown table, numbers to three significant digits.
table="$(dirname "$run")/table"
"$table" "$tmp/out5" > "$tmp/table.md"
check "table: one row per figure" 3 "$(grep -c '^| good ' "$tmp/table.md")"
check "table: host in the head" 1 "$(grep -c '^Host: other cpu, 2 cores' "$tmp/table.md")"
check "table: the median with its range" 1 "$(grep -c '| n400 | [0-9.]* ([0-9.]*-[0-9.]*) | ms |' "$tmp/table.md")"
set +e
"$table" "$tmp/nonexistent" > /dev/null 2>&1
rc_tab=$?
set -e
check "table: unreadable file is refused" 2 "$rc_tab"

echo "$passes passed, $fails failed"
exit $((fails > 0))
