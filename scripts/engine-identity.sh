#!/usr/bin/env bash
# Byte-identity of the physics across a change: two `yamor` binaries (before and after) run the
# same scenarios in one process (`yamor sim`) and their telemetry.csv and poses.csv are compared
# with cmp. The scenarios: every library robot's own gait (robots/*.toml, 20 s), the failure
# experiment (scenarios/fault-limb.toml to 70 s: the shoulder dies at 60 s, held), and three
# written here: friction, gravity and slope changing during a run; a rough ground; a limp module
# that dies and comes back.
#
#   scripts/engine-identity.sh BASE_YAMOR NEW_YAMOR [ENGINE_FLAG...]
#
# e.g. scripts/engine-identity.sh /tmp/base/yamor target/release/yamor
# Extra arguments go to the new binary only (e.g. --engine rapier). Prints one line per scenario
# and exits non-zero if any file differs. ENGINE_IDENTITY_KEEP=1 keeps the run directories.
set -euo pipefail
base=${1:?usage: scripts/engine-identity.sh BASE_YAMOR NEW_YAMOR [ARGS...]}
new=${2:?usage: scripts/engine-identity.sh BASE_YAMOR NEW_YAMOR [ARGS...]}
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/yamor-identity.XXXXXX")
[ "${ENGINE_IDENTITY_KEEP:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT

cat >"$work/world-changes.toml" <<EOF
robot = "$root/robots/eleven.toml"
duration = 12.0
seed = 2
[[world.change]]
time = 3.0
friction = 0.4
[[world.change]]
time = 6.0
gravity = 7.0
[[world.change]]
time = 9.0
terrain = { slope = 8.0, slope_direction = 30.0 }
EOF
cat >"$work/rough.toml" <<EOF
robot = "$root/robots/quadruped.toml"
duration = 12.0
seed = 3
[world.terrain]
kind = "rough"
slope = 4.0
EOF
cat >"$work/limp-restart.toml" <<EOF
robot = "$root/robots/eleven.toml"
duration = 12.0
seed = 4
[faults]
policy = "limp"
[[faults.kill]]
time = 3.0
module = "shoulder"
restart = 7.0
EOF

# name|file|duration
cases=()
for robot in "$root"/robots/*.toml; do
  cases+=("$(basename "$robot" .toml)|$robot|20")
done
cases+=("fault-limb|$root/scenarios/fault-limb.toml|70")
cases+=("world-changes|$work/world-changes.toml|12")
cases+=("rough|$work/rough.toml|12")
cases+=("limp-restart|$work/limp-restart.toml|12")

differ=0
for case in "${cases[@]}"; do
  IFS='|' read -r name file duration <<<"$case"
  "$base" sim "$file" --duration "$duration" --out "$work/base/$name" >/dev/null 2>>"$work/log" ||
    { cat "$work/log" >&2; exit 2; }
  "$new" sim "$file" --duration "$duration" --out "$work/new/$name" "$@" >/dev/null 2>>"$work/log" ||
    { cat "$work/log" >&2; exit 2; }
  verdict="identical"
  for f in telemetry.csv poses.csv; do
    if ! cmp -s "$work/base/$name/$f" "$work/new/$name/$f"; then
      verdict="DIFFERS ($f)"
      differ=1
      break
    fi
  done
  rows=$(($(wc -l <"$work/new/$name/telemetry.csv") - 1))
  printf '%-14s %5s s  %5d ticks  telemetry.csv, poses.csv: %s\n' "$name" "$duration" "$rows" "$verdict"
done
exit "$differ"
