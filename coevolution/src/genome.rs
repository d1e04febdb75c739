//! The tree genome (paper Section IV) and its decoding into a protocol robot file.
//!
//! A [`Genome`] is a tree of [`Node`]s stored flat, the root first and every parent before its
//! children. A node holds one module's structural genes (docking face on its parent, docking
//! rotation, initial joint angle, rigid or oscillating) and its control genes (E, phi, and for a
//! mirrored limb the mirror limb's own first phase). [`Genome::to_robot_file`] writes it as a
//! protocol [`RobotFile`] whose `mirror` sections apply the symmetric mapping of
//! `protocol::robot`; [`Genome::to_robot`] resolves that file into the phenotype.

use protocol::geometry::{Face, QuarterTurn};
use protocol::robot::{MirrorSpec, ModuleSpec, RobotError, RobotFile};
use protocol::units::wrap_phase;
use protocol::{Robot, Role};
use serde::{Deserialize, Serialize};

/// One module of the genotype.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Index of the parent node (smaller than this node's); `None` only for the root.
    pub parent: Option<usize>,
    /// The parent's face this module docks on (ignored for the root).
    pub face: Face,
    /// Docking rotation about the face normal (ignored for the root).
    pub rotation: QuarterTurn,
    /// Initial joint angle, rad: the oscillation is centred on it.
    pub angle: f64,
    /// Oscillating or rigid.
    pub role: Role,
    /// E, rad^2, in `[MIN_ENERGY, MAX_ENERGY]`. Kept on rigid modules too, so that a module turned
    /// oscillating again gets its old amplitude back.
    pub energy: f64,
    /// phi, rad, in `[0, 2 pi)`: the phase difference to the parent oscillator (unused on the root).
    pub phase: f64,
    /// `Some(phi_m)`: the limb starting at this node is mirrored across the spine, and `phi_m`
    /// (rad) is the mirror limb's own first phase; the rest of the limb shares this limb's genes.
    pub mirror_phase: Option<f64>,
}

impl Node {
    /// A root node: oscillating, straight, with energy `energy` (rad^2).
    pub fn root(energy: f64) -> Node {
        Node {
            parent: None,
            face: Face::BodyBack,
            rotation: QuarterTurn(0),
            angle: 0.0,
            role: Role::Oscillating,
            energy,
            phase: 0.0,
            mirror_phase: None,
        }
    }
}

/// A robot's genotype: a tree of modules, root first, parents before children.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Genome {
    /// The nodes; `nodes[0]` is the root.
    pub nodes: Vec<Node>,
}

impl Genome {
    /// A genome of a single oscillating module with energy `energy` (rad^2).
    pub fn single(energy: f64) -> Genome {
        Genome {
            nodes: vec![Node::root(energy)],
        }
    }

    /// Number of nodes (modules of the genotype, before mirroring).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether there are no nodes (never true for a genome the operators made).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The module id node `i` gets in the robot file.
    pub fn id(i: usize) -> String {
        format!("g{i}")
    }

    /// Children of node `i`, in index order.
    pub fn children(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.nodes
            .iter()
            .enumerate()
            .filter(move |(_, n)| n.parent == Some(i))
            .map(|(c, _)| c)
    }

    /// Node `i` and all its descendants, in index order.
    pub fn subtree(&self, i: usize) -> Vec<usize> {
        let mut inside = vec![false; self.nodes.len()];
        let mut out = Vec::new();
        for (j, n) in self.nodes.iter().enumerate().skip(i) {
            let member = j == i || n.parent.is_some_and(|p| p >= i && inside[p]);
            if member {
                inside[j] = true;
                out.push(j);
            }
        }
        out
    }

    /// The genome without the subtree at `i` (which must not be the root), indices renumbered.
    pub fn without_subtree(&self, i: usize) -> Genome {
        let drop = self.subtree(i);
        let mut keep = vec![true; self.nodes.len()];
        for &d in &drop {
            keep[d] = false;
        }
        self.retain(&keep)
    }

    /// Keeps the nodes flagged in `keep` (a dropped node's descendants must be dropped too),
    /// renumbering parents.
    pub(crate) fn retain(&self, keep: &[bool]) -> Genome {
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        let mut nodes = Vec::new();
        for (i, n) in self.nodes.iter().enumerate() {
            if !keep[i] {
                continue;
            }
            let parent = match n.parent {
                None => None,
                Some(p) if keep[p] => Some(new_index[p]),
                Some(_) => continue,
            };
            new_index[i] = nodes.len();
            nodes.push(Node {
                parent,
                ..n.clone()
            });
        }
        Genome { nodes }
    }

    /// The subtree at `i` as a stand-alone list of nodes: its root first with `parent = None`,
    /// the others' parents renumbered within the list.
    pub fn extract(&self, i: usize) -> Vec<Node> {
        let members = self.subtree(i);
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        for (k, &m) in members.iter().enumerate() {
            new_index[m] = k;
        }
        members
            .iter()
            .enumerate()
            .map(|(k, &m)| {
                let n = &self.nodes[m];
                Node {
                    parent: if k == 0 {
                        None
                    } else {
                        n.parent.map(|p| new_index[p])
                    },
                    ..n.clone()
                }
            })
            .collect()
    }

    /// Appends the stand-alone subtree `branch` (as from [`extract`](Self::extract)) docked on
    /// node `parent`'s `face` with `rotation`. Returns the index of the branch's root.
    pub fn graft(
        &mut self,
        parent: usize,
        face: Face,
        rotation: QuarterTurn,
        branch: &[Node],
    ) -> usize {
        let offset = self.nodes.len();
        for (k, n) in branch.iter().enumerate() {
            let mut node = n.clone();
            if k == 0 {
                node.parent = Some(parent);
                node.face = face;
                node.rotation = rotation;
            } else {
                node.parent = n.parent.map(|p| p + offset);
            }
            self.nodes.push(node);
        }
        offset
    }

    /// The faces of node `i` that no child uses (mirror images included) and that are not its own
    /// docking face, in [`Face::ALL`] order.
    pub fn free_faces(&self, i: usize) -> Vec<Face> {
        let mut used: Vec<Face> = Vec::new();
        if self.nodes.get(i).is_some_and(|n| n.parent.is_some()) {
            used.push(Face::BodyBack);
        }
        for c in self.children(i) {
            let n = &self.nodes[c];
            used.push(n.face);
            if n.mirror_phase.is_some() {
                used.push(n.face.mirrored());
            }
        }
        Face::ALL
            .into_iter()
            .filter(|f| !used.contains(f))
            .collect()
    }

    /// Whether every dock from the root down to node `i` (included) lies in the plane of
    /// symmetry: front, back, top or bottom faces with rotation 0 or 2. A limb docked on a side
    /// face of such a node can be mirrored.
    pub fn in_plane(&self, i: usize) -> bool {
        let mut at = Some(i);
        while let Some(a) = at {
            let n = &self.nodes[a];
            if n.parent.is_some() && (n.face.is_side() || !n.rotation.0.is_multiple_of(2)) {
                return false;
            }
            at = n.parent;
        }
        true
    }

    /// Whether the limb at node `i` may carry a mirror: it docks on a side face of an in-plane
    /// node and the mirror face is not used by a sibling.
    pub fn can_mirror(&self, i: usize) -> bool {
        let n = &self.nodes[i];
        let Some(p) = n.parent else {
            return false;
        };
        n.face.is_side()
            && self.in_plane(p)
            && !self
                .children(p)
                .any(|c| c != i && self.occupies(c, n.face.mirrored()))
    }

    /// Whether the phenotype is symmetric about the spine: every node that leaves the plane of
    /// symmetry from a node in it (a side face, or a quarter-turned dock) carries a mirror. The
    /// spine is then the nodes in the plane, and everything else lies in mirrored limbs.
    pub fn is_symmetric(&self) -> bool {
        self.nodes.iter().enumerate().all(|(i, n)| match n.parent {
            Some(p) if self.in_plane(p) && !self.in_plane(i) => n.mirror_phase.is_some(),
            _ => true,
        })
    }

    /// Whether child `c` takes `face` of its parent (itself or its mirror image).
    fn occupies(&self, c: usize, face: Face) -> bool {
        let n = &self.nodes[c];
        n.face == face || (n.mirror_phase.is_some() && n.face.mirrored() == face)
    }

    /// The genome as a protocol robot file named `name`: node `i` is module `g<i>`, mirrored
    /// limbs carry a `mirror` section (their copies are named `g<i>-m`).
    pub fn to_robot_file(&self, name: &str) -> RobotFile {
        let modules = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let docked = n.parent.is_some();
                ModuleSpec {
                    id: Genome::id(i),
                    parent: n.parent.map(Genome::id),
                    face: docked.then_some(n.face),
                    rotation: if docked { n.rotation } else { QuarterTurn(0) },
                    angle: n.angle,
                    role: n.role,
                    energy: Some(n.energy),
                    phase: docked.then(|| wrap_phase(n.phase)),
                    mirror: n.mirror_phase.filter(|_| docked).map(|phase| MirrorSpec {
                        phase: wrap_phase(phase),
                        id: None,
                    }),
                }
            })
            .collect();
        RobotFile {
            name: name.to_string(),
            description: Some(format!(
                "evolved by yamor evolve: {} genotype modules",
                self.nodes.len()
            )),
            provenance: None,
            modules,
        }
    }

    /// Decodes and resolves the genome: the phenotype, mirrors expanded.
    pub fn to_robot(&self, name: &str) -> Result<Robot, RobotError> {
        Robot::from_file(self.to_robot_file(name), None)
    }
}

/// Degrees of freedom of a robot: its oscillating modules (mirror copies included).
pub fn degrees_of_freedom(robot: &Robot) -> usize {
    robot
        .modules
        .iter()
        .filter(|m| m.role == Role::Oscillating)
        .count()
}
