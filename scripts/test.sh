#!/usr/bin/env bash
# The test command: installs what the tests need if it is missing, builds once, runs every test.
#   scripts/test.sh [CARGO TEST ARGS...]     e.g. scripts/test.sh -- --nocapture
# One function per prerequisite; each does nothing when its prerequisite is there already.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"

# apt-get as root (directly, or through sudo for a normal user), waiting up to 10 minutes for
# another apt-get to finish.
apt_install() {
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get -o DPkg::Lock::Timeout=600 update
    $sudo env DEBIAN_FRONTEND=noninteractive \
        apt-get -o DPkg::Lock::Timeout=600 install -y "$@"
}

# The replay page's test (launch/tests/viewer.rs) drives headless Chromium: Debian's package.
need_chromium() {
    if [ ! -x /usr/bin/chromium ]; then
        echo "scripts/test.sh: /usr/bin/chromium is missing; installing Debian's chromium" >&2
        apt_install chromium
    fi
}

# The Slurm executor's tests (launch/tests/cluster.rs) run against a real one-node cluster:
# installed if missing and started here (the tests start it themselves too, idempotently), and
# stopped when this script ends.
need_slurm() {
    scripts/slurm-local.sh start
    # Quietly, so that cargo test's summary stays the last lines of the output.
    trap 'scripts/slurm-local.sh stop >/dev/null 2>&1 || true' EXIT
}

# The MuJoCo engine's library (the `mujoco` feature; both engines are built and tested): fetched
# into third_party/mujoco/ from the mujoco==3.17.0 wheel with pip, if it is not there yet.
need_mujoco() {
    scripts/fetch-mujoco.sh
}

# The ODE engine's library (the `ode` feature; built and tested beside the others): Debian's
# libode-dev (ODE 0.16, double precision), installed with apt-get if it is missing.
need_ode() {
    if dpkg-query -W -f='${Status}' libode-dev 2>/dev/null | grep -q "install ok installed"; then
        return
    fi
    echo "scripts/test.sh: libode-dev is missing; installing Debian's libode-dev" >&2
    if ! apt_install -q libode-dev >/dev/null; then
        echo "scripts/test.sh: could not install libode-dev (the ODE engine's library); install it with apt-get install libode-dev" >&2
        exit 1
    fi
}

# One build of everything the tests need (dependencies at opt-level 3, see Cargo.toml); the
# cross-process tests use its binaries in target/debug.
build() {
    cargo build --workspace --all-targets --locked --features mujoco,ode
}

run_tests() {
    cargo test --workspace --locked --features mujoco,ode "$@"
}

need_chromium
need_slurm
need_mujoco
need_ode
build
run_tests "$@"
