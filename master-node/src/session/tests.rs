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

#[test]
fn when_the_modules_learn_the_master_sets_the_start_gait_only_and_broadcasts_every_fitness() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = "robot = \"robots/snake.toml\"\nduration = 60.0\nseed = 3\n\
                [optimizer]\nlearner = \"distributed\"\n";
    let scenario =
        protocol::scenario::Scenario::from_toml(text, &repo.join("s.toml")).expect("scenario");
    let robot = scenario.robot.clone();
    let logic = crate::setup::optimizing_master(&scenario).expect("optimising master");
    let links = LinkPlan::plain(1);
    let mut master = MasterSession::new(
        logic,
        &robot,
        &links,
        false,
        vec![],
        ScheduledDeaths::default(),
    );
    let acks = vec![0; robot.len()];
    let mut fitnesses = Vec::new();
    let mut last_seq = 0;
    for k in 0..3000 {
        // The root walks at 2 cm/s.
        let root = [0.02 * k as f64 * protocol::units::TICK, 0.0];
        let out = master.on_tick(MasterInput {
            root,
            ..input(k, FailedSet::NONE, &acks)
        });
        if k == 0 {
            assert_eq!(master.sent().len(), robot.len(), "the start gait");
        } else {
            assert!(
                master.sent().is_empty(),
                "tick {k}: the modules set their genes"
            );
        }
        let message = out.vector.filter(|m| m.seq > last_seq);
        if let Some(record) = &out.evaluation {
            let message = message.as_ref().expect("a new message with the fitness");
            let f = message.fitness.expect("the fitness");
            assert_eq!((f.evaluation, f.segment), (record.index as u64, 0));
            assert_eq!(f.fitness, record.fitness);
            fitnesses.push(f.fitness);
        }
        if let Some(m) = message {
            last_seq = m.seq;
        }
    }
    assert!(fitnesses.len() >= 3, "{fitnesses:?}");
    for f in &fitnesses {
        assert!((f - 0.02).abs() < 1e-6, "the root's speed: {fitnesses:?}");
    }
}
