//! The MuJoCo engine's library (feature `mujoco`, docs/model.md): stops the build with the command
//! that fetches the library when it is missing, and gives this package's binaries and tests an
//! rpath to it, so that they run without LD_LIBRARY_PATH. The packages whose binaries link the
//! engine (launch, in-process, tests) use this file as their build script too.

use std::path::PathBuf;

/// The library mujoco-rs 7.0.0 binds.
const LIBRARY: &str = "libmujoco.so.3.17.0";

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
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
