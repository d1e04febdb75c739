//! Cost of a tick, for the design notes: `cargo test --release -p physics-server --test probe
//! -- --ignored --nocapture`.
mod common;
use common::*;
use physics_server::WorldConfig;

#[test]
#[ignore]
fn tick_cost_of_an_eleven_module_robot() {
    let r = eleven();
    let mut w = world(&r, &WorldConfig::default());
    let ticks = 3000;
    let start = std::time::Instant::now();
    run(&mut w, ticks, |m, t| {
        let th = std::f64::consts::PI * t - m as f64;
        (0.5 * th.sin(), 0.5 * std::f64::consts::PI * th.cos())
    });
    let us = start.elapsed().as_secs_f64() / ticks as f64 * 1e6;
    println!(
        "eleven modules: {us:.0} us per 10 ms tick ({:.0} x real time)",
        1e4 / us
    );
}
