//! Module failures: which modules are dead, how the CPG is re-routed around them, and the fault
//! schedule a scenario asks for (the paper's module-failure experiment, with real process deaths).
//!
//! A failed module's oscillator is gone and it relays nothing. Each live module listens to its
//! nearest live ancestor in the docking tree ([`delivery_parent`]) and couples to the nearest live
//! ancestor that runs an oscillator ([`coupling_source`]): the children of a dead module are
//! re-routed past it. Every process computes this from the same [`FailedSet`], which the master
//! broadcasts as the topology.

mod schedule;

pub use schedule::{ChaosSpec, DeadServo, FaultSchedule, FaultsSpec, KillSpec};

use crate::robot::{MAX_MODULES, ModuleIndex, Robot};
use serde::{Deserialize, Serialize};

/// The set of failed modules (at most [`MAX_MODULES`]), as a bit set that fits a bus message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
pub struct FailedSet(pub [u64; 2]);

const _: () = assert!(MAX_MODULES <= 128);

impl FailedSet {
    /// No module failed.
    pub const NONE: FailedSet = FailedSet([0, 0]);

    /// Whether `module` failed.
    pub fn contains(&self, module: ModuleIndex) -> bool {
        module < 128 && self.0[module / 64] & (1 << (module % 64)) != 0
    }

    /// Marks `module` failed (ignored beyond [`MAX_MODULES`]).
    pub fn insert(&mut self, module: ModuleIndex) {
        if module < 128 {
            self.0[module / 64] |= 1 << (module % 64);
        }
    }

    /// Marks `module` alive again.
    pub fn remove(&mut self, module: ModuleIndex) {
        if module < 128 {
            self.0[module / 64] &= !(1 << (module % 64));
        }
    }

    /// Whether no module failed.
    pub fn is_empty(&self) -> bool {
        self.0 == [0, 0]
    }

    /// Number of failed modules.
    pub fn len(&self) -> usize {
        (self.0[0].count_ones() + self.0[1].count_ones()) as usize
    }

    /// The failed modules, in index order.
    pub fn iter(&self) -> impl Iterator<Item = ModuleIndex> + '_ {
        (0..128).filter(|&m| self.contains(m))
    }
}

/// The nearest live ancestor of `module` in the docking tree: whom it listens to (`None` for the
/// root, or when every ancestor failed).
pub fn delivery_parent(
    robot: &Robot,
    module: ModuleIndex,
    failed: FailedSet,
) -> Option<ModuleIndex> {
    let mut at = robot.modules.get(module)?.parent()?;
    loop {
        if !failed.contains(at) {
            return Some(at);
        }
        at = robot.modules[at].parent()?;
    }
}

/// The nearest live ancestor of `module` that runs an oscillator: whose phase it locks to.
pub fn coupling_source(
    robot: &Robot,
    module: ModuleIndex,
    failed: FailedSet,
) -> Option<ModuleIndex> {
    let mut at = delivery_parent(robot, module, failed)?;
    loop {
        if robot.modules[at].has_oscillator() {
            return Some(at);
        }
        at = delivery_parent(robot, at, failed)?;
    }
}

#[cfg(test)]
mod tests;
