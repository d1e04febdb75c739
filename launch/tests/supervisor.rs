//! The process supervisor of `yamor run`, with `sh` and `sleep` standing in for the physics
//! server and the module processes. Every test has its own registry folder and bus domain, and
//! every wait is bounded.

use launch::supervisor::{
    BusDomain, ExitHow, ProcessSpec, PsTable, RestartPolicy, Role, RunOutcome, RunPlan, StopHandle,
    StopLadder, SuperviseError, SupervisorEvent, list_runs, registry, supervise, supervise_with,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Longest any supervised run of these tests may take.
const LIMIT: Duration = Duration::from_secs(20);

/// A run id no other test (of this or a concurrent test process) uses.
fn run_id() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    (u64::from(std::process::id()) << 32 | u64::from(nanos & 0xffff) << 16)
        + NEXT.fetch_add(1, Ordering::SeqCst)
}

fn sh(name: &str, script: &str, role: Role) -> ProcessSpec {
    ProcessSpec::new(name, "sh", role).args(["-c", script])
}

fn sleeper(name: &str, seconds: &str) -> ProcessSpec {
    ProcessSpec::new(name, "sleep", Role::Participant).args([seconds])
}

/// A plan in `dir` with a short stop ladder and the test's own registry.
fn plan(dir: &Path, processes: Vec<ProcessSpec>) -> RunPlan {
    let mut plan = RunPlan::new(run_id(), dir.join("run"), processes);
    plan.registry = dir.join("runs");
    plan.stop = StopLadder {
        grace: Duration::from_millis(400),
        term: Duration::from_millis(400),
    };
    plan
}

/// A supervised run on its own thread.
struct Run {
    events: Receiver<SupervisorEvent>,
    done: Receiver<Result<RunOutcome, SuperviseError>>,
    seen: Vec<SupervisorEvent>,
    stop: StopHandle,
}

fn start(plan: &RunPlan) -> Run {
    let (etx, events) = mpsc::channel();
    let (dtx, done) = mpsc::channel();
    let stop = StopHandle::new();
    let (plan, handle) = (plan.clone(), stop.clone());
    std::thread::spawn(move || {
        let result = supervise_with(&plan, &handle, |e| {
            let _ = etx.send(e);
        });
        let _ = dtx.send(result);
    });
    Run {
        events,
        done,
        seen: Vec::new(),
        stop,
    }
}

impl Run {
    /// The first event (seen from now on) that `pick` accepts.
    fn wait_for<T>(&mut self, mut pick: impl FnMut(&SupervisorEvent) -> Option<T>) -> T {
        let deadline = Instant::now() + LIMIT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let event = self
                .events
                .recv_timeout(left)
                .expect("the awaited event came");
            let picked = pick(&event);
            self.seen.push(event);
            if let Some(t) = picked {
                return t;
            }
        }
    }

    fn started(&mut self, name: &str) -> u32 {
        self.wait_for(|e| match e {
            SupervisorEvent::Started { name: n, pid, .. } if n == name => Some(*pid),
            _ => None,
        })
    }

    fn finish(mut self) -> (Result<RunOutcome, SuperviseError>, Vec<SupervisorEvent>) {
        let result = self
            .done
            .recv_timeout(LIMIT)
            .expect("supervise returned in time");
        self.seen.extend(self.events.try_iter());
        (result, self.seen)
    }
}

/// Whether `pid` runs (a zombie does not).
fn running(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    let state = stat
        .rsplit(')')
        .next()
        .and_then(|s| s.split_whitespace().next());
    !matches!(state, Some("Z" | "X") | None)
}

/// Whether any live process is in process group `pgid`.
fn group_running(pgid: u32) -> bool {
    let Ok(procs) = std::fs::read_dir("/proc") else {
        return false;
    };
    procs.flatten().any(|p| {
        let Ok(pid) = p.file_name().to_string_lossy().parse::<u32>() else {
            return false;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            return false;
        };
        let fields: Vec<&str> = stat
            .rsplit(')')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        fields.first().is_some_and(|s| *s != "Z")
            && fields.get(2) == Some(&pgid.to_string().as_str())
    })
}

/// A Clock that ends the run cleanly on SIGINT; it prints `ready` once its trap is set. (`wait`
/// lets the trap run at once; the background `sleep` ignores SIGINT and is swept with the
/// Clock's process group.)
const TRAP_INT: &str = "trap 'echo clock got SIGINT; exit 0' INT; echo ready; sleep 30 & wait";

/// Waits until the log of `name` contains `text`.
fn wait_for_log(plan: &RunPlan, name: &str, text: &str) {
    let path = plan.run_dir.join("logs").join(format!("{name}.log"));
    let deadline = Instant::now() + LIMIT;
    while !std::fs::read_to_string(&path).is_ok_and(|l| l.contains(text)) {
        assert!(Instant::now() < deadline, "{name} never logged {text:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn log(plan: &RunPlan, name: &str) -> String {
    std::fs::read_to_string(plan.run_dir.join("logs").join(format!("{name}.log")))
        .expect("the process log exists")
}

fn registry_files(plan: &RunPlan) -> Vec<PathBuf> {
    std::fs::read_dir(&plan.registry)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

fn pids(events: &[SupervisorEvent]) -> Vec<u32> {
    let pid = |e: &SupervisorEvent| match e {
        SupervisorEvent::Started { pid, .. } => Some(*pid),
        _ => None,
    };
    events.iter().filter_map(pid).collect()
}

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
fn fake_bus_files(bus: &BusDomain) -> (Vec<PathBuf>, PathBuf) {
    let ours = vec![
        PathBuf::from(format!("/dev/shm/{}abc", bus.prefix)),
        PathBuf::from(format!("/dev/shm/{}service.dynamic", bus.prefix)),
    ];
    for f in &ours {
        std::fs::write(f, b"x").expect("fake shm file");
    }
    std::fs::create_dir_all(bus.root.join("nodes")).expect("bus root");
    std::fs::write(bus.root.join("nodes").join("node"), b"x").expect("root file");
    // The same characters without the final `_` are another run's prefix (`yr<hex>0_`).
    let theirs = PathBuf::from(format!(
        "/dev/shm/{}0_abc",
        bus.prefix.trim_end_matches('_')
    ));
    std::fs::write(&theirs, b"x").expect("other run's shm file");
    (ours, theirs)
}

fn check_bus_removed(plan: &RunPlan, outcome_removed: usize, ours: &[PathBuf], theirs: &Path) {
    for f in ours {
        assert!(!f.exists(), "{} is left", f.display());
    }
    assert!(!plan.bus.root.exists(), "the bus root is left");
    assert!(theirs.exists(), "another run's file was removed");
    // Two shm files, and root, root/nodes, root/nodes/node.
    assert_eq!(outcome_removed, 5);
    std::fs::remove_file(theirs).expect("remove the other run's file");
}

#[test]
fn the_runs_bus_resources_are_removed_and_nobody_elses() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![sh("physics-server", "sleep 0.2", Role::Clock)],
    );
    let (ours, theirs) = fake_bus_files(&plan.bus);
    let (result, events) = start(&plan).finish();
    let outcome = result.expect("the run succeeds");
    check_bus_removed(&plan, outcome.removed_bus_entries, &ours, &theirs);
    assert!(events.contains(&SupervisorEvent::CleanedUp {
        removed_bus_entries: 5
    }));
}

#[test]
fn the_bus_resources_are_removed_when_the_clock_crashes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 0.2; exit 3", Role::Clock),
            sleeper("module-1", "30"),
        ],
    );
    let (ours, theirs) = fake_bus_files(&plan.bus);
    let (result, _) = start(&plan).finish();
    let outcome = result.expect("supervise itself succeeds");
    assert_eq!(outcome.clock.status, Some(3));
    assert!(outcome.clock.crashed);
    check_bus_removed(&plan, outcome.removed_bus_entries, &ours, &theirs);
    assert!(registry_files(&plan).is_empty());
}

#[test]
fn list_runs_sees_a_live_run_with_its_processes_and_not_after_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 1", Role::Clock),
            sleeper("module-1", "30"),
            sleeper("module-2", "30"),
        ],
    );
    let run = start(&plan);
    let deadline = Instant::now() + LIMIT;
    let live = loop {
        let runs = list_runs(&plan.registry);
        if let Some(r) = runs.iter().find(|r| r.processes.len() == 3) {
            break r.clone();
        }
        assert!(
            Instant::now() < deadline,
            "the run never showed up: {runs:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(live.run_id, plan.run_id);
    assert_eq!(live.supervisor_pid, std::process::id());
    assert_eq!(live.bus_prefix, plan.bus.prefix);
    assert_eq!(live.alive(), 3);
    let table = PsTable(std::slice::from_ref(&live)).to_string();
    assert!(
        table.contains(&plan.run_id.to_string()) && table.contains("module-2"),
        "{table}"
    );
    assert!(table.contains("3/3"), "{table}");
    let (result, _) = run.finish();
    result.expect("the run succeeds");
    assert!(list_runs(&plan.registry).is_empty());
    assert!(PsTable(&[]).to_string().contains("no live runs"));
}

#[test]
fn list_runs_forgets_a_dead_supervisors_run_and_removes_its_leftovers() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut gone = std::process::Command::new("true")
        .spawn()
        .expect("true runs");
    let dead_pid = gone.id();
    gone.wait().expect("true ends");
    let bus = BusDomain::for_run(run_id());
    let shm = PathBuf::from(format!("/dev/shm/{}abc", bus.prefix));
    std::fs::write(&shm, b"x").expect("fake shm file");
    std::fs::create_dir_all(&bus.root).expect("bus root");
    let entry = registry::LiveRun {
        run_id: run_id(),
        run_dir: dir.path().join("run"),
        bus_prefix: bus.prefix.clone(),
        bus_root: bus.root.clone(),
        supervisor_pid: dead_pid,
        started_unix: 0,
        processes: vec![registry::LiveProcess {
            name: "module-1".into(),
            pid: dead_pid,
            role: "participant".into(),
            alive: false,
        }],
    };
    let path = registry::write(dir.path(), &entry).expect("entry written");
    assert!(path.exists());
    assert!(list_runs(dir.path()).is_empty());
    assert!(!path.exists(), "the stale entry is deleted");
    assert!(
        !shm.exists() && !bus.root.exists(),
        "and its bus, nobody being left"
    );
}

#[test]
fn a_missing_program_is_a_spawn_error_naming_it_and_nothing_is_started() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = "/nonexistent/yamor-no-such-module";
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 30", Role::Clock),
            sleeper("module-1", "30"),
            ProcessSpec::new("module-2", missing, Role::Participant),
            ProcessSpec::new(
                "module-3",
                "yamor-no-such-program-in-path",
                Role::Participant,
            ),
        ],
    );
    std::fs::create_dir_all(&plan.bus.root).expect("bus root");
    let (result, events) = start(&plan).finish();
    let err = result.expect_err("a missing program fails the run");
    let SuperviseError::Spawn(spawn) = &err else {
        panic!("not a spawn error: {err}");
    };
    assert_eq!(spawn.name(), "module-2");
    assert!(err.to_string().contains(missing), "{err}");
    assert!(pids(&events).is_empty(), "nothing started: {events:?}");
    assert!(registry_files(&plan).is_empty());
    assert!(
        !plan.bus.root.exists(),
        "the bus root is removed after an error too"
    );
}

#[test]
fn a_program_that_fails_to_start_stops_everything_already_started() {
    let dir = tempfile::tempdir().expect("temp dir");
    // An executable file whose interpreter is missing: only exec itself fails (ENOENT).
    let bogus = dir.path().join("not-a-program");
    std::fs::write(&bogus, "#!/nonexistent/yamor-interpreter\n").expect("bogus file");
    let mut perms = std::fs::metadata(&bogus).expect("metadata").permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o755);
    std::fs::set_permissions(&bogus, perms).expect("chmod");
    let plan = plan(
        dir.path(),
        vec![
            sh("physics-server", "sleep 30", Role::Clock),
            sleeper("module-1", "30"),
            ProcessSpec::new("module-2", &bogus, Role::Participant),
            sleeper("module-3", "30"),
        ],
    );
    std::fs::create_dir_all(&plan.bus.root).expect("bus root");
    let (result, events) = start(&plan).finish();
    let err = result.expect_err("a failed spawn fails the run");
    let SuperviseError::Spawn(spawn) = &err else {
        panic!("not a spawn error: {err}");
    };
    assert_eq!(spawn.name(), "module-2");
    assert!(err.to_string().contains("not-a-program"), "{err}");
    let started = pids(&events);
    assert_eq!(started.len(), 2, "module-3 was never started: {events:?}");
    assert!(started.iter().all(|p| !running(*p) && !group_running(*p)));
    assert!(registry_files(&plan).is_empty());
    assert!(!plan.bus.root.exists());
}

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

#[test]
fn a_plan_without_a_clock_is_refused_before_anything_starts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(dir.path(), vec![sleeper("module-1", "30")]);
    let err = supervise(&plan, |_| {}).expect_err("no clock");
    assert!(matches!(err, SuperviseError::Plan(_)), "{err}");
    assert!(!plan.run_dir.exists());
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
