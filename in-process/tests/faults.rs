//! Module failures in the in-process runner: orphans re-routed past a dead module lock to their
//! new parent, a restarted module locks again, the dead joint follows the policy.

use in_process::{SimConfig, Simulation};
use module_node::Oscillator;
use protocol::Robot;
use protocol::fault::{FailedSet, coupling_source};
use protocol::scenario::Scenario;
use std::f64::consts::{PI, TAU};
use std::path::Path;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn eleven() -> Robot {
    Robot::load(&repo().join("robots/eleven.toml")).expect("library robot")
}

/// A scenario of `robot` for `duration` s with the `[faults]` section `faults`.
fn scenario(robot: &Robot, duration: f64, faults: &str) -> Scenario {
    let text = format!(
        "robot = \"robots/eleven.toml\"\nduration = {duration}\nseed = 5\n[faults]\n{faults}"
    );
    Scenario::from_toml(&text, &repo().join("scenario.toml")).unwrap_or_else(|e| {
        panic!("{e}: {}", robot.name);
    })
}

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

/// How far module `child` is from lagging its coupling source by its phi, rad.
fn lock_error(sim: &Simulation, child: usize, failed: FailedSet) -> f64 {
    let source = coupling_source(sim.robot(), child, failed).expect("has a source");
    let fw = sim.cpg().firmwares();
    let phase = |m: usize| Oscillator::phase(&fw[m].oscillator().expect("oscillates").state);
    wrap(phase(source) - phase(child) - fw[child].coupling().phase).abs()
}

fn run_until(sim: &mut Simulation, t: f64) {
    while sim.time() < t - 1e-9 {
        sim.step();
    }
}

#[test]
fn orphaned_children_lock_to_their_new_parent_within_three_periods() {
    let robot = eleven();
    for (dead, orphan) in [
        ("shoulder", "upper_arm"),
        ("elbow", "forearm"),
        ("upper_arm-m", "elbow-m"),
    ] {
        let s = scenario(
            &robot,
            30.0,
            &format!("[[faults.kill]]\ntime = 10.0\nmodule = \"{dead}\"\n"),
        );
        let mut sim = Simulation::new(s.robot.clone(), &SimConfig::from_scenario(&s)).expect("sim");
        let (d, o) = (
            robot.index_of(dead).expect("dead"),
            robot.index_of(orphan).expect("orphan"),
        );
        run_until(&mut sim, 10.0);
        assert!(!sim.cpg().is_dead(d));
        let mut failed = FailedSet::NONE;
        failed.insert(d);
        // The master sends the topology the tick after the failure; it arrives one tick later.
        // Three 2 s periods after that the orphan lags its new parent by its phi.
        run_until(&mut sim, 10.02 + 6.0);
        assert!(sim.cpg().is_dead(d));
        let e = lock_error(&sim, o, failed);
        assert!(
            e < 0.05,
            "{orphan} (orphan of {dead}): {e} rad from its phi"
        );
        // Its new parent is the dead module's parent (or that one's source).
        assert_ne!(coupling_source(&robot, o, failed), Some(d));
        run_until(&mut sim, 30.0);
        assert!(lock_error(&sim, o, failed) < 0.05);
    }
}

#[test]
fn a_restarted_module_rejoins_and_locks_to_its_parent_again() {
    let robot = eleven();
    let s = scenario(
        &robot,
        30.0,
        "[[faults.kill]]\ntime = 8.0\nmodule = \"shoulder\"\nrestart = 16.0\n",
    );
    let mut sim = Simulation::new(s.robot.clone(), &SimConfig::from_scenario(&s)).expect("sim");
    let (shoulder, upper) = (
        robot.index_of("shoulder").expect("shoulder"),
        robot.index_of("upper_arm").expect("upper_arm"),
    );
    run_until(&mut sim, 16.0);
    assert!(sim.cpg().is_dead(shoulder));
    run_until(&mut sim, 16.01);
    assert!(!sim.cpg().is_dead(shoulder), "back at its restart tick");
    // Three periods after the rejoin the restarted module, from its initial state, lags the root
    // by its phi again, and its child is back on it.
    run_until(&mut sim, 16.03 + 6.0);
    assert!(lock_error(&sim, shoulder, FailedSet::NONE) < 0.05);
    assert!(lock_error(&sim, upper, FailedSet::NONE) < 0.05);
}

#[test]
fn a_dead_joint_holds_its_angle_or_goes_limp_as_the_policy_says() {
    let robot = eleven();
    let shoulder = robot.index_of("shoulder").expect("shoulder");
    for (policy, holds) in [("hold", true), ("limp", false)] {
        let s = scenario(
            &robot,
            20.0,
            &format!(
                "policy = \"{policy}\"\n[[faults.kill]]\ntime = 10.0\nmodule = \"shoulder\"\n"
            ),
        );
        let mut sim = Simulation::new(s.robot.clone(), &SimConfig::from_scenario(&s)).expect("sim");
        run_until(&mut sim, 10.0);
        let at_death = sim.step().angles[shoulder];
        let mut largest: f64 = 0.0;
        let mut settled = (f64::INFINITY, f64::NEG_INFINITY);
        while sim.time() < 20.0 {
            let t = sim.time();
            let row = sim.step();
            largest = largest.max((row.angles[shoulder] - at_death).abs());
            if holds {
                assert_eq!(row.targets[shoulder], at_death, "the held target");
            }
            if t > 11.0 {
                settled = (
                    settled.0.min(row.angles[shoulder]),
                    settled.1.max(row.angles[shoulder]),
                );
            }
        }
        println!("{policy}: at death {at_death}, largest {largest}, after 1 s {settled:?}");
        if holds {
            assert!(largest < 0.05, "{policy}: the joint moved {largest} rad");
        } else {
            assert!(
                largest > 0.05,
                "{policy}: a limp joint swings ({largest} rad)"
            );
        }
    }
}
