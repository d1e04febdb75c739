//! One cell of the link sweep's grid: its policy, clock error, loss model, loss and latency, and
//! the link spec every link of its runs gets.

use super::sweep::Variant;
use protocol::clock::ParentState;
use protocol::link::{GilbertElliott, LinkSpec};

/// One cell of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Parent-state policy.
    pub policy: ParentState,
    /// Clock error bound, ppm.
    pub ppm: f64,
    /// Loss model.
    pub variant: Variant,
    /// Mean burst length of the bursty variant, messages (1 for independent loss).
    pub burst_length: f64,
    /// Latency, ms.
    pub latency: f64,
    /// Long-run loss rate.
    pub loss: f64,
    /// Every link's spec.
    pub spec: LinkSpec,
}

impl Cell {
    /// The loss model as written in tables and names: `independent` or `bursty<length>`.
    pub fn model(&self) -> String {
        match self.variant {
            Variant::Independent => "independent".into(),
            Variant::Bursty => format!("bursty{}", self.burst_length),
        }
    }

    /// A file-safe name of the cell:
    /// `<policy>-ppm<ppm>-<model>-latency<ms>ms-loss<rate>`.
    pub fn name(&self) -> String {
        format!(
            "{}-ppm{}-{}-latency{}ms-loss{}",
            self.policy,
            self.ppm,
            self.model(),
            self.latency,
            self.loss
        )
    }

    /// Whether `other` is in the same panel of the report and the plots (same policy, clock
    /// error and loss model).
    pub fn same_panel(&self, other: &Cell) -> bool {
        self.policy == other.policy
            && self.ppm == other.ppm
            && self.variant == other.variant
            && self.burst_length == other.burst_length
    }
}

/// The link spec of a cell.
pub fn cell_spec(variant: Variant, latency: f64, jitter: f64, loss: f64, burst: f64) -> LinkSpec {
    let base = LinkSpec {
        latency,
        jitter,
        ..LinkSpec::default()
    };
    match variant {
        Variant::Independent => LinkSpec { loss, ..base },
        Variant::Bursty if loss > 0.0 => {
            let r = 1.0 / burst;
            LinkSpec {
                burst: Some(GilbertElliott {
                    p: (loss * r / (1.0 - loss)).min(1.0),
                    r,
                    loss_good: 0.0,
                    loss_bad: 1.0,
                }),
                ..base
            }
        }
        Variant::Bursty => base,
    }
}
