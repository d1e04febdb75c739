//! The MuJoCo engine: a placeholder until the engine itself lands (its own module replaces this
//! file): MuJoCo is not listed as built in, and a world asking for it stops with the error that
//! says how to get it.

use super::AnyEngine;
use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::Layout;

/// Whether this module is the engine (the placeholder is not: `crate::engines_built_in` then
/// leaves MuJoCo out).
pub(crate) const BUILT_IN: bool = false;

/// Builds the MuJoCo engine on `layout`.
pub(crate) fn build(_layout: &Layout, config: &WorldConfig) -> Result<AnyEngine, BuildError> {
    Err(BuildError::EngineMissing {
        engine: config.engine,
    })
}

/// MuJoCo's fine reference (`crate::engine::fine_reference`).
pub(crate) fn fine_reference() -> WorldConfig {
    WorldConfig {
        engine: protocol::scenario::EngineKind::Mujoco,
        ..WorldConfig::default()
    }
}
