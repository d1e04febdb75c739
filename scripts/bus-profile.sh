#!/usr/bin/env bash
# Where a `yamor run` tick's time goes: processor time, time waiting for a processor, and
# context switches per tick of each kind of process (the physics server and its ringing thread,
# the master, the modules summed), read from /proc over a window in the middle of a run. With
# perf installed and BUS_PROFILE_PERF=1 it then records the scheduler over a second window
# (`perf sched record`, needs the rights to trace; tracing slows every switch, so not during the
# first) and prints the wall-clock intervals between ticks (the server wakes its ringing thread
# once per lockstep tick): their median and mean, and the share of the time spent in ticks over
# 1 ms (a process of the run waiting for a processor, most often behind other work).
#
#   scripts/bus-profile.sh [ROBOT] [ENGINE] [WINDOW_S]    (defaults: robots/eleven.toml rapier 2)
#
# YAMOR sets the yamor binary (default target/release/yamor; the process binaries sit beside
# it). The run is long enough to outlast the window and is stopped after it. docs/architecture.md
# ("Where a tick's time goes") quotes its figures.
set -euo pipefail
robot=${1:-robots/eleven.toml}
engine=${2:-rapier}
window=${3:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
yamor=${YAMOR:-$root/target/release/yamor}
work=$(mktemp -d "${TMPDIR:-/tmp}/yamor-bus-profile.XXXXXX")
trap 'rm -rf "$work"' EXIT

# One line per thread of the run's processes: kind, cpu ns, wait ns, voluntary, involuntary.
snapshot() {
  local comm pid task kind
  for pid in $(pgrep -x physics-server; pgrep -x master-node; pgrep -x module-node); do
    # This run's processes only (another run may be going on beside it).
    tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx "YAMOR_RUN_DIR=$work/run" || continue
    comm=$(cat "/proc/$pid/comm" 2>/dev/null) || continue
    for task in /proc/"$pid"/task/*; do
      kind=$comm
      [ "$(cat "$task/comm" 2>/dev/null)" = bell-ringer ] && kind="$comm/bell-ringer"
      read -r cpu wait _ < "$task/schedstat" 2>/dev/null || continue
      vol=$(awk '/^voluntary_ctxt_switches/ {print $2}' "$task/status" 2>/dev/null) || continue
      inv=$(awk '/^nonvoluntary_ctxt_switches/ {print $2}' "$task/status" 2>/dev/null) || continue
      echo "${task##*/} $kind $cpu $wait $vol $inv"
    done
  done
}

"$yamor" run "$root/$robot" --engine "$engine" --duration 600 --out "$work/run" \
  >"$work/yamor.log" 2>&1 &
run=$!
# Wait for the ticks to flow (the telemetry file grows), then one more second.
for _ in $(seq 1 600); do
  [ -s "$work/run/telemetry.csv" ] && break
  sleep 0.1
done
sleep 1
rows() { wc -l < "$work/run/telemetry.csv"; }
snapshot > "$work/before"
t0=$(date +%s.%N); r0=$(rows)
sleep "$window"
snapshot > "$work/after"
t1=$(date +%s.%N); r1=$(rows)
# Tracing slows every switch: its window comes after the one above.
if [ "${BUS_PROFILE_PERF:-0}" = 1 ]; then
  perf sched record -a -o "$work/sched.data" -- sleep "$window" >/dev/null 2>&1
fi
kill -INT "$run" 2>/dev/null || true
wait "$run" 2>/dev/null || true

# The telemetry is written in blocks: the row count is good to a few ticks over the window.
ticks=$((r1 - r0))
[ "$ticks" -gt 0 ] || { echo "no tick in the window: see $work/yamor.log" >&2; exit 1; }
echo "$engine, $(basename "$robot" .toml): $ticks ticks in $(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.2f", b - a}') s"
awk -v ticks="$ticks" '
  NR == FNR { cpu[$1] = $3; wait[$1] = $4; vol[$1] = $5; inv[$1] = $6; next }
  ($1 in cpu) {
    k = $2; n[k]++
    c[k] += $3 - cpu[$1]; w[k] += $4 - wait[$1]; v[k] += $5 - vol[$1]; i[k] += $6 - inv[$1]
  }
  END {
    printf "%-28s %7s %12s %18s %12s %14s\n", "process", "threads", "cpu us/tick", "runq wait us/tick", "vol cs/tick", "invol cs/tick"
    for (k in n) {
      printf "%-28s %7d %12.1f %18.1f %12.2f %14.2f\n", k, n[k], c[k] / 1e3 / ticks, w[k] / 1e3 / ticks, v[k] / ticks, i[k] / ticks
      tc += c[k]; tw += w[k]; tv += v[k]; ti += i[k]
    }
    printf "%-28s %7s %12.1f %18.1f %12.2f %14.2f\n", "total", "", tc / 1e3 / ticks, tw / 1e3 / ticks, tv / ticks, ti / ticks
  }' "$work/before" "$work/after"

if [ "${BUS_PROFILE_PERF:-0}" = 1 ] && [ -s "$work/sched.data" ]; then
  perf sched timehist -w -i "$work/sched.data" 2>/dev/null |
    awk '/physics-server/ && /awakened: bell-ringer/ { print $1 }' |
    awk 'NR > 1 { d = ($1 - last) * 1e6; print d } { last = $1 }' | sort -n |
    awk '{ d[NR] = $1; s += $1; if ($1 > 1000) { slow += $1; ns++ } }
      END {
        if (NR == 0) { print "no tick seen by perf"; exit }
        printf "tick intervals (perf sched): %d, median %.0f us, mean %.0f us; %d over 1 ms, %.0f %% of the time\n", NR, d[int((NR + 1) / 2)], s / NR, ns, 100 * slow / s
      }'
fi
