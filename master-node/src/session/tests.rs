//! The master without processes: its failure watch, its broadcast and its scheduled deaths.

use super::*;
use crate::schedule::{Master, ParameterChange};
use std::path::Path;

fn snake() -> Robot {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    Robot::load(&repo.join("robots/snake.toml")).expect("library robot")
}

fn scripted(robot: &Robot, changes: Vec<ParameterChange>, schedule: Vec<Tick>) -> MasterSession {
    let logic = MasterLogic::Scripted(Master::new(changes));
    let links = LinkPlan::plain(1);
    MasterSession::new(
        logic,
        robot,
        &links,
        false,
        schedule,
        ScheduledDeaths::default(),
    )
}

fn input(tick: Tick, failed: FailedSet, acks: &[u64]) -> MasterInput<'_> {
    MasterInput {
        tick,
        failed,
        root: [0.0, 0.0],
        acks,
    }
}

#[test]
fn the_failure_watch_sends_a_topology_once_per_change_of_the_failed_set() {
    let robot = snake();
    let mut master = scripted(&robot, Vec::new(), Vec::new());
    let acks = vec![0; robot.len()];
    let none = FailedSet::NONE;
    assert_eq!(master.on_tick(input(0, none, &acks)).topology, None);
    let mut two = FailedSet::NONE;
    two.insert(2);
    assert_eq!(master.on_tick(input(1, two, &acks)).topology, Some(two));
    assert_eq!(master.on_tick(input(2, two, &acks)).topology, None, "once");
    assert_eq!(
        master.on_tick(input(3, none, &acks)).topology,
        Some(none),
        "back"
    );
}

#[test]
fn the_vector_goes_out_at_the_start_and_with_each_change_and_a_dead_module_is_not_awaited() {
    let robot = snake();
    let message = ParameterMessage {
        module: 1,
        energy: 0.2,
        phase: 0.5,
    };
    let change = ParameterChange { tick: 3, message };
    let mut master = scripted(&robot, vec![change], Vec::new());
    let mut acks = vec![0; robot.len()];
    let first = master.on_tick(input(0, FailedSet::NONE, &acks));
    let seq = first.vector.expect("the vector at start").seq;
    // Everyone acknowledges but module 2, which is failed: no resend waits for it.
    acks.iter_mut().for_each(|a| *a = seq);
    acks[2] = 0;
    let mut failed = FailedSet::NONE;
    failed.insert(2);
    for k in 1..3 {
        let out = master.on_tick(input(k, failed, &acks));
        assert!(
            out.vector.is_none(),
            "tick {k}: nothing new, nobody live behind"
        );
    }
    let out = master.on_tick(input(3, failed, &acks));
    let vector = out.vector.expect("the change at its tick").parameters;
    assert_eq!(vector[1], message);
    assert_eq!(master.sent(), &[message]);
}

#[test]
fn a_scheduled_death_happens_at_its_tick_once_and_never_at_a_masters_first_tick() {
    let robot = snake();
    let acks = vec![0; robot.len()];
    let mut master = scripted(&robot, Vec::new(), vec![5, 10]);
    for k in 0..5 {
        assert!(
            !master.on_tick(input(k, FailedSet::NONE, &acks)).dies,
            "tick {k}"
        );
    }
    assert!(master.on_tick(input(5, FailedSet::NONE, &acks)).dies);
    // Its successor begins at 6 with the count; the next death is at 10.
    let logic = MasterLogic::Scripted(Master::new(Vec::new()));
    let deaths = master.deaths();
    assert_eq!(deaths.done(), 1);
    let links = LinkPlan::plain(1);
    let mut next = MasterSession::new(logic, &robot, &links, false, vec![5, 10], deaths);
    for k in 6..10 {
        assert!(
            !next.on_tick(input(k, FailedSet::NONE, &acks)).dies,
            "tick {k}"
        );
    }
    assert!(next.on_tick(input(10, FailedSet::NONE, &acks)).dies);
    assert_eq!(next.deaths().done(), 2);
}
