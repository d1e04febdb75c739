//! Same robot, same configuration, same setpoints: bit-identical trajectories, in every engine
//! built in.
mod common;
use common::*;
use physics_server::{EngineKind, Pose, WorldConfig};

fn trajectory(engine: EngineKind) -> (Vec<Pose>, Vec<f64>) {
    let r = eleven();
    let mut w = world(&r, &on(engine, WorldConfig::default()));
    let mut poses = Vec::new();
    let mut angles = vec![0.0; w.module_count()];
    let mut all = Vec::new();
    for _ in 0..300 {
        let t = w.time();
        for m in 0..w.module_count() {
            let th = std::f64::consts::PI * t - m as f64;
            w.set_setpoint(m, 0.6 * th.sin(), 0.6 * std::f64::consts::PI * th.cos());
        }
        w.step_tick();
        poses.push(w.root_pose());
        w.joint_angles(&mut angles);
        all.extend_from_slice(&angles);
    }
    (poses, all)
}

#[test]
fn two_identical_runs_give_bit_identical_trajectories() {
    for &engine in engines() {
        two_runs_agree(engine);
    }
}

fn two_runs_agree(engine: EngineKind) {
    let (poses_a, angles_a) = trajectory(engine);
    let (poses_b, angles_b) = trajectory(engine);
    let bits = |p: &[Pose]| -> Vec<u64> {
        p.iter()
            .flat_map(|p| p.position.iter().chain(&p.orientation).map(|v| v.to_bits()))
            .collect()
    };
    assert_eq!(bits(&poses_a), bits(&poses_b), "{engine}: the poses differ");
    let a: Vec<u64> = angles_a.iter().map(|v| v.to_bits()).collect();
    let b: Vec<u64> = angles_b.iter().map(|v| v.to_bits()).collect();
    assert_eq!(a, b, "{engine}: the joint angles differ");
    // The robot did move, so the comparison is not between two resting robots.
    let [x, y] = poses_a.last().unwrap().planar();
    assert!(x.hypot(y) > 1e-3, "{engine}: did not move");
}
