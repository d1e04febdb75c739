#!/usr/bin/env bash
# The link sweep: parent-state policy x clock error x loss model x loss x latency 0-300 ms, and
# Powell learning online under some of the links (experiments/link-sweep.toml),
# in-process simulations on every core. Writes results.csv, report.md and PNG/SVG heatmaps.
#   scripts/link-sweep.sh [SWEEP.toml] [OUT]     (default experiments/link-sweep.toml)
set -euo pipefail
cd "$(dirname "$0")/.."
sweep="${1:-experiments/link-sweep.toml}"
out="${2:-runs/link-sweep-$(date +%s)}"
cargo build --release --bin yamor
./target/release/yamor experiment link-sweep "$sweep" --out "$out"
echo "report: $out/report.md"
