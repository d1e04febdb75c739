//! The MuJoCo engine's library (feature `mujoco`, docs/model.md): stops the build with the command
//! that fetches the library when it is missing, and gives this package's binaries and tests an
//! rpath to it, so that they run without LD_LIBRARY_PATH. The ODE engine's (feature `ode`):
//! stops the build with the package to install when the system has no `libode`. The packages
//! whose binaries link the engines (launch, in-process, tests) use this file as their build
//! script too.

use std::path::PathBuf;

/// The library mujoco-rs 7.0.0 binds.
const LIBRARY: &str = "libmujoco.so.3.17.0";

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_ODE").is_some() {
        check_ode();
    }
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    // .cargo/config.toml sets the folder (third_party/mujoco of the repository).
    let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR").map(PathBuf::from) else {
        println!("cargo::error=MUJOCO_DYNAMIC_LINK_DIR is not set (.cargo/config.toml sets it)");
        return;
    };
    let library = dir.join(LIBRARY);
    println!("cargo::rerun-if-changed={}", library.display());
    if !library.is_file() {
        println!(
            "cargo::error=the mujoco feature needs MuJoCo's library in {}: run scripts/fetch-mujoco.sh",
            dir.display()
        );
        return;
    }
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.display());
}

/// Stops the build with the package to install when the linker would find no `libode`: neither
/// pkg-config knows `ode` nor is `libode.so` in a system library folder.
fn check_ode() {
    let pkg_config = std::process::Command::new("pkg-config")
        .args(["--exists", "ode"])
        .status()
        .is_ok_and(|s| s.success());
    let dirs = [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
        "/usr/local/lib",
    ];
    let found = pkg_config
        || dirs
            .iter()
            .any(|d| PathBuf::from(d).join("libode.so").exists());
    if !found {
        println!(
            "cargo::error=the ode feature needs ODE's library: apt-get install libode-dev (Debian's ODE 0.16, double precision)"
        );
    }
}
