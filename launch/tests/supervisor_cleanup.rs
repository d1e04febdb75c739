//! The supervisor always cleans up: bus resources, the registry of live runs, failed spawns.

mod common;

use common::*;
use launch::supervisor::{
    BusDomain, ProcessSpec, PsTable, Role, RunPlan, SuperviseError, SupervisorEvent, list_runs,
    registry, supervise,
};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
fn a_plan_without_a_clock_is_refused_before_anything_starts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = plan(dir.path(), vec![sleeper("module-1", "30")]);
    let err = supervise(&plan, |_| {}).expect_err("no clock");
    assert!(matches!(err, SuperviseError::Plan(_)), "{err}");
    assert!(!plan.run_dir.exists());
}

#[test]
fn a_zombie_is_not_alive() {
    let child = std::process::Command::new("true")
        .spawn()
        .expect("true starts");
    let pid = child.id();
    // Not reaped: it stays a zombie until `wait`.
    let until = Instant::now() + Duration::from_secs(10);
    while registry::pid_alive(pid) {
        assert!(Instant::now() < until, "the exited child counts as alive");
        std::thread::sleep(Duration::from_millis(10));
    }
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("still in /proc");
    assert!(stat.contains(") Z "), "{stat}");
    let mut child = child;
    child.wait().expect("reaped");
}

/// Fake files of a run domain, `age` old.
fn old_domain_files(bus: &BusDomain, age: Duration) -> Vec<PathBuf> {
    let files = vec![
        PathBuf::from(format!("/dev/shm/{}abc", bus.prefix)),
        bus.root.join("nodes").join("node"),
    ];
    std::fs::create_dir_all(bus.root.join("nodes")).expect("bus root");
    for f in &files {
        std::fs::write(f, b"x").expect("fake file");
    }
    let then = std::time::SystemTime::now() - age;
    for f in files.iter().chain([&bus.root]) {
        let file = std::fs::File::open(f).expect("open");
        file.set_modified(then).expect("set mtime");
    }
    files
}

#[test]
fn a_stale_run_domain_without_a_registry_entry_is_found_from_its_files_and_removed() {
    let bus = BusDomain::for_run(0xdead_0000_0000 + u64::from(std::process::id()));
    let files = old_domain_files(&bus, Duration::from_secs(60));
    // (Another test's sweep, or a `yamor ps` elsewhere, may have removed it first.)
    launch::supervisor::stale::sweep(&[]);
    for f in &files {
        assert!(!f.exists(), "{} is left", f.display());
    }
    assert!(!bus.root.exists());
}

#[test]
fn a_run_domain_a_live_process_owns_or_a_young_one_is_left_alone() {
    let owned = BusDomain::for_run(0xbeef_0000_0000 + u64::from(std::process::id()));
    let young = BusDomain::for_run(0xcafe_0000_0000 + u64::from(std::process::id()));
    old_domain_files(&owned, Duration::from_secs(60));
    old_domain_files(&young, Duration::ZERO);
    // A child of the run not yet on the bus carries the domain's prefix in its environment.
    let mut owner = std::process::Command::new("sleep")
        .arg("30")
        .env(launch::supervisor::ENV_BUS_PREFIX, &owned.prefix)
        .spawn()
        .expect("sleep starts");
    let removed = launch::supervisor::stale::sweep(&[]);
    let _ = owner.kill();
    let _ = owner.wait();
    assert!(!removed.iter().any(|(d, _)| *d == owned || *d == young));
    assert!(owned.root.exists() && young.root.exists());
    owned.remove_resources().expect("clean up");
    young.remove_resources().expect("clean up");
}
