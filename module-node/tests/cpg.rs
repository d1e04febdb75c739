//! The CPG against the properties of paper Eq. 2-4 (docs/model.md, "The CPG").

use module_node::{CpgNetwork, Oscillator};
use protocol::Robot;
use protocol::clock::{FirmwareTiming, ParentState};
use protocol::link::LinkPlan;
use protocol::message::ParameterMessage;
use protocol::units::TICKS_PER_PERIOD;
use std::f64::consts::PI;

/// A tree with two branches; `relay` is rigid, so `after_relay` couples to `spine` through it.
const TREE: &str = r#"
name = "tree"
[[module]]
id = "root"
energy = 0.4
[[module]]
id = "spine"
parent = "root"
face = "lever_front"
energy = 0.3
phase = 1.0
[[module]]
id = "relay"
parent = "spine"
face = "lever_front"
role = "rigid"
[[module]]
id = "after_relay"
parent = "relay"
face = "lever_front"
energy = 0.5
phase = 2.5
[[module]]
id = "side"
parent = "root"
face = "body_left"
energy = 0.2
phase = 4.0
[[module]]
id = "tip"
parent = "side"
face = "lever_front"
energy = 0.6
phase = 5.5
"#;

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// Phase-lock error of every coupled oscillator: theta_source - theta_child - phi, wrapped, rad.
fn phase_errors(robot: &Robot, net: &CpgNetwork) -> Vec<(String, f64)> {
    let fw = net.firmwares();
    (0..robot.len())
        .filter_map(|i| {
            let child = fw[i].oscillator()?;
            let src = fw[robot.coupling_source(i)?].oscillator()?;
            let d = Oscillator::phase(&src.state) - Oscillator::phase(&child.state);
            Some((
                robot.modules[i].id.clone(),
                wrap(d - fw[i].coupling().phase),
            ))
        })
        .collect()
}

/// Runs `ticks` ticks and returns `module`'s oscillator x after each.
fn x_trace(net: &mut CpgNetwork, module: usize, ticks: u64) -> Vec<f64> {
    (0..ticks)
        .map(|_| {
            net.step();
            net.firmwares()[module]
                .oscillator()
                .map_or(f64::NAN, |o| o.state.x)
        })
        .collect()
}

/// The CPG of `robot` with every parent state extrapolated to the true time (the paper's
/// equations with an exactly known parent: locked phase differences are exactly phi; the
/// paper's firmware, `hold`, adds the delay's lag: tests/parent_state.rs).
fn synced(robot: &Robot, seed: u64) -> CpgNetwork {
    let timing = FirmwareTiming::with_policy(ParentState::ExtrapolateSynced);
    CpgNetwork::with_timing(robot, seed, &LinkPlan::plain(seed), &timing)
}

fn robot(text: &str) -> Robot {
    Robot::from_toml(text, None).expect("test robot is valid")
}

#[test]
fn an_unperturbed_oscillator_converges_to_amplitude_sqrt_e_and_a_2_s_period() {
    let single = robot("name = \"one\"\n[[module]]\nid = \"root\"\nenergy = 0.45\n");
    for seed in 0..8 {
        let mut net = CpgNetwork::new(&single, seed);
        let xs = x_trace(&mut net, 0, 10 * TICKS_PER_PERIOD);
        let last_period = &xs[xs.len() - TICKS_PER_PERIOD as usize..];
        let amplitude = last_period.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            (amplitude - 0.45f64.sqrt()).abs() < 2e-3,
            "seed {seed}: amplitude {amplitude}"
        );
        // Upward zero crossings, linearly interpolated, over the last 5 periods.
        let start = xs.len() - 5 * TICKS_PER_PERIOD as usize;
        let crossings: Vec<f64> = (start..xs.len() - 1)
            .filter(|&k| xs[k] < 0.0 && xs[k + 1] >= 0.0)
            .map(|k| (k as f64 + xs[k] / (xs[k] - xs[k + 1])) * 0.01)
            .collect();
        assert!(crossings.len() >= 4, "seed {seed}: {crossings:?}");
        for w in crossings.windows(2) {
            assert!(
                (w[1] - w[0] - 2.0).abs() < 1e-3,
                "seed {seed}: period {}",
                w[1] - w[0]
            );
        }
    }
}

/// From random states the phase differences lock to phi. The locking follows the averaged phase
/// equation d(delta)/dt = -(w / 2 tau) sin(delta) (time constant 0.42 s), so a start near the
/// unstable anti-phase point takes longer, and a child waits for its parent to lock first. Over
/// 100 seeds x 4 couplings (one across a rigid relay): at least 99 % are within 0.05 rad after
/// 3 periods, none is off by more than 0.25 rad, and all are within 0.05 rad after 4 periods.
#[test]
fn phase_differences_converge_to_phi_from_random_states_also_across_a_rigid_relay() {
    let tree = robot(TREE);
    let (mut pairs, mut late, mut worst_at_3) = (0usize, 0usize, 0.0f64);
    for seed in 0..100 {
        let mut net = synced(&tree, seed);
        for _ in 0..(3 * TICKS_PER_PERIOD) {
            net.step();
        }
        let errors = phase_errors(&tree, &net);
        assert_eq!(errors.len(), 4, "every oscillator but the root is coupled");
        for (_, e) in &errors {
            pairs += 1;
            late += usize::from(e.abs() >= 0.05);
            worst_at_3 = worst_at_3.max(e.abs());
        }
        for _ in 0..TICKS_PER_PERIOD {
            net.step();
        }
        for (id, e) in phase_errors(&tree, &net) {
            assert!(
                e.abs() < 0.05,
                "seed {seed}: {id} is {e} rad off its phi after 4 periods"
            );
        }
    }
    assert!(
        late * 100 <= pairs,
        "{late} of {pairs} not within 0.05 rad after 3 periods"
    );
    assert!(
        worst_at_3 < 0.25,
        "worst error after 3 periods {worst_at_3}"
    );
}

#[test]
fn a_rigid_module_relays_its_parents_state_unchanged() {
    let tree = robot(TREE);
    let mut net = CpgNetwork::new(&tree, 3);
    let relay = tree.index_of("relay").expect("exists");
    let spine = tree.index_of("spine").expect("exists");
    let mut previous_spine = None;
    for _ in 0..50 {
        let out = net.step().to_vec();
        assert!(net.firmwares()[relay].oscillator().is_none());
        assert_eq!(out[relay].setpoint.target, 0.0, "held at its initial angle");
        // What the relay sends at k is what the spine sent at k - 1.
        if let Some(prev) = previous_spine {
            assert_eq!(out[relay].state, Some(prev));
        }
        previous_spine = out[spine].state;
    }
}

#[test]
fn a_live_change_of_e_and_phi_settles_within_two_periods_without_a_jump_in_x() {
    let tree = robot(TREE);
    let tip = tree.index_of("tip").expect("exists");
    let mut net = synced(&tree, 11);
    let before = x_trace(&mut net, tip, 6 * TICKS_PER_PERIOD);
    let (new_energy, new_phase) = (0.15, 2.0);
    net.send_parameters(ParameterMessage {
        module: tip as u32,
        energy: new_energy,
        phase: new_phase,
    });
    let after = x_trace(&mut net, tip, 2 * TICKS_PER_PERIOD);
    let largest_step = |xs: &[f64]| {
        xs.windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0f64, f64::max)
    };
    let steady_step = largest_step(&before[(5 * TICKS_PER_PERIOD) as usize..]);
    let worst_step = largest_step(&[&before[before.len() - 1..], &after[..]].concat());
    // x is continuous: no tick moves it more than a tick of the old, larger gait did.
    assert!(
        worst_step <= steady_step * 1.05,
        "largest change of x in one tick {worst_step} vs steady {steady_step}"
    );
    let osc = net.firmwares()[tip].oscillator().expect("oscillates");
    let radius = osc.state.norm();
    assert!(
        (radius - new_energy.sqrt()).abs() < 0.02,
        "amplitude {radius} vs {}",
        new_energy.sqrt()
    );
    let error = phase_errors(&tree, &net)
        .into_iter()
        .find(|(id, _)| id == "tip")
        .map(|(_, e)| e)
        .expect("tip is coupled");
    assert!(
        error.abs() < 0.05,
        "phase error {error} two periods after the change"
    );
}

#[test]
fn parameters_out_of_range_are_rejected_and_counted_never_used() {
    let tree = robot(TREE);
    let tip = tree.index_of("tip").expect("exists");
    let mut net = CpgNetwork::new(&tree, 1);
    net.step();
    for (energy, phase) in [
        (0.0, 1.0),
        (2.0, 1.0),
        (f64::NAN, 1.0),
        (0.2, f64::INFINITY),
    ] {
        net.send_parameters(ParameterMessage {
            module: tip as u32,
            energy,
            phase,
        });
    }
    net.step();
    let fw = &net.firmwares()[tip];
    assert_eq!(fw.rejected(), 4);
    assert_eq!(fw.oscillator().map(|o| o.energy), Some(0.6));
    assert_eq!(fw.coupling().phase, 5.5);
}
