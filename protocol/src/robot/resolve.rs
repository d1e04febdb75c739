//! Validation of a robot file and the symmetric genotype-to-phenotype mapping.

use super::error::{RobotError, RobotErrorKind as K};
use super::file::{ModuleSpec, Provenance, RobotFile};
use super::{Dock, MAX_MODULES, Module, Robot, Role};
use crate::geometry::{Face, HINGE_LIMIT, QuarterTurn};
use crate::quote;
use crate::units::{MAX_ENERGY, check_energy};
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::TAU as TWO_PI;
use std::path::Path;

fn field(module: &str, field: &'static str, problem: impl Into<String>) -> K {
    K::Field {
        module: module.to_string(),
        field,
        problem: problem.into(),
    }
}

/// Checks one module's own fields, independent of the others.
fn check_fields(m: &ModuleSpec) -> Result<(), K> {
    check_id(&m.id, &m.id, "id")?;
    if !m.angle.is_finite() || m.angle.abs() > HINGE_LIMIT {
        return Err(field(
            &m.id,
            "angle",
            format!(
                "{} rad is outside the hinge range [-{HINGE_LIMIT:.3}, {HINGE_LIMIT:.3}]",
                quote::value(m.angle)
            ),
        ));
    }
    if m.rotation.0 > 3 {
        return Err(field(
            &m.id,
            "rotation",
            format!("{} is not a quarter turn 0, 1, 2 or 3", m.rotation.0),
        ));
    }
    if let Some(e) = m.energy
        && let Err(out) = check_energy(e)
    {
        return Err(field(
            &m.id,
            "energy",
            format!("{out} (the amplitude is sqrt(E))"),
        ));
    }
    if let Some(p) = m.phase
        && !p.is_finite()
    {
        return Err(field(&m.id, "phase", format!("{p} is not a finite number")));
    }
    if let Some(mirror) = &m.mirror {
        if !mirror.phase.is_finite() {
            return Err(field(
                &m.id,
                "mirror.phase",
                format!("{} is not a finite number", mirror.phase),
            ));
        }
        if let Some(id) = &mirror.id {
            check_id(&m.id, id, "mirror.id")?;
        }
    }
    Ok(())
}

/// Whether `name` is one the run's tools give their own meaning: `master` (the master process,
/// and the master end of a `[[link.override]]`), `physics-server`, and `module-<n>` (the process
/// of module n in `yamor kill` / `yamor restart`). No module may be called so.
pub fn is_reserved_name(name: &str) -> bool {
    crate::names::ProcessName::parse(name).is_some()
}

fn check_id(module: &str, id: &str, name: &'static str) -> Result<(), K> {
    if is_reserved_name(id) {
        return Err(field(
            module,
            name,
            format!(
                "'{id}' is reserved ('master', 'physics-server' and 'module-<n>' name the run's \
                 processes in `yamor kill`, `yamor restart` and link overrides)"
            ),
        ));
    }
    if id.is_empty() {
        return Err(field(module, name, "must not be empty"));
    }
    if id.len() > MAX_ID_LENGTH {
        return Err(field(
            module,
            name,
            format!("is longer than {MAX_ID_LENGTH} characters"),
        ));
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
    {
        return Err(field(
            module,
            name,
            format!(
                "{} is not allowed (letters, digits, '_' and '-')",
                quote::name(&c.to_string())
            ),
        ));
    }
    Ok(())
}

/// Longest robot name, characters: it becomes part of the default run directory's name
/// (`runs/<name>-seed<N>-<unix time>`), so it must stay a short, single path component.
pub const MAX_NAME_LENGTH: usize = 64;

/// Longest module id, characters.
pub const MAX_ID_LENGTH: usize = 32;

/// The robot's name is a file-name component: letters, digits, '_' and '-' only (no '/', no
/// '.', so no `..` and no absolute path), at most [`MAX_NAME_LENGTH`] characters.
fn check_robot_name(name: &str) -> Result<(), K> {
    let bad = |problem: String| {
        Err(K::BadName {
            name: name.to_string(),
            problem,
        })
    };
    if name.is_empty() {
        return bad("must not be empty".into());
    }
    if name.chars().count() > MAX_NAME_LENGTH {
        return bad(format!("is longer than {MAX_NAME_LENGTH} characters"));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
    {
        return bad(format!(
            "{} is not allowed (letters, digits, '_' and '-': the name becomes part of a \
             directory name)",
            quote::name(&c.to_string())
        ));
    }
    Ok(())
}

/// Validates the genotype and maps it to the phenotype.
pub(super) fn resolve(genotype: RobotFile, file: Option<&Path>) -> Result<Robot, RobotError> {
    let modules = resolve_modules(&genotype).map_err(|kind| RobotError::new(file, kind))?;
    Ok(Robot {
        name: genotype.name.clone(),
        modules,
        genotype,
    })
}

/// Checks the `[provenance]` table: a spec named, a finite fitness, a commit in hexadecimal.
fn check_provenance(p: &Provenance) -> Result<(), K> {
    let bad = |field: &'static str, problem: String| K::Provenance { field, problem };
    if p.spec.trim().is_empty() {
        return Err(bad("spec", "is empty: name the GA's spec file".into()));
    }
    if !p.fitness.is_finite() {
        return Err(bad("fitness", format!("{} m/s is not finite", p.fitness)));
    }
    let hex = p
        .commit
        .chars()
        .all(|c| c.is_ascii_digit() || ('a'..='f').contains(&c));
    if !(7..=40).contains(&p.commit.len()) || !hex {
        return Err(bad(
            "commit",
            format!(
                "{} is not 7 to 40 lowercase hexadecimal digits",
                quote::name(&p.commit)
            ),
        ));
    }
    Ok(())
}

fn resolve_modules(g: &RobotFile) -> Result<Vec<Module>, K> {
    check_robot_name(&g.name)?;
    if let Some(p) = &g.provenance {
        check_provenance(p)?;
    }
    if g.modules.is_empty() {
        return Err(K::NoModules);
    }
    if g.modules.len() > MAX_MODULES {
        return Err(K::TooManyModules {
            count: g.modules.len(),
            limit: MAX_MODULES,
        });
    }
    let mut by_id: HashMap<&str, usize> = HashMap::new();
    for (i, m) in g.modules.iter().enumerate() {
        check_fields(m)?;
        if by_id.insert(m.id.as_str(), i).is_some() {
            return Err(K::DuplicateId {
                module: m.id.clone(),
            });
        }
    }
    let root = find_root(g)?;
    let parents = link_parents(g, &by_id)?;
    check_acyclic(g, &parents)?;
    check_genotype_faces(g, &parents)?;
    for (i, m) in g.modules.iter().enumerate() {
        if m.mirror.is_some() {
            check_mirror_site(g, &parents, i)?;
        }
    }
    let children = children_lists(&parents);
    let mut out = Vec::new();
    express(g, &children, root, None, Mirror::No, &mut out);
    if out.len() > MAX_MODULES {
        return Err(K::TooManyModules {
            count: out.len(),
            limit: MAX_MODULES,
        });
    }
    check_phenotype(&out)?;
    Ok(out)
}

fn find_root(g: &RobotFile) -> Result<usize, K> {
    let mut root: Option<usize> = None;
    for (i, m) in g.modules.iter().enumerate() {
        if m.parent.is_some() {
            continue;
        }
        if let Some(r) = root {
            return Err(K::TwoRoots {
                first: g.modules[r].id.clone(),
                second: m.id.clone(),
            });
        }
        root = Some(i);
    }
    let root = root.ok_or(K::NoRoot)?;
    let m = &g.modules[root];
    if m.face.is_some() {
        return Err(field(&m.id, "face", "the root has no parent to dock on"));
    }
    if m.rotation.0 != 0 {
        return Err(field(
            &m.id,
            "rotation",
            "the root has no parent to dock on",
        ));
    }
    if m.phase.is_some() {
        return Err(field(
            &m.id,
            "phase",
            "the root has no parent oscillator, so no phase difference",
        ));
    }
    if m.energy.is_none() {
        return Err(field(
            &m.id,
            "energy",
            "missing: the root always runs an oscillator, even when rigid",
        ));
    }
    if m.mirror.is_some() {
        return Err(field(&m.id, "mirror", "the root cannot be mirrored"));
    }
    Ok(root)
}

fn link_parents(g: &RobotFile, by_id: &HashMap<&str, usize>) -> Result<Vec<Option<usize>>, K> {
    g.modules
        .iter()
        .map(|m| {
            let Some(parent) = &m.parent else {
                return Ok(None);
            };
            let p = *by_id.get(parent.as_str()).ok_or_else(|| K::Orphan {
                module: m.id.clone(),
                parent: parent.clone(),
            })?;
            if m.face.is_none() {
                return Err(field(
                    &m.id,
                    "face",
                    format!("missing: which face of '{parent}' is it docked on?"),
                ));
            }
            if m.role == Role::Oscillating {
                if m.energy.is_none() {
                    return Err(field(&m.id, "energy", "missing for an oscillating module"));
                }
                if m.phase.is_none() {
                    return Err(field(&m.id, "phase", "missing for an oscillating module"));
                }
            }
            Ok(Some(p))
        })
        .collect()
}

fn check_acyclic(g: &RobotFile, parents: &[Option<usize>]) -> Result<(), K> {
    for start in 0..g.modules.len() {
        let mut at = start;
        for _ in 0..=g.modules.len() {
            match parents[at] {
                None => break,
                Some(p) if p == start => {
                    return Err(K::Cycle {
                        module: g.modules[start].id.clone(),
                    });
                }
                Some(p) => at = p,
            }
        }
        if parents[at].is_some() {
            return Err(K::Cycle {
                module: g.modules[start].id.clone(),
            });
        }
    }
    Ok(())
}

fn check_genotype_faces(g: &RobotFile, parents: &[Option<usize>]) -> Result<(), K> {
    let mut taken: BTreeMap<(usize, Face), usize> = BTreeMap::new();
    for (i, m) in g.modules.iter().enumerate() {
        let (Some(p), Some(face)) = (parents[i], m.face) else {
            continue;
        };
        let parent = &g.modules[p];
        if face == Face::BodyBack && parents[p].is_some() {
            return Err(field(
                &m.id,
                "face",
                format!(
                    "body_back of '{}' is where '{}' itself docks to its parent",
                    parent.id, parent.id
                ),
            ));
        }
        if let Some(other) = taken.insert((p, face), i) {
            return Err(K::FaceTaken {
                module: m.id.clone(),
                parent: parent.id.clone(),
                face: face.to_string(),
                other: g.modules[other].id.clone(),
            });
        }
    }
    Ok(())
}

/// A mirrored limb must hang off a side face of the spine, and the spine from the root to the
/// limb must lie in the plane of symmetry, so that the mirror image is a valid YaMoR robot.
fn check_mirror_site(g: &RobotFile, parents: &[Option<usize>], i: usize) -> Result<(), K> {
    let m = &g.modules[i];
    if !m.face.is_some_and(Face::is_side) {
        return Err(field(
            &m.id,
            "mirror",
            "only a limb docked on a left or right face can be mirrored across the spine",
        ));
    }
    let mut at = parents[i];
    while let Some(a) = at {
        let spine = &g.modules[a];
        if let Some(face) = spine.face {
            let in_plane = !face.is_side() && spine.rotation.0.is_multiple_of(2);
            if !in_plane {
                return Err(field(
                    &m.id,
                    "mirror",
                    format!(
                        "'{}' on the way to the root docks on {face} with rotation {}, so it is not \
                         on the plane of symmetry (spine modules use front, back, top or bottom \
                         faces with rotation 0 or 2)",
                        spine.id, spine.rotation.0
                    ),
                ));
            }
        }
        at = parents[a];
    }
    Ok(())
}

fn children_lists(parents: &[Option<usize>]) -> Vec<Vec<usize>> {
    let mut children = vec![Vec::new(); parents.len()];
    for (i, p) in parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p].push(i);
        }
    }
    children
}

#[derive(Clone, Copy, PartialEq)]
enum Mirror {
    No,
    /// Expressing the mirror image; `first` is true for the limb's first module.
    Yes {
        first: bool,
    },
}

/// Appends gene `i` (and its subtree) to `out` depth first, docked on `parent`.
fn express(
    g: &RobotFile,
    children: &[Vec<usize>],
    i: usize,
    parent: Option<usize>,
    mirror: Mirror,
    out: &mut Vec<Module>,
) {
    let spec = &g.modules[i];
    let mirrored = mirror != Mirror::No;
    let (id, phase) = match mirror {
        Mirror::No => (spec.id.clone(), spec.phase),
        Mirror::Yes { first: true } => {
            let mirror_spec = spec.mirror.as_ref();
            let id = mirror_spec
                .and_then(|s| s.id.clone())
                .unwrap_or_else(|| format!("{}-m", spec.id));
            (id, mirror_spec.map(|s| s.phase))
        }
        Mirror::Yes { first: false } => (format!("{}-m", spec.id), spec.phase),
    };
    let dock = parent.zip(spec.face).map(|(p, face)| Dock {
        parent: p,
        face: if mirrored { face.mirrored() } else { face },
        rotation: if mirrored {
            spec.rotation.mirrored()
        } else {
            QuarterTurn(spec.rotation.0)
        },
    });
    let index = out.len();
    out.push(Module {
        id,
        dock,
        angle: spec.angle,
        role: spec.role,
        energy: spec.energy.unwrap_or(MAX_ENERGY / 2.0),
        phase: dock.map_or(0.0, |_| phase.unwrap_or(0.0).rem_euclid(TWO_PI)),
        gene: i,
        mirrored,
    });
    for &c in &children[i] {
        let child_mirror = match mirror {
            Mirror::No => Mirror::No,
            Mirror::Yes { .. } => Mirror::Yes { first: false },
        };
        express(g, children, c, Some(index), child_mirror, out);
        if mirror == Mirror::No && g.modules[c].mirror.is_some() {
            express(
                g,
                children,
                c,
                Some(index),
                Mirror::Yes { first: true },
                out,
            );
        }
    }
}

fn check_phenotype(modules: &[Module]) -> Result<(), K> {
    let mut ids: HashMap<&str, usize> = HashMap::new();
    let mut faces: HashMap<(usize, Face), usize> = HashMap::new();
    for (i, m) in modules.iter().enumerate() {
        if ids.insert(m.id.as_str(), i).is_some() {
            return Err(K::DuplicateId {
                module: m.id.clone(),
            });
        }
        if let Some(d) = m.dock
            && let Some(other) = faces.insert((d.parent, d.face), i)
        {
            return Err(K::FaceTaken {
                module: m.id.clone(),
                parent: modules[d.parent].id.clone(),
                face: d.face.to_string(),
                other: modules[other].id.clone(),
            });
        }
    }
    Ok(())
}
