//! `evaluations.csv` of an optimising run (written by `master_node::setup::Records`), read back.

use crate::error::ViewerError;
use protocol::run_files::RunFile;
use std::path::Path;

/// One fitness evaluation of the online optimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Its number, from 0.
    pub index: u64,
    /// When the gait was set, s of simulated time.
    pub started: f64,
    /// When its fitness was accepted, s.
    pub ended: f64,
    /// Powell iteration it belongs to.
    pub iteration: u64,
    /// Its fitness: the root's ground-plane speed, m/s.
    pub fitness: f64,
    /// Whether the speed estimates settled (else the period bound ended it).
    pub settled: bool,
    /// Best fitness so far, m/s.
    pub best: f64,
    /// The per-period speed estimates, m/s.
    pub estimates: Vec<f64>,
    /// The parameter vector evaluated (E in rad^2, phi in rad).
    pub vector: Vec<f64>,
}

/// Reads `evaluations.csv` from a run directory; `Ok(None)` when the run did not optimise.
pub fn load(run_dir: &Path) -> Result<Option<Vec<Evaluation>>, ViewerError> {
    let path = RunFile::Evaluations.path(run_dir);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| ViewerError::io(&path, e))?;
    parse(&text, &path).map(Some)
}

/// Parses `evaluations.csv` text; `path` names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<Vec<Evaluation>, ViewerError> {
    let bad = |line: usize, problem: String| ViewerError::Line {
        path: path.to_path_buf(),
        line,
        problem,
    };
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    const HEADER: &str =
        "index,started_s,ended_s,iteration,line,fitness,settled,best,estimates,vector";
    if header != HEADER {
        return Err(bad(1, format!("header is '{header}', expected '{HEADER}'")));
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate() {
        let number = n + 2;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 10 {
            return Err(bad(number, format!("{} fields, expected 10", f.len())));
        }
        let num = |k: usize, name: &str| -> Result<f64, ViewerError> {
            f[k].parse::<f64>()
                .map_err(|_| bad(number, format!("{name}: '{}' is not a number", f[k])))
        };
        let list = |k: usize, name: &str| -> Result<Vec<f64>, ViewerError> {
            f[k].split_whitespace()
                .map(|v| {
                    v.parse::<f64>()
                        .map_err(|_| bad(number, format!("{name}: '{v}' is not a number")))
                })
                .collect()
        };
        out.push(Evaluation {
            index: num(0, "index")? as u64,
            started: num(1, "started_s")?,
            ended: num(2, "ended_s")?,
            iteration: num(3, "iteration")? as u64,
            fitness: num(5, "fitness")?,
            settled: match f[6] {
                "true" => true,
                "false" => false,
                other => return Err(bad(number, format!("settled: '{other}' is not a bool"))),
            },
            best: num(7, "best")?,
            estimates: list(8, "estimates")?,
            vector: list(9, "vector")?,
        });
    }
    Ok(out)
}
