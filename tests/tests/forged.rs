//! Foreign and corrupt bus messages are rejected and counted, never used.

use protocol::bus::{Answer, Bus, BusDomain, Header, PROTOCOL_VERSION, answer_kind};
use protocol::message::SetpointMessage;
use std::time::{Duration, Instant};
use yamor_tests::{Sandbox, leftovers, run_domain, text};

#[test]
fn messages_with_a_wrong_protocol_version_or_run_id_are_rejected_and_counted_never_used() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario("forged", "quadruped", "duration = 6.0\nseed = 5\n");
    let s = scenario.to_str().expect("utf-8").to_string();
    let run_dir = sandbox.path("run");
    let yamor = sandbox.spawn(&["run", &s, "--out", run_dir.to_str().expect("utf-8")]);
    let live = sandbox.wait_for_live_run(13, Duration::from_secs(60));
    let domain = BusDomain {
        prefix: live.bus_prefix.clone(),
        root: live.bus_root.clone(),
    };
    // An intruder on the run's bus sends setpoints that would wreck the gait if they were used.
    let bus = Bus::open("intruder", &domain, 11).expect("intruder joins the bus");
    let (_ticks, _listener, answers, notifier) = bus.participant_ports().expect("ports");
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
            let mut wrong_version = Header::new(0, live.run_id, tick);
            wrong_version.version = PROTOCOL_VERSION + 1;
            let wrong_run = Header::new(1, live.run_id ^ 0x5a5a, tick);
            for header in [wrong_version, wrong_run] {
                let answer = Answer {
                    header,
                    kind: answer_kind::SETPOINT,
                    setpoint: wild,
                };
                if answers.send_copy(answer).is_ok() {
                    sent += 1;
                }
            }
            let _ = notifier.notify();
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
    let sim_dir = sandbox.path("sim");
    let sim = sandbox.yamor(
        &["sim", &s, "--out", sim_dir.to_str().expect("utf-8")],
        Duration::from_secs(240),
    );
    assert!(sim.status.success(), "{}", text(&sim));
    let a = std::fs::read_to_string(run_dir.join("telemetry.csv")).expect("run telemetry");
    let b = std::fs::read_to_string(sim_dir.join("telemetry.csv")).expect("sim telemetry");
    assert!(a == b, "a forged message was used");
    assert!(leftovers(&run_domain(&run_dir)).is_empty());
}
