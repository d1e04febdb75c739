//! The tick messages the server publishes.

use crate::core::ServerCore;
use protocol::bus::{BusError, Header, TickBell, TickFlag, TickMessage, TickPublisher};
use protocol::message::Tick;
use protocol::names::Sender;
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

/// Publishes a tick message and rings the tick bell: every participant wakes.
pub(super) fn publish_tick(
    publisher: &TickPublisher,
    bell: &TickBell,
    message: TickMessage,
) -> Result<(), BusError> {
    publisher
        .send_copy(message)
        .map_err(BusError::send("yamor/tick"))?;
    bell.ring();
    Ok(())
}
