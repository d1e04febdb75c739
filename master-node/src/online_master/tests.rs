use super::*;
use crate::optimize::{Gene, GeneKind, OnlinePowell, ParameterSpace, paper_config};

/// A stand-in for the robot: its speed, m/s, as a function of module 0's E and module 1's phi,
/// best (0.3 m/s) at E = 0.5, phi = 2.0.
fn speed(energy: f64, phase: f64) -> f64 {
    0.3 - (energy - 0.5).powi(2) - 0.05 * (1.0 - (phase - 2.0).cos())
}

fn master() -> OptimizingMaster {
    let space = ParameterSpace::new(vec![
        Gene {
            kind: GeneKind::Energy,
            modules: vec![0],
        },
        Gene {
            kind: GeneKind::Phase,
            modules: vec![1],
        },
    ])
    .expect("valid genes");
    let optimizer = OnlinePowell::new(space, vec![(0.2, 0.0), (0.3, 0.5)], paper_config())
        .expect("valid start");
    OptimizingMaster::new(optimizer, FitnessConfig::default()).expect("valid settings")
}

/// Runs the master against the stand-in for `ticks` ticks: the root moves along x at the speed
/// of the gait in force, and parameters sent during tick k take effect at k + 1, as on the bus.
fn run(master: &mut OptimizingMaster, ticks: u64) -> Vec<Vec<ParameterMessage>> {
    let (mut energy, mut phase, mut x) = (0.2, 0.5, 0.0);
    let mut sent = Vec::new();
    let mut out = Vec::new();
    for tick in 0..ticks {
        out.clear();
        master.on_tick(tick, [x, 0.0], &mut out).expect("no error");
        for p in &out {
            match p.module {
                0 => energy = p.energy,
                1 => phase = p.phase,
                _ => {}
            }
        }
        if !out.is_empty() {
            sent.push(out.clone());
        }
        x += speed(energy, phase) * 0.01;
    }
    sent
}

#[test]
fn every_evaluation_measures_its_own_gait_over_at_least_three_periods() {
    let mut m = master();
    run(&mut m, 40_000);
    let records = m.records();
    assert!(records.len() >= 10, "{} evaluations", records.len());
    for r in records {
        assert!(
            r.ended - r.started >= 600,
            "evaluation {} took {} ticks",
            r.index,
            r.ended - r.started
        );
        let expected = speed(r.vector[0], r.vector[1]);
        // The first period holds one tick of the previous gait: at most 1/200 of the difference.
        assert!(
            (r.fitness - expected).abs() < 0.005,
            "evaluation {}: {} vs {expected}",
            r.index,
            r.fitness
        );
        assert!(r.settled);
    }
    // Evaluations follow each other without a gap: the robot is never idle or reset.
    for w in records.windows(2) {
        assert_eq!(w[1].started, w[0].ended);
    }
}

#[test]
fn the_master_climbs_to_the_best_gait_and_keeps_it() {
    let mut m = master();
    let sent = run(&mut m, 200_000);
    let records = m.records();
    let first = records.first().expect("evaluated").fitness;
    let best = records.last().expect("evaluated").best;
    assert!((first - speed(0.2, 0.5)).abs() < 1e-3);
    assert!(
        best > 0.3 - 0.01,
        "best {best} after {} evaluations",
        records.len()
    );
    assert!(m.finished(), "Powell converged within 2000 s");
    // Every gait sent sets both modules, energies in range, phases wrapped.
    for batch in &sent {
        assert_eq!(batch.len(), 2);
        for p in batch {
            assert!(p.energy > 0.0 && p.energy <= std::f64::consts::FRAC_PI_4);
            assert!((0.0..std::f64::consts::TAU).contains(&p.phase));
        }
    }
}

#[test]
fn a_checkpointed_master_resumes_with_the_same_evaluations() {
    let mut a = master();
    run(&mut a, 5_000);
    let bytes = postcard::to_allocvec(&a).expect("serialises");
    let mut b: OptimizingMaster = postcard::from_bytes(&bytes).expect("deserialises");
    let (mut out_a, mut out_b) = (Vec::new(), Vec::new());
    for tick in 5_000..9_000u64 {
        let x = tick as f64 * 0.001;
        out_a.clear();
        out_b.clear();
        let ra = a.on_tick(tick, [x, 0.0], &mut out_a).expect("a");
        let rb = b.on_tick(tick, [x, 0.0], &mut out_b).expect("b");
        assert_eq!(ra, rb);
        assert_eq!(out_a, out_b);
    }
}

/// The stand-in robot's state: the gait in force and the root's x, m.
struct StandIn {
    energy: f64,
    phase: f64,
    x: f64,
}

impl StandIn {
    /// Runs `master` for tick `tick`; returns the evaluation that ended.
    fn tick(&mut self, master: &mut OptimizingMaster, tick: u64) -> Option<EvaluationRecord> {
        let mut out = Vec::new();
        let ended = master
            .on_tick(tick, [self.x, 0.0], &mut out)
            .expect("no error");
        self.apply(&out);
        self.x += speed(self.energy, self.phase) * 0.01;
        ended
    }

    fn apply(&mut self, out: &[ParameterMessage]) {
        for p in out {
            match p.module {
                0 => self.energy = p.energy,
                1 => self.phase = p.phase,
                _ => {}
            }
        }
    }
}

#[test]
fn a_master_resumed_after_a_gap_repeats_and_loses_no_evaluation() {
    let mut a = master();
    let mut robot = StandIn {
        energy: 0.2,
        phase: 0.5,
        x: 0.0,
    };
    // Run until the 6th evaluation ends: that is the checkpoint.
    let mut tick = 0;
    while a.records().len() < 6 {
        robot.tick(&mut a, tick);
        tick += 1;
    }
    let saved = postcard::to_allocvec(&a).expect("serialises");
    // The uninterrupted master goes on.
    let mut robot_a = StandIn { ..robot };
    let mut next_a = None;
    let mut t = tick;
    while next_a.is_none() {
        next_a = robot_a.tick(&mut a, t);
        t += 1;
    }
    // The other dies: 3 s pass without it (the robot keeps its gait), then it resumes.
    let mut b: OptimizingMaster = postcard::from_bytes(&saved).expect("deserialises");
    for _ in 0..300 {
        robot.x += speed(robot.energy, robot.phase) * 0.01;
        tick += 1;
    }
    let mut out = Vec::new();
    b.resume(tick, &mut out).expect("resumes");
    assert_eq!(out.len(), 2, "the gait in force is sent again");
    robot.apply(&out);
    let mut next_b = None;
    while next_b.is_none() {
        next_b = robot.tick(&mut b, tick);
        tick += 1;
    }
    let (next_a, next_b) = (next_a.expect("a"), next_b.expect("b"));
    // Nothing lost, nothing repeated: the evaluation after the checkpoint has the next index,
    // the same gait, and was measured from the resume on.
    assert_eq!(next_b.index, 6);
    assert_eq!(next_a.index, 6);
    assert_eq!(next_b.vector, next_a.vector);
    // a started it at the tick the 6th evaluation ended; b lost that tick's successor and 300
    // more.
    assert_eq!(next_b.started, next_a.started + 301);
    assert_eq!(&b.records()[..6], &a.records()[..6]);
    assert!((next_b.fitness - next_a.fitness).abs() < 0.005);
}
