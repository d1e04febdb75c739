//! Real module deaths in `yamor run`: the process is killed, the physics server notices within the
//! tick, the run goes on and matches the in-process run bit for bit; chaos down to the root.

use std::time::Duration;
use yamor_tests::{Sandbox, leftovers, run_domain, text};

const LONG: Duration = Duration::from_secs(300);

fn read(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn a_module_killed_mid_run_is_detected_in_its_tick_and_the_run_matches_the_in_process_run() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "kill",
        "eleven",
        "duration = 12.0\nseed = 3\n[faults]\npolicy = \"hold\"\n\
         [[faults.kill]]\ntime = 4.0\nmodule = \"shoulder\"\nrestart = 8.0\n",
    );
    let (one, many) = sandbox.sim_and_run(&scenario, "kill");
    // No gap: every tick recorded once, in order; and the same as in one process.
    let telemetry = read(&many, "telemetry.csv");
    assert_eq!(telemetry.lines().count(), 1 + 1200);
    assert!(telemetry == read(&one, "telemetry.csv"), "the runs differ");
    // Detected by iceoryx2's dead-node check within the tick of the death (tick 400), back at
    // its restart tick; the same ticks in one process, where the scenario says so.
    let faults = read(&many, "faults.csv");
    assert!(
        faults.contains("400,4,failed,shoulder,dead node"),
        "{faults}"
    );
    assert!(faults.contains("800,8,rejoined,shoulder,"), "{faults}");
    let in_process = read(&one, "faults.csv");
    assert!(
        in_process.contains("400,4,failed,shoulder,scheduled"),
        "{in_process}"
    );
    // The orphan was re-routed to the root and back.
    let topology = read(&many, "topology.csv");
    assert!(
        topology.contains("401,4.01,shoulder,upper_arm->root"),
        "{topology}"
    );
    assert!(
        topology.contains("801,8.01,,upper_arm->shoulder"),
        "{topology}"
    );
    assert_eq!(topology, read(&one, "topology.csv"));
    // The module's log shows its death and its successor's start; the bus is clean.
    let log = read(&many, "logs/module-3.log");
    assert!(log.contains("the scenario kills this module now"), "{log}");
    assert!(log.contains("restarted: joining the run"), "{log}");
    assert!(leftovers(&run_domain(&many)).is_empty());
}

/// The ages (ticks) of the parent state `column` used, tick by tick, from telemetry.csv.
fn parent_ages(telemetry: &str, column: &str) -> Vec<u32> {
    let mut lines = telemetry.lines();
    let header = lines.next().expect("a header");
    let at = header
        .split(',')
        .position(|c| c == column)
        .unwrap_or_else(|| panic!("no {column} in {header}"));
    lines
        .map(|l| {
            let cell = l.split(',').nth(at).expect("a cell");
            cell.parse().unwrap_or(u32::MAX)
        })
        .collect()
}

/// The quadruped's hips couple to the chest through the rigid waist, which forwards the chest's
/// state: two hops, so the state hips use is 2 ticks old. With the waist dead, hips hear nothing
/// new until the topology re-routes them to the chest's own copy (1 tick old); when the waist
/// rejoins they take its copy again.
#[test]
fn a_killed_relay_re_routes_its_children_to_the_source_and_the_run_matches_the_sim() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "relay",
        "quadruped",
        "duration = 6.0\nseed = 3\n[faults]\npolicy = \"hold\"\n\
         [[faults.kill]]\ntime = 2.0\nmodule = \"waist\"\nrestart = 4.0\n",
    );
    let (one, many) = sandbox.sim_and_run(&scenario, "relay");
    let telemetry = read(&many, "telemetry.csv");
    assert!(telemetry == read(&one, "telemetry.csv"), "the runs differ");
    let hips = parent_ages(&telemetry, "hips.parent_age");
    let front_hip = parent_ages(&telemetry, "front_hip.parent_age");
    assert_eq!(hips.len(), 600);
    // The waist dies at tick 200 and is back at 400; each topology arrives two ticks after it
    // (at 202 and 402), and at the end of that tick the hips' one link moves: its new parent's
    // first state is the one sent the tick after, arriving a tick later (docs/model.md).
    let expected = |k: usize| match k {
        201..=203 => k as u32 - 198, // nothing new: the topology, then the new link's first state
        204..=401 => 1,              // re-routed to the chest's own copy
        402 | 403 => k as u32 - 400, // the chest's copies refused, the relay's not yet there
        _ => 2,                      // behind the relay
    };
    for (k, &age) in hips.iter().enumerate().skip(10) {
        assert_eq!(age, expected(k), "hips at tick {k}");
    }
    for (k, &age) in front_hip.iter().enumerate().skip(10) {
        assert_eq!(
            age, 1,
            "front_hip, a direct child of the chest, at tick {k}"
        );
    }
    assert!(leftovers(&run_domain(&many)).is_empty());
}

#[test]
fn killing_every_module_but_the_root_ends_the_run_cleanly_with_a_record_that_says_so() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "chaos",
        "snake",
        "duration = 8.0\nseed = 2\n[faults]\n[faults.chaos]\nevery = 1.0\nseed = 4\n",
    );
    let out = sandbox.path("run");
    let done = sandbox.yamor(
        &[
            "run",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ],
        LONG,
    );
    assert!(done.status.success(), "{}", text(&done));
    assert!(read(&out, "summary.toml").contains("ticks = 800"));
    let faults = read(&out, "faults.csv");
    assert_eq!(faults.matches(",failed,").count(), 5, "{faults}");
    let report = read(&out, "faults.toml");
    assert!(report.contains("live_at_end = 1"), "{report}");
    assert!(
        report.contains("every module but the root failed"),
        "{report}"
    );
    assert!(leftovers(&run_domain(&out)).is_empty());
}

#[test]
fn yamor_kill_and_restart_take_a_module_out_of_a_live_run_and_back() {
    let mut sandbox = Sandbox::new();
    let (run, out) = sandbox.start_long_snake_run("run", 100);
    let o = out.to_str().expect("utf-8");
    let killed = sandbox.yamor(&["kill", o, "s2"], Duration::from_secs(30));
    assert!(killed.status.success(), "{}", text(&killed));
    let until = std::time::Instant::now() + Duration::from_secs(60);
    while !std::fs::read_to_string(out.join("faults.csv")).is_ok_and(|f| f.contains("failed,s2")) {
        assert!(
            std::time::Instant::now() < until,
            "the death was not detected"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let restarted = sandbox.yamor(&["restart", o, "s2"], Duration::from_secs(30));
    assert!(restarted.status.success(), "{}", text(&restarted));
    while !std::fs::read_to_string(out.join("faults.csv")).is_ok_and(|f| f.contains("rejoined,s2"))
    {
        assert!(
            std::time::Instant::now() < until,
            "the module did not rejoin"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let unknown = sandbox.yamor(&["kill", o, "nosuch"], Duration::from_secs(30));
    assert!(!unknown.status.success());
    assert!(
        text(&unknown).contains("no module 'nosuch'"),
        "{}",
        text(&unknown)
    );
    // Ctrl-C ends the long run early and cleanly.
    // SAFETY: plain kill(2) of a process this test started.
    unsafe { libc::kill(sandbox.pid(run) as i32, libc::SIGINT) };
    let done = sandbox.wait(run, LONG);
    assert!(done.status.success(), "{}", text(&done));
    assert!(leftovers(&run_domain(&out)).is_empty());
}
