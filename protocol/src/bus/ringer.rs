//! A bell rung from a thread of its own, so that the thread that asks for the ring does not pay
//! for the wake-ups.
//!
//! Ringing a bell with many sleepers costs the ringer a wake-up per sleeper inside one system
//! call: about 80 us for the 13 modules of the 11-DOF robot on a 2-core virtual machine, most
//! of it sending the idle processor its wake-up interrupt. The physics server rings the modules'
//! bell for an early tick just before it steps the physics (docs/architecture.md, "One tick"),
//! so those 80 us delayed every tick. Through a [`Ringer`] it wakes one thread (one sleeper, of
//! this process), and that thread rings the bell on the other processor while the server steps.

use super::bell::Bell;
use super::futex::{self, Sharing};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::thread::JoinHandle;

/// Starting the ringer's thread failed.
#[derive(Debug, thiserror::Error)]
#[error("cannot start the thread that rings the bell: {0}")]
pub struct RingerError(#[from] std::io::Error);

/// What the asking thread and the ringing thread share.
struct Shared {
    bell: Bell,
    /// Rings asked for so far; the ringing thread sleeps on it (a futex of this process).
    requests: AtomicU32,
    /// Whether the ringing thread is asleep or about to be (the ask then wakes it).
    asleep: AtomicBool,
    /// Set by [`Drop`]: ring what was asked, then end.
    stop: AtomicBool,
}

/// Owns a bell and a thread that rings it when asked ([`Ringer::ring_later`]).
pub struct Ringer {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for Ringer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ringer")
            .field("bell", &self.shared.bell)
            .finish()
    }
}

impl Ringer {
    /// Starts the thread that will ring `bell`.
    pub fn spawn(bell: Bell) -> Result<Ringer, RingerError> {
        let shared = Arc::new(Shared {
            bell,
            requests: AtomicU32::new(0),
            asleep: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        });
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("bell-ringer".into())
            .spawn(move || ring_when_asked(&theirs))?;
        Ok(Ringer {
            shared,
            thread: Some(thread),
        })
    }

    /// Asks the thread to ring the bell, and returns: everything published before this call is
    /// published before the ring. Costs one wake-up of one thread when it sleeps, none when it
    /// is awake (it then sees the ask before it sleeps again).
    pub fn ring_later(&self) {
        self.shared.requests.fetch_add(1, Ordering::SeqCst);
        if self.shared.asleep.load(Ordering::SeqCst) {
            futex::wake(&self.shared.requests, 1, Sharing::Threads);
        }
    }

    /// Rings the bell from this thread, at once.
    pub fn ring_now(&self) {
        self.shared.bell.ring();
    }
}

/// The ringing thread: one ring per batch of asks, until the stop.
fn ring_when_asked(shared: &Shared) {
    // Woken once per tick, just before the physics step: it must not wait for a processor.
    super::slice::ask_short_slice_or_log();
    let mut done = 0u32;
    loop {
        shared.asleep.store(true, Ordering::SeqCst);
        if shared.requests.load(Ordering::SeqCst) == done && !shared.stop.load(Ordering::SeqCst) {
            futex::wait(&shared.requests, done, None, Sharing::Threads);
        }
        shared.asleep.store(false, Ordering::SeqCst);
        let asked = shared.requests.load(Ordering::SeqCst);
        if asked != done {
            done = asked;
            shared.bell.ring();
        }
        if shared.stop.load(Ordering::SeqCst) {
            return;
        }
    }
}

impl Drop for Ringer {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        self.shared.requests.fetch_add(1, Ordering::SeqCst);
        futex::wake(&self.shared.requests, 1, Sharing::Threads);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::{BellName, BusDomain};
    use std::sync::mpsc;
    use std::time::Duration;

    fn domain(tag: &str) -> BusDomain {
        BusDomain {
            prefix: format!("yringertest{}{tag}_", std::process::id()),
            root: std::env::temp_dir().join(format!("yringertest-{}-{tag}", std::process::id())),
        }
    }

    #[test]
    fn a_ring_asked_of_the_ringer_wakes_a_waiter_on_its_bell_in_another_opening() {
        let d = domain("wake");
        let ringer = Ringer::spawn(Bell::open(&d, BellName::Tick).expect("bell")).expect("ringer");
        let participant = Bell::open(&d, BellName::Tick).expect("bell");
        let mut rang = Vec::new();
        for _ in 0..3 {
            let seen = participant.seen();
            let (tx, rx) = mpsc::channel();
            let waiter = Bell::open(&d, BellName::Tick).expect("bell");
            std::thread::spawn(move || {
                let _ = tx.send(waiter.wait(seen, Duration::from_secs(10)));
            });
            std::thread::sleep(Duration::from_millis(20));
            ringer.ring_later();
            rang.push(rx.recv_timeout(Duration::from_secs(20)).unwrap_or(false));
        }
        drop(ringer);
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Tick));
        assert_eq!(rang, [true, true, true], "every ask rang the bell");
    }

    #[test]
    fn dropping_the_ringer_rings_what_was_asked_and_ends_its_thread() {
        let d = domain("drop");
        let bell = Bell::open(&d, BellName::Tick).expect("bell");
        let seen = bell.seen();
        let ringer = Ringer::spawn(Bell::open(&d, BellName::Tick).expect("bell")).expect("ringer");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            ringer.ring_later();
            drop(ringer);
            let _ = tx.send(());
        });
        let ended = rx.recv_timeout(Duration::from_secs(20)).is_ok();
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Tick));
        assert!(ended, "the drop returned");
        assert_ne!(bell.seen(), seen, "the ask was rung");
    }
}
