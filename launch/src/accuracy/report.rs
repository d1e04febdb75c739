//! What `yamor bench --accuracy` found: every engine's reference, today and twins, the
//! candidates, the budgets and the table it prints.

use super::{ERROR_FLOOR, Figures, largest};
use physics_server::{EngineKind, WorldConfig};

/// One engine's measurements.
#[derive(Debug, Clone)]
pub struct EngineAccuracy {
    /// The engine.
    pub engine: EngineKind,
    /// Its fine reference's figures ([`super::reference`]).
    pub reference: Figures,
    /// Its default world's figures ([`super::today`]).
    pub today: Figures,
    /// Today's [`super::twins`]: their names and figures.
    pub twins: Vec<(String, Figures)>,
}

/// The harness's answer.
#[derive(Debug, Clone)]
pub struct AccuracyReport {
    /// Gait names, in figure order.
    pub gaits: Vec<String>,
    /// Every engine measured, the default first.
    pub engines: Vec<EngineAccuracy>,
    /// Each further configuration under test: its name, configuration and figures.
    pub candidates: Vec<(String, WorldConfig, Figures)>,
}

impl AccuracyReport {
    /// Names of the error columns, in [`Figures::errors`] order.
    pub fn error_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.gaits.iter().map(|g| format!("{g} (m)")).collect();
        names.push("servo step t90 (s)".into());
        names.push("servo overshoot (rad)".into());
        names.push("servo tracking RMS (rad)".into());
        names
    }

    /// The floor of each error, in [`Figures::errors`] order.
    pub fn floors(&self) -> Vec<f64> {
        let mut floors = vec![ERROR_FLOOR[0]; self.gaits.len()];
        floors.extend([ERROR_FLOOR[1], ERROR_FLOOR[2], ERROR_FLOOR[2]]);
        floors
    }

    /// The measurements of `engine`, if it was measured.
    pub fn engine(&self, engine: EngineKind) -> Option<&EngineAccuracy> {
        self.engines.iter().find(|e| e.engine == engine)
    }

    /// The errors of `figures` against the fine reference of `against` (empty if that engine was
    /// not measured).
    pub fn errors(&self, figures: &Figures, against: EngineKind) -> Vec<f64> {
        self.engine(against)
            .map_or_else(Vec::new, |e| figures.errors(&e.reference))
    }

    /// The largest error of `engine`'s twins against its own reference, per figure.
    pub fn twin_spread(&self, engine: EngineKind) -> Vec<f64> {
        let Some(e) = self.engine(engine) else {
            return Vec::new();
        };
        let errors: Vec<Vec<f64>> = e
            .twins
            .iter()
            .map(|(_, f)| f.errors(&e.reference))
            .collect();
        largest(errors.iter().map(Vec::as_slice))
    }

    /// `engine`'s budget: per figure the largest error of its today and its twins against its own
    /// reference, at least the figure's floor.
    pub fn budget(&self, engine: EngineKind) -> Vec<f64> {
        let Some(e) = self.engine(engine) else {
            return Vec::new();
        };
        let today = e.today.errors(&e.reference);
        let floors = self.floors();
        let spread = self.twin_spread(engine);
        largest([today.as_slice(), floors.as_slice(), spread.as_slice()].into_iter())
    }

    /// Whether `figures` of a configuration of `engine` keep every error against that engine's
    /// reference within its budget.
    pub fn within_budget(&self, figures: &Figures, engine: EngineKind) -> bool {
        let budget = self.budget(engine);
        let errors = self.errors(figures, engine);
        !errors.is_empty() && errors.iter().zip(&budget).all(|(e, b)| e <= b)
    }

    /// Whether candidate `i` holds its engine's budget.
    pub fn candidate_within_budget(&self, i: usize) -> bool {
        self.candidates
            .get(i)
            .is_some_and(|(_, config, figures)| self.within_budget(figures, config.engine))
    }
}

impl std::fmt::Display for AccuracyReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names = self.error_names();
        writeln!(
            f,
            "fine references (each engine's today under far finer numerics); the distance is \
             between the two references' answers"
        )?;
        write!(f, "{:<28}", "figure")?;
        for e in &self.engines {
            write!(f, "{:>14}", e.engine.name())?;
        }
        let pair = (self.engines.len() == 2).then(|| (&self.engines[0], &self.engines[1]));
        if pair.is_some() {
            write!(f, "{:>14}", "distance")?;
        }
        writeln!(f)?;
        let values: Vec<Vec<f64>> = self
            .engines
            .iter()
            .map(|e| reference_values(&e.reference))
            .collect();
        let distance = pair.map(|(a, b)| a.reference.errors(&b.reference));
        for (row, name) in names.iter().enumerate() {
            write!(f, "{name:<28}")?;
            for v in &values {
                write!(f, "{:>14.4}", v[row])?;
            }
            if let Some(d) = &distance {
                write!(f, "{:>14.3e}", d[row])?;
            }
            writeln!(f)?;
        }
        for (k, e) in self.engines.iter().enumerate() {
            writeln!(f)?;
            self.engine_table(f, e)?;
            if k + 1 < self.engines.len() {
                writeln!(f)?;
            }
        }
        Ok(())
    }
}

impl AccuracyReport {
    /// One engine's table: its today against every reference, its twins, its candidates, its
    /// budget.
    fn engine_table(
        &self,
        f: &mut std::fmt::Formatter<'_>,
        e: &EngineAccuracy,
    ) -> std::fmt::Result {
        let engine = e.engine;
        let names = self.error_names();
        let budget = self.budget(engine);
        let spread = self.twin_spread(engine);
        let candidates: Vec<&(String, WorldConfig, Figures)> = self
            .candidates
            .iter()
            .filter(|(_, c, _)| c.engine == engine)
            .collect();
        writeln!(
            f,
            "{engine}: errors of today against each reference; budget = the largest error of \
             today and its {} twins ({}) against {engine}'s reference, floors {:?}",
            e.twins.len(),
            e.twins
                .iter()
                .map(|(n, _)| n.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            ERROR_FLOOR
        )?;
        write!(f, "{:<28}", "figure")?;
        for against in &self.engines {
            write!(f, "{:>16}", format!("vs {} ref", against.engine))?;
        }
        write!(f, "{:>16}", "twins, largest")?;
        // Each candidate's column as wide as its name, at least 16.
        let widths: Vec<usize> = candidates
            .iter()
            .map(|(name, ..)| (name.len() + 2).max(16))
            .collect();
        for ((name, ..), w) in candidates.iter().zip(&widths) {
            write!(f, "{name:>w$}")?;
        }
        writeln!(f, "{:>12}", "budget")?;
        let today_errors: Vec<Vec<f64>> = self
            .engines
            .iter()
            .map(|against| self.errors(&e.today, against.engine))
            .collect();
        let candidate_errors: Vec<Vec<f64>> = candidates
            .iter()
            .map(|(_, _, figures)| self.errors(figures, engine))
            .collect();
        for (row, name) in names.iter().enumerate() {
            write!(f, "{name:<28}")?;
            for errors in &today_errors {
                write!(f, "{:>16.3e}", errors[row])?;
            }
            write!(f, "{:>16.3e}", spread.get(row).copied().unwrap_or(f64::NAN))?;
            for (errors, w) in candidate_errors.iter().zip(&widths) {
                let mark = if errors[row] <= budget[row] { ' ' } else { '!' };
                write!(f, "{:>w$.3e}{mark}", errors[row], w = w - 1)?;
            }
            writeln!(f, "{:>12.3e}", budget[row])?;
        }
        let displacements = self.gaits.len();
        write!(f, "{:<28}", "total displacement error (m)")?;
        for errors in &today_errors {
            write!(f, "{:>16.4}", errors[..displacements].iter().sum::<f64>())?;
        }
        write!(f, "{:>16}", "")?;
        for (errors, w) in candidate_errors.iter().zip(&widths) {
            write!(f, "{:>w$.4}", errors[..displacements].iter().sum::<f64>())?;
        }
        writeln!(f)?;
        let first = self.engines.first().map_or(1.0, |e| e.today.wall);
        let default = self.engines.first().map_or(engine, |e| e.engine);
        write!(
            f,
            "{:<28}{:>16.3}",
            format!("replay wall / {default} today"),
            e.today.wall / first
        )?;
        write!(f, "{:>w$}", "", w = 16 * self.engines.len())?;
        for ((_, _, figures), w) in candidates.iter().zip(&widths) {
            write!(f, "{:>w$.3}", figures.wall / first)?;
        }
        if candidates.is_empty() {
            return Ok(());
        }
        writeln!(f)?;
        write!(f, "{:<28}", "within budget (no '!')")?;
        write!(f, "{:>w$}", "", w = 16 * (self.engines.len() + 1))?;
        for ((_, _, figures), w) in candidates.iter().zip(&widths) {
            let within = self.within_budget(figures, engine);
            write!(f, "{:>w$}", if within { "yes" } else { "no" })?;
        }
        Ok(())
    }
}

/// The reference's figure per row of [`AccuracyReport::error_names`]: the displacement's length.
fn reference_values(reference: &Figures) -> Vec<f64> {
    let mut values: Vec<f64> = reference
        .displacements
        .iter()
        .map(|d| d[0].hypot(d[1]))
        .collect();
    values.extend([
        reference.step_t90,
        reference.step_overshoot,
        reference.tracking_rms,
    ]);
    values
}
