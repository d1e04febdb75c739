//! The phases Powell chose under a link, against the same start and seed without latency, and
//! their figures (docs/links.md, "Online optimisation under the link"):
//! - `powell_phi_shift.svg`/`.png`: the mean phi shift against latency, a line per policy and
//!   start, beside the shift that would compensate the latency's lag exactly,
//!   -(lag(latency) - lag(0)) ([`super::lines::predicted_lag`]);
//! - `powell_speed.svg`/`.png`: the speed before and after against latency;
//! - `powell_phi_genes-<policy>-<start>.svg`/`.png`: heatmaps of every phase gene's shift over
//!   latency (mean over seeds);
//! - `powell_speed_after.svg`/`.png`: a heatmap of the speed after over policy and start x latency;
//! - [`report`]: the report's section on the optimisation runs, the same figures as a table.

use super::heatmap::Heatmap;
use super::powell::{PowellResult, phase_genes};
use super::sweep::{Sweep, SweepError};
use crate::plot::{Plot, Series};
use protocol::clock::ParentState;
use std::path::Path;

use crate::plot::LINE_COLORS as COLORS;

/// The run of the same policy, start and seed as `run` at the reference latency `reference` ms.
pub fn reference_of<'a>(
    results: &'a [PowellResult],
    run: &PowellResult,
    reference: f64,
) -> Option<&'a PowellResult> {
    results.iter().find(|z| {
        z.policy == run.policy
            && z.start == run.start
            && z.seed == run.seed
            && z.latency == reference
    })
}

/// Every phase gene's phi minus the reference's, each wrapped to (-pi, pi], rad; `None` when
/// either run has no best gait (or they differ in genes).
pub fn gene_shifts(run: &PowellResult, reference: &PowellResult) -> Option<Vec<f64>> {
    if run.phases.is_empty() || run.phases.len() != reference.phases.len() {
        return None;
    }
    Some(
        run.phases
            .iter()
            .zip(&reference.phases)
            .map(|(a, b)| super::metrics::wrap(a - b))
            .collect(),
    )
}

/// The mean of `values`, `None` if empty.
fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values
        .into_iter()
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// The runs of `policy` from `start` at `latency` ms.
fn runs_at<'a>(
    results: &'a [PowellResult],
    policy: ParentState,
    start: &'a str,
    latency: f64,
) -> impl Iterator<Item = &'a PowellResult> + 'a {
    results
        .iter()
        .filter(move |r| r.policy == policy && r.start == start && r.latency == latency)
}

/// Per phase gene, the mean over seeds of its shift against the reference latency, rad; `None`
/// for a gene when no seed has both runs.
pub fn mean_gene_shifts(
    results: &[PowellResult],
    policy: ParentState,
    start: &str,
    latency: f64,
    reference: f64,
) -> Vec<Option<f64>> {
    let shifts: Vec<Vec<f64>> = runs_at(results, policy, start, latency)
        .filter_map(|r| gene_shifts(r, reference_of(results, r, reference)?))
        .collect();
    let genes = shifts.iter().map(Vec::len).max().unwrap_or(0);
    (0..genes)
        .map(|g| mean(shifts.iter().filter_map(|s| s.get(g).copied())))
        .collect()
}

/// The mean over seeds and phase genes of the shift against the reference latency, rad (the
/// report's "phi shift").
pub fn mean_shift(
    results: &[PowellResult],
    policy: ParentState,
    start: &str,
    latency: f64,
    reference: f64,
) -> Option<f64> {
    mean(
        runs_at(results, policy, start, latency)
            .filter_map(|r| gene_shifts(r, reference_of(results, r, reference)?))
            .flatten(),
    )
}

/// The shift of phi that would keep every coupling's walked phase difference as it is at the
/// reference latency, rad: -(lag(latency) - lag(reference)).
pub fn compensating_shift(policy: ParentState, latency: f64, reference: f64) -> f64 {
    // 0 - x, not -x: no shift is +0, not -0.
    0.0 - (super::lines::predicted_lag(policy, latency)
        - super::lines::predicted_lag(policy, reference))
}

fn write_error(e: crate::plot::PlotError) -> SweepError {
    SweepError::Write {
        path: e.path,
        message: e.message,
    }
}

/// The latencies of the `[powell]` section, sorted, and its reference (the first as written).
fn latencies(sweep: &Sweep) -> Option<(Vec<f64>, f64)> {
    let spec = sweep.file.powell.as_ref()?;
    let mut sorted = spec.latency.clone();
    sorted.sort_by(f64::total_cmp);
    Some((sorted, *spec.latency.first()?))
}

fn start_names(sweep: &Sweep) -> Vec<&'static str> {
    sweep.file.powell.as_ref().map_or(Vec::new(), |s| {
        s.starts
            .iter()
            .map(|&st| match st {
                protocol::scenario::OptimizerStart::Robot => "robot",
                protocol::scenario::OptimizerStart::Random => "random",
            })
            .collect()
    })
}

/// Writes every figure of the module doc into `dir`.
pub fn write_plots(sweep: &Sweep, results: &[PowellResult], dir: &Path) -> Result<(), SweepError> {
    let Some((lat, reference)) = latencies(sweep) else {
        return Ok(());
    };
    let starts = start_names(sweep);
    let policies = &sweep.file.policies;
    let mut shift = Vec::new();
    let mut speed = Vec::new();
    let mut color = COLORS.iter().cycle();
    for &policy in policies {
        let c0 = COLORS[policies.iter().position(|&p| p == policy).unwrap_or(0) % COLORS.len()];
        if policy != ParentState::ExtrapolateSynced || policies.len() == 1 {
            shift.push(Series {
                name: format!("{policy}: compensating shift"),
                color: (c0.0 / 2 + 120, c0.1 / 2 + 120, c0.2 / 2 + 120),
                points: lat
                    .iter()
                    .map(|&l| (l, compensating_shift(policy, l, reference)))
                    .collect(),
                width: 1,
            });
        }
        for &start in &starts {
            let &c = color.next().unwrap_or(&COLORS[0]);
            shift.push(Series {
                name: format!("{policy}, {start} start"),
                color: c,
                points: lat
                    .iter()
                    .filter_map(|&l| Some((l, mean_shift(results, policy, start, l, reference)?)))
                    .collect(),
                width: 2,
            });
            let at = |l: f64, f: fn(&PowellResult) -> f64| {
                Some((l, mean(runs_at(results, policy, start, l).map(f))?))
            };
            speed.push(Series {
                name: format!("{policy}, {start} start: after"),
                color: c,
                points: lat
                    .iter()
                    .filter_map(|&l| at(l, |r| r.speed_after))
                    .collect(),
                width: 2,
            });
            speed.push(Series {
                name: format!("{policy}, {start} start: before"),
                color: (c.0 / 2 + 120, c.1 / 2 + 120, c.2 / 2 + 120),
                points: lat
                    .iter()
                    .filter_map(|&l| at(l, |r| r.initial_speed))
                    .collect(),
                width: 1,
            });
        }
    }
    let name = &sweep.robot.name;
    Plot {
        title: format!(
            "{name}: phi chosen by Powell minus phi without latency (mean over genes, seeds)"
        ),
        x: "latency per link (ms)".into(),
        y: "phi shift (rad)".into(),
        series: shift,
        references: vec![(0.0, (160, 160, 160))],
    }
    .write(dir, "powell_phi_shift")
    .map_err(write_error)?;
    Plot {
        title: format!("{name}: speed before and after Powell (mean over seeds)"),
        x: "latency per link (ms)".into(),
        y: "speed (m/s)".into(),
        series: speed,
        references: Vec::new(),
    }
    .write(dir, "powell_speed")
    .map_err(write_error)?;
    let ticks: Vec<String> = lat.iter().map(|l| format!("{l} ms")).collect();
    let genes = phase_genes(sweep);
    let mut rows = Vec::new();
    let mut values = Vec::new();
    for &policy in policies {
        for &start in &starts {
            Heatmap {
                title: format!("{name}, {policy}, {start} start: phi shift per gene (rad)"),
                x_label: "latency per link".into(),
                y_label: "phase gene (first module)".into(),
                x_ticks: ticks.clone(),
                y_ticks: genes.clone(),
                values: (0..genes.len())
                    .map(|g| {
                        lat.iter()
                            .map(|&l| {
                                mean_gene_shifts(results, policy, start, l, reference)
                                    .get(g)
                                    .copied()
                                    .flatten()
                            })
                            .collect()
                    })
                    .collect(),
                decimals: 2,
                reference: None,
            }
            .write(dir, &format!("powell_phi_genes-{policy}-{start}"))
            .map_err(write_error)?;
            rows.push(format!("{policy}, {start}"));
            values.push(
                lat.iter()
                    .map(|&l| mean(runs_at(results, policy, start, l).map(|r| r.speed_after)))
                    .collect(),
            );
        }
    }
    Heatmap {
        title: format!("{name}: speed after Powell (m/s, mean over seeds)"),
        x_label: "latency per link".into(),
        y_label: "policy, start".into(),
        x_ticks: ticks,
        y_ticks: rows,
        values,
        decimals: 3,
        reference: None,
    }
    .write(dir, "powell_speed_after")
    .map_err(write_error)
}

/// The report's section on the optimisation runs (Markdown).
pub fn report(sweep: &Sweep, results: &[PowellResult]) -> String {
    use std::fmt::Write as _;
    let Some(spec) = &sweep.file.powell else {
        return String::new();
    };
    let reference = spec.latency[0];
    let mut md = format!(
        "\n## Online optimisation under the link\n\nPowell's method for {} simulated minutes \
         per run (symmetric vector), seeds {:?}, loss {}. \"phi shift\" is the mean over the \
         phase genes and seeds of the best gait's phi minus the phi of the same start and seed \
         at {reference} ms; if Powell compensated the latency's lag exactly it would be the \
         compensating shift, -(lag(latency) - lag({reference} ms)) (docs/model.md). Every run, \
         every gene: `powell.csv`; figures: `powell_phi_shift`, `powell_speed`, \
         `powell_speed_after`, `powell_phi_genes-*`.\n",
        spec.minutes, spec.seeds, spec.loss
    );
    for &policy in &sweep.file.policies {
        for &start in &spec.starts {
            let name = super::powell::start_name(start);
            let _ = write!(
                md,
                "\n{policy}, from the {} start:\n\n| latency (ms) | speed before (m/s) | \
                 speed after (m/s) | evaluations | iterations | phi shift (rad) | compensating \
                 shift (rad) |\n|---|---|---|---|---|---|---|\n",
                if name == "robot" {
                    "robot file's"
                } else {
                    "random"
                }
            );
            for &latency in &spec.latency {
                let these: Vec<&PowellResult> = results
                    .iter()
                    .filter(|r| r.policy == policy && r.start == name && r.latency == latency)
                    .collect();
                let n = these.len().max(1) as f64;
                let before = these.iter().map(|r| r.initial_speed).sum::<f64>() / n;
                let after = these.iter().map(|r| r.speed_after).sum::<f64>() / n;
                let evaluations = these.iter().map(|r| r.evaluations as f64).sum::<f64>() / n;
                let iterations = these.iter().map(|r| r.iterations as f64).sum::<f64>() / n;
                let shift = mean_shift(results, policy, name, latency, reference)
                    .map_or("-".to_string(), |s| format!("{s:+.3}"));
                let predicted = compensating_shift(policy, latency, reference);
                let _ = writeln!(
                    md,
                    "| {latency} | {before:.4} | {after:.4} | {evaluations:.1} | {iterations:.1} \
                     | {shift} | {predicted:+.3} |"
                );
            }
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn result(latency: f64, seed: u64, phases: Vec<f64>) -> PowellResult {
        PowellResult {
            policy: ParentState::Hold,
            latency,
            start: "robot".into(),
            seed,
            initial_speed: 0.1,
            speed_after: 0.12,
            phases,
            evaluations: 10,
            iterations: 1,
        }
    }

    #[test]
    fn the_phi_shift_is_each_gene_s_wrapped_difference_from_the_same_seed_without_latency() {
        let results = vec![
            result(0.0, 1, vec![3.0, -3.0]),
            result(0.0, 2, vec![0.0, 0.0]),
            result(150.0, 1, vec![2.5, 3.0]),
            result(150.0, 2, vec![-0.3, -0.1]),
        ];
        let genes = mean_gene_shifts(&results, ParentState::Hold, "robot", 150.0, 0.0);
        // Seed 1: -0.5 and 6 - 2 pi (wrapped); seed 2: -0.3 and -0.1.
        let second = ((6.0 - 2.0 * PI) - 0.1) / 2.0;
        assert!((genes[0].unwrap() - (-0.4)).abs() < 1e-12);
        assert!((genes[1].unwrap() - second).abs() < 1e-12);
        let all = mean_shift(&results, ParentState::Hold, "robot", 150.0, 0.0).unwrap();
        assert!((all - (-0.4 + second) / 2.0).abs() < 1e-12);
        assert_eq!(
            mean_shift(&results, ParentState::Hold, "random", 150.0, 0.0),
            None
        );
    }

    #[test]
    fn compensating_hold_s_lag_at_150_ms_shifts_phi_back_by_omega_times_the_extra_delay() {
        // 150 ms is 15 more ticks of delay at arrival than the plain bus's one.
        let shift = compensating_shift(ParentState::Hold, 150.0, 0.0);
        assert!((shift + PI * 0.15).abs() < 1e-12);
        assert_eq!(
            compensating_shift(ParentState::ExtrapolateSynced, 300.0, 0.0),
            0.0
        );
    }
}
