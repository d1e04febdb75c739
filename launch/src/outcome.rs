//! The last lines of `yamor run`, `yamor sim` and `yamor optimize`: what happened, in the terms
//! of the measure that was optimised, where the results are, and the next commands to see them.

use master_node::setup::OptimizationSummary;
use physics_server::summary::Summary;
use protocol::run_files::RunFile;
use std::fmt::{self, Write};
use std::path::{Path, PathBuf};

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The run directory.
    pub out: PathBuf,
    /// The command as the user typed it (`yamor`, `./target/release/yamor`, ...).
    pub yamor: String,
    /// The physics server's summary.
    pub summary: Summary,
    /// The optimisation's summary (`optimization.toml`), if the run optimised.
    pub optimization: Option<OptimizationSummary>,
    /// Processes of a multi-process run.
    pub processes: Option<usize>,
}

impl Outcome {
    /// The outcome of the run in `out`, its optimisation read from `optimization.toml`.
    pub fn read(out: &Path, summary: Summary, processes: Option<usize>) -> Outcome {
        let optimization = std::fs::read_to_string(RunFile::Optimization.path(out))
            .ok()
            .and_then(|text| toml::from_str(&text).ok());
        Outcome {
            out: out.to_path_buf(),
            yamor: std::env::args().next().unwrap_or_else(|| "yamor".into()),
            summary,
            optimization,
            processes,
        }
    }
}

/// "1 Powell iteration", "3 Powell iterations".
fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// "x3.2" for a speed that rose from `from` to `to`, if that says anything.
fn factor(from: f64, to: f64) -> String {
    if from > 1e-4 && to.is_finite() {
        format!(" (x{:.1})", to / from)
    } else {
        String::new()
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.summary;
        let out = self.out.display();
        let yamor = &self.yamor;
        let mut files = String::new();
        if let Some(o) = &self.optimization {
            writeln!(
                f,
                "Learned speed: {:.4} -> {:.4} m/s{}, the root's speed over the ground (the \
                 fitness: distance in the ground plane per second, any heading)",
                o.initial_speed,
                o.speed_after_powell,
                factor(o.initial_speed, o.speed_after_powell)
            )?;
            writeln!(
                f,
                "               {}, {}, {:.1} simulated minutes; {}",
                count(o.fitness_evaluations, "fitness evaluation"),
                count(o.powell_iterations, "Powell iteration"),
                o.minutes,
                if o.converged {
                    "Powell's method converged".to_string()
                } else {
                    format!(
                        "the run ended ({:.0} s) before Powell's method converged",
                        s.duration
                    )
                }
            )?;
            writeln!(f, "Best gait:     {out}/best-robot.toml")?;
            writeln!(
                f,
                "See it:        {yamor} view {out}    (writes {out}/view.html: a 3-D replay)"
            )?;
            writeln!(
                f,
                "               {yamor} sim {out}/best-robot.toml    (walks the best gait, in \
                 one process)"
            )?;
            files.push_str("optimization.toml, evaluations.csv, iterations.csv, ");
        } else {
            writeln!(
                f,
                "Walked {:.1} s: the root covered {:.3} m over the ground ({:.4} m/s; along x, \
                 its start heading, {:+.4} m/s); {:.1}x real time",
                s.duration,
                s.ground_speed * s.duration,
                s.ground_speed,
                s.mean_forward_speed,
                s.speed_up
            )?;
            writeln!(
                f,
                "See it:        {yamor} view {out}    (writes {out}/view.html: a 3-D replay)"
            )?;
        }
        if let (Some(p50), Some(p99)) = (s.tick_jitter_p50_ms, s.tick_jitter_p99_ms) {
            writeln!(f, "Tick jitter:   p50 {p50:.3} ms, p99 {p99:.3} ms")?;
        }
        files.push_str("telemetry.csv, poses.csv, summary.toml");
        if let Some(n) = self.processes {
            let _ = write!(files, ", logs/ of the {n} processes");
        }
        write!(f, "Run directory: {out} ({files})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use physics_server::summary::Track;

    fn outcome(optimization: Option<OptimizationSummary>) -> Outcome {
        let track = Track {
            start: [0.0; 3],
            half: [-0.1, 0.3, 0.0],
            end: [-0.2, 0.6, 0.0],
        };
        Outcome {
            out: "runs/quickstart".into(),
            yamor: "yamor".into(),
            summary: Summary::new("eleven", 1, 6000, track, 10.0),
            optimization,
            processes: Some(15),
        }
    }

    #[test]
    fn an_optimising_run_reports_the_learned_speed_and_the_next_commands() {
        let text = outcome(Some(OptimizationSummary {
            initial_speed: 0.01,
            speed_after_powell: 0.035,
            minutes: 9.5,
            fitness_evaluations: 80,
            powell_iterations: 3,
            converged: true,
            parameters: 12,
        }))
        .to_string();
        assert!(
            text.contains("Learned speed: 0.0100 -> 0.0350 m/s (x3.5)"),
            "{text}"
        );
        assert!(
            text.contains("80 fitness evaluations, 3 Powell iterations, 9.5 simulated minutes")
        );
        assert!(text.contains("runs/quickstart/best-robot.toml"), "{text}");
        assert!(text.contains("yamor view runs/quickstart "), "{text}");
        assert!(
            text.contains("yamor sim runs/quickstart/best-robot.toml"),
            "{text}"
        );
        // The speed along x (negative here) is left to summary.toml.
        assert!(!text.contains("-0.0"), "{text}");
        assert!(text.ends_with("logs/ of the 15 processes)"), "{text}");
    }

    #[test]
    fn a_run_without_optimisation_reports_the_distance_over_the_ground_and_says_what_x_is() {
        let text = outcome(None).to_string();
        // 0.632 m in the ground plane in 60 s, of which -0.2 m along x.
        assert!(
            text.contains("covered 0.632 m over the ground (0.0105 m/s"),
            "{text}"
        );
        assert!(
            text.contains("along x, its start heading, -0.0033 m/s"),
            "{text}"
        );
    }
}
