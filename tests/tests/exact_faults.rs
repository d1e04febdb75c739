//! Faults that stay exact: a death is found in its tick whoever removes the dead node, every
//! scheduled master death happens (also after a resume), and with chaos, restarts and a master
//! death `yamor run` still equals `yamor sim` bit for bit (the CI soak).

use protocol::scenario::Scenario;
use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use yamor_tests::{Sandbox, leftovers, run_domain, text};

const LONG: Duration = Duration::from_secs(300);

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The rows of `faults.csv` as (tick, event, who), without how the death was noticed (the
/// in-process runner says "scheduled").
fn fault_rows(dir: &Path) -> BTreeSet<(u64, String, String)> {
    let Ok(text) = std::fs::read_to_string(dir.join("faults.csv")) else {
        return BTreeSet::new();
    };
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert!(f.len() >= 4, "faults.csv row {l}");
            let tick = f[0].parse().unwrap_or_else(|_| panic!("tick in {l}"));
            (tick, f[2].to_string(), f[3].to_string())
        })
        .collect()
}

/// Every death and rejoin the scenario schedules, as faults.csv rows: a module at its death and
/// restart ticks, the master at its death and the tick after (lockstep holds the clock for it).
fn scheduled_rows(scenario: &Path, ticks: u64) -> BTreeSet<(u64, String, String)> {
    let s = Scenario::load(scenario).expect("the scenario loads");
    let mut rows = BTreeSet::new();
    for (m, module) in s.robot.modules.iter().enumerate() {
        if let Some(d) = s.faults.death(m) {
            rows.insert((d, "failed".into(), module.id.clone()));
        }
        if let Some(r) = s.faults.restart(m) {
            rows.insert((r, "rejoined".into(), module.id.clone()));
        }
    }
    for &d in &s.faults.master {
        rows.insert((d, "failed".into(), "master".into()));
        if d + 1 < ticks {
            rows.insert((d + 1, "rejoined".into(), "master".into()));
        }
    }
    rows
}

/// Runs `scenario` in one process and as processes; returns both run directories.
#[test]
fn a_death_is_detected_in_its_tick_even_when_another_process_removes_the_dead_node_first() {
    let mut sandbox = Sandbox::new();
    // A short deadline: were the death found by the missed deadlines only, it would show 2
    // ticks late, quickly.
    let scenario = sandbox.scenario(
        "race",
        "eleven",
        "duration = 5.0\nseed = 4\ndeadline = 0.3\n[faults]\n\
         [[faults.kill]]\ntime = 1.0\nmodule = \"shoulder\"\nrestart = 3.0\n\
         [[faults.kill]]\ntime = 2.0\nmodule = \"tail\"\n",
    );
    let s = scenario.to_str().expect("utf-8");
    let (one, many) = (sandbox.path("sim"), sandbox.path("run"));
    let a = sandbox.yamor(&["sim", s, "--out", one.to_str().expect("utf-8")], LONG);
    assert!(a.status.success(), "{}", text(&a));
    let run = sandbox.spawn(&["run", s, "--out", many.to_str().expect("utf-8")]);
    // Another process of the run's domain removes dead nodes as fast as it can (as a restarted
    // module's bus opening used to), racing the physics server.
    let until = Instant::now() + Duration::from_secs(60);
    while !many.join("run.toml").exists() {
        assert!(Instant::now() < until, "the run did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    let domain = run_domain(&many);
    let done = Arc::new(AtomicBool::new(false));
    let removed = {
        let done = done.clone();
        std::thread::spawn(move || {
            let mut removed = 0;
            while !done.load(Ordering::SeqCst) {
                removed += protocol::bus::remove_dead_nodes(&domain).map_or(0, |d| d.len());
                std::thread::sleep(Duration::from_micros(500));
            }
            removed
        })
    };
    let b = sandbox.wait(run, LONG);
    done.store(true, Ordering::SeqCst);
    let removed = removed.join().expect("the cleaner ends");
    assert!(b.status.success(), "{}", text(&b));
    let faults = read(&many, "faults.csv");
    eprintln!("the cleaner removed {removed} dead nodes; faults.csv:\n{faults}");
    assert!(faults.contains("100,1,failed,shoulder,"), "{faults}");
    assert!(faults.contains("200,2,failed,tail,"), "{faults}");
    assert!(faults.contains("300,3,rejoined,shoulder,"), "{faults}");
    assert!(!faults.contains("missed deadlines"), "{faults}");
    assert_eq!(fault_rows(&many), fault_rows(&one));
    assert!(
        read(&many, "telemetry.csv") == read(&one, "telemetry.csv"),
        "the runs differ (the cleaner removed {removed} dead nodes)"
    );
    assert!(leftovers(&run_domain(&many)).is_empty());
}

#[test]
fn every_scheduled_master_death_happens_also_after_a_resume_and_the_sim_dies_alike() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "masters",
        "snake",
        "duration = 12.0\nseed = 2\ndeadline = 0.5\n[optimizer]\nstart = \"random\"\n\
         stop_when_converged = false\n[faults]\nkill_master = [3.0, 6.0, 9.0]\n",
    );
    let (one, many) = sandbox.sim_and_run(&scenario, "masters");
    let rows = fault_rows(&many);
    for (d, t) in [(300, 3), (600, 6), (900, 9)] {
        assert!(
            rows.contains(&(d, "failed".into(), "master".into())),
            "{rows:?}: death at {t} s"
        );
        assert!(
            rows.contains(&(d + 1, "rejoined".into(), "master".into())),
            "{rows:?}: rejoin after {t} s"
        );
    }
    assert_eq!(rows, scheduled_rows(&scenario, 1200));
    assert_eq!(rows, fault_rows(&one));
    let log = read(&many, "logs/master.log");
    assert_eq!(
        log.matches("the scenario kills the master now").count(),
        3,
        "{log}"
    );
    assert!(
        read(&many, "telemetry.csv") == read(&one, "telemetry.csv"),
        "the runs differ"
    );
    assert_eq!(
        read(&many, "evaluations.csv"),
        read(&one, "evaluations.csv")
    );
    assert!(leftovers(&run_domain(&many)).is_empty());
}

/// The CI soak: 3 runs of 20 s of the 11-DOF robot, a random module dying every second and
/// rejoining 2 s later, and the master killed once. Every death and rejoin at its tick, the
/// same in both runners, and the same telemetry.
#[test]
fn chaos_with_restarts_and_a_master_death_keeps_the_run_equal_to_the_sim() {
    let mut sandbox = Sandbox::new();
    for seed in 1..=3 {
        let scenario = sandbox.scenario(
            &format!("soak-{seed}"),
            "eleven",
            &format!(
                "duration = 20.0\nseed = {seed}\n[faults]\nkill_master = [{}.5]\n\
                 [faults.chaos]\nevery = 1.0\nrestart = 2.0\nseed = {seed}\n",
                4 + 3 * seed
            ),
        );
        let (one, many) = sandbox.sim_and_run(&scenario, &format!("soak-{seed}"));
        let expected = scheduled_rows(&scenario, 2000);
        let rows = fault_rows(&many);
        assert_eq!(rows, expected, "seed {seed}: faults.csv of the run");
        assert_eq!(
            fault_rows(&one),
            expected,
            "seed {seed}: faults.csv of the sim"
        );
        assert!(
            expected.iter().filter(|r| r.1 == "rejoined").count() >= 10,
            "seed {seed}: {expected:?}"
        );
        assert!(
            read(&many, "telemetry.csv") == read(&one, "telemetry.csv"),
            "seed {seed}: the runs differ"
        );
        assert!(leftovers(&run_domain(&many)).is_empty());
    }
}
