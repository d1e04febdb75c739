//! The payloads on the bus, defined once for every process. iceoryx2 identifies a payload type
//! across processes by its type name, size and alignment.

use crate::message::{SetpointMessage, StateMessage, Tick};
use crate::names::Sender;
use crate::pose::Pose;
use crate::robot::MAX_MODULES;
use iceoryx2::prelude::ZeroCopySend;

/// Version of the bus protocol; a message of another version is rejected.
pub const PROTOCOL_VERSION: u32 = 4;

/// Carried by every message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::Header")]
pub struct Header {
    /// [`PROTOCOL_VERSION`] of the sender.
    pub version: u32,
    /// The sender's wire id ([`Sender::wire`]); read it with [`Header::sender`].
    pub sender: u32,
    /// The run this message belongs to.
    pub run_id: u64,
    /// The tick during which it was sent.
    pub tick: Tick,
}

/// Why a received message was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    #[error("protocol version {got}, expected {PROTOCOL_VERSION}")]
    Version { got: u32 },
    #[error("run id {got:#x}, expected {expected:#x}")]
    RunId { got: u64, expected: u64 },
    #[error("sender {got} is not the expected sender {expected:?}")]
    Sender { got: u32, expected: Sender },
    #[error("sender id {0} is no process of a run")]
    UnknownSender(u32),
    #[error("answer kind {0} is none of hello (0), setpoint (1), ack (2), ack-and-stop (3)")]
    AnswerKind(u32),
    #[error("tick flag {0} is neither 0 (run on) nor 1 (stop)")]
    TickFlag(u32),
    #[error("malformed payload: {0}")]
    Malformed(&'static str),
}

impl Header {
    /// A header of this protocol version.
    pub fn new(sender: Sender, run_id: u64, tick: Tick) -> Header {
        Header {
            version: PROTOCOL_VERSION,
            sender: sender.wire(),
            run_id,
            tick,
        }
    }

    /// Who sent it.
    pub fn sender(&self) -> Result<Sender, Rejected> {
        Sender::from_wire(self.sender).ok_or(Rejected::UnknownSender(self.sender))
    }

    /// Checks version and run id, and that `expected` sent it.
    pub fn check_from(&self, run_id: u64, expected: Sender) -> Result<(), Rejected> {
        self.check(run_id)?;
        if self.sender != expected.wire() {
            return Err(Rejected::Sender {
                got: self.sender,
                expected,
            });
        }
        Ok(())
    }

    /// Checks version and run id.
    pub fn check(&self, run_id: u64) -> Result<(), Rejected> {
        if self.version != PROTOCOL_VERSION {
            return Err(Rejected::Version { got: self.version });
        }
        if self.run_id != run_id {
            return Err(Rejected::RunId {
                got: self.run_id,
                expected: run_id,
            });
        }
        Ok(())
    }
}

/// What the physics server publishes at the start of every tick: the tick and the telemetry of
/// the state at its start.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::TickMessage")]
pub struct TickMessage {
    /// Sender is the server; `tick` is the tick that starts.
    pub header: Header,
    /// [`TickFlag`] on the wire: 0 run on, 1 the run is over (participants stop), 2 the tick
    /// starts early for the modules. Read it with [`TickMessage::flag`].
    pub stop: u32,
    /// Number of valid entries of `angles`.
    pub modules: u32,
    /// Root module pose at the tick's start (the speed sensor reads it).
    pub root: Pose,
    /// Joint angles at the tick's start, rad.
    pub angles: [f64; MAX_MODULES],
    /// The modules the server holds failed (a [`crate::fault::FailedSet`]'s bits).
    pub failed: [u64; 2],
    /// The newest master message sequence each module reported as applied in its answer to the
    /// previous tick (0: none yet): the master's acknowledgements.
    pub acks: [u64; MAX_MODULES],
}

/// Whether the run goes on after a tick message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickFlag {
    /// A tick starts, with the state at its start: answer it.
    RunOn,
    /// The run is over: stop.
    Stop,
    /// In lockstep, the tick starts for the modules only, before the server has stepped the
    /// physics of the tick before: a module's tick needs nothing of that step (it needs the tick
    /// number, and the messages sent during the ticks before, all on the bus once the barrier
    /// closed). Its `root`, `angles` and `acks` are not filled in. The tick's [`TickFlag::RunOn`]
    /// message follows once the physics is stepped; a module that already answered the tick
    /// ignores it, and the master, who needs the state, acts on that one only.
    Early,
}

impl TickFlag {
    /// The value [`TickMessage::stop`] carries.
    pub const fn wire(self) -> u32 {
        match self {
            TickFlag::RunOn => 0,
            TickFlag::Stop => 1,
            TickFlag::Early => 2,
        }
    }
}

impl TickMessage {
    /// The decoded [`TickMessage::stop`]. (The wire keeps a plain `u32`: a value in shared memory
    /// that another process wrote is not trusted to be a valid Rust enum.)
    pub fn flag(&self) -> Result<TickFlag, Rejected> {
        match self.stop {
            0 => Ok(TickFlag::RunOn),
            1 => Ok(TickFlag::Stop),
            2 => Ok(TickFlag::Early),
            other => Err(Rejected::TickFlag(other)),
        }
    }
}

/// The master's topology: which modules failed. Every live module re-routes its coupling past
/// them (see [`crate::fault`]). Kept by the service for late joiners, like the parameters.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::TopologyMessage")]
pub struct TopologyMessage {
    /// Sender is the master; `tick` is when it was sent.
    pub header: Header,
    /// The failed modules (a [`crate::fault::FailedSet`]'s bits).
    pub failed: [u64; 2],
}

/// A module's state to its children, or a rigid module relaying its parent's.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::StateEnvelope")]
pub struct StateEnvelope {
    /// Sender is the publishing module.
    pub header: Header,
    /// The state, with its origin oscillator and stamp.
    pub state: StateMessage,
}

/// What an [`Answer`] says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnswerKind {
    /// "I am here": sent until the first tick arrives, so the server knows who takes part.
    Hello,
    /// A module's setpoint for the tick.
    Setpoint,
    /// The master has handled the tick.
    Ack,
    /// The master has handled the tick and the run should end after it (the optimisation is
    /// over and the scenario asks to stop then).
    AckStop,
}

impl AnswerKind {
    /// The value [`Answer::kind`] carries on the wire.
    pub const fn wire(self) -> u32 {
        match self {
            AnswerKind::Hello => 0,
            AnswerKind::Setpoint => 1,
            AnswerKind::Ack => 2,
            AnswerKind::AckStop => 3,
        }
    }

    /// The kind a wire value stands for.
    pub const fn from_wire(kind: u32) -> Result<AnswerKind, Rejected> {
        match kind {
            0 => Ok(AnswerKind::Hello),
            1 => Ok(AnswerKind::Setpoint),
            2 => Ok(AnswerKind::Ack),
            3 => Ok(AnswerKind::AckStop),
            other => Err(Rejected::AnswerKind(other)),
        }
    }
}

/// What a participant answers the physics server each tick.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::Answer")]
pub struct Answer {
    /// Sender is the module or the master; `tick` is the tick answered.
    pub header: Header,
    /// [`AnswerKind::wire`]; decoded with the rest by [`Answer::decode`].
    pub kind: u32,
    /// The sending process's id: which process of the participant this is. A hello from the
    /// process the server already knows (sent again before it saw its first tick) is not a new
    /// process; a hello from another one is.
    pub incarnation: u64,
    /// The setpoint (for [`AnswerKind::Setpoint`]).
    pub setpoint: SetpointMessage,
}

/// An [`Answer`] decoded once at the boundary: every field typed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received {
    /// Who answered.
    pub sender: Sender,
    /// The tick answered.
    pub tick: Tick,
    /// What the answer says.
    pub kind: AnswerKind,
    /// The sending process's id ([`Answer::incarnation`]).
    pub incarnation: u64,
    /// The setpoint (for [`AnswerKind::Setpoint`]).
    pub setpoint: SetpointMessage,
}

impl Answer {
    /// An answer of `kind` from `sender`'s process `incarnation` to tick `tick` of run `run_id`.
    pub fn new(
        sender: Sender,
        run_id: u64,
        tick: Tick,
        kind: AnswerKind,
        incarnation: u64,
        setpoint: SetpointMessage,
    ) -> Answer {
        Answer {
            header: Header::new(sender, run_id, tick),
            kind: kind.wire(),
            incarnation,
            setpoint,
        }
    }

    /// Checks version and run id and decodes sender and kind.
    pub fn decode(&self, run_id: u64) -> Result<Received, Rejected> {
        self.header.check(run_id)?;
        Ok(Received {
            sender: self.header.sender()?,
            tick: self.header.tick,
            kind: AnswerKind::from_wire(self.kind)?,
            incarnation: self.incarnation,
            setpoint: self.setpoint,
        })
    }
}
