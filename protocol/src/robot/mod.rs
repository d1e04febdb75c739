//! Robot descriptions.
//!
//! A robot file ([`RobotFile`], TOML) is the genotype of the paper's Section IV: a tree of modules,
//! each docked on a face of its parent, with a docking rotation, an initial joint angle, a role and
//! the CPG parameters E and phi. A module may carry a `mirror` section: the symmetric
//! genotype-to-phenotype mapping then adds the mirror image of that module's whole limb on the other
//! side of the spine, sharing the limb's parameters except the limb's first phase.
//!
//! [`Robot::from_toml`] parses, validates and resolves a file into the phenotype, a [`Robot`]: a flat
//! list of modules, parents before children, the root first. Every error names the file, the module
//! and the field; no input makes it panic.

mod error;
mod file;
mod resolve;
pub use resolve::{MAX_ID_LENGTH, MAX_NAME_LENGTH, is_reserved_name};

pub use error::{RobotError, RobotErrorKind};
pub use file::{MirrorSpec, ModuleSpec, Provenance, RobotFile};

use crate::geometry::{Face, QuarterTurn};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::names::{MAX_MODULES, ModuleIndex};

/// Whether a module's joint follows its oscillator or is held at its initial angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The joint follows `offset + x` of the module's own oscillator.
    #[default]
    Oscillating,
    /// The joint is held at its initial angle. A rigid module has no oscillator and relays its
    /// parent's state to its children, except the root, whose oscillator always runs.
    Rigid,
}

/// Where a module is docked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dock {
    /// The parent module.
    pub parent: ModuleIndex,
    /// The parent's face this module's back face is fastened to.
    pub face: Face,
    /// Rotation about the face normal.
    pub rotation: QuarterTurn,
}

/// One module of the phenotype.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Unique name (mirror copies get their own).
    pub id: String,
    /// Where it is docked; `None` for the root.
    pub dock: Option<Dock>,
    /// Initial joint angle, rad; also the offset the oscillation is centred on.
    pub angle: f64,
    /// Oscillating or rigid.
    pub role: Role,
    /// E, rad^2: the oscillator's amplitude is sqrt(E). In [1e-3, pi/4] (`units::check_energy`).
    pub energy: f64,
    /// phi, rad: phase difference to the parent oscillator, in [0, 2 pi). 0 for the root.
    pub phase: f64,
    /// Index of the genotype module (in the file's order) this module expresses.
    pub gene: usize,
    /// Whether this module is the mirror image of its gene.
    pub mirrored: bool,
}

impl Module {
    /// Whether the module runs an oscillator: every oscillating module, and the root always.
    pub fn has_oscillator(&self) -> bool {
        self.role == Role::Oscillating || self.dock.is_none()
    }

    /// The parent module, if any.
    pub fn parent(&self) -> Option<ModuleIndex> {
        self.dock.map(|d| d.parent)
    }
}

/// A resolved, valid robot: the phenotype.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// Modules, root first, every parent before its children.
    pub modules: Vec<Module>,
    /// The genotype this robot was resolved from.
    pub genotype: RobotFile,
}

impl Robot {
    /// Parses, validates and resolves a robot file's text. `file` names it in errors.
    pub fn from_toml(text: &str, file: Option<&Path>) -> Result<Robot, RobotError> {
        let parsed: RobotFile = toml::from_str(text).map_err(|e| {
            let sentence = crate::quote::toml_error(&e, text);
            RobotError::new(file, RobotErrorKind::Syntax(sentence))
        })?;
        Robot::from_file(parsed, file)
    }

    /// Reads, validates and resolves a robot file.
    pub fn load(path: &Path) -> Result<Robot, RobotError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| RobotError::new(Some(path), RobotErrorKind::Read(e.to_string())))?;
        Robot::from_toml(&text, Some(path))
    }

    /// Validates and resolves a parsed robot file.
    pub fn from_file(genotype: RobotFile, file: Option<&Path>) -> Result<Robot, RobotError> {
        resolve::resolve(genotype, file)
    }

    /// Number of modules.
    pub fn len(&self) -> usize {
        self.modules.len()
    }

    /// Whether the robot has no modules (never true for a resolved robot).
    pub fn is_empty(&self) -> bool {
        self.modules.is_empty()
    }

    /// Children of a module, in index order.
    pub fn children(&self, module: ModuleIndex) -> impl Iterator<Item = ModuleIndex> + '_ {
        self.modules
            .iter()
            .enumerate()
            .filter(move |(_, m)| m.parent() == Some(module))
            .map(|(i, _)| i)
    }

    /// The nearest ancestor of `module` that runs an oscillator: the source of its coupling.
    pub fn coupling_source(&self, module: ModuleIndex) -> Option<ModuleIndex> {
        let mut at = self.modules.get(module)?.parent()?;
        loop {
            let m = &self.modules[at];
            if m.has_oscillator() {
                return Some(at);
            }
            at = m.parent()?;
        }
    }

    /// Whether `module` is a limb's first mirrored module (mirrored, with a parent that is
    /// not): when mirrored limbs share their genes, it keeps a phase of its own.
    pub fn is_limb_start(&self, module: ModuleIndex) -> bool {
        let Some(m) = self.modules.get(module) else {
            return false;
        };
        let parent_mirrored = m
            .parent()
            .and_then(|p| self.modules.get(p))
            .is_some_and(|p| p.mirrored);
        m.mirrored && !parent_mirrored
    }

    /// Index of a module by id.
    pub fn index_of(&self, id: &str) -> Option<ModuleIndex> {
        self.modules.iter().position(|m| m.id == id)
    }

    /// The phenotype written out as an explicit robot file (no mirror sections): what actually
    /// runs. It resolves to the same modules.
    pub fn to_explicit_file(&self) -> RobotFile {
        let modules = self
            .modules
            .iter()
            .map(|m| ModuleSpec {
                id: m.id.clone(),
                parent: m.dock.map(|d| self.modules[d.parent].id.clone()),
                face: m.dock.map(|d| d.face),
                rotation: m.dock.map(|d| d.rotation).unwrap_or_default(),
                angle: m.angle,
                role: m.role,
                energy: Some(m.energy),
                phase: m.dock.map(|_| m.phase),
                mirror: None,
            })
            .collect();
        RobotFile {
            name: self.name.clone(),
            description: self.genotype.description.clone(),
            provenance: self.genotype.provenance.clone(),
            modules,
        }
    }
}

#[cfg(test)]
mod tests;
