//! The link sweep's `[powell]` section: online optimisation under a link, its table, CSV and
//! figures (launch/src/experiment/powell.rs, powell_plots.rs).

use std::path::Path;

#[test]
fn a_tiny_powell_sweep_writes_the_phases_chosen_and_their_figures_against_the_run_without_latency()
{
    let out = tempfile::tempdir().expect("temp dir");
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/snake.toml");
    let file = out.path().join("sweep.in.toml");
    std::fs::write(
        &file,
        format!(
            "robot = {:?}\nduration = 8.0\nseeds = [1]\nlatency = [0.0]\nloss = [0.0]\n\
             variants = [\"independent\"]\npolicies = [\"hold\"]\nwindow = 2.0\n\
             [powell]\nminutes = 0.75\nlatency = [0.0, 100.0]\nstarts = [\"robot\"]\n",
            robot.display().to_string()
        ),
    )
    .expect("write");
    let dir = out.path().join("sweep");
    launch::experiment::link_sweep(
        &file,
        None,
        &dir,
        &launch::executor::Executor::local(2),
        false,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("sweep runs");
    let csv = std::fs::read_to_string(dir.join("powell.csv")).expect("powell.csv");
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let header = &rows[0];
    assert_eq!(
        header[..8],
        [
            "policy",
            "latency_ms",
            "start",
            "seed",
            "initial_speed_m_s",
            "speed_after_m_s",
            "evaluations",
            "iterations"
        ]
    );
    // The snake's symmetric vector has a phase gene per module after the first.
    let phis = header.iter().filter(|h| h.starts_with("phi_")).count();
    assert!(phis >= 1, "{csv}");
    for row in &rows[1..] {
        assert_eq!(row.len(), 8 + phis, "{csv}");
        let evaluations: usize = row[6].parse().expect("evaluations");
        assert!(evaluations >= 1, "{csv}");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    // The reference is its own reference: no shift. At 100 ms, hold's lag grows by omega times
    // ten more ticks of delay, pi * 0.1 = 0.314 rad, which phi would have to give back.
    assert!(
        report.contains("| +0.000 | +0.000 |") && report.contains("| -0.314 |"),
        "{report}"
    );
    for stem in [
        "powell_phi_shift",
        "powell_speed",
        "powell_speed_after",
        "powell_phi_genes-hold-robot",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("svg");
        assert!(
            svg.contains("<svg") && svg.contains("latency"),
            "{stem}.svg"
        );
    }
}
