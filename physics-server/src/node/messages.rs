//! The tick messages the server publishes.

use crate::core::ServerCore;
use protocol::bus::{
    Bell, BusError, Header, Ringer, RingerError, TickBells, TickFlag, TickMessage, TickPublisher,
};
use protocol::message::Tick;
use protocol::names::Sender;
use protocol::pose::Pose;
use protocol::robot::MAX_MODULES;

/// Begins the core's next tick and returns its message: the state at its start, the failed set
/// before it, and the acknowledgements the modules gave in the last tick.
pub(super) fn tick_message(core: &mut ServerCore, run_id: u64) -> TickMessage {
    let k = core.tick();
    let failed = core.failed().0;
    let row = core.begin_tick();
    let modules = row.angles.len();
    let mut message = TickMessage {
        header: Header::new(Sender::Server, run_id, k),
        stop: TickFlag::RunOn.wire(),
        modules: modules as u32,
        root: row.root,
        angles: [0.0; MAX_MODULES],
        failed,
        acks: [0; MAX_MODULES],
    };
    message.angles[..modules].copy_from_slice(&row.angles);
    message.acks[..modules].copy_from_slice(core.acks());
    message
}

/// The early message of tick `k` (lockstep): the modules may start it while the server steps the
/// physics of tick `k - 1`. It carries the tick and the failed set, not the state.
pub(super) fn early_message(core: &ServerCore, run_id: u64, k: Tick) -> TickMessage {
    TickMessage {
        header: Header::new(Sender::Server, run_id, k),
        stop: TickFlag::Early.wire(),
        modules: core.row().angles.len() as u32,
        root: Pose::default(),
        angles: [0.0; MAX_MODULES],
        failed: core.failed().0,
        acks: [0; MAX_MODULES],
    }
}

/// The message that ends the run after `ran` ticks.
pub(super) fn stop_message(core: &ServerCore, run_id: u64, ran: Tick) -> TickMessage {
    TickMessage {
        header: Header::new(Sender::Server, run_id, ran),
        stop: TickFlag::Stop.wire(),
        modules: core.row().angles.len() as u32,
        root: core.world().root_pose(),
        angles: [0.0; MAX_MODULES],
        failed: core.failed().0,
        acks: [0; MAX_MODULES],
    }
}

/// Whose bell a tick message rings: who acts on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Wake {
    /// The modules (an early tick): rung by the ringer's thread while the server steps on.
    Modules,
    /// The master (the state of a tick the modules started early).
    Master,
    /// Every participant (a tick that did not start early, the stop).
    Everyone,
}

/// The server's two tick bells. The modules' bell has a thread of its own
/// ([`protocol::bus::Ringer`]): waking a dozen modules costs more than the rest of a tick's
/// bus work, and the early tick's ring comes just before the physics step.
pub(super) struct ServerBells {
    modules: Ringer,
    master: Bell,
}

impl ServerBells {
    /// Gives the modules' bell its ringing thread.
    pub(super) fn new(bells: TickBells) -> Result<ServerBells, RingerError> {
        Ok(ServerBells {
            modules: Ringer::spawn(bells.modules)?,
            master: bells.master,
        })
    }
}

/// Publishes a tick message and rings the bells of those who act on it.
pub(super) fn publish_tick(
    publisher: &TickPublisher,
    bells: &ServerBells,
    message: TickMessage,
    wake: Wake,
) -> Result<(), BusError> {
    publisher
        .send_copy(message)
        .map_err(BusError::send("yamor/tick"))?;
    match wake {
        Wake::Modules => bells.modules.ring_later(),
        Wake::Master => bells.master.ring(),
        Wake::Everyone => {
            bells.modules.ring_now();
            bells.master.ring();
        }
    }
    Ok(())
}
