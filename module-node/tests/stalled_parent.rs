//! Eq. 2-3 far from the limit cycle: when a parent's E drops to the optimiser's lower bound, its
//! oscillator is overdamped and nearly still, and a child fed that state can leave its own cycle
//! (docs/reproduction.md). The firmware must follow the equations there too: it is checked
//! against an independent fixed-step RK4 integration of the equations (docs/model.md, "The CPG").

use module_node::CpgNetwork;
use protocol::Robot;
use protocol::message::ParameterMessage;

/// A chain root -> a -> b -> c with the parameters random seed 1 of the Table II experiment had
/// on eleven's root, shoulder, upper arm and elbow at 32 s.
const CHAIN: &str = r#"
name = "chain"
[[module]]
id = "root"
energy = 0.785
[[module]]
id = "a"
parent = "root"
face = "lever_front"
energy = 0.785
phase = 4.437
[[module]]
id = "b"
parent = "a"
face = "lever_front"
energy = 0.6134
phase = 1.662
[[module]]
id = "c"
parent = "b"
face = "lever_front"
energy = 0.7382
phase = 6.2404
"#;

/// docs/model.md "The CPG", written out again: tau = 1/pi, alpha = 1, w = 1.5; oscillator i > 0 is
/// coupled to oscillator i - 1.
fn derivative(energy: &[f64], phase: &[f64], s: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let tau = 1.0 / std::f64::consts::PI;
    let w = 1.5;
    (0..s.len())
        .map(|i| {
            let [x, v] = s[i];
            let p = if i == 0 {
                0.0
            } else {
                let [xj, vj] = s[i - 1];
                w * ((phase[i].sin() * xj + phase[i].cos() * vj) * x.hypot(v) / xj.hypot(vj) - v)
            };
            let dv = -((x * x + v * v - energy[i]) / energy[i]) * v - x + p;
            [v / tau, dv / tau]
        })
        .collect()
}

/// Classical RK4 with step `dt` s over `seconds` s.
fn rk4(
    energy: &[f64],
    phase: &[f64],
    mut s: Vec<[f64; 2]>,
    seconds: f64,
    dt: f64,
) -> Vec<[f64; 2]> {
    let shifted = |s: &[[f64; 2]], k: &[[f64; 2]], h: f64| -> Vec<[f64; 2]> {
        s.iter()
            .zip(k)
            .map(|(a, d)| [a[0] + h * d[0], a[1] + h * d[1]])
            .collect()
    };
    for _ in 0..(seconds / dt).round() as usize {
        let k1 = derivative(energy, phase, &s);
        let k2 = derivative(energy, phase, &shifted(&s, &k1, dt / 2.0));
        let k3 = derivative(energy, phase, &shifted(&s, &k2, dt / 2.0));
        let k4 = derivative(energy, phase, &shifted(&s, &k3, dt));
        for i in 0..s.len() {
            for j in 0..2 {
                s[i][j] += dt / 6.0 * (k1[i][j] + 2.0 * k2[i][j] + 2.0 * k3[i][j] + k4[i][j]);
            }
        }
    }
    s
}

fn states(net: &CpgNetwork) -> Vec<[f64; 2]> {
    net.firmwares()
        .iter()
        .map(|f| {
            let o = f.oscillator().expect("every module oscillates");
            [o.state.x, o.state.y]
        })
        .collect()
}

#[test]
fn a_child_of_a_stalled_parent_leaves_its_cycle_as_the_equations_say() {
    let robot = Robot::from_toml(CHAIN, None).expect("valid");
    let mut net = CpgNetwork::new(&robot, 1);
    for _ in 0..1000 {
        net.step();
    }
    let a = robot.index_of("a").expect("a") as u32;
    let stalled = 0.001;
    net.send_parameters(ParameterMessage {
        module: a,
        energy: stalled,
        phase: 4.437,
    });
    while net.firmwares()[a as usize]
        .oscillator()
        .is_some_and(|o| o.energy != stalled)
    {
        net.step();
    }
    let energy: Vec<f64> = net
        .firmwares()
        .iter()
        .filter_map(|f| f.oscillator().map(|o| o.energy))
        .collect();
    let phase: Vec<f64> = net.firmwares().iter().map(|f| f.coupling().phase).collect();
    let mut reference = states(&net);
    let mut furthest_b: f64 = 0.0;
    for second in 1..=6 {
        reference = rk4(&energy, &phase, reference, 1.0, 2e-5);
        for _ in 0..100 {
            net.step();
            furthest_b = furthest_b.max(states(&net)[2][0].abs());
        }
        let ours = states(&net);
        for (i, (o, r)) in ours.iter().zip(&reference).enumerate() {
            // The firmware sees its parent 10 ms late, extrapolated along the parent's cycle.
            assert!(
                (o[0] - r[0]).abs() < 0.1,
                "{} s after the change, module {i}: x {} against the reference {}",
                second,
                o[0],
                r[0]
            );
        }
    }
    // The regime is the interesting one: a holds still near where it was, and b leaves its
    // cycle of amplitude sqrt(0.6134) = 0.78 rad by far.
    let a_radius = {
        let [x, v] = states(&net)[1];
        x.hypot(v)
    };
    assert!(a_radius > 0.1, "a decays slowly: radius {a_radius}");
    assert!(furthest_b > 1.5, "b left its cycle: |x| up to {furthest_b}");
}
