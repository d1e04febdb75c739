//! Foreign and corrupt bus messages are rejected and counted, never used.

use protocol::Sender;
use protocol::bus::{
    Answer, AnswerKind, BellName, Bus, BusDomain, Header, PROTOCOL_VERSION, TopologyMessage,
};
use protocol::message::SetpointMessage;
use std::time::{Duration, Instant};
use yamor_tests::{Sandbox, leftovers, run_domain, text};

/// Joins a live run's bus as `name`, a process of the test.
fn join(live: &launch::supervisor::LiveRun, name: &str) -> Bus {
    let domain = BusDomain {
        prefix: live.bus_prefix.clone(),
        root: live.bus_root.clone(),
    };
    Bus::open(name, &domain, 11).expect("joins the run's bus")
}

/// Runs `scenario` in process and asserts its telemetry equals the run's in `run_dir`, and that
/// the run left no bus resources.
fn assert_equals_the_sim(sandbox: &mut Sandbox, scenario: &str, run_dir: &std::path::Path) {
    let sim_dir = sandbox.path("sim");
    let sim = sandbox.yamor(
        &["sim", scenario, "--out", sim_dir.to_str().expect("utf-8")],
        Duration::from_secs(240),
    );
    assert!(sim.status.success(), "{}", text(&sim));
    let a = std::fs::read_to_string(run_dir.join("telemetry.csv")).expect("run telemetry");
    let b = std::fs::read_to_string(sim_dir.join("telemetry.csv")).expect("sim telemetry");
    assert!(
        a == b,
        "the run differs from the undisturbed in-process run"
    );
    assert!(leftovers(&run_domain(run_dir)).is_empty());
}

#[test]
fn messages_with_a_wrong_protocol_version_or_run_id_are_rejected_and_counted_never_used() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("forged", "quadruped", "duration = 6.0\nseed = 5\n");
    let s = scenario.to_str().expect("utf-8").to_string();
    let run_dir = sandbox.path("run");
    let yamor = sandbox.spawn(&["run", &s, "--out", run_dir.to_str().expect("utf-8")]);
    let live = sandbox.wait_for_live_run(13, Duration::from_secs(60));
    // An intruder on the run's bus sends setpoints that would wreck the gait if they were used.
    let bus = join(&live, "intruder");
    let (_ticks, _bell, answers, notifier) = bus.participant_ports(BellName::Tick).expect("ports");
    let wild = SetpointMessage {
        target: 1.5,
        rate: 0.0,
        x: 9.0,
        v: 9.0,
        parent_age: 0,
        master_seq: 0,
    };
    let mut sent = 0u64;
    let until = Instant::now() + Duration::from_secs(2);
    while Instant::now() < until {
        for tick in 0..600 {
            let mut wrong_version = Header::new(Sender::Module(0), live.run_id, tick);
            wrong_version.version = PROTOCOL_VERSION + 1;
            let wrong_run = Header::new(Sender::Module(1), live.run_id ^ 0x5a5a, tick);
            for header in [wrong_version, wrong_run] {
                let answer = Answer {
                    header,
                    kind: AnswerKind::Setpoint.wire(),
                    incarnation: u64::from(std::process::id()),
                    setpoint: wild,
                };
                if answers.send_copy(answer).is_ok() {
                    sent += 1;
                }
            }
            notifier.ring();
            // A trickle, not a flood: a flood would overflow the server's answer buffer.
            std::thread::sleep(Duration::from_millis(2));
            if Instant::now() >= until {
                break;
            }
        }
    }
    drop((answers, notifier, bus));
    let done = sandbox.wait(yamor, Duration::from_secs(240));
    assert!(done.status.success(), "{}", text(&done));
    let summary = physics_server::summary::Summary::read(&run_dir).expect("summary");
    let rejected = summary.rejected_messages.expect("counted");
    assert!(sent > 0);
    assert!(rejected > 0, "nothing rejected of {sent} forged answers");
    assert!(rejected <= sent, "rejected {rejected} of {sent}");
    // Never used: the telemetry equals the undisturbed in-process run.
    assert_equals_the_sim(&mut sandbox, &s, &run_dir);
}

/// Forged topologies to the modules (a wrong run id, a wrong protocol version) are refused by
/// every module that hears them, and `summary.toml` counts them: `rejected_messages` is the sum
/// over every process, and its `[rejected]` table says which process refused how many.
#[test]
fn messages_rejected_by_the_modules_are_counted_in_the_summary_per_process() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("forged-topology", "quadruped", "duration = 6.0\nseed = 5\n");
    let s = scenario.to_str().expect("utf-8").to_string();
    let run_dir = sandbox.path("run");
    let yamor = sandbox.spawn(&["run", &s, "--out", run_dir.to_str().expect("utf-8")]);
    let live = sandbox.wait_for_live_run(13, Duration::from_secs(60));
    let bus = join(&live, "intruder");
    let topology = bus.topology_publisher().expect("a topology publisher");
    let mut sent = 0u64;
    let until = Instant::now() + Duration::from_secs(2);
    let mut tick = 0;
    while Instant::now() < until {
        let mut wrong_version = Header::new(Sender::Master, live.run_id, tick);
        wrong_version.version = PROTOCOL_VERSION + 1;
        let wrong_run = Header::new(Sender::Master, live.run_id ^ 0x5a5a, tick);
        for header in [wrong_version, wrong_run] {
            // Every module failed: the robot would stop dead if this were used.
            let forged = TopologyMessage {
                header,
                failed: [u64::MAX, u64::MAX],
            };
            if topology.send_copy(forged).is_ok() {
                sent += 1;
            }
        }
        tick += 1;
        // A trickle: each module's buffer holds 8 messages and it empties it every tick.
        std::thread::sleep(Duration::from_millis(5));
    }
    drop((topology, bus));
    let done = sandbox.wait(yamor, Duration::from_secs(240));
    assert!(done.status.success(), "{}", text(&done));
    let summary = physics_server::summary::Summary::read(&run_dir).expect("summary");
    let per_process = summary.rejected.clone().expect("the [rejected] table");
    let by_modules: u64 = per_process
        .iter()
        .filter(|(name, _)| name.starts_with("module-"))
        .map(|(_, n)| n)
        .sum();
    assert!(sent > 0);
    assert!(
        by_modules > 0,
        "no module's rejection counted: {per_process:?}"
    );
    // Each of the 11 modules hears each forged message at most once.
    assert!(
        by_modules <= 11 * sent,
        "{by_modules} of {sent} sent: {per_process:?}"
    );
    assert_eq!(
        per_process.len(),
        13,
        "one count per process: {per_process:?}"
    );
    assert_eq!(
        summary.rejected_messages,
        Some(per_process.values().sum()),
        "rejected_messages is not the sum of the processes' counts"
    );
    // Never used: the telemetry equals the undisturbed in-process run.
    assert_equals_the_sim(&mut sandbox, &s, &run_dir);
    // Which, with nothing forged, names the same processes, each with none rejected.
    let sim = physics_server::summary::Summary::read(&sandbox.path("sim")).expect("summary");
    let sim_counts = sim.rejected.expect("the in-process [rejected] table");
    assert!(
        sim_counts.keys().eq(per_process.keys()) && sim_counts.values().all(|&n| n == 0),
        "{sim_counts:?} against {per_process:?}"
    );
    assert_eq!(sim.rejected_messages, Some(0));
}

/// A process says hello until it sees its first tick, so the server can get a hello of a
/// participant's own process during a tick (under load, during tick 0). That is no new process:
/// the participant lives on, and the run equals the in-process run. (Before hellos named their
/// process, such a hello counted as a replacement: a death at tick 0 and a rejoin at tick 1.)
#[test]
fn a_repeated_hello_of_a_participants_own_process_is_not_a_new_process() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("hello", "quadruped", "duration = 4.0\nseed = 2\n");
    let s = scenario.to_str().expect("utf-8").to_string();
    let run_dir = sandbox.path("run");
    let yamor = sandbox.spawn(&["run", &s, "--out", run_dir.to_str().expect("utf-8")]);
    let live = sandbox.wait_for_live_run(13, Duration::from_secs(60));
    let module = live
        .processes
        .iter()
        .find(|p| p.name == "module-2")
        .expect("module-2 is registered");
    let bus = join(&live, "echo");
    let (_ticks, _bell, answers, notifier) = bus.participant_ports(BellName::Tick).expect("ports");
    let idle = SetpointMessage::IDLE;
    let until = Instant::now() + Duration::from_secs(2);
    let mut sent = 0;
    while Instant::now() < until {
        let hello = Answer::new(
            Sender::Module(2),
            live.run_id,
            0,
            AnswerKind::Hello,
            u64::from(module.pid),
            idle,
        );
        if answers.send_copy(hello).is_ok() {
            sent += 1;
        }
        notifier.ring();
        std::thread::sleep(Duration::from_millis(2));
    }
    drop((answers, notifier, bus));
    let done = sandbox.wait(yamor, Duration::from_secs(240));
    assert!(done.status.success(), "{}", text(&done));
    assert!(sent > 100, "only {sent} hellos sent");
    let faults = std::fs::read_to_string(run_dir.join("faults.csv")).unwrap_or_default();
    assert!(
        faults.lines().count() <= 1,
        "a repeated hello made a fault:\n{faults}"
    );
    assert_equals_the_sim(&mut sandbox, &s, &run_dir);
}
