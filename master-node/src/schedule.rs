//! Scripted parameter changes, sent at their tick.

use protocol::message::{ParameterMessage, Tick};

/// New parameters for one module at a given tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterChange {
    /// The tick during which the master sends the change (it arrives one tick later).
    pub tick: Tick,
    /// What it sends.
    pub message: ParameterMessage,
}

/// The master's side of the lockstep protocol: each tick it answers with the parameter messages
/// it sends during that tick.
#[derive(Debug, Clone, Default)]
pub struct Master {
    /// Changes not sent yet, latest first (so the next one is popped from the end).
    pending: Vec<ParameterChange>,
}

impl Master {
    /// A master that will send `changes` at their ticks. Changes of one tick go out in the order
    /// given, so the last one for a module wins.
    pub fn new(mut changes: Vec<ParameterChange>) -> Master {
        changes.sort_by_key(|c| c.tick);
        changes.reverse();
        Master { pending: changes }
    }

    /// Handles tick `tick`: the messages sent during it (every change due at or before `tick`).
    pub fn on_tick(&mut self, tick: Tick, out: &mut Vec<ParameterMessage>) {
        while let Some(next) = self.pending.last() {
            if next.tick > tick {
                break;
            }
            out.push(next.message);
            self.pending.pop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn change(tick: Tick, module: u32) -> ParameterChange {
        ParameterChange {
            tick,
            message: ParameterMessage {
                module,
                energy: 0.1,
                phase: 0.0,
            },
        }
    }

    #[test]
    fn changes_go_out_at_their_tick_in_tick_order() {
        let mut master = Master::new(vec![change(5, 1), change(2, 0), change(5, 2)]);
        let mut out = Vec::new();
        for tick in 0..5 {
            master.on_tick(tick, &mut out);
        }
        assert_eq!(out.iter().map(|m| m.module).collect::<Vec<_>>(), [0]);
        out.clear();
        master.on_tick(5, &mut out);
        assert_eq!(out.iter().map(|m| m.module).collect::<Vec<_>>(), [1, 2]);
        out.clear();
        master.on_tick(6, &mut out);
        assert!(out.is_empty());
    }
}
