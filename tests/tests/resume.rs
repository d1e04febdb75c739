//! A killed master is started again by the supervisor and resumes from its checkpoint: no
//! evaluation is lost or repeated, and the optimisation goes on where it was.

use std::time::Duration;
use yamor_tests::{Sandbox, leftovers, run_domain, text, wait_for_rows};

const LONG: Duration = Duration::from_secs(300);

fn read(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The rows of `evaluations.csv` below its header.
fn rows(dir: &std::path::Path) -> Vec<String> {
    read(dir, "evaluations.csv")
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

fn field(row: &str, i: usize) -> &str {
    row.split(',').nth(i).unwrap_or_else(|| panic!("row {row}"))
}

#[test]
fn a_killed_master_is_restarted_and_resumes_without_losing_or_repeating_an_evaluation() {
    killed_master_resumes("");
}

#[test]
fn a_killed_master_running_cma_es_resumes_its_learner_from_the_checkpoint() {
    killed_master_resumes("learner = \"cmaes\"\n");
}

/// Kills the master of a run whose `[optimizer]` section ends with `learner`, and checks that
/// the restarted master went on where the uninterrupted one would have.
fn killed_master_resumes(learner: &str) {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "resume",
        "snake",
        &format!(
            "duration = 90.0\nseed = 2\ndeadline = 0.3\n[optimizer]\nstart = \"random\"\n{learner}"
        ),
    );
    let s = scenario.to_str().expect("utf-8");
    let (one, many) = (sandbox.path("optimize"), sandbox.path("run"));
    // The uninterrupted optimisation, in one process (the same as `yamor run`, by another test).
    let a = sandbox.yamor(
        &["optimize", s, "--out", one.to_str().expect("utf-8")],
        LONG,
    );
    assert!(a.status.success(), "{}", text(&a));
    let reference = rows(&one);

    let run = sandbox.spawn(&["run", s, "--out", many.to_str().expect("utf-8")]);
    let live = sandbox.wait_for_live_run(8, Duration::from_secs(60));
    wait_for_rows(&many.join("evaluations.csv"), 3, Duration::from_secs(120));
    let master = live
        .processes
        .iter()
        .find(|p| p.name == "master")
        .expect("the master runs");
    // SAFETY: plain kill(2) of a process this test started (through yamor).
    unsafe { libc::kill(master.pid as i32, libc::SIGKILL) };
    let done = sandbox.wait(run, LONG);
    assert!(done.status.success(), "{}", text(&done));

    let log = read(&many, "logs/master.log");
    assert!(log.contains("resuming from the checkpoint"), "{log}");
    let resumed = rows(&many);
    // Every index once, in order.
    for (i, row) in resumed.iter().enumerate() {
        assert_eq!(field(row, 0), i.to_string(), "{row}");
    }
    // Before the kill the run is the reference, bit for bit; the first evaluation that differs is
    // the one the master was measuring when it died: the same gait, measured again from the
    // resume on (a later start).
    let same = resumed
        .iter()
        .zip(&reference)
        .take_while(|(a, b)| a == b)
        .count();
    assert!(same >= 3, "the rows written before the kill were kept");
    assert!(same < resumed.len(), "an evaluation was interrupted");
    let (interrupted, original) = (&resumed[same], &reference[same]);
    assert_eq!(field(interrupted, 9), field(original, 9), "the same gait");
    let start = |row: &str| field(row, 1).parse::<f64>().expect("started_s");
    assert!(start(interrupted) > start(original));
    assert!(
        resumed.len() > same + 1,
        "the optimisation went on after the resume: {} rows",
        resumed.len()
    );
    // The run itself completed, and the restarted master left nothing on the bus.
    assert!(read(&many, "summary.toml").contains("ticks = 9000"));
    assert!(leftovers(&run_domain(&many)).is_empty());
    assert!(read(&many, "optimization.toml").contains("fitness_evaluations"));
}

#[test]
fn a_module_killed_and_restarted_by_the_fault_model_resumes_its_own_learner_from_its_checkpoint() {
    let mut sandbox = Sandbox::new();
    // The forearm dies at 20 s and a new process of it starts at 25 s; every module learns.
    let scenario = sandbox.scenario(
        "module-resume",
        "eleven",
        "duration = 60.0\nseed = 3\n[optimizer]\nstart = \"random\"\nlearner = \"distributed\"\n\
         [faults]\n[[faults.kill]]\ntime = 20.0\nmodule = \"forearm\"\nrestart = 25.0\n",
    );
    let (one, many) = sandbox.optimize_and_run(&scenario, LONG);
    let forearm = protocol::scenario::Scenario::load(&scenario)
        .expect("the scenario loads")
        .robot
        .index_of("forearm")
        .expect("eleven has a forearm");
    let log = read(&many, &format!("logs/module-{forearm}.log"));
    assert!(log.contains("restarted: joining the run"), "{log}");
    // The restarted process resumed the learner the killed one saved: it was told every
    // fitness of the run, those before its death included (a learner started afresh would
    // hold only those since its restart). On ideal links every module hears every fitness,
    // and none ended while it was dead (the master drops an evaluation the failure spoils).
    let evaluations = rows(&many);
    let ended = |row: &String| field(row, 2).parse::<f64>().expect("ended_s");
    let before = evaluations.iter().filter(|r| ended(r) < 20.0).count();
    assert!(before >= 2, "{evaluations:?}");
    assert!(
        evaluations
            .iter()
            .all(|r| !(20.0..25.0).contains(&ended(r)))
    );
    let learner = module_node::checkpoint::load(&many, forearm)
        .expect("the checkpoint loads")
        .expect("the forearm saved its learner");
    assert_eq!(learner.told(), evaluations.len() as u64, "{evaluations:?}");
    assert_eq!(learner.skipped(), 0);
    // And the restarted module did what the in-process runner's did, bit for bit.
    assert_eq!(
        read(&many, "evaluations.csv"),
        read(&one, "evaluations.csv")
    );
    assert!(
        read(&many, "telemetry.csv") == read(&one, "telemetry.csv"),
        "the runs differ"
    );
}
