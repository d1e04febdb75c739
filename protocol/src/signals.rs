//! A stop flag raised by SIGINT and SIGTERM, for the processes' loops.
//!
//! iceoryx2's own signal handling is disabled on every node (it swallows SIGTERM); instead each
//! process checks this flag every time it wakes up, ends its loop, and drops its ports cleanly.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn raise(_signal: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

/// Installs the handler for SIGINT and SIGTERM and returns the flag they raise.
pub fn install_stop_flag() -> &'static AtomicBool {
    let handler = raise as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
    &STOP
}

/// Whether a stop was asked for.
pub fn stop_requested(flag: &AtomicBool) -> bool {
    flag.load(Ordering::SeqCst)
}
