//! The two futex calls under the bells ([`super::Bell`], [`super::Ringer`]): sleep while a word
//! holds a value, and wake those asleep on it.

use std::sync::atomic::AtomicU32;
use std::time::Duration;

/// Whose waiters share a futex word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Sharing {
    /// Processes that map the same file (the bells in the run's shared memory).
    Processes,
    /// Threads of this process only (cheaper for the kernel to look up).
    Threads,
}

impl Sharing {
    fn op(self, op: libc::c_int) -> libc::c_int {
        match self {
            Sharing::Processes => op,
            Sharing::Threads => op | libc::FUTEX_PRIVATE_FLAG,
        }
    }
}

/// Sleeps while `word` holds `expected`, until a wake, a signal or `timeout` (none: no bound).
/// Returns at once when the word no longer holds `expected`.
pub(super) fn wait(word: &AtomicU32, expected: u32, timeout: Option<Duration>, sharing: Sharing) {
    let timeout = timeout.map(|t| libc::timespec {
        tv_sec: t.as_secs() as libc::time_t,
        tv_nsec: t.subsec_nanos() as libc::c_long,
    });
    let timeout_ptr = timeout
        .as_ref()
        .map_or(std::ptr::null(), |t| t as *const libc::timespec);
    // SAFETY: FUTEX_WAIT on a live, aligned 32-bit word, with a relative timeout or none; it
    // only reads the word.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr() as *const u32,
            sharing.op(libc::FUTEX_WAIT),
            expected,
            timeout_ptr,
            std::ptr::null::<u32>(),
            0u32,
        );
    }
}

/// Wakes up to `count` of those asleep on `word`.
pub(super) fn wake(word: &AtomicU32, count: i32, sharing: Sharing) {
    // SAFETY: FUTEX_WAKE on a live, aligned 32-bit word; it only wakes waiters.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr() as *const u32,
            sharing.op(libc::FUTEX_WAKE),
            count,
            std::ptr::null::<libc::timespec>(),
            std::ptr::null::<u32>(),
            0u32,
        );
    }
}
