use super::*;
use crate::robot::Robot;

/// root - a - b(rigid) - c - d, and root - e.
fn chain() -> Robot {
    Robot::from_toml(
        r#"
name = "chain"
[[module]]
id = "root"
energy = 0.3
[[module]]
id = "a"
energy = 0.3
phase = 1.0
parent = "root"
face = "lever_front"
[[module]]
id = "b"
parent = "a"
face = "lever_front"
role = "rigid"
[[module]]
id = "c"
energy = 0.3
phase = 1.0
parent = "b"
face = "lever_front"
[[module]]
id = "d"
energy = 0.3
phase = 1.0
parent = "c"
face = "lever_front"
[[module]]
id = "e"
energy = 0.3
phase = 1.0
parent = "root"
face = "body_left"
"#,
        None,
    )
    .expect("valid robot")
}

fn set(modules: &[usize]) -> FailedSet {
    let mut s = FailedSet::NONE;
    for &m in modules {
        s.insert(m);
    }
    s
}

#[test]
fn without_failures_the_routes_are_the_robots() {
    let r = chain();
    for m in 0..r.len() {
        assert_eq!(
            delivery_parent(&r, m, FailedSet::NONE),
            r.modules[m].parent()
        );
        assert_eq!(
            coupling_source(&r, m, FailedSet::NONE),
            r.coupling_source(m)
        );
    }
}

#[test]
fn orphans_are_rerouted_to_the_nearest_live_ancestor() {
    let r = chain();
    // c's parent b is rigid and relays a; with a dead, c listens to b and couples to the root.
    let failed = set(&[1]);
    assert_eq!(delivery_parent(&r, 2, failed), Some(0));
    assert_eq!(delivery_parent(&r, 3, failed), Some(2));
    assert_eq!(coupling_source(&r, 3, failed), Some(0));
    // With a, b and c dead, d listens to and couples to the root.
    let failed = set(&[1, 2, 3]);
    assert_eq!(delivery_parent(&r, 4, failed), Some(0));
    assert_eq!(coupling_source(&r, 4, failed), Some(0));
    // Other branches are untouched.
    assert_eq!(delivery_parent(&r, 5, failed), Some(0));
}

#[test]
fn a_failed_set_holds_every_index_up_to_128() {
    let mut s = FailedSet::NONE;
    for m in [0, 1, 63, 64, 100, 127] {
        s.insert(m);
        assert!(s.contains(m));
    }
    assert_eq!(s.len(), 6);
    assert_eq!(s.iter().collect::<Vec<_>>(), vec![0, 1, 63, 64, 100, 127]);
    s.remove(64);
    assert!(!s.contains(64));
    s.insert(500);
    assert_eq!(s.len(), 5);
}

fn spec(text: &str) -> FaultsSpec {
    toml::from_str(text).expect("valid section")
}

#[test]
fn the_schedule_names_the_field_of_a_bad_kill() {
    let r = chain();
    let cases = [
        (
            "[[kill]]\ntime = 5.0\nmodule = \"zz\"\n",
            "faults.kill.module",
        ),
        (
            "[[kill]]\ntime = 5.0\nmodule = \"root\"\n",
            "faults.kill.module",
        ),
        (
            "[[kill]]\ntime = 50.0\nmodule = \"a\"\n",
            "faults.kill.time",
        ),
        (
            "[[kill]]\ntime = 5.0\nmodule = \"a\"\nrestart = 4.0\n",
            "faults.kill.restart",
        ),
        ("kill_master = [-1.0]\n", "faults.kill_master"),
        ("[chaos]\nevery = 0.1\n", "faults.chaos.every"),
    ];
    for (text, field) in cases {
        let e = FaultSchedule::new(&spec(text), &r, 20.0, 1).expect_err(text);
        assert_eq!(e.0, field, "{text}: {}", e.1);
    }
    assert!(
        toml::from_str::<FaultsSpec>("[[kill]]\ntime = 1.0\nmodule = \"a\"\nwhen = 2\n").is_err()
    );
}

#[test]
fn a_restart_in_the_same_tick_as_its_kill_is_refused() {
    let r = chain();
    for restart in ["5.001", "5.004"] {
        let text = format!("[[kill]]\ntime = 5.0\nmodule = \"a\"\nrestart = {restart}\n");
        let e = FaultSchedule::new(&spec(&text), &r, 20.0, 1).expect_err(&text);
        assert_eq!(e.0, "faults.kill.restart", "{text}: {}", e.1);
        assert!(
            e.1.contains("same 10 ms tick") && e.1.contains("0.01 s"),
            "{}",
            e.1
        );
    }
    // One tick later is a different tick: allowed.
    let s = spec("[[kill]]\ntime = 5.0\nmodule = \"a\"\nrestart = 5.01\n");
    let f = FaultSchedule::new(&s, &r, 20.0, 1).expect("the next tick is allowed");
    assert_eq!(f.restart(1), Some(501));
}

#[test]
fn chaos_kills_every_non_root_module_once_at_its_period_and_is_seeded() {
    let r = chain();
    let s = spec("[chaos]\nevery = 2.0\nseed = 9\n");
    let a = FaultSchedule::new(&s, &r, 60.0, 1).expect("valid");
    let b = FaultSchedule::new(&s, &r, 60.0, 1).expect("valid");
    assert_eq!(a, b);
    let mut deaths: Vec<u64> = (1..r.len()).map(|m| a.death(m).expect("dies")).collect();
    deaths.sort_unstable();
    assert_eq!(deaths, vec![200, 400, 600, 800, 1000]);
    assert_eq!(a.death(0), None);
    let other = FaultSchedule::new(&spec("[chaos]\nevery = 2.0\nseed = 10\n"), &r, 60.0, 1);
    assert_ne!(other.expect("valid"), a, "another seed, another order");
}

#[test]
fn a_restarted_module_is_dead_only_between_its_death_and_restart() {
    let r = chain();
    let s = spec("[[kill]]\ntime = 2.0\nmodule = \"c\"\nrestart = 5.0\n");
    let f = FaultSchedule::new(&s, &r, 20.0, 1).expect("valid");
    assert!(!f.dead_at(3, 199));
    assert!(f.dead_at(3, 200));
    assert!(f.dead_at(3, 499));
    assert!(!f.dead_at(3, 500));
    assert_eq!(f.restart(3), Some(500));
}

#[test]
fn master_deaths_less_than_two_ticks_apart_are_refused_naming_both_times() {
    let r = chain();
    let e = FaultSchedule::new(&spec("kill_master = [5.0, 2.0, 5.01]\n"), &r, 20.0, 1)
        .expect_err("5 s and 5.01 s are one tick apart");
    assert_eq!(e.0, "faults.kill_master");
    assert!(e.1.contains("5 s and 5.01 s"), "{}", e.1);
    let ok = FaultSchedule::new(&spec("kill_master = [5.0, 2.0, 5.02]\n"), &r, 20.0, 1);
    assert_eq!(ok.expect("two ticks apart").master, vec![200, 500, 502]);
}

#[test]
fn chaos_with_restarts_brings_every_victim_back_after_its_delay_within_the_run() {
    let r = chain();
    let s = spec("[chaos]\nevery = 2.0\nseed = 9\nrestart = 3.0\n");
    let f = FaultSchedule::new(&s, &r, 11.0, 1).expect("valid");
    for m in 1..r.len() {
        let d = f.death(m).expect("dies");
        // Deaths at 2, 4, 6, 8, 10 s; back 3 s later unless that is past the run's 11 s.
        assert_eq!(
            f.restart(m),
            (d + 300 < 1100).then_some(d + 300),
            "module {m}"
        );
    }
    let bad = FaultSchedule::new(&spec("[chaos]\nevery = 2.0\nrestart = 0.0\n"), &r, 11.0, 1);
    assert_eq!(bad.expect_err("no delay").0, "faults.chaos.restart");
}
