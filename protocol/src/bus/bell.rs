//! The barrier's doorbells: how the physics server wakes every participant for a new tick with
//! one system call, how a participant wakes the server when it has answered (with none when the
//! server is not asleep), and how each sleeps until then with one.
//!
//! A bell is a 32-bit ring counter and a count of sleepers in a shared-memory file of the run's
//! domain (`/dev/shm/<prefix>tick_bell`, `<prefix>pose_bell` and `<prefix>answer_bell`, removed
//! with the domain's other files), and a futex on the counter. The sender publishes its message
//! on the iceoryx2 service, then [`Bell::ring`]s: it increments the counter and, if anyone sleeps on the bell, wakes them
//! all (`FUTEX_WAKE`). A receiver reads the counter ([`Bell::seen`]) before it looks for
//! messages, and when it needs more it [`Bell::wait`]s for the counter to move on from what it
//! read (`FUTEX_WAIT`, with a timeout), so a ring between its look and its wait is never missed.
//!
//! A bell carries nothing but "look again": the messages, and every check of who sent them, stay
//! on the iceoryx2 services. A foreign ring only costs a spurious look. The bells replace
//! iceoryx2's events on the barrier (a unix datagram per listener and per notification, and per
//! wake-up four `fcntl`s, a `setsockopt` and two `recvfrom`s in the listener), which were most of
//! a module process's system calls per tick.

use super::domain::{BusDomain, SHM_DIR};
use super::futex::{self, Sharing};
use std::fs::OpenOptions;
use std::os::fd::AsRawFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

/// The bell's file holds one page: the ring counter, then the count of sleepers.
const BELL_BYTES: usize = 4096;

/// Which bell of the barrier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BellName {
    /// The server rings it after publishing a tick the modules act on; the modules sleep on it.
    Tick,
    /// The server rings it after publishing a tick with the state at its start; the master
    /// sleeps on it (in lockstep the modules start a tick before the server has that state, see
    /// [`super::TickFlag::Early`]).
    Pose,
    /// A participant rings it after answering; the server sleeps on it.
    Answer,
}

impl BellName {
    fn file(self) -> &'static str {
        match self {
            BellName::Tick => "tick_bell",
            BellName::Pose => "pose_bell",
            BellName::Answer => "answer_bell",
        }
    }
}

/// Opening a bell failed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("cannot open the bell {path}: {why}")]
pub struct BellError {
    /// The bell's shared-memory file.
    pub path: PathBuf,
    /// What the system said.
    pub why: String,
}

/// One of the barrier's doorbells, shared by the physics server and every participant.
pub struct Bell {
    base: *const AtomicU32,
}

// SAFETY: the pointer is to a shared mapping that lives as long as the bell; every access is
// atomic.
unsafe impl Send for Bell {}
// SAFETY: as above.
unsafe impl Sync for Bell {}

impl std::fmt::Debug for Bell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bell").field("seen", &self.seen()).finish()
    }
}

impl Bell {
    /// The file of bell `name` in `domain`.
    pub fn path(domain: &BusDomain, name: BellName) -> PathBuf {
        std::path::Path::new(SHM_DIR).join(format!("{}{}", domain.prefix, name.file()))
    }

    /// Opens bell `name` of `domain`, creating it (readable by this user only) if it is not
    /// there.
    pub fn open(domain: &BusDomain, name: BellName) -> Result<Bell, BellError> {
        let path = Bell::path(domain, name);
        let fail = |why: String| BellError {
            path: path.clone(),
            why,
        };
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .mode(0o600)
            .open(&path)
            .map_err(|e| fail(e.to_string()))?;
        let len = file.metadata().map_err(|e| fail(e.to_string()))?.len();
        if len < BELL_BYTES as u64 {
            // A new file is all zeros; growing an existing one keeps its counter.
            file.set_len(BELL_BYTES as u64)
                .map_err(|e| fail(e.to_string()))?;
        }
        // SAFETY: a shared, read-write mapping of the whole (one-page) file; checked below.
        let base = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                BELL_BYTES,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                file.as_raw_fd(),
                0,
            )
        };
        if base == libc::MAP_FAILED {
            return Err(fail(std::io::Error::last_os_error().to_string()));
        }
        // The mapping outlives the file descriptor, which closes here.
        Ok(Bell {
            base: base as *const AtomicU32,
        })
    }

    fn counter(&self) -> &AtomicU32 {
        // SAFETY: the mapping is page-aligned, one page long and mapped until drop.
        unsafe { &*self.base }
    }

    fn sleepers(&self) -> &AtomicU32 {
        // SAFETY: the second word of the same mapping.
        unsafe { &*self.base.add(1) }
    }

    /// The ring count now: read it before looking for a tick, and wait on it.
    pub fn seen(&self) -> u32 {
        self.counter().load(Ordering::Acquire)
    }

    /// Rings: everyone asleep on the bell wakes and looks for what was just published. No
    /// system call when nobody sleeps: a sleeper counts itself before it checks the counter, so
    /// either this ring sees it or it sees this ring.
    pub fn ring(&self) {
        self.counter().fetch_add(1, Ordering::SeqCst);
        if self.sleepers().load(Ordering::SeqCst) == 0 {
            return;
        }
        futex::wake(self.counter(), i32::MAX, Sharing::Processes);
    }

    /// Sleeps until the bell rings after `seen` was read (at once if it has already), a signal,
    /// or `timeout`. Returns whether it rang.
    pub fn wait(&self, seen: u32, timeout: Duration) -> bool {
        self.sleepers().fetch_add(1, Ordering::SeqCst);
        if self.counter().load(Ordering::SeqCst) == seen {
            futex::wait(self.counter(), seen, Some(timeout), Sharing::Processes);
        }
        self.sleepers().fetch_sub(1, Ordering::SeqCst);
        self.counter().load(Ordering::SeqCst) != seen
    }

    /// Like [`Bell::wait`], but first looks at the counter for up to `spin`, giving the
    /// processor away between looks (`sched_yield`), before it sleeps. A ring in that time
    /// wakes nobody: the ringer sees no sleeper and makes no system call, and the waiter is
    /// not sent to sleep and woken again (on a virtual machine a wake-up of an idle processor
    /// is the most expensive step of a tick). For a waiter whose ring is due shortly.
    pub fn wait_spinning(&self, seen: u32, spin: Duration, timeout: Duration) -> bool {
        let started = std::time::Instant::now();
        let spin = spin.min(timeout);
        while started.elapsed() < spin {
            if self.counter().load(Ordering::SeqCst) != seen {
                return true;
            }
            std::thread::yield_now();
        }
        self.wait(seen, timeout.saturating_sub(started.elapsed()))
    }
}

impl Drop for Bell {
    fn drop(&mut self) {
        // SAFETY: unmaps the mapping made in `open`, once.
        unsafe {
            libc::munmap(self.base as *mut libc::c_void, BELL_BYTES);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn domain(tag: &str) -> BusDomain {
        BusDomain {
            prefix: format!("ybelltest{}{tag}_", std::process::id()),
            root: std::env::temp_dir().join(format!("ybelltest-{}-{tag}", std::process::id())),
        }
    }

    #[test]
    fn a_ring_wakes_a_waiter_in_another_thread_through_a_second_opening_of_the_bell() {
        let d = domain("wake");
        let server = Bell::open(&d, BellName::Tick).expect("bell");
        let participant = Bell::open(&d, BellName::Tick).expect("bell");
        let seen = participant.seen();
        let started = Instant::now();
        let waiter = std::thread::spawn(move || {
            participant.wait(seen, Duration::from_secs(10));
            participant.seen()
        });
        std::thread::sleep(Duration::from_millis(50));
        server.ring();
        let after = waiter.join().expect("waiter");
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Tick));
        assert_eq!(after, seen + 1);
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "woken, not timed out"
        );
    }

    #[test]
    fn a_ring_before_the_wait_is_not_missed_and_an_unrung_bell_times_out() {
        let d = domain("early");
        let bell = Bell::open(&d, BellName::Tick).expect("bell");
        let seen = bell.seen();
        bell.ring();
        let started = Instant::now();
        bell.wait(seen, Duration::from_secs(10));
        let early = started.elapsed();
        let now = bell.seen();
        let started = Instant::now();
        bell.wait(now, Duration::from_millis(30));
        let waited = started.elapsed();
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Tick));
        assert!(
            early < Duration::from_secs(10),
            "returned at once: {early:?}"
        );
        assert!(
            waited >= Duration::from_millis(25),
            "slept until the timeout: {waited:?}"
        );
    }

    #[test]
    fn a_ring_during_the_spin_ends_the_wait_without_sleeping() {
        let d = domain("spin");
        let ringer = Bell::open(&d, BellName::Answer).expect("bell");
        let waiter = Bell::open(&d, BellName::Answer).expect("bell");
        let seen = waiter.seen();
        let started = Instant::now();
        let thread = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(2));
            ringer.ring();
        });
        let rang = waiter.wait_spinning(seen, Duration::from_secs(10), Duration::from_secs(20));
        let waited = started.elapsed();
        let _ = thread.join();
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Answer));
        assert!(rang);
        assert!(
            waited < Duration::from_secs(10),
            "spun to the end: {waited:?}"
        );
    }

    #[test]
    fn a_spinning_wait_without_a_ring_ends_at_its_timeout() {
        let d = domain("spin-timeout");
        let bell = Bell::open(&d, BellName::Answer).expect("bell");
        let seen = bell.seen();
        let started = Instant::now();
        let rang = bell.wait_spinning(seen, Duration::from_millis(5), Duration::from_millis(20));
        let waited = started.elapsed();
        let _ = std::fs::remove_file(Bell::path(&d, BellName::Answer));
        assert!(!rang);
        assert!(
            waited >= Duration::from_millis(20),
            "returned early: {waited:?}"
        );
    }
}
