//! The paper's figures from the table's runs: Fig. 5 (the current optimum after each iteration,
//! every run from a random start), Fig. 6 (parameters and fitness over time, one run) and Fig. 4
//! (the CPG's trajectories through gait transitions, from a run's telemetry).

use super::Table2Error;
use super::run::RunOutcome;
use super::spec::Row;
use super::table::{QUANTITIES, Stat, runs_of, stat};
use crate::plot::{Plot, Series};
use protocol::run_files::RunFile;
use protocol::units::TICK;
use std::io::BufRead;
use std::path::Path;

/// Distinct line colours, cycled.
const PALETTE: [(u8, u8, u8); 12] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (0, 0, 128),
    (128, 128, 0),
];

fn color(i: usize) -> (u8, u8, u8) {
    PALETTE[i % PALETTE.len()]
}

fn minutes(tick: u64) -> f64 {
    tick as f64 * TICK / 60.0
}

/// What Fig. 5 plots after each iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fig5Line {
    /// The current optimum, as the paper's Fig. 5 (it may drop: re-evaluation).
    CurrentOptimum,
    /// The best fitness of any evaluation so far (never drops).
    BestSoFar,
}

impl Fig5Line {
    /// Its value after an iteration.
    fn after(self, it: &master_node::IterationRecord) -> f64 {
        match self {
            Fig5Line::CurrentOptimum => it.speed_end,
            Fig5Line::BestSoFar => it.best,
        }
    }

    /// Its value at the end of the run.
    fn at_end(self, run: &RunOutcome) -> Option<f64> {
        match self {
            Fig5Line::CurrentOptimum => Some(run.summary.speed_after_powell),
            Fig5Line::BestSoFar => run.evaluations.last().map(|e| e.best),
        }
    }
}

/// `line` of a run over simulated minutes: the initial speed, the value after each completed
/// iteration, and the value at the end of the run.
pub fn fig5_track(run: &RunOutcome, line: Fig5Line) -> Vec<(f64, f64)> {
    let mut points = Vec::new();
    if let Some(first) = run.evaluations.first() {
        points.push((minutes(first.ended), run.summary.initial_speed));
    }
    for it in &run.iterations {
        points.push((minutes(it.ended), line.after(it)));
    }
    if let (Some(last), Some(end)) = (run.evaluations.last(), line.at_end(run)) {
        points.push((minutes(last.ended), end));
    }
    points
}

/// Fig. 5: `line` of every random-start run; dashed, the mean initial speed, the mean of `line`
/// after two iterations and the evolved gait's mean speed.
pub fn fig5(runs: &[RunOutcome], line: Fig5Line) -> Plot {
    let random: Vec<&RunOutcome> = runs_of(runs, Row::Random).collect();
    let series = random
        .iter()
        .enumerate()
        .map(|(i, r)| Series {
            name: format!("seed {}", r.seed),
            color: color(i),
            points: fig5_track(r, line),
            width: 2,
        })
        .collect();
    let mut references = Vec::new();
    if let Some(s) = stat(runs, Row::Random, &QUANTITIES[0]) {
        references.push((s.mean, (214, 39, 40)));
    }
    let after_two: Vec<f64> = random
        .iter()
        .filter_map(|r| r.iterations.get(1).map(|i| line.after(i)))
        .collect();
    if let Some(s) = Stat::of(&after_two) {
        references.push((s.mean, (31, 119, 180)));
    }
    if let Some(s) = stat(runs, Row::Evolved, &QUANTITIES[0]) {
        references.push((s.mean, (44, 160, 44)));
    }
    let what = match line {
        Fig5Line::CurrentOptimum => "current optimum",
        Fig5Line::BestSoFar => "best fitness so far",
    };
    Plot {
        title: format!("Fig. 5: online optimisation from scratch, {what} after each iteration"),
        x: "simulated time (min)".into(),
        y: "speed (m/s)".into(),
        series,
        references,
    }
}

/// Fig. 6, top: every parameter of `run` over simulated minutes, a step per evaluation.
pub fn fig6_parameters(run: &RunOutcome) -> Plot {
    let n = run.evaluations.last().map_or(0, |e| e.vector.len());
    let series = (0..n)
        .map(|k| {
            let mut points = Vec::new();
            for e in &run.evaluations {
                if let Some(&v) = e.vector.get(k) {
                    points.push((minutes(e.started), v));
                    points.push((minutes(e.ended), v));
                }
            }
            Series {
                name: run.parameters.get(k).cloned().unwrap_or_default(),
                color: color(k),
                points,
                width: 1,
            }
        })
        .collect();
    Plot {
        title: format!(
            "Fig. 6 (top): CPG parameters during Powell's method, {} seed {}",
            run.row.name(),
            run.seed
        ),
        x: "simulated time (min)".into(),
        y: "E (rad^2) and phi (rad)".into(),
        series,
        references: Vec::new(),
    }
}

/// Fig. 6, bottom: the current fitness of every evaluation and the best so far (bold).
pub fn fig6_fitness(run: &RunOutcome) -> Plot {
    let at = |f: fn(&master_node::EvaluationRecord) -> f64| {
        run.evaluations
            .iter()
            .map(|e| (minutes(e.ended), f(e)))
            .collect()
    };
    Plot {
        title: format!(
            "Fig. 6 (bottom): current and maximum fitness, {} seed {}",
            run.row.name(),
            run.seed
        ),
        x: "simulated time (min)".into(),
        y: "speed (m/s)".into(),
        series: vec![
            Series {
                name: "current fitness".into(),
                color: (127, 127, 127),
                points: at(|e| e.fitness),
                width: 1,
            },
            Series {
                name: "maximum fitness".into(),
                color: (0, 0, 0),
                points: at(|e| e.best),
                width: 3,
            },
        ],
        references: Vec::new(),
    }
}

/// Vertical offset between two modules' lines in Fig. 4 (x stays within sqrt(pi/4) = 0.89).
const OFFSET: f64 = 2.0;

/// Fig. 4: the oscillators' x over the first `window` s of `run`'s `telemetry.csv`, one line per
/// module offset by [`OFFSET`] downwards, and a grey vertical at every gait sent in the window.
pub fn fig4(run: &RunOutcome, window: f64) -> Result<Plot, Table2Error> {
    let path = RunFile::Telemetry.path(&run.dir);
    let error = |message: String| Table2Error::Read {
        file: path.clone(),
        message,
    };
    let file = std::fs::File::open(&path).map_err(|e| error(e.to_string()))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = lines
        .next()
        .ok_or_else(|| error("empty file".into()))?
        .map_err(|e| error(e.to_string()))?;
    let columns: Vec<(usize, String)> = header
        .split(',')
        .enumerate()
        .filter_map(|(i, c)| c.strip_suffix(".x").map(|id| (i, id.to_string())))
        .collect();
    if columns.is_empty() {
        return Err(error("no oscillator column (<id>.x) in the header".into()));
    }
    let mut points: Vec<Vec<(f64, f64)>> = vec![Vec::new(); columns.len()];
    for (n, line) in lines.enumerate() {
        let line = line.map_err(|e| error(e.to_string()))?;
        let cells: Vec<&str> = line.split(',').collect();
        let number = |i: usize| cells.get(i).and_then(|c| c.parse::<f64>().ok());
        let t = number(0).ok_or_else(|| error(format!("row {}: no time", n + 2)))?;
        if t > window {
            break;
        }
        for (k, (i, _)) in columns.iter().enumerate() {
            let x = number(*i).ok_or_else(|| error(format!("row {}: bad x", n + 2)))?;
            points[k].push((t, x - OFFSET * k as f64));
        }
    }
    let end = points[0].last().map_or(window, |p| p.0);
    let low = -OFFSET * columns.len() as f64 + 1.0;
    let mut series: Vec<Series> = run
        .evaluations
        .iter()
        .map(|e| e.started as f64 * TICK)
        .filter(|&t| t > 0.0 && t <= end)
        .map(|t| Series {
            name: String::new(),
            color: (190, 190, 190),
            points: vec![(t, low), (t, 1.0)],
            width: 1,
        })
        .collect();
    series.extend(
        columns
            .iter()
            .zip(points)
            .enumerate()
            .map(|(k, ((_, id), points))| Series {
                name: format!("{id}.x - {}", OFFSET * k as f64),
                color: color(k),
                points,
                width: 1,
            }),
    );
    Ok(Plot {
        title: format!(
            "Fig. 4: CPG trajectories through gait transitions, {} seed {}",
            run.row.name(),
            run.seed
        ),
        x: "simulated time (s)".into(),
        y: "oscillator state x (rad), offset per module".into(),
        series,
        references: Vec::new(),
    })
}

/// Writes the figures into `dir`. Fig. 4 and Fig. 6 show the random start's first seed; without
/// it (the run failed, and the report names it) they are left out.
pub fn write_figures(runs: &[RunOutcome], window: f64, dir: &Path) -> Result<(), Table2Error> {
    fig5(runs, Fig5Line::CurrentOptimum).write(dir, "fig5-optimum")?;
    fig5(runs, Fig5Line::BestSoFar).write(dir, "fig5-best")?;
    if let Some(run) = runs.iter().find(|r| r.row == Row::Random && r.seed == 1) {
        fig6_parameters(run).write(dir, "fig6-parameters")?;
        fig6_fitness(run).write(dir, "fig6-fitness")?;
        fig4(run, window)?.write(dir, "fig4-cpg")?;
    }
    Ok(())
}
