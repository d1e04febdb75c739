#!/usr/bin/env bash
# A multi-process run over lossy, late Bluetooth links (scenarios/lossy-links.toml): every module
# its own process; the master resends its vector until every module acknowledges it.
#   scripts/lossy-run.sh [SCENARIO.toml] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/lossy-links.toml}"
out="${2:-runs/lossy-$(date +%s)}"
cargo build --release --workspace --bins
./target/release/yamor run "$scenario" --out "$out"
echo "--- $out/broadcast.toml (resends, acknowledgements)"
cat "$out/broadcast.toml"
