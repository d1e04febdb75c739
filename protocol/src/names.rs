//! Who is who in a run, built and read in one place: the sender of a message ([`Sender`], its
//! wire id in every message header) and the name of a process ([`ProcessName`]: its iceoryx2
//! node, its log file, its name in `yamor kill`).

use std::fmt;

/// Index of a module in a robot's module list (`Robot::modules`); the root is 0.
pub type ModuleIndex = usize;

/// Largest number of modules in one robot: the senders `0..MAX_MODULES` are modules.
pub const MAX_MODULES: usize = 128;

/// Who sent a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sender {
    /// The module with this index.
    Module(ModuleIndex),
    /// The master.
    Master,
    /// The physics server.
    Server,
}

impl Sender {
    /// The physics server's wire id.
    const SERVER_WIRE: u32 = u32::MAX;
    /// The master's wire id.
    const MASTER_WIRE: u32 = u32::MAX - 1;

    /// The id a message header carries: the module index, or the two ids no module index reaches.
    pub const fn wire(self) -> u32 {
        match self {
            Sender::Module(i) => i as u32,
            Sender::Master => Self::MASTER_WIRE,
            Sender::Server => Self::SERVER_WIRE,
        }
    }

    /// The sender a wire id stands for; `None` for an id no process of any robot has (a module
    /// index from [`MAX_MODULES`] on that is not one of the two special ids).
    pub const fn from_wire(id: u32) -> Option<Sender> {
        match id {
            Self::SERVER_WIRE => Some(Sender::Server),
            Self::MASTER_WIRE => Some(Sender::Master),
            i if (i as usize) < MAX_MODULES => Some(Sender::Module(i as ModuleIndex)),
            _ => None,
        }
    }

    /// The process that sends as this sender.
    pub const fn process(self) -> ProcessName {
        match self {
            Sender::Module(i) => ProcessName::Module(i),
            Sender::Master => ProcessName::Master,
            Sender::Server => ProcessName::PhysicsServer,
        }
    }
}

/// The name of one process of a multi-process run: `physics-server`, `master` or `module-<n>`.
/// Robot files may not use these as module ids ([`ProcessName::parse`] tells them apart).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ProcessName {
    /// The physics server, the run's clock.
    PhysicsServer,
    /// The master (broadcast, optimiser, failure watch).
    Master,
    /// The firmware process of the module with this index.
    Module(ModuleIndex),
}

impl ProcessName {
    /// The name `text` stands for: `physics-server`, `master`, or `module-` followed by decimal
    /// digits only. `None` for anything else (`module-x`, `masters`, `module-`).
    pub fn parse(text: &str) -> Option<ProcessName> {
        match text {
            "physics-server" => Some(ProcessName::PhysicsServer),
            "master" => Some(ProcessName::Master),
            other => {
                let digits = other.strip_prefix("module-")?;
                if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                    return None;
                }
                // All digits, so the only failure left is overflow: a name still, of no module.
                Some(ProcessName::Module(
                    digits.parse().unwrap_or(ModuleIndex::MAX),
                ))
            }
        }
    }

    /// The sender this process's messages carry.
    pub const fn sender(self) -> Sender {
        match self {
            ProcessName::PhysicsServer => Sender::Server,
            ProcessName::Master => Sender::Master,
            ProcessName::Module(i) => Sender::Module(i),
        }
    }

    /// The binary this process runs (`physics-server`, `master-node`, `module-node`).
    pub const fn binary(self) -> &'static str {
        match self {
            ProcessName::PhysicsServer => "physics-server",
            ProcessName::Master => "master-node",
            ProcessName::Module(_) => "module-node",
        }
    }
}

impl fmt::Display for ProcessName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProcessName::PhysicsServer => f.write_str("physics-server"),
            ProcessName::Master => f.write_str("master"),
            ProcessName::Module(i) => write!(f, "module-{i}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sender_survives_the_wire_and_foreign_ids_are_nobody() {
        for s in [
            Sender::Server,
            Sender::Master,
            Sender::Module(0),
            Sender::Module(MAX_MODULES - 1),
        ] {
            assert_eq!(Sender::from_wire(s.wire()), Some(s));
        }
        assert_eq!(Sender::from_wire(MAX_MODULES as u32), None);
        assert_eq!(Sender::from_wire(u32::MAX - 2), None);
    }

    #[test]
    fn a_process_name_reads_back_as_itself_and_lookalikes_are_not_names() {
        for p in [
            ProcessName::PhysicsServer,
            ProcessName::Master,
            ProcessName::Module(0),
            ProcessName::Module(17),
        ] {
            assert_eq!(ProcessName::parse(&p.to_string()), Some(p));
            assert_eq!(p.sender().process(), p);
        }
        for text in [
            "module-x",
            "masters",
            "module-",
            "module--1",
            "Master",
            "module-1a",
        ] {
            assert_eq!(ProcessName::parse(text), None, "{text}");
        }
    }
}
