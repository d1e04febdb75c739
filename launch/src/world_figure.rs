//! `fitness.png` / `fitness.svg` of an optimising run whose world changed during the run: the
//! fitness of every evaluation and the best so far over simulated time, each world change
//! marked by a vertical line. Drawn from the run directory's files (`evaluations.csv`,
//! `world.csv`), so `yamor run` and `yamor optimize` draw the same figure.

use crate::plot::{Plot, PlotError, Series};
use protocol::run_files::RunFile;
use std::path::Path;

/// One row of `world.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldEvent {
    /// When, s.
    pub time: f64,
    /// The field set (`friction`, `gravity`).
    pub field: String,
    /// Its new value.
    pub value: f64,
}

/// `world.csv` could not be read.
#[derive(Debug, thiserror::Error)]
pub enum WorldFigureError {
    /// A file could not be read or parsed.
    #[error("{}: {message}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Reads `world.csv` of `run_dir` (no file: no changes).
pub fn world_events(run_dir: &Path) -> Result<Vec<WorldEvent>, WorldFigureError> {
    let path = run_dir.join(physics_server::records::WORLD_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => {
            return Err(WorldFigureError::Read {
                path,
                message: e.to_string(),
            });
        }
    };
    text.lines()
        .skip(1)
        .enumerate()
        .map(|(i, line)| {
            let bad = || WorldFigureError::Read {
                path: path.clone(),
                message: format!("line {}: not tick,t,field,value: {line:?}", i + 2),
            };
            let cells: Vec<&str> = line.split(',').collect();
            let [_, t, field, value] = cells[..] else {
                return Err(bad());
            };
            Ok(WorldEvent {
                time: t.parse().map_err(|_| bad())?,
                field: field.to_string(),
                value: value.parse().map_err(|_| bad())?,
            })
        })
        .collect()
}

/// The figure: every evaluation's fitness and the best so far (m/s) against simulated minutes,
/// a vertical line at each world change.
pub fn fitness_with_changes(
    evaluations: &[yamor_viewer::evaluations::Evaluation],
    events: &[WorldEvent],
) -> Plot {
    let minutes = |s: f64| s / 60.0;
    let fitness: Vec<(f64, f64)> = evaluations
        .iter()
        .map(|e| (minutes(e.ended), e.fitness))
        .collect();
    let best = evaluations
        .iter()
        .map(|e| (minutes(e.ended), e.best))
        .collect();
    let top = evaluations
        .iter()
        .map(|e| e.fitness.max(e.best))
        .fold(0.0f64, f64::max);
    let mut series = vec![
        Series {
            name: "fitness of each evaluation".into(),
            color: (127, 127, 127),
            points: fitness,
            width: 1,
        },
        Series {
            name: "best so far".into(),
            color: (0, 0, 0),
            points: best,
            width: 2,
        },
    ];
    for event in events {
        series.push(Series {
            name: format!(
                "{} = {} at {:.1} min",
                event.field,
                event.value,
                minutes(event.time)
            ),
            color: (200, 30, 30),
            points: vec![(minutes(event.time), 0.0), (minutes(event.time), top)],
            width: 2,
        });
    }
    Plot {
        title: "Online optimisation in a changing world".into(),
        x: "simulated time (min)".into(),
        y: "speed (m/s)".into(),
        series,
        references: Vec::new(),
    }
}

/// Writes `fitness.png` and `fitness.svg` into `run_dir` if the run optimised and its world
/// changed; returns whether it did.
pub fn write(run_dir: &Path) -> Result<bool, WorldFigureError> {
    let events = world_events(run_dir)?;
    if events.is_empty() {
        return Ok(false);
    }
    let evaluations = yamor_viewer::evaluations::load(run_dir)
        .map_err(|e| WorldFigureError::Read {
            path: RunFile::Evaluations.path(run_dir),
            message: e.to_string(),
        })?
        .unwrap_or_default();
    if evaluations.is_empty() {
        return Ok(false);
    }
    fitness_with_changes(&evaluations, &events).write(run_dir, "fitness")?;
    Ok(true)
}
