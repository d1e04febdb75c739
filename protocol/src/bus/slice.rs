//! Asks the kernel for a short scheduling slice for the thread that calls it, so that a bus
//! process woken by a ring runs at once instead of queueing behind a busy neighbour.
//!
//! A tick wakes every process of the run once or twice, and each wake-up must be served before
//! the tick can close. On a machine whose processors are busy with other work, a woken process
//! waits for the running one to use up its slice (milliseconds) unless it may preempt it; since
//! Linux 6.12 a task that asks for a shorter slice (`sched_setattr`, `sched_runtime` of a
//! `SCHED_OTHER` task, 0.1 to 100 ms, no privilege needed) gets an earlier deadline and may
//! preempt on wake-up. The slice is the time a process may run before the scheduler looks at
//! the others: a module's or the master's tick takes tens of microseconds, so a short slice
//! costs them nothing. Its share of the processor is unchanged (that is its nice value), and
//! older kernels ignore the request for ordinary tasks. Nothing a process computes depends on
//! it.

/// The slice the bus processes ask for, ns: the shortest the kernel grants.
const SLICE_NS: u64 = 100_000;

/// Asks for a [`SLICE_NS`] slice for the calling thread, keeping its policy and nice value.
/// Returns the system's refusal, if any (an old kernel or a sandbox that forbids the call):
/// the run works the same without it.
pub fn ask_short_slice() -> Result<(), std::io::Error> {
    // SAFETY: getpriority(2) of this process reads its nice value; -1 is a valid value, so errno
    // is not checked (a failure leaves nice 0, which sched_setattr then refuses if lowering it).
    let nice = unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
    let attr = libc::sched_attr {
        size: std::mem::size_of::<libc::sched_attr>() as u32,
        sched_policy: libc::SCHED_OTHER as u32,
        sched_flags: 0,
        sched_nice: nice,
        sched_priority: 0,
        sched_runtime: SLICE_NS,
        sched_deadline: 0,
        sched_period: 0,
    };
    // SAFETY: sched_setattr(2) on the calling thread (pid 0) with a fully initialised attribute
    // of the size it declares; it only reads `attr`.
    let done = unsafe {
        libc::syscall(
            libc::SYS_sched_setattr,
            0,
            &attr as *const libc::sched_attr,
            0u32,
        )
    };
    if done == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// [`ask_short_slice`], logging a refusal (at debug level: it changes only how soon a woken
/// process runs).
pub fn ask_short_slice_or_log() {
    if let Err(why) = ask_short_slice() {
        tracing::debug!(%why, "no short scheduling slice");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slice the kernel holds for this thread, ns, when it reports it (`/proc` with
    /// scheduler statistics).
    fn slice_now() -> Option<u64> {
        let tid = unsafe { libc::syscall(libc::SYS_gettid) };
        let text = std::fs::read_to_string(format!("/proc/self/task/{tid}/sched")).ok()?;
        let line = text.lines().find(|l| l.starts_with("se.slice"))?;
        line.split(':').nth(1)?.trim().parse().ok()
    }

    /// Whether the running kernel grants custom slices to ordinary tasks (Linux 6.12 on).
    fn kernel_has_custom_slices() -> bool {
        let Ok(release) = std::fs::read_to_string("/proc/sys/kernel/osrelease") else {
            return false;
        };
        let mut parts = release.trim().split(['.', '-']);
        let major: u32 = parts.next().and_then(|p| p.parse().ok()).unwrap_or(0);
        let minor: u32 = parts.next().and_then(|p| p.parse().ok()).unwrap_or(0);
        (major, minor) >= (6, 12)
    }

    #[test]
    fn a_granted_short_slice_is_the_one_asked_for_and_leaves_the_nice_value() {
        // Its own thread: the request changes only the calling thread.
        std::thread::spawn(|| {
            let nice = unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
            let granted = ask_short_slice().is_ok();
            if granted
                && kernel_has_custom_slices()
                && let Some(slice) = slice_now()
            {
                assert_eq!(slice, SLICE_NS);
            }
            assert_eq!(unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) }, nice);
        })
        .join()
        .expect("thread");
    }
}
