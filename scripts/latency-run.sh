#!/usr/bin/env bash
# The latency scenario (scenarios/latency.toml) as processes: the 11-DOF robot, the paper's
# `hold` firmware, 150 ms on every link and 10 % bursty loss, learning online with Powell's method.
#   scripts/latency-run.sh [SCENARIO.toml] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/latency.toml}"
out="${2:-runs/latency-$(date +%s)}"
cargo build --release --workspace --bins
./target/release/yamor run "$scenario" --out "$out"
echo "--- $out/scenario.toml [firmware] (the policy in force)"
grep -A1 '^\[firmware\]' "$out/scenario.toml"
echo "--- $out/optimization.toml (speed before and after, the parameters chosen)"
cat "$out/optimization.toml"
echo "--- $out/broadcast.toml (resends, acknowledgements)"
cat "$out/broadcast.toml"
