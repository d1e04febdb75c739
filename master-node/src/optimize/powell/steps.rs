//! The transitions of Powell's state machine: NR's `powell` loop, cut at every evaluation.
//!
//! Every transition leaves `phase` and `ask` consistent: either a point to evaluate, or finished.

use super::events::{Evaluation, PowellEvent};
use super::{Phase, Powell, PowellAsk, PowellTellError, Reevaluation};
use crate::optimize::bounds::line_interval;
use crate::optimize::line::{LineAsk, LineConfig, LineMinimum, LineSearch, LineTellError};

/// How a line search went, for the record.
#[derive(Debug, Clone, Copy)]
struct LineOutcome {
    /// Where it ended, in units of its direction.
    t: f64,
    evaluations: usize,
    converged: bool,
}

impl Powell {
    /// Handles a told value `f` (already in the minimised sense).
    pub(super) fn on_value(
        &mut self,
        f: f64,
        events: &mut Vec<PowellEvent>,
    ) -> Result<(), PowellTellError> {
        let PowellAsk::Evaluate(asked) = &self.ask else {
            return Err(PowellTellError::Finished);
        };
        let asked = asked.clone();
        if let Phase::Line { search, .. } = &mut self.phase {
            search.tell(f).map_err(|e| match e {
                LineTellError::Finished => PowellTellError::Finished,
                LineTellError::NotFinite(x) => PowellTellError::NotFinite(x),
            })?;
        }
        // Nothing below fails.
        self.evaluations += 1;
        events.push(PowellEvent::Evaluated(Evaluation {
            index: self.evaluations,
            iteration: self.iteration,
            stage: self.stage(),
            point: asked,
            value: self.reported(f),
        }));
        let phase = std::mem::replace(&mut self.phase, Phase::Start);
        match phase {
            Phase::Start => {
                self.value = f;
                self.history = vec![f];
                self.iteration_start = self.point.clone();
                self.begin_iteration(events);
            }
            Phase::Line {
                line,
                direction,
                search,
            } => self.continue_line(line, direction, search, events),
            Phase::Reevaluate {
                line,
                direction,
                t,
                evaluations,
                converged,
            } => {
                self.record_reevaluation(f);
                let outcome = LineOutcome {
                    t,
                    evaluations,
                    converged,
                };
                self.after_line(line, direction, outcome, events);
            }
            Phase::Extrapolate { direction } => self.after_extrapolation(f, direction, events),
            Phase::Finished { converged } => self.phase = Phase::Finished { converged },
        }
        Ok(())
    }

    /// Starts iteration `iteration + 1` from the current point (NR: `fp = fret; ibig = 0; del = 0`).
    fn begin_iteration(&mut self, events: &mut Vec<PowellEvent>) {
        self.iteration += 1;
        self.f_iteration_start = self.value;
        self.largest_decrease = 0.0;
        self.largest_line = None;
        self.f_extrapolated = None;
        match self.directions.first().cloned() {
            Some(direction) => self.start_line(0, direction, events),
            // Only an inconsistent checkpoint has no directions.
            None => self.finish(false, events),
        }
    }

    /// Starts the line minimisation `line` along `direction` from the current point, whose value
    /// is known. Step and tolerance are scaled so that they are Euclidean lengths.
    fn start_line(&mut self, line: usize, direction: Vec<f64>, events: &mut Vec<PowellEvent>) {
        self.f_line_start = self.value;
        let norm = direction.iter().map(|d| d * d).sum::<f64>().sqrt();
        let config = LineConfig {
            initial_step: self.config.line.initial_step / norm,
            tolerance: self.config.line.tolerance / norm,
            max_evaluations: self.config.line.max_evaluations,
        };
        let bounds = line_interval(&self.point, &direction, &self.bounds);
        match LineSearch::with_origin_value(0.0, self.value, config, bounds) {
            Ok(search) => self.continue_line(line, direction, search, events),
            // Only a degenerate direction (zero, or so long that the tolerance underflows) gets
            // here: the line is skipped as if it had not moved.
            Err(_) => {
                let skipped = LineMinimum {
                    x_min: 0.0,
                    f_min: self.value,
                    evaluations: 0,
                    converged: false,
                };
                self.end_line(line, direction, skipped, events);
            }
        }
    }

    /// Asks the line search's next point, or ends the line.
    fn continue_line(
        &mut self,
        line: usize,
        direction: Vec<f64>,
        search: LineSearch,
        events: &mut Vec<PowellEvent>,
    ) {
        match search.next() {
            LineAsk::Evaluate(t) => {
                self.ask = PowellAsk::Evaluate(self.along(&direction, t));
                self.phase = Phase::Line {
                    line,
                    direction,
                    search,
                };
            }
            LineAsk::Done(minimum) => self.end_line(line, direction, minimum, events),
        }
    }

    /// NR `linmin`'s end: move to the line's minimum. A line that did not move is followed by a
    /// re-evaluation of the point when that is enabled.
    fn end_line(
        &mut self,
        line: usize,
        direction: Vec<f64>,
        minimum: LineMinimum,
        events: &mut Vec<PowellEvent>,
    ) {
        let moved = minimum.x_min != 0.0;
        if moved {
            self.point = self.along(&direction, minimum.x_min);
            self.value = minimum.f_min;
            self.history = vec![minimum.f_min];
        } else if let Reevaluation::Mean { .. } = self.config.reevaluation {
            self.ask = PowellAsk::Evaluate(self.point.clone());
            self.phase = Phase::Reevaluate {
                line,
                direction,
                t: minimum.x_min,
                evaluations: minimum.evaluations,
                converged: minimum.converged,
            };
            return;
        }
        let outcome = LineOutcome {
            t: minimum.x_min,
            evaluations: minimum.evaluations,
            converged: minimum.converged,
        };
        self.after_line(line, direction, outcome, events);
    }

    /// The current point's value becomes the mean of its latest `window` evaluations.
    fn record_reevaluation(&mut self, f: f64) {
        self.history.push(f);
        if let Reevaluation::Mean { window } = self.config.reevaluation {
            let excess = self.history.len().saturating_sub(window);
            self.history.drain(..excess);
        }
        self.value = self.history.iter().sum::<f64>() / self.history.len() as f64;
    }

    /// After a line: keep track of the largest decrease, go on with the next line, or, after the
    /// line along `p_N - p_0`, update the direction set.
    fn after_line(
        &mut self,
        line: usize,
        direction: Vec<f64>,
        outcome: LineOutcome,
        events: &mut Vec<PowellEvent>,
    ) {
        events.push(PowellEvent::LineEnd {
            iteration: self.iteration,
            line,
            moved: outcome.t != 0.0,
            evaluations: outcome.evaluations,
            converged: outcome.converged,
            point: self.point.clone(),
            value: self.reported(self.value),
        });
        let n = self.directions.len();
        if line < n {
            let decrease = self.f_line_start - self.value;
            if decrease > self.largest_decrease {
                self.largest_decrease = decrease;
                self.largest_line = Some(line);
            }
            match self.directions.get(line + 1).cloned() {
                Some(next) => self.start_line(line + 1, next, events),
                None => self.end_of_lines(events),
            }
            return;
        }
        // The line along p_N - p_0: NR stores its displacement (xit *= xmin). If it did not move,
        // p_N - p_0 itself is kept rather than a zero vector.
        let new = if outcome.t != 0.0 {
            direction.iter().map(|d| d * outcome.t).collect()
        } else {
            direction
        };
        let replaced = self.largest_line.filter(|&big| big < n);
        if let Some(big) = replaced {
            // NR: xi[ibig] = xi[n]; xi[n] = xit.
            self.directions.swap(big, n - 1);
            self.directions[n - 1] = new;
        }
        self.end_iteration(replaced, events);
        self.begin_iteration(events);
    }

    /// After the N lines of an iteration: test convergence, then evaluate `2 p_N - p_0`.
    fn end_of_lines(&mut self, events: &mut Vec<PowellEvent>) {
        let (fp, fret) = (self.f_iteration_start, self.value);
        // NR's test. On a deterministic function an iteration never ends worse than it started;
        // on a measured one it can (re-evaluation found the current point slower than it seemed).
        // A worse iteration is noise, not convergence: it does not stop the method (the iteration
        // limit still does).
        let decrease = fp - fret;
        if decrease >= 0.0
            && 2.0 * decrease <= self.config.ftol * (fp.abs() + fret.abs()) + self.config.ftol_abs
        {
            self.end_iteration(None, events);
            self.finish(true, events);
            return;
        }
        if self.iteration >= self.config.max_iterations {
            self.end_iteration(None, events);
            self.finish(false, events);
            return;
        }
        let direction: Vec<f64> = self
            .point
            .iter()
            .zip(&self.iteration_start)
            .map(|(p, p0)| p - p0)
            .collect();
        // The next iteration's p_0 is p_N (NR: pt = p before the extra line minimisation).
        self.iteration_start = self.point.clone();
        if direction.iter().all(|&d| d == 0.0) {
            self.end_iteration(None, events);
            self.begin_iteration(events);
            return;
        }
        self.ask = PowellAsk::Evaluate(self.along(&direction, 1.0));
        self.phase = Phase::Extrapolate { direction };
    }

    /// NR's test on `f_E`: minimise along `p_N - p_0` and replace a direction, or keep the set.
    fn after_extrapolation(&mut self, fe: f64, direction: Vec<f64>, events: &mut Vec<PowellEvent>) {
        self.f_extrapolated = Some(fe);
        let (fp, fret, del) = (self.f_iteration_start, self.value, self.largest_decrease);
        if fe < fp {
            let t =
                2.0 * (fp - 2.0 * fret + fe) * (fp - fret - del).powi(2) - del * (fp - fe).powi(2);
            if t < 0.0 && self.largest_line.is_some() {
                let n = self.directions.len();
                self.start_line(n, direction, events);
                return;
            }
        }
        self.end_iteration(None, events);
        self.begin_iteration(events);
    }

    fn end_iteration(&mut self, replaced: Option<usize>, events: &mut Vec<PowellEvent>) {
        events.push(PowellEvent::IterationEnd {
            iteration: self.iteration,
            value_start: self.reported(self.f_iteration_start),
            value_end: self.reported(self.value),
            extrapolated: self.f_extrapolated.map(|f| self.reported(f)),
            replaced,
            directions: self.directions.clone(),
        });
    }

    fn finish(&mut self, converged: bool, events: &mut Vec<PowellEvent>) {
        let value = self.reported(self.value);
        self.phase = Phase::Finished { converged };
        self.ask = PowellAsk::Done {
            point: self.point.clone(),
            value,
            converged,
            iterations: self.iteration,
            evaluations: self.evaluations,
        };
        events.push(PowellEvent::Finished {
            converged,
            iterations: self.iteration,
            point: self.point.clone(),
            value,
        });
    }

    /// `p + t u`, clamped into interval bounds.
    fn along(&self, direction: &[f64], t: f64) -> Vec<f64> {
        self.point
            .iter()
            .zip(direction)
            .zip(&self.bounds)
            .map(|((p, d), bound)| bound.clamp(p + t * d))
            .collect()
    }
}
