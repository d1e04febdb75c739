//! The other engines across processes: `yamor run` equals `yamor sim` bit for bit under MuJoCo
//! and ODE too, with a module dying (held rigid), another dying and coming back, and the master
//! dying and resuming while Powell optimises. (Needs the binaries built with `--features mujoco`
//! or `--features ode`.)
#![cfg(any(feature = "mujoco", feature = "ode"))]

use std::path::Path;
use yamor_tests::{Sandbox, leftovers, run_domain};

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The rows of `faults.csv` as (tick, event, who), without how the death was noticed.
fn fault_rows(dir: &Path) -> Vec<String> {
    let mut rows: Vec<String> = read(dir, "faults.csv")
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!("{},{},{}", f[0], f[2], f[3])
        })
        .collect();
    rows.sort();
    rows
}

/// Under `engine`, `yamor run` of eleven with faults and restarts equals its `yamor sim`.
fn a_run_with_faults_and_restarts_equals_the_sim_bit_for_bit(engine: &str) {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        &format!("{engine}-faults"),
        "eleven",
        &format!(
            "duration = 4.0\nseed = 3\n\
         [world]\nengine = \"{engine}\"\n\
         [optimizer]\nstart = \"robot\"\nsymmetric = true\nstop_when_converged = false\n\
         [faults]\npolicy = \"hold\"\nkill_master = [1.5]\n\
         [[faults.kill]]\ntime = 1.0\nmodule = \"shoulder\"\nrestart = 2.5\n\
         [[faults.kill]]\ntime = 2.0\nmodule = \"tail\"\n"
        ),
    );
    let (sim, run) = sandbox.sim_and_run(&scenario, engine);
    for name in ["telemetry.csv", "poses.csv", "evaluations.csv"] {
        assert!(
            read(&sim, name) == read(&run, name),
            "{name}: yamor run and yamor sim differ under {engine}"
        );
    }
    let rows = fault_rows(&run);
    assert_eq!(rows, fault_rows(&sim), "faults.csv differs");
    for needle in [
        "100,failed,shoulder",
        "150,failed,master",
        "200,failed,tail",
        "250,rejoined,shoulder",
    ] {
        assert!(rows.iter().any(|r| r == needle), "{needle} not in {rows:?}");
    }
    assert!(
        read(&sim, "world.toml").contains(&format!("engine = \"{engine}\"")),
        "world.toml records the engine"
    );
    assert!(
        leftovers(&run_domain(&run)).is_empty(),
        "bus resources left behind"
    );
}

#[cfg(feature = "mujoco")]
#[test]
fn under_mujoco_a_run_with_faults_and_restarts_equals_the_sim_bit_for_bit() {
    a_run_with_faults_and_restarts_equals_the_sim_bit_for_bit("mujoco");
}

#[cfg(feature = "ode")]
#[test]
fn under_ode_a_run_with_faults_and_restarts_equals_the_sim_bit_for_bit() {
    a_run_with_faults_and_restarts_equals_the_sim_bit_for_bit("ode");
}
