//! Re-routing around a dead module with one state link per module (docs/model.md, "The
//! firmware's timing"): at the tick the master's topology re-routes a module, its link moves to
//! the new delivery parent and carries that parent's states sent from the next tick on.

use module_node::CpgNetwork;
use protocol::Robot;
use protocol::fault::FailedSet;
use protocol::link::{LinkPlan, LinkSpec};

/// root -> a -> b -> c, every module oscillating.
const CHAIN: &str = r#"
name = "chain"
[[module]]
id = "root"
energy = 0.4
[[module]]
id = "a"
parent = "root"
face = "lever_front"
energy = 0.3
phase = 1.0
[[module]]
id = "b"
parent = "a"
face = "lever_front"
energy = 0.3
phase = 1.0
[[module]]
id = "c"
parent = "b"
face = "lever_front"
energy = 0.3
phase = 1.0
"#;

const A: usize = 1;
const B: usize = 2;
const C: usize = 3;

/// The ages (ticks) of the parent state c used at each tick 0..40 and c's state source after
/// each tick, when b dies before tick 20 and the master's topology (sent during tick 25, so
/// delivered at 26) re-routes c to a; every link has `latency_ms`.
fn c_after_b_dies(latency_ms: f64) -> (Vec<u32>, Vec<Option<usize>>) {
    let robot = Robot::from_toml(CHAIN, None).expect("valid");
    let links = LinkPlan::uniform(
        LinkSpec {
            latency: latency_ms,
            ..LinkSpec::default()
        },
        7,
    );
    let mut cpg = CpgNetwork::with_links(&robot, 7, &links);
    let (mut ages, mut sources) = (Vec::new(), Vec::new());
    for k in 0..40 {
        if k == 20 {
            cpg.kill(B);
        }
        if k == 26 {
            let mut failed = FailedSet::default();
            failed.insert(B);
            cpg.send_topology(25, failed);
        }
        ages.push(cpg.step()[C].setpoint.parent_age);
        sources.push(cpg.inboxes()[C].state_source());
    }
    (ages, sources)
}

#[test]
fn a_re_routed_module_switches_its_one_link_at_the_topology_s_tick() {
    let (_, sources) = c_after_b_dies(0.0);
    assert!(sources[..26].iter().all(|&s| s == Some(B)), "{sources:?}");
    assert!(sources[26..].iter().all(|&s| s == Some(A)), "{sources:?}");
}

#[test]
fn on_the_plain_bus_the_new_parent_s_first_state_is_the_one_sent_the_tick_after_the_switch() {
    let (ages, _) = c_after_b_dies(0.0);
    // b's last state (sent at 19) is held, older every tick, until the topology arrives.
    assert_eq!(ages[19], 1);
    assert_eq!(&ages[20..26], &[1, 2, 3, 4, 5, 6]);
    // At 26 c couples to a and drops b's state; a's state sent at 27 arrives at 28.
    assert_eq!(&ages[26..28], &[u32::MAX, u32::MAX]);
    assert!(ages[28..].iter().all(|&a| a == 1), "{ages:?}");
}

#[test]
fn behind_a_thirty_ms_link_the_first_state_arrives_three_ticks_later_and_nothing_old_is_in_flight()
{
    let (ages, _) = c_after_b_dies(30.0);
    // Sent at 27, due at 27 + 1 + 3 = 31: nothing of a's earlier states was on the new link.
    assert!(ages[26..31].iter().all(|&a| a == u32::MAX), "{ages:?}");
    assert!(ages[31..].iter().all(|&a| a == 4), "{ages:?}");
}
