# Aggregates the raw JSON lines of all repeats (slurped: one array) into one line per
# (bench, metric): the median value over the repeats, with min and max.
# With $base (an array of the baseline's lines) each line also gets the baseline's value, the
# change (new / baseline) and a status, judged against the noise band (see benchmarks/README.md);
# a time or rate whose baseline came from another host is "other-host", not judged.
def median: sort | if length == 0 then null
  elif length % 2 == 1 then .[(length / 2) | floor]
  else (.[length / 2 - 1] + .[length / 2]) / 2 end;
def nums: map(select(type == "number"));
# Lower is better for times, higher for rates; anything else (counts, accuracies) should not move.
def kind: (.unit // "") as $u
  | if ($u | test("^(ns|us|µs|ms|s|min|h)(\\b|/|$)")) then "time"
    elif ($u | test("/s$|per_s$|_per_s$|Hz$")) then "rate"
    else "exact" end;
def spread: if (.min != null and .max != null and .min > 0) then .max / .min else null end;

group_by([.bench, .metric])
| map(
    . as $g
    | ($g | map(.value) | nums) as $v
    | ($g | map(.peer_value) | nums) as $pv
    | ($g | map(.ratio) | nums) as $r
    | $g[0]
      + {value: ($v | median), repeats: ($v | length), min: ($v | min), max: ($v | max),
         peer: ($g[0].peer // null), peer_value: ($pv | median), ratio: ($r | median)}
      | del(.repeat)
  )
| if $base == null then .[] else
    ($base | map(select(type == "object" and .bench != null and .metric != null))) as $base
    | ($base | map({key: (.bench + "\u0000" + .metric), value: .}) | from_entries) as $b
    | (map(.bench + "\u0000" + .metric)) as $seen
    | (.[]
       | . as $cur
       | ($b[$cur.bench + "\u0000" + $cur.metric]) as $old
       | if $old == null or $old.value == null or $cur.value == null then
           $cur + {baseline_value: ($old.value // null), change: null, noise_band: null,
                   status: (if $old == null then "new" elif $cur.value == null then "failed" else "new" end)}
         else
           ($cur | kind) as $k
           | (if $old.value == 0 then (if $cur.value == 0 then 1 else null end) else $cur.value / $old.value end) as $ch
           # Noise band: with 3+ repeats on both sides, the larger max/min spread of the two runs,
           # at least 1.10; with fewer, the host's documented slowdown of up to 1.6x.
           | (if (($cur.repeats // 1) >= 3 and ($old.repeats // 1) >= 3) then
                ([1.10, ($cur | spread // 1), ($old | spread // 1)] | max)
              else 1.6 end) as $band
           # A time or rate from another CPU says nothing about this code (hosts change between
           # sessions); lines without a host (older baselines) are taken as the same machine.
           | ($k != "exact" and $old.host != null and $cur.host != null and $old.host != $cur.host) as $other
           | $cur + {baseline_value: $old.value, change: $ch,
                     noise_band: (if $k == "exact" then null else $band end),
                     status: (if $other then "other-host"
                              elif $ch == null then "changed"
                              elif $k == "exact" then (if (($cur.value - $old.value) | fabs) <= 1e-9 * ([($old.value | fabs), 1e-300] | max) then "ok" else "changed" end)
                              elif $ch > $band then (if $k == "time" then "slower" else "faster" end)
                              elif $ch < 1 / $band then (if $k == "time" then "faster" else "slower" end)
                              else "ok" end)}
         end),
      ($base[] | select((.bench + "\u0000" + .metric) as $k | $seen | index($k) | not)
       | {bench, metric, value: null, unit, peer: null, peer_value: null, ratio: null,
          baseline_value: .value, change: null, noise_band: null, status: "missing"})
  end
