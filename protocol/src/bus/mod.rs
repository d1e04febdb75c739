//! The iceoryx2 bus: payloads, service names, and the one helper through which every process
//! opens every service with the same settings, sized for the robot.
//!
//! Services (each publish-subscribe service is paired with an event service of the same name, on
//! which senders `notify()` after `send()` so that receivers can block instead of spinning):
//!
//! | service | publishers | subscribers | payload |
//! |---|---|---|---|
//! | `yamor/tick` | physics server | modules, master | [`TickMessage`] |
//! | `yamor/answer` | modules, master | physics server | [`Answer`] |
//! | `yamor/state/<i>` | module i | its children | [`StateEnvelope`] |
//! | `yamor/parameters` | master | modules (history 1: a late joiner gets the last vector) | postcard bytes of `Vec<ParameterMessage>`, [`Header`] as user header |
//!
//! Isolation: every run has its own domain ([`BusDomain`]: an iceoryx2 prefix and root folder),
//! so concurrent runs never see each other.

mod payload;
mod services;

pub use payload::{
    Answer, Header, PROTOCOL_VERSION, Rejected, SENDER_MASTER, SENDER_SERVER, StateEnvelope,
    TickMessage, answer_kind,
};
pub use services::{
    AnswerListener, AnswerNotifier, AnswerPublisher, AnswerSubscriber, Bus, BusError,
    ParameterPublisher, ParameterSubscriber, StatePublisher, StateSubscriber, TickListener,
    TickNotifier, TickPublisher, TickSubscriber, decode_parameters, encode_parameters,
};

use std::path::PathBuf;

/// Environment variable naming the run's iceoryx2 prefix.
pub const ENV_PREFIX: &str = "YAMOR_BUS_PREFIX";
/// Environment variable naming the run's iceoryx2 root folder.
pub const ENV_ROOT: &str = "YAMOR_BUS_ROOT";

/// A run's private iceoryx2 domain.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BusDomain {
    /// Prefix of every iceoryx2 file and shared-memory segment of the run.
    pub prefix: String,
    /// Root folder of the run's iceoryx2 files.
    pub root: PathBuf,
}

impl BusDomain {
    /// The domain named by [`ENV_PREFIX`] and [`ENV_ROOT`], as the supervisor sets them.
    pub fn from_env() -> Result<BusDomain, BusError> {
        let get = |name: &'static str| {
            std::env::var(name).map_err(|_| BusError::Domain(format!("{name} is not set")))
        };
        Ok(BusDomain {
            prefix: get(ENV_PREFIX)?,
            root: PathBuf::from(get(ENV_ROOT)?),
        })
    }
}
