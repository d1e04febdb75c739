//! `yamor bench` with more than one engine built in: every measurement for each engine, side by
//! side, with each one's ratio to the default.

use super::{BenchReport, ProcessBenchSeries};
use physics_server::EngineKind;
use protocol::units::TICK;

/// One engine's measurements.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineBench {
    /// The engine.
    pub engine: EngineKind,
    /// Physics alone and the in-process sim.
    pub physics: BenchReport,
    /// `yamor run` against `yamor sim` (with `--processes`).
    pub processes: Option<ProcessBenchSeries>,
}

impl EngineBench {
    /// Simulated seconds per wall second of every row of [`EnginesBenchReport`], in its order:
    /// physics fixed, physics replayed, the sim, the sim of the run pairs (median), the run
    /// (median), run / sim (median); NaN where not measured.
    fn figures(&self) -> [f64; 6] {
        let median = |figure: fn(&super::ProcessBenchReport) -> f64| {
            self.processes
                .as_ref()
                .map_or(f64::NAN, |p| p.spread(figure).0)
        };
        [
            self.physics.physics_fixed,
            self.physics.physics_replay,
            self.physics.full,
            median(|p| p.sim),
            median(|p| p.run),
            median(|p| p.run / p.sim),
        ]
    }
}

/// Every engine's [`EngineBench`], the default first.
#[derive(Debug, Clone, PartialEq)]
pub struct EnginesBenchReport {
    /// Robot measured.
    pub robot: String,
    /// One per engine.
    pub engines: Vec<EngineBench>,
}

/// Row names of the side-by-side table.
const ROWS: [&str; 6] = [
    "physics alone, fixed setpoints",
    "physics alone, replayed setpoints",
    "yamor sim (in process)",
    "yamor sim (beside the runs, median)",
    "yamor run (processes, median)",
    "ratio run / sim (median of pairs)",
];

impl std::fmt::Display for EnginesBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let seconds = self.engines.first().map_or(0.0, |e| e.physics.seconds);
        write!(
            f,
            "side by side, '{}', {seconds} s simulated: simulated seconds per wall second",
            self.robot
        )?;
        // One ratio column per engine after the default: how many times faster than it.
        let others = self.engines.get(1..).unwrap_or_default();
        if let [other] = others {
            write!(
                f,
                " ({} / {}: how many times faster)",
                other.engine, self.engines[0].engine
            )?;
        }
        write!(f, "\n  {:<38}", "")?;
        for e in &self.engines {
            write!(f, "{:>12}", e.engine.name())?;
        }
        for e in others {
            write!(
                f,
                "{:>18}",
                format!("{} / {}", e.engine, self.engines[0].engine)
            )?;
        }
        let figures: Vec<[f64; 6]> = self.engines.iter().map(EngineBench::figures).collect();
        for (row, name) in ROWS.iter().enumerate() {
            if figures.iter().all(|v| v[row].is_nan()) {
                continue;
            }
            write!(f, "\n  {name:<38}")?;
            for v in &figures {
                write!(f, "{:>12.3}", v[row])?;
            }
            for v in figures.iter().skip(1) {
                write!(f, "{:>18.3}", v[row] / figures[0][row])?;
            }
        }
        write!(f, "\n  {:<38}", "physics per tick, replayed, us")?;
        for v in &figures {
            write!(f, "{:>12.1}", TICK / v[1] * 1e6)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bench(engine: EngineKind, speed: f64) -> EngineBench {
        EngineBench {
            engine,
            physics: BenchReport {
                engine,
                seconds: 30.0,
                physics_fixed: speed,
                physics_replay: speed,
                full: speed / 2.0,
            },
            processes: None,
        }
    }

    /// The numbers of the table's "physics alone, fixed setpoints" row.
    fn physics_row(text: &str) -> Vec<f64> {
        text.lines()
            .find(|l| l.contains("physics alone, fixed"))
            .expect("the physics row")
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect()
    }

    #[test]
    fn two_engines_are_printed_side_by_side_with_their_ratio() {
        let report = EnginesBenchReport {
            robot: "eleven".into(),
            engines: vec![
                bench(EngineKind::Rapier, 20.0),
                bench(EngineKind::Mujoco, 60.0),
            ],
        };
        let text = report.to_string();
        let numbers = physics_row(&text);
        assert_eq!(numbers, vec![20.0, 60.0, 3.0], "{text}");
        // Without --processes there are no run rows; 10 ms at 20 simulated s per s is 500 us.
        assert!(!text.contains("yamor run"), "{text}");
        assert!(text.contains("500.0"), "{text}");
    }

    #[test]
    fn three_engines_get_a_ratio_to_the_default_each() {
        let report = EnginesBenchReport {
            robot: "eleven".into(),
            engines: vec![
                bench(EngineKind::Rapier, 20.0),
                bench(EngineKind::Mujoco, 60.0),
                bench(EngineKind::Ode, 30.0),
            ],
        };
        let text = report.to_string();
        assert!(
            text.contains("ode / rapier") && text.contains("mujoco / rapier"),
            "{text}"
        );
        let numbers = physics_row(&text);
        assert_eq!(numbers, vec![20.0, 60.0, 30.0, 3.0, 1.5], "{text}");
    }
}
