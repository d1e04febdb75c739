//! Helpers of the supervisor tests: `sh` and `sleep` stand in for the run's processes.
#![allow(dead_code, unused_imports)]

use launch::supervisor::{
    BusDomain, ExitHow, ProcessSpec, PsTable, RestartPolicy, Role, RunOutcome, RunPlan, StopHandle,
    StopLadder, SuperviseError, SupervisorEvent, list_runs, registry, supervise, supervise_with,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Longest any supervised run of these tests may take.
pub const LIMIT: Duration = Duration::from_secs(20);

/// A run id no other test (of this or a concurrent test process) uses.
pub fn run_id() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    (u64::from(std::process::id()) << 32 | u64::from(nanos & 0xffff) << 16)
        + NEXT.fetch_add(1, Ordering::SeqCst)
}

pub fn sh(name: &str, script: &str, role: Role) -> ProcessSpec {
    ProcessSpec::new(name, "sh", role).args(["-c", script])
}

pub fn sleeper(name: &str, seconds: &str) -> ProcessSpec {
    ProcessSpec::new(name, "sleep", Role::Participant).args([seconds])
}

/// A plan in `dir` with a short stop ladder and the test's own registry.
pub fn plan(dir: &Path, processes: Vec<ProcessSpec>) -> RunPlan {
    let mut plan = RunPlan::new(run_id(), dir.join("run"), processes);
    plan.registry = dir.join("runs");
    plan.stop = StopLadder {
        grace: Duration::from_millis(400),
        term: Duration::from_millis(400),
    };
    plan
}

/// A supervised run on its own thread.
pub struct Run {
    events: Receiver<SupervisorEvent>,
    done: Receiver<Result<RunOutcome, SuperviseError>>,
    seen: Vec<SupervisorEvent>,
    pub stop: StopHandle,
}

pub fn start(plan: &RunPlan) -> Run {
    let (etx, events) = mpsc::channel();
    let (dtx, done) = mpsc::channel();
    let stop = StopHandle::new();
    let (plan, handle) = (plan.clone(), stop.clone());
    std::thread::spawn(move || {
        let result = supervise_with(&plan, &handle, |e| {
            let _ = etx.send(e);
        });
        let _ = dtx.send(result);
    });
    Run {
        events,
        done,
        seen: Vec::new(),
        stop,
    }
}

impl Run {
    /// The first event (seen from now on) that `pick` accepts.
    pub fn wait_for<T>(&mut self, mut pick: impl FnMut(&SupervisorEvent) -> Option<T>) -> T {
        let deadline = Instant::now() + LIMIT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let event = self
                .events
                .recv_timeout(left)
                .expect("the awaited event came");
            let picked = pick(&event);
            self.seen.push(event);
            if let Some(t) = picked {
                return t;
            }
        }
    }

    pub fn started(&mut self, name: &str) -> u32 {
        self.wait_for(|e| match e {
            SupervisorEvent::Started { name: n, pid, .. } if n == name => Some(*pid),
            _ => None,
        })
    }

    pub fn finish(mut self) -> (Result<RunOutcome, SuperviseError>, Vec<SupervisorEvent>) {
        let result = self
            .done
            .recv_timeout(LIMIT)
            .expect("supervise returned in time");
        self.seen.extend(self.events.try_iter());
        (result, self.seen)
    }
}

/// Whether `pid` runs (a zombie does not).
pub fn running(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    let state = stat
        .rsplit(')')
        .next()
        .and_then(|s| s.split_whitespace().next());
    !matches!(state, Some("Z" | "X") | None)
}

/// Whether any live process is in process group `pgid`.
pub fn group_running(pgid: u32) -> bool {
    let Ok(procs) = std::fs::read_dir("/proc") else {
        return false;
    };
    procs.flatten().any(|p| {
        let Ok(pid) = p.file_name().to_string_lossy().parse::<u32>() else {
            return false;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            return false;
        };
        let fields: Vec<&str> = stat
            .rsplit(')')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        fields.first().is_some_and(|s| *s != "Z")
            && fields.get(2) == Some(&pgid.to_string().as_str())
    })
}

/// A Clock that ends the run cleanly on SIGINT; it prints `ready` once its trap is set. (`wait`
/// lets the trap run at once; the background `sleep` ignores SIGINT and is swept with the
/// Clock's process group.)
pub const TRAP_INT: &str = "trap 'echo clock got SIGINT; exit 0' INT; echo ready; sleep 30 & wait";

/// Waits until the log of `name` contains `text`.
pub fn wait_for_log(plan: &RunPlan, name: &str, text: &str) {
    let path = plan.run_dir.join("logs").join(format!("{name}.log"));
    let deadline = Instant::now() + LIMIT;
    while !std::fs::read_to_string(&path).is_ok_and(|l| l.contains(text)) {
        assert!(Instant::now() < deadline, "{name} never logged {text:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

pub fn log(plan: &RunPlan, name: &str) -> String {
    std::fs::read_to_string(plan.run_dir.join("logs").join(format!("{name}.log")))
        .expect("the process log exists")
}

pub fn registry_files(plan: &RunPlan) -> Vec<PathBuf> {
    std::fs::read_dir(&plan.registry)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

pub fn pids(events: &[SupervisorEvent]) -> Vec<u32> {
    let pid = |e: &SupervisorEvent| match e {
        SupervisorEvent::Started { pid, .. } => Some(*pid),
        _ => None,
    };
    events.iter().filter_map(pid).collect()
}
