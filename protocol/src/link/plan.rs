//! Which [`LinkSpec`] every directed link of a run has, and each link's seeded generator.

use super::{Link, LinkSpec, link_seed};
use crate::names::Sender;
use crate::robot::ModuleIndex;
use std::collections::BTreeMap;

/// One end of a directed link: a module or the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Endpoint {
    /// The module with this index.
    Module(ModuleIndex),
    /// The master.
    Master,
}

impl Endpoint {
    /// The id that seeds the link ([`link_seed`]): the module index, or the master's sender id.
    pub fn id(self) -> u32 {
        match self {
            Endpoint::Module(i) => i as u32,
            Endpoint::Master => Sender::Master.wire(),
        }
    }
}

/// Every directed link's spec in one run: a default and per-link overrides, and the run seed
/// every link's generator derives from. The default plan is the plain bus.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkPlan {
    /// Seed of the run ([`link_seed`] mixes it with the link's ends).
    pub run_seed: u64,
    /// Spec of every link without an override.
    pub default: LinkSpec,
    /// Specs of single directed links (from, to).
    pub overrides: BTreeMap<(Endpoint, Endpoint), LinkSpec>,
}

impl LinkPlan {
    /// The plain bus (every link perfect) in a run with seed `run_seed`.
    pub fn plain(run_seed: u64) -> LinkPlan {
        LinkPlan {
            run_seed,
            ..LinkPlan::default()
        }
    }

    /// Every link with `spec`.
    pub fn uniform(spec: LinkSpec, run_seed: u64) -> LinkPlan {
        LinkPlan {
            run_seed,
            default: spec,
            overrides: BTreeMap::new(),
        }
    }

    /// The spec of the directed link `from -> to`.
    pub fn spec(&self, from: Endpoint, to: Endpoint) -> LinkSpec {
        self.overrides
            .get(&(from, to))
            .copied()
            .unwrap_or(self.default)
    }

    /// The directed link `from -> to` with its own generator, seeded from the run seed.
    pub fn link(&self, from: Endpoint, to: Endpoint) -> Link {
        Link::new(
            self.spec(from, to),
            link_seed(self.run_seed, from.id(), to.id()),
        )
    }

    /// Whether every link is the plain bus.
    pub fn is_plain(&self) -> bool {
        self.default == LinkSpec::default()
            && self.overrides.values().all(|s| *s == LinkSpec::default())
    }
}
