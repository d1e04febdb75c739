//! The genes (free CPG parameters) of a robot, symmetric or not.

use super::space::{Gene, GeneKind};
use protocol::robot::{Robot, Role};
use std::collections::HashMap;

/// The free parameters of `robot`, in phenotype order (per module: its energy, then its phase).
///
/// - Only oscillating modules have parameters. Rigid modules have none, and neither has a rigid
///   root: its oscillator runs, but the coupling term normalises the parent's amplitude away and
///   the root has no parent phase, so no parameter of it changes the gait.
/// - The root has no phase parameter.
/// - `symmetric`: modules expressing the same genotype module (an original and its mirror image)
///   share the energy and the phase, except a limb's first mirrored module (mirrored, with a parent
///   that is not) which has its own phase.
/// - Not `symmetric` (after a failure): every oscillating module has its own energy and phase.
pub fn genes_from_robot(robot: &Robot, symmetric: bool) -> Vec<Gene> {
    let mut genes: Vec<Gene> = Vec::new();
    // (genotype module, kind) -> index in `genes`, for shared genes.
    let mut shared: HashMap<(usize, GeneKind), usize> = HashMap::new();
    let mut add = |genes: &mut Vec<Gene>, key: Option<(usize, GeneKind)>, kind, module| {
        if let Some(&index) = key.and_then(|k| shared.get(&k))
            && let Some(gene) = genes.get_mut(index)
        {
            gene.modules.push(module);
            return;
        }
        if let Some(key) = key {
            shared.insert(key, genes.len());
        }
        genes.push(Gene {
            kind,
            modules: vec![module],
        });
    };
    for (index, module) in robot.modules.iter().enumerate() {
        if module.role != Role::Oscillating {
            continue;
        }
        let energy_key = symmetric.then_some((module.gene, GeneKind::Energy));
        add(&mut genes, energy_key, GeneKind::Energy, index);
        if module.parent().is_none() {
            continue;
        }
        let limb_start = robot.is_limb_start(index);
        let phase_key = (symmetric && !limb_start).then_some((module.gene, GeneKind::Phase));
        add(&mut genes, phase_key, GeneKind::Phase, index);
    }
    genes
}

/// `genes` without the modules in `removed` (failed modules); genes left without modules are
/// dropped.
pub fn without_modules(genes: Vec<Gene>, removed: &[usize]) -> Vec<Gene> {
    genes
        .into_iter()
        .filter_map(|mut gene| {
            gene.modules.retain(|m| !removed.contains(m));
            (!gene.modules.is_empty()).then_some(gene)
        })
        .collect()
}
