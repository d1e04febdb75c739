#!/usr/bin/env bash
# Soak of the faults: N runs of the 11-DOF robot with random kill/restart schedules, each as
# processes (`yamor run`) and in one process (`yamor sim`). Prints each run's seed and schedule,
# then: runs, kills, rejoins, late detections (a fault row of the run that the in-process run,
# which follows the schedule, does not have), run/sim mismatches (telemetry or fault rows) and
# leaks (shared-memory files or bus folder left after the run). Not part of CI.
#
#   scripts/soak.sh N [DURATION_S]     (builds the release binaries first)
#
# Exits non-zero when any run mismatched, was late or leaked. SOAK_SEED sets the first seed
# (default: from the clock); SOAK_KEEP=1 keeps the run directories; SOAK_ENGINE=mujoco soaks
# the MuJoCo engine (fetched by scripts/fetch-mujoco.sh, built with --features mujoco), and
# SOAK_ENGINE=ode the ODE engine (libode-dev, built with --features ode), instead of rapier.
# SOAK_PROFILE=dev soaks the development build (target/debug) instead of the release one.
set -euo pipefail
n=${1:?usage: scripts/soak.sh N [DURATION_S]}
duration=${2:-20}
engine=${SOAK_ENGINE:-rapier}
root=$(cd "$(dirname "$0")/.." && pwd)
features=()
case "$engine" in
  rapier) ;;
  mujoco) "$root/scripts/fetch-mujoco.sh"; features=(--features mujoco) ;;
  ode) features=(--features ode) ;;
  *) echo "SOAK_ENGINE: $engine is not an engine (rapier, mujoco, ode)" >&2; exit 2 ;;
esac
case "${SOAK_PROFILE:-release}" in
  release) profile=(--release) dir=release ;;
  dev) profile=() dir=debug ;;
  *) echo "SOAK_PROFILE: ${SOAK_PROFILE} is not a profile (release, dev)" >&2; exit 2 ;;
esac
cargo build "${profile[@]}" --workspace --bins "${features[@]}" --manifest-path "$root/Cargo.toml" >&2
yamor="$root/target/$dir/yamor"
work=$(mktemp -d "${TMPDIR:-/tmp}/yamor-soak.XXXXXX")
export YAMOR_RUNS_DIR="$work/registry"
first=${SOAK_SEED:-$(( $(date +%s) % 100000 ))}
runs=0 kills=0 rejoins=0 late=0 mismatches=0 leaks=0 failures=0

rows() { # tick,event,module of a faults.csv, sorted (without how the death was noticed)
  [ -f "$1" ] && tail -n +2 "$1" | cut -d, -f1,3,4 | sort || true
}

for ((i = 0; i < n; i++)); do
  seed=$((first + i))
  # The schedule, drawn from the seed: chaos every 1-3 s, victims back after 0.5-3.5 s, and
  # 0-2 master deaths.
  # (Every $RANDOM is drawn here, never inside $(...): a subshell reseeds it.)
  RANDOM=$seed
  every=$((1 + RANDOM % 3))
  r=$RANDOM
  back=$(awk -v r="$r" 'BEGIN { printf "%.2f", 0.5 + (r % 300) / 100 }')
  masters="" count=$((RANDOM % 3))
  for ((m = 0; m < count; m++)); do
    r=$RANDOM
    t=$(awk -v r="$r" -v d="$duration" 'BEGIN { printf "%.2f", 1 + (r % int((d - 2) * 10)) / 10 }')
    masters="${masters:+$masters, }$t"
  done
  scenario="$work/soak-$seed.toml"
  cat >"$scenario" <<TOML
robot = "$root/robots/eleven.toml"
duration = $duration.0
seed = $seed
[world]
engine = "$engine"
[faults]
kill_master = [$masters]
[faults.chaos]
every = $every.0
restart = $back
seed = $seed
TOML
  echo "run $((i + 1))/$n ($engine): seed $seed, chaos every $every s, back after $back s, master deaths [$masters]"
  one="$work/sim-$seed" many="$work/run-$seed"
  if ! "$yamor" check "$scenario" >/dev/null 2>"$work/check.err"; then
    echo "  refused: $(tail -1 "$work/check.err")"; continue
  fi
  if ! "$yamor" sim "$scenario" --out "$one" >/dev/null 2>"$work/sim.err" \
    || ! "$yamor" run "$scenario" --out "$many" >/dev/null 2>"$work/run.err"; then
    echo "  FAILED: $(tail -1 "$work/sim.err") $(tail -1 "$work/run.err")"
    failures=$((failures + 1)); runs=$((runs + 1)); continue
  fi
  runs=$((runs + 1))
  k=$(rows "$many/faults.csv" | grep -c ',failed,' || true)
  r=$(rows "$many/faults.csv" | grep -c ',rejoined,' || true)
  l=$(comm -23 <(rows "$many/faults.csv") <(rows "$one/faults.csv") | wc -l)
  kills=$((kills + k)) rejoins=$((rejoins + r)) late=$((late + l))
  same=yes
  if ! cmp -s "$one/telemetry.csv" "$many/telemetry.csv" \
    || [ "$(rows "$one/faults.csv")" != "$(rows "$many/faults.csv")" ]; then
    same=no; mismatches=$((mismatches + 1))
  fi
  prefix=$(sed -n 's/^bus_prefix = "\(.*\)"/\1/p' "$many/run.toml")
  bus=$(sed -n 's/^bus_root = "\(.*\)"/\1/p' "$many/run.toml")
  left=$(find /dev/shm -maxdepth 1 -name "${prefix}*" 2>/dev/null | wc -l)
  [ -e "$bus" ] && left=$((left + 1))
  [ "$left" -gt 0 ] && leaks=$((leaks + 1))
  echo "  kills $k, rejoins $r, late $l, run = sim: $same, leaked entries $left"
  [ "${SOAK_KEEP:-0}" = 1 ] || rm -rf "$one" "$many"
done
echo "runs $runs, kills $kills, rejoins $rejoins, late detections $late, run/sim mismatches $mismatches, leaks $leaks, failed runs $failures (seeds $first..$((first + n - 1)), $work)"
[ "${SOAK_KEEP:-0}" = 1 ] || rm -rf "$work"
[ $((late + mismatches + leaks + failures)) -eq 0 ]
