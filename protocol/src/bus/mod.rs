//! The iceoryx2 bus: payloads, service names, and the one helper through which every process
//! opens every service with the same settings, sized for the robot.
//!
//! Services (the tick and answer services each have a [`Bell`], a futex in the domain's shared
//! memory, which senders ring after `send()` so that receivers can block instead of spinning):
//!
//! | service | publishers | subscribers | payload |
//! |---|---|---|---|
//! | `yamor/tick` | physics server | modules, master | [`TickMessage`] |
//! | `yamor/answer` | modules, master | physics server | [`Answer`] |
//! | `yamor/state/<i>` | module i | the modules whose delivery parent it is (its children, until a re-routing) | [`StateEnvelope`] |
//! | `yamor/parameters` | master | modules (history 1: a late joiner gets the last vector) | postcard bytes of a [`crate::message::MasterBroadcast`] (the vector, and the fitness when the modules learn), [`Header`] as user header |
//!
//! Isolation: every run has its own domain ([`BusDomain`]: an iceoryx2 prefix and root folder),
//! so concurrent runs never see each other.

mod bell;
mod domain;
mod futex;
mod participant;
mod payload;
mod ringer;
mod services;
mod slice;

pub use bell::{Bell, BellError, BellName};
pub use domain::{BusDomain, SHM_DIR};
pub use participant::{Participant, TickError};
pub use payload::{
    Answer, AnswerKind, Header, PROTOCOL_VERSION, Received, Rejected, StateEnvelope, TickFlag,
    TickMessage, TopologyMessage,
};
pub use ringer::{Ringer, RingerError};
pub use services::{
    AnswerListener, AnswerNotifier, AnswerPublisher, AnswerSubscriber, Bus, BusError, ListedNode,
    NodeLiveness, ParameterPublisher, ParameterSubscriber, StatePublisher, StateSubscriber,
    TickBell, TickBells, TickPublisher, TickSubscriber, TopologyPublisher, TopologySubscriber,
    decode_parameters, encode_parameters, list_nodes, reach_new_subscribers, remove_dead_nodes,
};
pub use slice::{ask_short_slice, ask_short_slice_or_log};

/// Environment variable naming the run's iceoryx2 prefix.
pub const ENV_PREFIX: &str = "YAMOR_BUS_PREFIX";
/// Environment variable naming the run's iceoryx2 root folder.
pub const ENV_ROOT: &str = "YAMOR_BUS_ROOT";
/// Environment variable naming the run id (decimal).
pub const ENV_RUN_ID: &str = "YAMOR_RUN_ID";
/// Environment variable naming the run directory.
pub const ENV_RUN_DIR: &str = "YAMOR_RUN_DIR";
