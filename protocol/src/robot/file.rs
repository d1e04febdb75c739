//! The robot file schema (TOML), exactly as users write it.

use super::Role;
use crate::geometry::{Face, QuarterTurn};
use serde::{Deserialize, Serialize};

/// A robot file: the genotype.
///
/// ```toml
/// name = "snake"
/// [[module]]
/// id = "head"
/// energy = 0.3
/// [[module]]
/// id = "m1"
/// parent = "head"
/// face = "lever_front"
/// energy = 0.3
/// phase = 1.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// The robot's name.
    pub name: String,
    /// Free text for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Where the robot came from, for a robot a genetic algorithm evolved; the simulation does
    /// not read it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// The modules, in any order; exactly one has no parent (the root).
    #[serde(rename = "module", default)]
    pub modules: Vec<ModuleSpec>,
}

/// One module of a robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleSpec {
    /// Unique name: letters, digits, `_` and `-`.
    pub id: String,
    /// The id of the module this one is docked on; absent for the root.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// The parent's face this module's back face is fastened to; required with `parent`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face: Option<Face>,
    /// Rotation about the face normal, quarter turns 0-3.
    #[serde(default)]
    pub rotation: QuarterTurn,
    /// Initial joint angle, rad; the oscillation is centred on it.
    #[serde(default)]
    pub angle: f64,
    /// `oscillating` (default) or `rigid`.
    #[serde(default)]
    pub role: Role,
    /// E, rad^2, in [1e-3, pi/4] (`units::MIN_ENERGY`, `units::MAX_ENERGY`); required for oscillating modules and for the root.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<f64>,
    /// phi, rad: phase difference to the parent oscillator; required for oscillating modules
    /// other than the root, forbidden on the root.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
    /// Mirror this module's whole limb onto the other side of the spine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mirror: Option<MirrorSpec>,
}

/// The mirror image of a limb (symmetric mapping, paper Section IV).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MirrorSpec {
    /// The mirror limb's first phase to the spine, rad: the one parameter it does not share.
    pub phase: f64,
    /// Id of the mirrored limb's first module; default `<id>-m`. Deeper modules of the mirror
    /// limb are always named `<id>-m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
}

/// Where an evolved robot came from: the `yamor evolve` run whose product it is (optional
/// `[provenance]` table of a robot file).
///
/// ```toml
/// [provenance]
/// spec = "experiments/evolve-fig2.toml"  # the GA's spec file, as run
/// seed = 1                                # the GA's seed
/// generation = 17                         # the generation whose best this robot is (0: random start)
/// fitness = 0.12                          # its fitness in the GA, m/s
/// commit = "4c35921"                      # the commit of the code that ran the GA
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The spec file of the run, as a path relative to the repository; not empty.
    pub spec: String,
    /// The genetic algorithm's seed.
    pub seed: u64,
    /// The generation whose best genome this robot is, from 0 (the random start).
    pub generation: usize,
    /// The genome's fitness in that run, m/s (the spec's measure of forward speed); finite.
    pub fitness: f64,
    /// The commit of the code that ran the GA: 7 to 40 lowercase hexadecimal digits.
    pub commit: String,
}
