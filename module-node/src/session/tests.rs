//! A module process's life without processes: its death, its silent wait as a restarted
//! process, and the history it starts from.

use super::*;
use std::path::Path;

/// The snake (head, s1, s2, ...: a chain) with `faults`.
fn scenario(faults: &str) -> Scenario {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = format!("robot = \"robots/snake.toml\"\nduration = 2.0\nseed = 3\n{faults}");
    Scenario::from_toml(&text, &repo.join("scenario.toml")).expect("scenario")
}

fn state(origin: u32, stamp: Tick, x: f64) -> StateMessage {
    StateMessage {
        origin,
        stamp,
        x,
        v: 0.5,
    }
}

#[test]
fn a_first_process_dies_at_its_scheduled_death_before_it_answers() {
    let s = scenario("[[faults.kill]]\ntime = 0.05\nmodule = \"s2\"\n");
    let me = s.robot.index_of("s2").expect("s2");
    let mut session = ModuleSession::new(&s, me).expect("module");
    for k in 0..5 {
        assert_eq!(session.begin(k), Begin::Hear, "tick {k}");
        assert!(session.step(k).is_some());
    }
    assert_eq!(session.begin(5), Begin::Die);
}

#[test]
fn a_restarted_process_is_silent_until_its_start_and_hears_no_state_sent_before_it() {
    let s = scenario("[[faults.kill]]\ntime = 0.05\nmodule = \"s2\"\nrestart = 0.08\n");
    let me = s.robot.index_of("s2").expect("s2");
    let parent = s.robot.modules[me].parent().expect("not the root");
    let mut session = ModuleSession::new(&s, me).expect("module");
    // The new process sees its first tick at 6, after the death at 5: it begins at 8.
    for k in 6..8 {
        assert_eq!(session.begin(k), Begin::Hear);
        session.hear(Heard::State(
            parent,
            k - 1,
            state(parent as u32, k - 1, 0.1 * k as f64),
        ));
        assert_eq!(session.step(k), None, "silent at {k}");
    }
    session.begin(8);
    session.hear(Heard::State(parent, 7, state(parent as u32, 7, 0.7)));
    let out = session.step(8).expect("answers at its start");
    // The same as a fresh module that kept nothing, started at 8: the states sent before its
    // start are not history.
    let mut inbox = BusHistory::default().fresh_inbox(&s.robot, me, &s.links);
    let robot = Arc::new(s.robot.clone());
    let mut firmware = Firmware::for_robot(&robot, me, s.file.seed, &s.timing())
        .expect("module")
        .starting_at(8);
    assert_eq!(out, inbox.step(&mut firmware, 8));
    assert_eq!(session.state_source(), Some(parent));
}

#[test]
fn a_message_sent_at_or_after_the_start_waits_for_the_start_and_is_no_history() {
    let s = scenario("[[faults.kill]]\ntime = 0.05\nmodule = \"s2\"\nrestart = 0.08\n");
    let me = s.robot.index_of("s2").expect("s2");
    let parent = s.robot.modules[me].parent().expect("not the root");
    let mut lagging = ModuleSession::new(&s, me).expect("module");
    let mut on_time = ModuleSession::new(&s, me).expect("module");
    // The lagging process hears the state of tick 8 while it still handles tick 7.
    lagging.begin(7);
    lagging.hear(Heard::State(parent, 8, state(parent as u32, 8, 0.8)));
    assert_eq!(lagging.step(7), None);
    on_time.begin(7);
    assert_eq!(on_time.step(7), None);
    for session in [&mut lagging, &mut on_time] {
        session.begin(8);
        assert!(session.step(8).is_some());
        session.begin(9);
    }
    on_time.hear(Heard::State(parent, 8, state(parent as u32, 8, 0.8)));
    assert_eq!(
        lagging.step(9),
        on_time.step(9),
        "the early state reaches the inbox as if heard on time"
    );
}

#[test]
fn a_restarted_process_resumes_its_learner_and_runs_the_genes_it_had_set() {
    let s = scenario(
        "[optimizer]\nlearner = \"distributed\"\n\
         [[faults.kill]]\ntime = 0.05\nmodule = \"s2\"\nrestart = 0.08\n",
    );
    let me = s.robot.index_of("s2").expect("s2");
    let setup = crate::DistributedSetup::of(&s).expect("the modules learn");
    let mut saved = setup.learner(&s.robot, me).expect("s2 oscillates");
    let fitness = protocol::message::FitnessMessage {
        evaluation: 0,
        segment: 0,
        fitness: 0.01,
    };
    let genes = saved.hear(fitness, (0.3, 1.0)).expect("a candidate");
    // A first process ignores a checkpoint (there is none to resume at tick 0).
    let mut first = ModuleSession::new(&s, me).expect("module");
    first.resume_learner(saved.clone());
    first.begin(0);
    first.step(0);
    assert_ne!(first.firmware().learner(), Some(&saved));
    // A process replacing the dead one resumes it at its start.
    let mut session = ModuleSession::new(&s, me).expect("module");
    session.resume_learner(saved.clone());
    for k in 6..=8 {
        session.begin(k);
        session.step(k);
    }
    let fw = session.firmware();
    assert_eq!(fw.learner(), Some(&saved));
    assert_eq!(fw.oscillator().map(|o| o.energy), Some(genes.0));
    assert_eq!(fw.coupling().phase, genes.1);
    assert!(session.learner_to_save().is_none(), "nothing new to save");
}
