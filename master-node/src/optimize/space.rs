//! The parameter space: how the optimiser's vector maps to every module's CPG parameters.
//!
//! Each coordinate of the vector is a [`Gene`]: one free parameter, either the energy E (rad^2)
//! or the phase phi (rad) of a group of phenotype modules that share it (a mirrored limb shares
//! its original's parameters except the limb's first phase). Energies are clamped into
//! `[MIN_ENERGY, MAX_ENERGY]`, phases wrapped into `[0, 2 pi)`; for Powell the energy lines are
//! bounded to that interval and the phase lines span at most 2 pi ([`ParameterSpace::bounds`]).

use super::bounds::Bound;
use protocol::units::MAX_ENERGY;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use thiserror::Error;

/// Smallest energy the optimiser sets, rad^2 (amplitude sqrt(1e-3) = 0.032 rad): the protocol's
/// lower bound for every E (`protocol::units::MIN_ENERGY` says why). It also keeps a line search
/// from driving a module to a standstill it cannot leave.
pub use protocol::units::MIN_ENERGY;

/// Which CPG parameter a gene is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GeneKind {
    /// E, rad^2, in `[MIN_ENERGY, MAX_ENERGY]`.
    Energy,
    /// phi, rad: phase difference to the parent oscillator, periodic with period 2 pi.
    Phase,
}

/// One free parameter and the phenotype modules that share it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Gene {
    /// Energy or phase.
    pub kind: GeneKind,
    /// Module indices (in the robot's phenotype order) that take this value; not empty.
    pub modules: Vec<usize>,
}

/// The CPG parameters of one module.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModuleGait {
    /// The module index.
    pub module: usize,
    /// E, rad^2.
    pub energy: f64,
    /// phi, rad, in `[0, 2 pi)`.
    pub phase: f64,
}

/// Why a parameter space could not be built.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SpaceError {
    /// A gene has no modules.
    #[error("gene {gene} has no modules")]
    EmptyGene {
        /// The gene's index.
        gene: usize,
    },
    /// A module appears in two genes of the same kind.
    #[error("module {module} has its {kind:?} in both gene {first} and gene {second}")]
    SharedModule {
        /// The module.
        module: usize,
        /// The parameter.
        kind: GeneKind,
        /// The first gene.
        first: usize,
        /// The second gene.
        second: usize,
    },
}

/// Why a gait could not be turned into a vector.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ToVectorError {
    /// A gene has no modules (only a hand-edited checkpoint can hold one).
    #[error("gene {gene} has no modules")]
    EmptyGene {
        /// The gene's index.
        gene: usize,
    },
    /// A gene names a module the gait does not have.
    #[error("the gait has {len} modules but a gene uses module {module}")]
    MissingModule {
        /// The module.
        module: usize,
        /// Modules in the gait.
        len: usize,
    },
    /// A value the vector needs is NaN or infinite.
    #[error("module {module}'s {kind:?} is not a finite number")]
    NotFinite {
        /// The module.
        module: usize,
        /// The parameter.
        kind: GeneKind,
    },
}

/// Why a vector could not be applied to a gait.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ApplyError {
    /// The vector does not have one value per gene.
    #[error("the vector has {got} values but the space has {expected} genes")]
    Length {
        /// Genes in the space.
        expected: usize,
        /// Values in the vector.
        got: usize,
    },
    /// A gene names a module the base gait does not have.
    #[error("the base gait has {len} modules but a gene uses module {module}")]
    MissingModule {
        /// The module.
        module: usize,
        /// Modules in the base gait.
        len: usize,
    },
    /// A vector value is NaN or infinite.
    #[error("vector value {index} is not a finite number")]
    NotFinite {
        /// Its index.
        index: usize,
    },
}

/// The map between an optimisation vector and per-module (E, phi). It (de)serialises as its list of
/// genes, checked again on the way in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Gene>", into = "Vec<Gene>")]
pub struct ParameterSpace {
    genes: Vec<Gene>,
    /// One more than the largest module index any gene uses (0 without genes).
    modules: usize,
}

impl ParameterSpace {
    /// A space with one coordinate per gene, in the order given.
    pub fn new(genes: Vec<Gene>) -> Result<ParameterSpace, SpaceError> {
        let mut owner: std::collections::HashMap<(usize, GeneKind), usize> = Default::default();
        for (index, gene) in genes.iter().enumerate() {
            if gene.modules.is_empty() {
                return Err(SpaceError::EmptyGene { gene: index });
            }
            for &module in &gene.modules {
                if let Some(&first) = owner.get(&(module, gene.kind))
                    && first != index
                {
                    return Err(SpaceError::SharedModule {
                        module,
                        kind: gene.kind,
                        first,
                        second: index,
                    });
                }
                owner.insert((module, gene.kind), index);
            }
        }
        let modules = genes
            .iter()
            .flat_map(|g| g.modules.iter())
            .map(|&m| m + 1)
            .max()
            .unwrap_or(0);
        Ok(ParameterSpace { genes, modules })
    }

    /// The genes, one per coordinate.
    pub fn genes(&self) -> &[Gene] {
        &self.genes
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.genes.len()
    }

    /// Whether there is no free parameter.
    pub fn is_empty(&self) -> bool {
        self.genes.is_empty()
    }

    /// Smallest gait length the space needs: one more than the largest module index it uses.
    pub fn modules_needed(&self) -> usize {
        self.modules
    }

    /// Bounds for Powell's line searches: energies in `[MIN_ENERGY, MAX_ENERGY]` rad^2, phase
    /// lines spanning at most 2 pi rad.
    pub fn bounds(&self) -> Vec<Bound> {
        self.genes
            .iter()
            .map(|g| match g.kind {
                GeneKind::Energy => Bound::Interval {
                    lo: MIN_ENERGY,
                    hi: MAX_ENERGY,
                },
                GeneKind::Phase => Bound::Periodic { span: TAU },
            })
            .collect()
    }

    /// The vector of a gait given as `(E rad^2, phi rad)` per module index. A gene takes the value
    /// of its first module; energies are clamped, phases wrapped.
    pub fn to_vector(&self, gait: &[(f64, f64)]) -> Result<Vec<f64>, ToVectorError> {
        self.genes
            .iter()
            .enumerate()
            .map(|(index, gene)| {
                let &module = gene
                    .modules
                    .first()
                    .ok_or(ToVectorError::EmptyGene { gene: index })?;
                let &(energy, phase) = gait.get(module).ok_or(ToVectorError::MissingModule {
                    module,
                    len: gait.len(),
                })?;
                let value = match gene.kind {
                    GeneKind::Energy => energy,
                    GeneKind::Phase => phase,
                };
                if !value.is_finite() {
                    return Err(ToVectorError::NotFinite {
                        module,
                        kind: gene.kind,
                    });
                }
                Ok(normalise(gene.kind, value))
            })
            .collect()
    }

    /// The gait `vector` describes: one entry per module of `base` (`(E rad^2, phi rad)` per module
    /// index), in index order. Modules without a gene keep their base values; energies are clamped
    /// into `[MIN_ENERGY, MAX_ENERGY]` and phases wrapped into `[0, 2 pi)`.
    pub fn apply(
        &self,
        vector: &[f64],
        base: &[(f64, f64)],
    ) -> Result<Vec<ModuleGait>, ApplyError> {
        if vector.len() != self.genes.len() {
            return Err(ApplyError::Length {
                expected: self.genes.len(),
                got: vector.len(),
            });
        }
        if base.len() < self.modules {
            return Err(ApplyError::MissingModule {
                module: self.modules - 1,
                len: base.len(),
            });
        }
        if let Some(index) = vector.iter().position(|v| !v.is_finite()) {
            return Err(ApplyError::NotFinite { index });
        }
        Ok(self.apply_checked(vector, base))
    }

    /// [`apply`](Self::apply) for inputs already checked; out-of-range modules are skipped.
    pub(crate) fn apply_checked(&self, vector: &[f64], base: &[(f64, f64)]) -> Vec<ModuleGait> {
        let mut gait: Vec<ModuleGait> = base
            .iter()
            .enumerate()
            .map(|(module, &(energy, phase))| ModuleGait {
                module,
                energy,
                phase,
            })
            .collect();
        for (gene, &value) in self.genes.iter().zip(vector) {
            let value = normalise(gene.kind, value);
            for &module in &gene.modules {
                if let Some(entry) = gait.get_mut(module) {
                    match gene.kind {
                        GeneKind::Energy => entry.energy = value,
                        GeneKind::Phase => entry.phase = value,
                    }
                }
            }
        }
        gait
    }
}

impl TryFrom<Vec<Gene>> for ParameterSpace {
    type Error = SpaceError;

    fn try_from(genes: Vec<Gene>) -> Result<ParameterSpace, SpaceError> {
        ParameterSpace::new(genes)
    }
}

impl From<ParameterSpace> for Vec<Gene> {
    fn from(space: ParameterSpace) -> Vec<Gene> {
        space.genes
    }
}

/// Clamps an energy, wraps a phase.
fn normalise(kind: GeneKind, value: f64) -> f64 {
    match kind {
        GeneKind::Energy => value.clamp(MIN_ENERGY, MAX_ENERGY),
        GeneKind::Phase => wrap_phase(value),
    }
}

pub use protocol::units::wrap_phase;
