//! The process supervisor of `yamor run`, with `sh` and `sleep` standing in for the physics
//! server and the module processes. Every test has its own registry folder and bus domain, and
//! every wait is bounded.

mod common;

use common::*;
use launch::supervisor::{
    ExitHow, RestartPolicy, Role, RunPlan, StopLadder, SupervisorEvent, list_runs, supervise,
};
use std::path::Path;
use std::time::{Duration, Instant};

/// Longest any supervised run of these tests may take.

#[test]
fn the_run_ends_when_the_clock_exits_and_the_participants_are_stopped_with_their_logs_kept() {
    let dir = tempfile::tempdir().expect("temp dir");
    let clock = "echo hello; echo \"bus=$YAMOR_BUS_PREFIX run=$YAMOR_RUN_ID\"; sleep 0.3";
    let plan = plan(
        dir.path(),
        vec![
            sleeper("module-1", "30"),
            sh("physics-server", clock, Role::Clock),
            sleeper("module-2", "30"),
        ],
    );
    let t = Instant::now();
    let (result, events) = start(&plan).finish();
    let outcome = result.expect("the run succeeds");
    assert!(
        t.elapsed() < Duration::from_secs(3),
        "took {:?}",
        t.elapsed()
    );
    assert!(
        outcome.clock.success() && !outcome.interrupted,
        "{outcome:?}"
    );
    assert_eq!(outcome.clock.how, ExitHow::Voluntary);
    for name in ["module-1", "module-2"] {
        let exits: Vec<_> = outcome.exits_of(name).collect();
        assert_eq!(exits.len(), 1, "{exits:?}");
        assert_eq!(exits[0].how, ExitHow::Terminated, "{}", exits[0]);
        assert_eq!(exits[0].signal, Some(15));
        assert!(!exits[0].crashed);
        assert!(exits[0].at >= outcome.clock.at);
    }
    let started: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            SupervisorEvent::Started { name, .. } => Some(name.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        started,
        ["physics-server", "module-1", "module-2"],
        "clock first"
    );
    let clock_log = log(&plan, "physics-server");
    assert!(clock_log.contains("hello"), "{clock_log}");
    let env = format!("bus={} run={}", plan.bus.prefix, plan.run_id);
    assert!(clock_log.contains(&env), "{clock_log}");
    assert!(log(&plan, "module-1").contains("supervisor sent signal 15"));
    assert!(
        registry_files(&plan).is_empty(),
        "{:?}",
        registry_files(&plan)
    );
    assert!(pids(&events).into_iter().all(|p| !running(p)));
}

#[test]
fn a_participant_that_ignores_sigterm_is_killed_with_what_it_started() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 0.2", Role::Clock),
            sh("module-1", "trap '' TERM; sleep 30", Role::Participant),
        ],
    );
    let (result, events) = start(&plan).finish();
    let outcome = result.expect("the run succeeds");
    let exit = outcome.exits_of("module-1").next().expect("module-1 ended");
    assert_eq!(exit.how, ExitHow::Killed, "{exit}");
    assert_eq!(exit.signal, Some(9));
    assert!(!exit.crashed);
    assert!(outcome.wall < Duration::from_secs(3), "{:?}", outcome.wall);
    assert!(
        pids(&events).into_iter().all(|p| !group_running(p)),
        "sleep survived"
    );
}

#[test]
fn a_participant_killed_from_outside_is_reported_as_crashed_and_the_run_goes_on() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 1; echo run over", Role::Clock),
            sleeper("module-1", "30"),
            sleeper("module-2", "30"),
        ],
    );
    let mut run = start(&plan);
    let victim = run.started("module-1");
    std::thread::sleep(Duration::from_millis(200));
    let status = std::process::Command::new("kill")
        .args(["-KILL", &victim.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    let exit = run.wait_for(|e| match e {
        SupervisorEvent::Exited(x) if x.pid == victim => Some(x.clone()),
        _ => None,
    });
    assert!(exit.crashed && exit.signal == Some(9), "{exit}");
    assert_eq!(exit.how, ExitHow::Voluntary);
    let (result, _) = run.finish();
    let outcome = result.expect("the run succeeds");
    assert!(outcome.clock.success(), "{}", outcome.clock);
    assert!(exit.at < outcome.clock.at, "killed during the run");
    assert!(log(&plan, "physics-server").contains("run over"));
    let other = outcome.exits_of("module-2").next().expect("module-2 ended");
    assert_eq!(other.how, ExitHow::Terminated);
    assert_eq!(outcome.crashed().count(), 1);
}

/// Fake iceoryx2 leftovers of `bus`, and one file of another run.
#[test]
fn an_interrupt_asks_the_clock_to_end_the_run_before_the_ladder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", TRAP_INT, Role::Clock),
            sleeper("module-1", "30"),
        ],
    );
    let mut run = start(&plan);
    run.started("module-1");
    wait_for_log(&plan, "physics-server", "ready");
    run.stop.stop();
    let (result, events) = run.finish();
    let outcome = result.expect("the run succeeds");
    assert!(outcome.interrupted);
    assert_eq!(outcome.clock.how, ExitHow::Interrupted, "{}", outcome.clock);
    assert!(outcome.clock.success() && !outcome.clock.crashed);
    assert!(log(&plan, "physics-server").contains("clock got SIGINT"));
    let module = outcome.exits_of("module-1").next().expect("module-1 ended");
    assert_eq!(module.how, ExitHow::Terminated);
    assert!(events.contains(&SupervisorEvent::Interrupted { signal: None }));
}

#[test]
fn a_second_interrupt_skips_the_rest_of_the_ladder_to_sigkill() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "trap '' INT TERM; sleep 30", Role::Clock),
            sleeper("module-1", "30"),
        ],
    );
    plan.stop = StopLadder {
        grace: Duration::from_secs(30),
        term: Duration::from_secs(30),
    };
    let mut run = start(&plan);
    run.started("module-1");
    run.stop.stop();
    run.wait_for(|e| matches!(e, SupervisorEvent::Signalled { signal: 2, .. }).then_some(()));
    run.stop.stop();
    let (result, _) = run.finish();
    let outcome = result.expect("the run succeeds");
    assert!(outcome.wall < Duration::from_secs(5), "{:?}", outcome.wall);
    assert!(
        outcome.exits.iter().all(|e| e.how == ExitHow::Killed),
        "{outcome:?}"
    );
}

#[test]
fn a_crashing_participant_is_restarted_by_its_policy_and_no_more() {
    let dir = tempfile::tempdir().expect("temp dir");
    let flaky = sh("module-1", "echo up; exit 1", Role::Participant)
        .restart(RestartPolicy::OnFailure { max_restarts: 2 });
    let plan = plan(
        dir.path(),
        vec![sh("physics-server", "sleep 1.5", Role::Clock), flaky],
    );
    let (result, events) = start(&plan).finish();
    let outcome = result.expect("the run succeeds");
    let exits: Vec<_> = outcome.exits_of("module-1").collect();
    assert_eq!(exits.len(), 3, "{exits:?}");
    assert!(exits.iter().all(|e| e.crashed && e.status == Some(1)));
    assert_eq!(
        exits.iter().map(|e| e.restart).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    let restarts: Vec<u32> = events
        .iter()
        .filter_map(|e| match e {
            SupervisorEvent::Started { name, restart, .. } if name == "module-1" => Some(*restart),
            _ => None,
        })
        .collect();
    assert_eq!(restarts, [0, 1, 2]);
    assert_eq!(log(&plan, "module-1").matches("up\n").count(), 3);
}

#[test]
fn a_panic_in_the_event_callback_still_stops_everything_and_cleans_up() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 30", Role::Clock),
            sleeper("module-1", "30"),
        ],
    );
    std::fs::create_dir_all(&plan.bus.root).expect("bus root");
    let mut started = Vec::new();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        supervise(&plan, |e| {
            if let SupervisorEvent::Started { name, pid, .. } = e {
                started.push(pid);
                assert_ne!(name, "module-1", "the callback panics");
            }
        })
    }));
    assert!(result.is_err(), "the panic goes through");
    assert_eq!(started.len(), 2);
    let deadline = Instant::now() + LIMIT;
    while started.iter().any(|p| running(*p)) {
        assert!(Instant::now() < deadline, "children survived the panic");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(registry_files(&plan).is_empty());
    assert!(!plan.bus.root.exists());
}

/// The helper process of the next test: supervises the plan described by its environment.
#[test]
#[ignore = "run by a_sigint_to_the_supervisor_is_forwarded_to_the_clock"]
fn helper_supervise_a_run_in_its_own_process() {
    let Some(dir) = std::env::var_os("YAMOR_SUPERVISOR_HELPER_DIR") else {
        return;
    };
    let plan = sigint_plan(Path::new(&dir));
    let text = match supervise(&plan, |_| {}) {
        Ok(o) => format!("interrupted={} clock={:?}\n", o.interrupted, o.clock.how),
        Err(e) => format!("error {e}\n"),
    };
    std::fs::write(Path::new(&dir).join("outcome.txt"), text).expect("outcome written");
}

fn sigint_plan(dir: &Path) -> RunPlan {
    plan(
        dir,
        vec![
            sh("physics-server", TRAP_INT, Role::Clock),
            sleeper("module-1", "30"),
        ],
    )
}

#[test]
fn a_sigint_to_the_supervisor_is_forwarded_to_the_clock() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exe = std::env::current_exe().expect("the test binary");
    let mut helper = std::process::Command::new(exe)
        .args([
            "--ignored",
            "--exact",
            "helper_supervise_a_run_in_its_own_process",
        ])
        .env("YAMOR_SUPERVISOR_HELPER_DIR", dir.path())
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("the helper starts");
    let registry = dir.path().join("runs");
    let clock_log_path = dir.path().join("run/logs/physics-server.log");
    let deadline = Instant::now() + LIMIT;
    let ready = || std::fs::read_to_string(&clock_log_path).is_ok_and(|l| l.contains("ready"));
    while !(list_runs(&registry).iter().any(|r| r.processes.len() == 2) && ready()) {
        if Instant::now() > deadline {
            let _ = helper.kill();
            panic!("the helper's run never showed up");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &helper.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    let ended = loop {
        if let Some(status) = helper.try_wait().expect("wait for the helper") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = helper.kill();
            panic!("the helper did not end after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(ended.success(), "{ended}");
    let outcome = std::fs::read_to_string(dir.path().join("outcome.txt")).expect("outcome");
    assert_eq!(outcome, "interrupted=true clock=Interrupted\n");
    let clock_log = std::fs::read_to_string(&clock_log_path).expect("clock log");
    assert!(clock_log.contains("clock got SIGINT"), "{clock_log}");
    assert!(list_runs(&registry).is_empty());
}
