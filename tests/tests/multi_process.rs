//! `yamor run`: every module its own process, against the in-process `yamor sim`.

use std::time::Duration;
use yamor_tests::{Sandbox, leftovers, run_domain, text, wait_for_ticks};

const LONG: Duration = Duration::from_secs(240);

fn telemetry(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv")
}

fn poses(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("poses.csv")).expect("poses.csv")
}

fn summary(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("summary.toml")).expect("summary.toml")
}

#[test]
fn run_and_sim_in_lockstep_give_bit_identical_telemetry_and_poses_for_the_quadruped_and_the_11_dof_robot()
 {
    let mut sandbox = Sandbox::new();
    for robot in ["quadruped", "eleven"] {
        let scenario = sandbox.scenario(
            robot,
            robot,
            "duration = 4.0\nseed = 3\n[[change]]\ntime = 2.0\nmodule = \"hips\"\nenergy = 0.2\nphase = 1.0\n"
                .replace("hips", if robot == "eleven" { "elbow" } else { "hips" })
                .as_str(),
        );
        let (sim_dir, run_dir) = sandbox.sim_and_run(&scenario, robot);
        let (a, b) = (telemetry(&sim_dir), telemetry(&run_dir));
        assert_eq!(a.lines().count(), 401, "header and 400 ticks");
        assert!(a == b, "{robot}: yamor run and yamor sim differ");
        // The module poses, every 4th tick (25 Hz): two parts of 7 numbers per module.
        let (pa, pb) = (poses(&sim_dir), poses(&run_dir));
        assert_eq!(pa.lines().count(), 101, "header and 100 pose rows");
        let columns = pa.lines().next().expect("header").split(',').count();
        let modules = a.lines().next().expect("header").matches(".angle").count();
        assert_eq!(columns, 1 + 14 * modules);
        assert!(
            pa == pb,
            "{robot}: the poses of yamor run and yamor sim differ"
        );
        // Every process left its log, the supervisor its own; no message was refused or late.
        let logs = std::fs::read_dir(run_dir.join("logs"))
            .expect("logs")
            .count();
        assert_eq!(
            logs,
            modules + 3,
            "one log per module, master and physics server, and the supervisor's"
        );
        let s = summary(&run_dir);
        assert!(
            s.contains("rejected_messages = 0") && s.contains("late_answers = 0"),
            "{s}"
        );
        assert!(
            leftovers(&run_domain(&run_dir)).is_empty(),
            "bus resources left behind"
        );
    }
}

#[test]
fn a_run_is_one_os_process_per_module() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("long", "eleven", "duration = 600.0\n");
    let out = sandbox.path("run");
    let yamor = sandbox.spawn(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    // 13 modules + master + physics server.
    let live = sandbox.wait_for_live_run(15, Duration::from_secs(60));
    wait_for_ticks(&out, 20, Duration::from_secs(60));
    let exe_of = |pid: u32| {
        std::fs::read_link(format!("/proc/{pid}/exe"))
            .map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .ok()
            .flatten()
            .unwrap_or_default()
    };
    let mut modules = Vec::new();
    for p in &live.processes {
        let exe = exe_of(p.pid);
        if p.name.starts_with("module-") {
            assert_eq!(
                exe, "module-node",
                "{} is pid {} running {exe}",
                p.name, p.pid
            );
            modules.push(p.pid);
        }
    }
    modules.sort_unstable();
    modules.dedup();
    assert_eq!(modules.len(), 13, "one process per module: {modules:?}");
    assert_eq!(
        live.processes
            .iter()
            .filter(|p| exe_of(p.pid) == "physics-server")
            .count(),
        1
    );
    assert_eq!(
        live.processes
            .iter()
            .filter(|p| exe_of(p.pid) == "master-node")
            .count(),
        1
    );
    // `yamor ps` lists the run and its processes.
    let ps = sandbox.yamor(&["ps"], Duration::from_secs(30));
    let listing = text(&ps);
    assert!(ps.status.success(), "{listing}");
    assert!(
        listing.contains(&format!("{:x}", live.run_id))
            || listing.contains(&live.run_id.to_string()),
        "{listing}"
    );
    assert!(
        listing.contains("module-12") && listing.contains("physics-server"),
        "{listing}"
    );
    // Ctrl-C ends the run cleanly: summary written, processes gone, bus resources removed.
    // SAFETY: plain kill(2) on our own child.
    unsafe { libc::kill(sandbox.pid(yamor) as i32, libc::SIGINT) };
    let done = sandbox.wait(yamor, Duration::from_secs(60));
    assert!(done.status.success(), "{}", text(&done));
    assert!(summary(&out).contains("ticks"));
    for pid in modules {
        assert!(!std::path::Path::new(&format!("/proc/{pid}")).exists() || exe_of(pid).is_empty());
    }
    assert!(
        leftovers(&run_domain(&out)).is_empty(),
        "bus resources left behind"
    );
}

#[test]
fn two_runs_started_at_once_do_not_see_each_others_messages() {
    let mut sandbox = Sandbox::new();
    let mut pairs = Vec::new();
    for seed in [11, 12] {
        let scenario = sandbox.scenario(
            &format!("s{seed}"),
            "quadruped",
            &format!("duration = 4.0\nseed = {seed}\n"),
        );
        let run_dir = sandbox.path(&format!("run{seed}"));
        let s = scenario.to_str().expect("utf-8").to_string();
        let child = sandbox.spawn(&["run", &s, "--out", run_dir.to_str().expect("utf-8")]);
        pairs.push((s, run_dir, child));
    }
    for (scenario, run_dir, child) in pairs {
        let done = sandbox.wait(child, LONG);
        assert!(done.status.success(), "{}", text(&done));
        let sim_dir = run_dir.with_extension("sim");
        let sim = sandbox.yamor(
            &["sim", &scenario, "--out", sim_dir.to_str().expect("utf-8")],
            LONG,
        );
        assert!(sim.status.success(), "{}", text(&sim));
        assert!(
            telemetry(&run_dir) == telemetry(&sim_dir),
            "{scenario}: the runs mixed"
        );
        assert!(summary(&run_dir).contains("rejected_messages = 0"));
    }
}

#[test]
fn after_a_run_with_a_killed_child_no_bus_resource_is_left_and_the_run_completes() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("kill", "quadruped", "duration = 20.0\ndeadline = 0.2\n");
    let out = sandbox.path("run");
    let yamor = sandbox.spawn(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let live = sandbox.wait_for_live_run(13, Duration::from_secs(60));
    wait_for_ticks(&out, 50, Duration::from_secs(60));
    let victim = live
        .processes
        .iter()
        .find(|p| p.name == "module-5")
        .expect("module-5 runs");
    // SAFETY: plain kill(2) of a process this test started (through yamor).
    unsafe { libc::kill(victim.pid as i32, libc::SIGKILL) };
    let done = sandbox.wait(yamor, LONG);
    assert!(done.status.success(), "{}", text(&done));
    let s = summary(&out);
    assert!(s.contains("ticks = 2000"), "the run completed: {s}");
    // The physics server found it among iceoryx2's dead nodes and failed it. If the module died
    // after answering a tick in which the server looked for dead nodes, that look removed its
    // node already, and the next tick finds it gone ("node removed"): the same death, detected
    // in the same tick (physics-server/src/faults.rs::dead_among).
    let faults = std::fs::read_to_string(out.join("faults.csv")).expect("faults.csv");
    assert_eq!(faults.matches(",failed,").count(), 1, "{faults}");
    assert!(
        faults.contains("dead node") || faults.contains("node removed"),
        "{faults}"
    );
    assert!(
        leftovers(&run_domain(&out)).is_empty(),
        "bus resources left behind"
    );
}

#[test]
fn in_real_time_the_tick_holds_10_ms_and_the_summary_reports_its_jitter() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("rt", "snake", "duration = 2.0\nclock = \"realtime\"\n");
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
    let summary = physics_summary(&out);
    let (p50, p99) = (
        summary.tick_jitter_p50_ms.expect("p50 reported"),
        summary.tick_jitter_p99_ms.expect("p99 reported"),
    );
    println!("realtime tick jitter p50 {p50:.3} ms, p99 {p99:.3} ms");
    assert!(p50.is_finite() && p99.is_finite() && 0.0 <= p50 && p50 <= p99);
    // Paced to the wall clock: 200 ticks of 10 ms cannot take less than 2 s.
    assert!(summary.wall_seconds >= 1.99, "{} s", summary.wall_seconds);
    assert_eq!(summary.ticks, 200);
}

fn physics_summary(dir: &std::path::Path) -> physics_server::summary::Summary {
    physics_server::summary::Summary::read(dir).expect("summary.toml")
}

#[test]
fn in_process_and_multi_process_optimisation_make_the_same_evaluations() {
    same_evaluations_in_process_and_as_processes("");
}

#[test]
fn in_process_and_multi_process_spsa_and_cma_es_make_the_same_evaluations() {
    same_evaluations_in_process_and_as_processes("learner = \"spsa\"\n");
    same_evaluations_in_process_and_as_processes("learner = \"cmaes\"\n");
}

#[test]
fn in_process_and_multi_process_distributed_learning_make_the_same_evaluations_over_lossy_links_too()
 {
    same_evaluations_in_process_and_as_processes("learner = \"distributed\"\n");
    // The fitness broadcast goes through the master's links: lost, delayed and resent, the same
    // way in both runners.
    same_evaluations_in_process_and_as_processes(
        "learner = \"distributed\"\n[link]\nlatency = 30.0\njitter = 10.0\nloss = 0.3\n\
         burst = { p = 0.02, r = 0.25 }\n",
    );
}

/// `yamor optimize` and `yamor run` of a scenario whose `[optimizer]` ends with `learner` write
/// the same evaluations, telemetry, poses and summary.
fn same_evaluations_in_process_and_as_processes(learner: &str) {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "opt",
        "snake",
        &format!("duration = 40.0\nseed = 2\n[optimizer]\nstart = \"random\"\n{learner}"),
    );
    let (one, many) = sandbox.optimize_and_run(&scenario, LONG);
    let read = |dir: &std::path::Path, name: &str| {
        std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let evaluations = read(&one, "evaluations.csv");
    assert!(evaluations.lines().count() >= 5, "{evaluations}");
    assert!(
        evaluations == read(&many, "evaluations.csv"),
        "the evaluations differ"
    );
    assert!(
        read(&one, "telemetry.csv") == read(&many, "telemetry.csv"),
        "the runs differ"
    );
    assert!(
        read(&one, "poses.csv") == read(&many, "poses.csv"),
        "the poses differ"
    );
    assert_eq!(
        read(&one, "optimization.toml"),
        read(&many, "optimization.toml")
    );
}
