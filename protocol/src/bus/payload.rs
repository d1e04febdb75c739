//! The payloads on the bus, defined once for every process. iceoryx2 identifies a payload type
//! across processes by its type name, size and alignment.

use crate::message::{SetpointMessage, StateMessage, Tick};
use crate::pose::Pose;
use crate::robot::MAX_MODULES;
use iceoryx2::prelude::ZeroCopySend;

/// Version of the bus protocol; a message of another version is rejected.
pub const PROTOCOL_VERSION: u32 = 2;

/// Sender id of the physics server.
pub const SENDER_SERVER: u32 = u32::MAX;
/// Sender id of the master.
pub const SENDER_MASTER: u32 = u32::MAX - 1;

/// Carried by every message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::Header")]
pub struct Header {
    /// [`PROTOCOL_VERSION`] of the sender.
    pub version: u32,
    /// Module index of the sender, or [`SENDER_SERVER`] / [`SENDER_MASTER`].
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
    #[error("sender {got} is not the expected sender {expected}")]
    Sender { got: u32, expected: u32 },
    #[error("malformed payload: {0}")]
    Malformed(&'static str),
}

impl Header {
    /// A header of this protocol version.
    pub fn new(sender: u32, run_id: u64, tick: Tick) -> Header {
        Header {
            version: PROTOCOL_VERSION,
            sender,
            run_id,
            tick,
        }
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
    /// 1 when the run is over: participants stop.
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

/// Kinds of [`Answer`].
pub mod answer_kind {
    /// "I am here": sent until the first tick arrives, so the server knows who takes part.
    pub const HELLO: u32 = 0;
    /// A module's setpoint for the tick.
    pub const SETPOINT: u32 = 1;
    /// The master has handled the tick.
    pub const ACK: u32 = 2;
    /// The master has handled the tick and the run should end after it (the optimisation is
    /// over and the scenario asks to stop then).
    pub const ACK_STOP: u32 = 3;
}

/// What a participant answers the physics server each tick.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("yamor::Answer")]
pub struct Answer {
    /// Sender is the module or the master; `tick` is the tick answered.
    pub header: Header,
    /// One of [`answer_kind`].
    pub kind: u32,
    /// The sending process's id: which process of the participant this is. A hello from the
    /// process the server already knows (sent again before it saw its first tick) is not a new
    /// process; a hello from another one is.
    pub incarnation: u64,
    /// The setpoint (for [`answer_kind::SETPOINT`]).
    pub setpoint: SetpointMessage,
}
