//! Emulated Bluetooth links in the in-process runner: the CPG under latency and loss, the
//! master's acknowledged broadcast, and the link sweep.

use in_process::{SimConfig, Simulation};
use launch::experiment::metrics::PhaseLock;
use physics_server::telemetry::TelemetryWriter;
use protocol::scenario::Scenario;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scenario of a library robot from `body` (TOML after the robot line).
fn scenario(robot: &str, body: &str) -> Scenario {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = repo().join("robots").join(format!("{robot}.toml"));
    let path = dir.path().join("s.toml");
    let text = format!("robot = {:?}\n{body}", robot.display().to_string());
    std::fs::write(&path, text).expect("write");
    Scenario::load(&path).expect("valid scenario")
}

/// Runs the scenario to its end: the telemetry CSV, the phase-lock tracker, the simulation.
fn run(s: &Scenario) -> (String, PhaseLock, Simulation) {
    let mut sim = Simulation::new(s.robot.clone(), &SimConfig::from_scenario(s)).expect("builds");
    let mut writer = TelemetryWriter::new(Vec::new(), &s.robot).expect("header");
    let mut lock = PhaseLock::new(&s.robot);
    for _ in 0..s.ticks() {
        let row = sim.step();
        writer.write(row).expect("in memory");
        lock.push(row);
    }
    let csv = String::from_utf8(writer.finish().expect("in memory")).expect("utf-8");
    (csv, lock, sim)
}

const CHANGE: &str = "[[change]]\ntime = 2.0\nmodule = \"s2\"\nenergy = 0.2\nphase = 2.0\n";

#[test]
fn with_zero_latency_and_loss_an_emulated_run_is_bit_identical_to_a_run_without_emulation() {
    let plain = scenario("snake", &format!("duration = 4.0\nseed = 5\n{CHANGE}"));
    let zero = scenario(
        "snake",
        &format!(
            "duration = 4.0\nseed = 5\n{CHANGE}[link]\nlatency = 0.0\nloss = 0.0\n\
             [[link.override]]\nfrom = \"master\"\nto = \"s2\"\njitter = 0.0\n\
             [[link.override]]\nfrom = \"head\"\nto = \"s1\"\nloss = 0.0\n"
        ),
    );
    let (a, _, sa) = run(&plain);
    let (b, _, sb) = run(&zero);
    assert_eq!(a.lines().count(), 401);
    assert!(a == b, "a zero link changed the run");
    assert_eq!(sa.broadcast(), sb.broadcast());
    assert_eq!(sa.broadcast().resends, 0, "nothing lost, nothing resent");
    // On the plain bus a parent's state is one tick old when it is used.
    let header: Vec<&str> = a.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "s1.parent_age")
        .expect("column");
    let last: Vec<&str> = a.lines().last().expect("row").split(',').collect();
    assert_eq!(last[col], "1");
}

const SYNCED: &str = "[firmware]\nparent_state = \"extrapolate-synced\"\n";

#[test]
fn with_thirty_percent_independent_loss_and_synced_extrapolation_the_11_dof_cpg_locks_to_phi() {
    let s = scenario(
        "eleven",
        &format!("duration = 20.0\nseed = 2\n[link]\nloss = 0.3\n{SYNCED}"),
    );
    let (_, lock, sim) = run(&s);
    let error = lock.error(5.0);
    let worst = lock.worst_error(5.0);
    println!(
        "30 % loss: mean phase error {error:.2e} rad, worst {worst:.2e} rad over the last 5 s, \
         locked after {:?} s",
        lock.lock_time(0.1)
    );
    // Measured (seed 2): mean 3.4e-11 rad, worst 1.4e-10 rad; locked after 6.7 s.
    assert!(error < 0.01, "mean phase error {error} rad");
    assert!(worst < 0.05, "worst phase error {worst} rad");
    assert!(lock.lock_time(0.1).is_some_and(|t| t < 15.0));
    let (sent, lost) = sim
        .cpg()
        .inboxes()
        .iter()
        .filter_map(|i| i.state_counts())
        .fold((0, 0), |(s, l), c| (s + c.sent, l + c.lost));
    let lost = lost as f64 / sent as f64;
    assert!((lost - 0.3).abs() < 0.02, "measured state loss {lost}");
}

#[test]
fn a_child_behind_a_link_that_loses_everything_free_runs_and_the_run_goes_on() {
    let s = scenario(
        "snake",
        "duration = 10.0\nseed = 4\n[[link.override]]\nfrom = \"head\"\nto = \"s1\"\nloss = 1.0\n",
    );
    let (csv, lock, sim) = run(&s);
    assert_eq!(csv.lines().count(), 1001, "every tick ran");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    let (age_s1, age_s2) = (col("s1.parent_age"), col("s2.parent_age"));
    for row in csv.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(f[age_s1], "", "s1 never hears its parent");
    }
    let last: Vec<&str> = csv.lines().last().expect("row").split(',').collect();
    assert_eq!(last[age_s2], "1", "s2 hears s1 as usual");
    // s1 free-runs on its own limit cycle: amplitude sqrt(E).
    let s1 = s.robot.index_of("s1").expect("s1");
    let osc = sim.cpg().firmwares()[s1].oscillator().expect("oscillates");
    let e = s.robot.modules[s1].energy;
    assert!(
        (osc.state.norm() - e.sqrt()).abs() < 0.02,
        "{}",
        osc.state.norm()
    );
    // The rest of the chain still locks to s1: only the head -> s1 pair is off.
    let errors: Vec<f64> = {
        let mut sim = Simulation::new(s.robot.clone(), &SimConfig::from_scenario(&s)).expect("b");
        let mut row = None;
        for _ in 0..s.ticks() {
            row = Some(sim.step().clone());
        }
        let row = row.expect("ran");
        lock.errors(&row).collect()
    };
    assert!(errors[1..].iter().all(|e| e.abs() < 0.05), "{errors:?}");
}

#[test]
fn parent_states_200_ms_old_are_extrapolated_along_the_limit_cycle_and_the_cpg_locks() {
    let s = scenario(
        "snake",
        &format!("duration = 15.0\nseed = 3\n[link]\nlatency = 200.0\n{SYNCED}"),
    );
    let (csv, lock, _) = run(&s);
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "s3.parent_age")
        .expect("column");
    let last: Vec<&str> = csv.lines().last().expect("row").split(',').collect();
    assert_eq!(last[col], "21", "sent at k, delivered at k + 1 + 20 ticks");
    let error = lock.error(5.0);
    println!("200 ms latency: mean phase error {error:.2e} rad");
    assert!(error < 0.02, "mean phase error {error} rad");
}

/// Under `hold` (the default) with independent loss q the newest state a child holds was sent
/// j + 1 ticks ago with P(j) = (1 - q) q^j, and it is used across a whole tick: the mean lag is
/// omega T (1.5 + q / (1 - q)) = 0.0606 rad at 30 % (docs/model.md). The tolerance, 5 %, is the
/// spread of the loss draws over a 10 s window (200 draws per link, 14 links) and the amplitude's
/// response to the jumps of the held phase.
#[test]
fn with_thirty_percent_loss_hold_lags_by_the_mean_age_of_the_held_state() {
    let s = scenario("eleven", "duration = 20.0\nseed = 2\n[link]\nloss = 0.3\n");
    let (_, lock, _) = run(&s);
    let error = lock.error(10.0);
    let q: f64 = 0.3;
    let predicted = std::f64::consts::PI * 0.01 * (1.5 + q / (1.0 - q));
    println!("hold, 30 % loss: mean phase error {error:.4} rad, predicted {predicted:.4} rad");
    assert!(
        (error - predicted).abs() < 0.05 * predicted,
        "{error} vs {predicted}"
    );
}

#[test]
fn master_vectors_arrive_despite_half_of_them_being_lost_and_the_resends_are_counted() {
    let overrides: String = ["head", "s1", "s2", "s3", "s4", "tail"]
        .iter()
        .map(|m| format!("[[link.override]]\nfrom = \"master\"\nto = \"{m}\"\nloss = 0.5\n"))
        .collect();
    let changes: String = (0..8)
        .map(|i| {
            format!(
                "[[change]]\ntime = {}\nmodule = \"s{}\"\nenergy = {}\nphase = {}.5\n",
                0.5 + f64::from(i) * 0.5,
                1 + i % 4,
                0.1 + 0.08 * f64::from(i),
                i % 6
            )
        })
        .collect();
    let s = scenario(
        "snake",
        &format!("duration = 6.0\nseed = 1\n{changes}[link]\n{overrides}"),
    );
    let (_, _, sim) = run(&s);
    let report = sim.broadcast();
    println!("50 % loss on master links: {report:?}");
    assert!(report.resends > 0, "{report:?}");
    assert!(report.acknowledged, "{report:?}");
    for (i, fw) in sim.cpg().firmwares().iter().enumerate() {
        let p = sim.vector()[i];
        assert_eq!(fw.coupling().phase, p.phase, "module {i}");
        if let Some(osc) = fw.oscillator() {
            assert_eq!(osc.energy, p.energy, "module {i}");
        }
    }
}

/// Pixels of the PNG at `path` in [x0, x1) x [y0, y1) that are clearly darker than white.
fn dark_pixels(path: &std::path::Path, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> usize {
    let file = std::fs::File::open(path).expect("png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| ((y * info.width + x) * 3) as usize))
        .filter(|&i| buf[i..i + 3].iter().map(|&c| u32::from(c)).sum::<u32>() < 3 * 160)
        .count()
}

#[test]
fn a_tiny_sweep_writes_its_csv_report_and_plots() {
    let out = tempfile::tempdir().expect("temp dir");
    let file = repo().join("experiments/tiny-sweep.toml");
    let results = launch::experiment::link_sweep(
        &file,
        None,
        out.path(),
        &launch::executor::Executor::local(2),
        false,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("sweep runs");
    assert_eq!(results.len(), 4);
    let csv = std::fs::read_to_string(out.path().join("results.csv")).expect("results.csv");
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with("variant,latency_ms,loss,seed,phase_error_rad"));
    let report = std::fs::read_to_string(out.path().join("report.md")).expect("report.md");
    assert!(
        report.contains("phase-lock error") && report.contains("| 30 % |"),
        "{report}"
    );
    for metric in ["phase_error", "lock_time", "speed", "resends"] {
        let png = std::fs::read(out.path().join(format!("{metric}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{metric}.png");
        // The PNG has its text: the panel's title above the grid, the loss labels left of it.
        let path = out.path().join(format!("{metric}.png"));
        assert!(
            dark_pixels(&path, (70, 300), (8, 34)) > 80,
            "{metric}.png: no title"
        );
        assert!(
            dark_pixels(&path, (10, 66), (60, 340)) > 40,
            "{metric}.png: no loss labels"
        );
        let svg = std::fs::read_to_string(out.path().join(format!("{metric}.svg"))).expect("svg");
        assert!(
            svg.contains("<svg") && svg.contains("latency (ms)"),
            "{metric}.svg"
        );
    }
    // The plain cell locks with hold's lag of 1.5 ticks (omega 1.5 T = 0.047 rad; settled, each
    // coupling of the snake is within 2e-4 rad of it), and loss is measured near its setting.
    let plain = &results[0];
    assert_eq!((plain.cell.latency, plain.cell.loss), (0.0, 0.0));
    let lag = std::f64::consts::PI * 0.015;
    assert!(
        (plain.runs[0].phase_error - lag).abs() < 1e-3,
        "{:?}",
        plain.runs[0]
    );
    let lossy = results.iter().find(|c| c.cell.loss == 0.3).expect("cell");
    assert!((lossy.runs[0].state_loss - 0.3).abs() < 0.05);
}
