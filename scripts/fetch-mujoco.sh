#!/usr/bin/env bash
# Fetches MuJoCo 3.17.0's shared library for the `mujoco` cargo feature (the MuJoCo engine,
# docs/model.md): pip downloads the `mujoco==3.17.0` wheel (which ships the library) and this
# unpacks `libmujoco.so.3.17.0` into third_party/mujoco/ (ignored by git), beside the tracked
# `libmujoco.so`, a linker script that leads the linker to it. Does nothing when the library is
# there already.
#
#   scripts/fetch-mujoco.sh
#
# The build finds the folder through .cargo/config.toml (MUJOCO_DYNAMIC_LINK_DIR) and gives the
# binaries an rpath to it (physics-server/build.rs).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
version=3.17.0
dir="$root/third_party/mujoco"
lib="libmujoco.so.$version"
if [ -f "$dir/$lib" ]; then
    exit 0
fi
python=${PYTHON:-python3}
work=$(mktemp -d "${TMPDIR:-/tmp}/yamor-mujoco.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo "scripts/fetch-mujoco.sh: downloading the mujoco==$version wheel with pip" >&2
"$python" -m pip download --quiet --no-deps --only-binary=:all: "mujoco==$version" -d "$work"
wheel=$(find "$work" -maxdepth 1 -name "mujoco-$version-*.whl" | head -n 1)
if [ -z "$wheel" ]; then
    echo "scripts/fetch-mujoco.sh: pip gave no mujoco-$version wheel for this machine" >&2
    exit 1
fi
# A wheel is a zip file; Python unpacks it (no unzip needed).
"$python" - "$wheel" "$work" "$lib" <<'PY'
import sys, zipfile
wheel, out, lib = sys.argv[1:]
with zipfile.ZipFile(wheel) as z:
    z.extract(f"mujoco/{lib}", out)
PY
mkdir -p "$dir"
mv "$work/mujoco/$lib" "$dir/$lib.partial"
mv "$dir/$lib.partial" "$dir/$lib"
echo "scripts/fetch-mujoco.sh: $dir/$lib" >&2
