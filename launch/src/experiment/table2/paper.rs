//! The paper's Table II (Marbach & Ijspeert 2005, 10 runs per row, simulated minutes).
//!
//! The PDF extraction kept every standard deviation but only some means: the speeds (from the
//! text of Section VI), 44 minutes for the random start and "one hour" for the evolved gait. The
//! other means are unknown here and the table says so.

use super::spec::Row;

/// One cell of the paper's table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCell {
    /// The mean over 10 runs, if the extraction kept it.
    pub mean: Option<f64>,
    /// The standard deviation over 10 runs.
    pub std: f64,
    /// Whether the mean is the text's round figure ("one hour").
    pub approximate: bool,
}

const fn cell(mean: f64, std: f64) -> PaperCell {
    PaperCell {
        mean: Some(mean),
        std,
        approximate: false,
    }
}

const fn unknown(std: f64) -> PaperCell {
    PaperCell {
        mean: None,
        std,
        approximate: false,
    }
}

/// The paper's row, in the order of [`super::table::QUANTITIES`]: initial speed (m/s), speed
/// after Powell (m/s), time (minutes), fitness evaluations, Powell iterations.
pub fn paper_row(row: Row) -> [PaperCell; 5] {
    match row {
        Row::Random => [
            cell(0.14, 0.08),
            cell(0.38, 0.07),
            cell(44.0, 19.13),
            unknown(100.55),
            unknown(1.26),
        ],
        Row::Evolved => [
            cell(0.37, 0.03),
            cell(0.44, 0.03),
            PaperCell {
                approximate: true,
                ..cell(60.0, 20.68)
            },
            unknown(124.28),
            unknown(1.12),
        ],
        Row::Failure => [
            cell(0.22, 0.06),
            cell(0.38, 0.08),
            unknown(40.39),
            unknown(219.82),
            unknown(2.06),
        ],
    }
}
