//! The barrier without processes: missing, late, dead, replaced and returning participants.

use super::*;
use protocol::fault::DeadServo;

const IDLE: SetpointMessage = SetpointMessage::IDLE;

fn answer(sender: Sender, tick: Tick, kind: AnswerKind, incarnation: u64) -> Received {
    Received {
        sender,
        tick,
        kind,
        incarnation,
        setpoint: SetpointMessage {
            target: 0.25,
            ..IDLE
        },
    }
}

/// Two modules and the master, everyone here as processes 100, 101 and 200.
fn started() -> Barrier {
    let mut b = Barrier::new(2);
    for (s, pid) in [(Sender::Module(0), 100), (Sender::Module(1), 101)] {
        b.hello_at_start(&answer(s, 0, AnswerKind::Hello, pid));
    }
    assert_eq!(b.not_here(), vec![Sender::Master]);
    b.hello_at_start(&answer(Sender::Master, 0, AnswerKind::Hello, 200));
    assert!(b.not_here().is_empty());
    b
}

/// Tick `k` where everyone in `answering` answers it.
fn tick(b: &mut Barrier, k: Tick, answering: &[Sender]) -> Vec<BarrierEvent> {
    b.open(k);
    for &s in answering {
        let kind = if s == Sender::Master {
            AnswerKind::Ack
        } else {
            AnswerKind::Setpoint
        };
        b.answer(&answer(s, k, kind, 0));
    }
    b.close(&[], |_| false, true)
}

const ALL: [Sender; 3] = [Sender::Module(0), Sender::Module(1), Sender::Master];

#[test]
fn a_tick_is_complete_once_every_participant_answered_and_each_setpoint_is_applied_once() {
    let mut b = started();
    b.open(0);
    assert!(!b.complete());
    let first = b.answer(&answer(Sender::Module(1), 0, AnswerKind::Setpoint, 101));
    assert!(matches!(first, AnswerEffect::Apply { module: 1, .. }));
    let again = b.answer(&answer(Sender::Module(1), 0, AnswerKind::Setpoint, 101));
    assert_eq!(
        again,
        AnswerEffect::None,
        "a duplicate is not applied twice"
    );
    b.answer(&answer(Sender::Module(0), 0, AnswerKind::Setpoint, 100));
    assert_eq!(b.awaited(), vec![Sender::Master]);
    b.answer(&answer(Sender::Master, 0, AnswerKind::Ack, 200));
    assert!(b.complete());
    assert!(b.close(&[], |_| false, true).is_empty());
    assert_eq!(b.late(), 0);
}

#[test]
fn a_missing_participant_is_late_and_dropped_after_three_missed_deadlines() {
    let mut b = started();
    let present = [Sender::Module(0), Sender::Master];
    for k in 0..u64::from(MAX_MISSES - 1) {
        assert!(tick(&mut b, k, &present).is_empty(), "tick {k}");
        assert!(b.is_waited(Sender::Module(1)));
    }
    let events = tick(&mut b, 2, &present);
    assert_eq!(
        events,
        vec![BarrierEvent::Failed {
            who: Sender::Module(1),
            how: Detection::MissedDeadlines
        }]
    );
    assert!(!b.is_waited(Sender::Module(1)));
    assert_eq!(b.dropped(), &[Sender::Module(1)]);
    assert_eq!(b.late(), 3);
    // No longer waited for: the next tick completes without it.
    b.open(3);
    b.answer(&answer(Sender::Module(0), 3, AnswerKind::Setpoint, 100));
    b.answer(&answer(Sender::Master, 3, AnswerKind::Ack, 200));
    assert!(b.complete());
}

#[test]
fn in_real_time_a_missing_participant_keeps_its_place_and_its_misses_only_count_as_late() {
    let mut b = started();
    for k in 0..10 {
        b.open(k);
        b.answer(&answer(Sender::Module(0), k, AnswerKind::Setpoint, 100));
        b.answer(&answer(Sender::Master, k, AnswerKind::Ack, 200));
        assert!(b.close(&[], |_| false, false).is_empty());
    }
    assert!(b.is_waited(Sender::Module(1)));
    assert_eq!(b.late(), 10);
}

#[test]
fn a_late_answer_to_an_earlier_tick_is_counted_and_never_applied() {
    let mut b = started();
    tick(&mut b, 0, &ALL);
    b.open(1);
    let stale = b.answer(&answer(Sender::Module(0), 0, AnswerKind::Setpoint, 100));
    assert_eq!(stale, AnswerEffect::None);
    assert!(!b.has_answered(Sender::Module(0)));
    assert_eq!(b.late(), 1);
    // It missed tick 1 as well: one more.
    b.answer(&answer(Sender::Module(1), 1, AnswerKind::Setpoint, 101));
    b.answer(&answer(Sender::Master, 1, AnswerKind::Ack, 200));
    assert!(b.close(&[], |_| false, true).is_empty());
    assert_eq!(b.late(), 2);
}

#[test]
fn a_dead_participant_ends_the_wait_fails_in_its_tick_and_a_new_process_rejoins() {
    let mut b = started();
    tick(&mut b, 0, &ALL);
    b.open(1);
    b.answer(&answer(Sender::Module(0), 1, AnswerKind::Setpoint, 100));
    b.answer(&answer(Sender::Master, 1, AnswerKind::Ack, 200));
    assert_eq!(b.awaited(), vec![Sender::Module(1)]);
    assert!(b.found_dead(Sender::Module(1)));
    assert!(!b.found_dead(Sender::Module(1)), "found once");
    assert!(b.complete(), "the dead are not waited for");
    let dead = [(Sender::Module(1), Detection::DeadNode)];
    let events = b.close(&dead, |_| false, true);
    assert_eq!(
        events,
        vec![BarrierEvent::Failed {
            who: Sender::Module(1),
            how: Detection::DeadNode
        }]
    );
    assert!(!b.is_waited(Sender::Module(1)));
    assert_eq!(b.late(), 0, "a death is no missed deadline");
    // Its new process says hello before the restart tick and is waited for again from it.
    b.hello_between_ticks(&answer(Sender::Module(1), 0, AnswerKind::Hello, 555));
    assert!(b.greeted(Sender::Module(1)));
    b.restart_due(1);
    b.open(2);
    for s in ALL {
        let kind = if s == Sender::Master {
            AnswerKind::Ack
        } else {
            AnswerKind::Setpoint
        };
        b.answer(&answer(s, 2, kind, 0));
    }
    // The server still holds it failed (its servo follows the dead-servo policy) until now.
    let events = b.close(&[], |i| i == 1, true);
    assert_eq!(
        events,
        vec![BarrierEvent::Rejoined {
            who: Sender::Module(1)
        }]
    );
    assert!(!b.greeted(Sender::Module(1)));
}

#[test]
fn a_hello_of_a_new_process_during_a_tick_means_the_one_waited_for_is_dead() {
    let mut b = started();
    b.open(0);
    b.answer(&answer(Sender::Module(0), 0, AnswerKind::Hello, 100));
    assert!(
        b.replaced().is_empty(),
        "its own process repeating its hello"
    );
    b.answer(&answer(Sender::Module(0), 0, AnswerKind::Hello, 999));
    assert_eq!(b.replaced(), vec![(Sender::Module(0), Detection::Replaced)]);
    assert!(b.replaced().is_empty(), "reported once");
    assert_eq!(b.awaited(), vec![Sender::Module(1), Sender::Master]);
}

#[test]
fn a_dead_master_is_expected_back_the_next_tick_and_its_first_answer_is_a_rejoin() {
    let mut b = started();
    b.open(0);
    b.answer(&answer(Sender::Module(0), 0, AnswerKind::Setpoint, 100));
    b.answer(&answer(Sender::Module(1), 0, AnswerKind::Setpoint, 101));
    let dead = [(Sender::Master, Detection::DeadNode)];
    let events = b.close(&dead, |_| false, true);
    assert_eq!(events.len(), 1);
    let none = FaultSchedule::default();
    let expected = b.before_tick(1, &none);
    assert_eq!(expected, vec![Sender::Master]);
    b.hello_between_ticks(&answer(Sender::Master, 0, AnswerKind::Hello, 201));
    b.hellos_done(&expected);
    assert!(b.is_waited(Sender::Master));
    let events = tick(&mut b, 1, &ALL);
    assert_eq!(
        events,
        vec![BarrierEvent::Rejoined {
            who: Sender::Master
        }]
    );
}

#[test]
fn the_masters_ack_and_stop_ends_the_run_and_only_the_master_may_ask() {
    let mut b = started();
    b.open(0);
    b.answer(&answer(Sender::Module(0), 0, AnswerKind::AckStop, 100));
    assert!(!b.stop_asked());
    assert!(
        !b.has_answered(Sender::Module(0)),
        "a module's ack is no answer"
    );
    b.answer(&answer(Sender::Master, 0, AnswerKind::AckStop, 200));
    assert!(b.stop_asked());
    assert!(b.has_answered(Sender::Master));
}

#[test]
fn a_module_the_server_holds_failed_that_answers_is_back() {
    let mut b = started();
    let events = {
        b.open(0);
        for s in ALL {
            let kind = if s == Sender::Master {
                AnswerKind::Ack
            } else {
                AnswerKind::Setpoint
            };
            b.answer(&answer(s, 0, kind, 0));
        }
        b.close(&[], |i| i == 0, true)
    };
    assert_eq!(
        events,
        vec![BarrierEvent::Rejoined {
            who: Sender::Module(0)
        }]
    );
}

#[test]
fn answers_of_no_participant_change_nothing() {
    let mut b = started();
    b.open(0);
    let e = b.answer(&answer(Sender::Module(7), 0, AnswerKind::Setpoint, 1));
    assert_eq!(e, AnswerEffect::None);
    let e = b.answer(&answer(Sender::Server, 0, AnswerKind::Setpoint, 1));
    assert_eq!(e, AnswerEffect::None);
    assert_eq!(b.awaited().len(), 3);
}

#[test]
fn the_clock_waits_for_a_restarted_modules_hello_the_tick_before_its_restart() {
    let mut faults = FaultSchedule {
        policy: DeadServo::Hold,
        modules: vec![None, Some((10, Some(20))), Some((30, Some(31)))],
        master: Vec::new(),
    };
    let mut b = Barrier::new(3);
    assert!(b.before_tick(18, &faults).is_empty());
    assert_eq!(b.before_tick(19, &faults), vec![Sender::Module(1)]);
    // A restart right after the death: no new process can be there before, so at the tick.
    assert_eq!(b.before_tick(31, &faults), vec![Sender::Module(2)]);
    assert!(!hello_due(&faults, 2, 30));
    faults.modules[1] = None;
    assert!(b.before_tick(19, &faults).is_empty());
}

#[test]
fn a_module_brought_back_at_a_tick_is_waited_for_again_from_it() {
    let faults = FaultSchedule {
        policy: DeadServo::Hold,
        modules: vec![None, Some((1, Some(3)))],
        master: Vec::new(),
    };
    let mut b = Barrier::new(2);
    for s in [Sender::Module(0), Sender::Module(1), Sender::Master] {
        b.hello_at_start(&answer(s, 0, AnswerKind::Hello, 1));
    }
    b.open(1);
    b.found_dead(Sender::Module(1));
    b.close(&[(Sender::Module(1), Detection::DeadNode)], |_| false, true);
    assert!(!b.is_waited(Sender::Module(1)));
    b.before_tick(2, &faults);
    assert!(!b.is_waited(Sender::Module(1)));
    b.before_tick(3, &faults);
    assert!(b.is_waited(Sender::Module(1)));
}
