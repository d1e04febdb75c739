//! Why a robot world could not be built.

/// A robot or a configuration that cannot be simulated. Every variant names its culprit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A [`crate::WorldConfig`] value is out of range.
    #[error("bad world configuration: `{field}`: {reason}")]
    Config {
        /// The field, as spelled in [`crate::WorldConfig`] (`servo.` prefix for servo fields).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The configuration asks for an engine this binary was built without.
    #[error("this binary has no {engine} engine: {}", how_to_get(*engine))]
    EngineMissing {
        /// The engine asked for.
        engine: protocol::scenario::EngineKind,
    },
    /// The robot has no modules.
    #[error("robot `{robot}` has no modules")]
    Empty {
        /// The robot's name.
        robot: String,
    },
    /// A module's dock refers to a module that is not built before it.
    #[error(
        "robot `{robot}`: module `{module}` is docked on module #{parent}, which does not come before it"
    )]
    BadParent {
        /// The robot's name.
        robot: String,
        /// The module's id.
        module: String,
        /// The index its dock names.
        parent: usize,
    },
    /// A module's initial joint angle is outside the hinge range.
    #[error(
        "robot `{robot}`: module `{module}` starts at {angle} rad, outside the hinge range +-{limit} rad"
    )]
    AngleOutOfRange {
        /// The robot's name.
        robot: String,
        /// The module's id.
        module: String,
        /// Its initial angle, rad.
        angle: f64,
        /// The hinge limit, rad.
        limit: f64,
    },
    /// Two parts of the robot overlap in the initial pose (by more than twice the collision
    /// shrink), so the configuration cannot be assembled.
    #[error(
        "robot `{robot}`: the {part_a} of module `{module_a}` interpenetrates the {part_b} of module `{module_b}` in the initial pose"
    )]
    Interpenetration {
        /// The robot's name.
        robot: String,
        /// First module's id.
        module_a: String,
        /// `body` or `lever`.
        part_a: &'static str,
        /// Second module's id.
        module_b: String,
        /// `body` or `lever`.
        part_b: &'static str,
    },
}

/// How to get a binary with `engine`, as the end of a sentence.
fn how_to_get(engine: protocol::scenario::EngineKind) -> &'static str {
    use protocol::scenario::EngineKind;
    match engine {
        EngineKind::Mujoco => {
            "get it with scripts/fetch-mujoco.sh, then build with --features mujoco"
        }
        EngineKind::Ode => {
            "install Debian's libode-dev (apt-get install libode-dev), then build with --features ode"
        }
        EngineKind::Rapier => "rapier is always built in",
    }
}
