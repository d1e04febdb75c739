//! The run itself: start every process (the Clock first), watch them until the Clock ends or an
//! interrupt arrives, restart crashed participants by their policy, then stop the rest.

use super::child::{self, Running, Sent};
use super::control;
use super::error::{SpawnError, SuperviseError};
use super::outcome::{ProcessExit, RunOutcome, SupervisorEvent};
use super::registry::{self, LiveProcess, LiveRun};
use super::spec::{RESTART_DELAY, RestartPolicy, Role, RunPlan, StopLadder};
use super::wake::{StopHandle, Wake, Wakers};
use std::path::PathBuf;
use std::time::Duration;
use tokio::task::JoinHandle;
use tokio::time::Instant;

/// Every process of the run and what became of them.
pub(super) struct Fleet<'a> {
    pub plan: &'a RunPlan,
    logs: PathBuf,
    start: Instant,
    pub running: Vec<Running>,
    pub exits: Vec<ProcessExit>,
    pub pipes: Vec<JoinHandle<()>>,
    /// Restarts so far, per process of the plan.
    restarts: Vec<u32>,
    /// Restarts due: (process index, when).
    due: Vec<(usize, Instant)>,
    on_event: &'a mut dyn FnMut(SupervisorEvent),
    pub wakers: Wakers,
    /// Interrupts received so far, and how many of them had arrived when the stop began: one
    /// more hurries the ladder.
    pub interrupts: u32,
    pub interrupts_at_stop: u32,
    entry: LiveRun,
}

/// Runs `plan` to the end. The caller removes the bus and the registry entry afterwards.
pub(super) async fn run(
    plan: &RunPlan,
    stop: StopHandle,
    on_event: &mut dyn FnMut(SupervisorEvent),
) -> Result<RunOutcome, SuperviseError> {
    if let Some(spec) = plan.processes.iter().find(|p| !child::findable(p)) {
        return Err(SpawnError::NotFound {
            name: spec.name.clone(),
            program: spec.program.clone(),
        }
        .into());
    }
    let logs = plan.run_dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(|source| SuperviseError::LogDir {
        path: logs.clone(),
        source,
    })?;
    let wakers = Wakers::new(stop).map_err(SuperviseError::Signals)?;
    let mut fleet = Fleet {
        plan,
        logs,
        start: Instant::now(),
        running: Vec::new(),
        exits: Vec::new(),
        pipes: Vec::new(),
        restarts: vec![0; plan.processes.len()],
        due: Vec::new(),
        on_event,
        wakers,
        interrupts: 0,
        interrupts_at_stop: 0,
        entry: entry(plan),
    };
    let clock_first = plan
        .processes
        .iter()
        .enumerate()
        .filter(|(_, p)| p.role == Role::Clock);
    let rest = plan
        .processes
        .iter()
        .enumerate()
        .filter(|(_, p)| p.role != Role::Clock);
    for (index, _) in clock_first.chain(rest) {
        if let Err(e) = fleet.start(index) {
            tracing::error!(error = %e, "spawn failed: stopping the run");
            fleet.abort(plan.stop.term).await;
            return Err(e.into());
        }
    }
    if let Err(e) = registry::write(&plan.registry, &fleet.entry) {
        fleet.abort(plan.stop.term).await;
        return Err(e.into());
    }
    let interrupted = fleet.watch().await;
    fleet.interrupts_at_stop = fleet.interrupts;
    fleet.emit(SupervisorEvent::Stopping);
    if interrupted {
        fleet.interrupt_clock(plan.stop.grace).await;
    }
    fleet.ladder(plan.stop).await;
    fleet.drain().await;
    Ok(fleet.outcome(interrupted))
}

/// The registry entry of `plan`, without processes yet.
pub(super) fn entry(plan: &RunPlan) -> LiveRun {
    LiveRun {
        run_id: plan.run_id,
        run_dir: plan.run_dir.clone(),
        bus_prefix: plan.bus.prefix.clone(),
        bus_root: plan.bus.root.clone(),
        supervisor_pid: std::process::id(),
        started_unix: registry::now_unix(),
        processes: Vec::new(),
    }
}

impl Fleet<'_> {
    pub fn emit(&mut self, event: SupervisorEvent) {
        (self.on_event)(event);
    }

    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }

    /// Spawns process `index` (its next instance) and lists it in the registry entry.
    fn start(&mut self, index: usize) -> Result<(), SpawnError> {
        let restart = self.restarts[index];
        let r = child::spawn(self.plan, index, restart, &self.logs)?;
        let live = LiveProcess {
            name: r.name.clone(),
            pid: r.pid,
            role: r.role.as_str().into(),
            alive: true,
        };
        match self
            .entry
            .processes
            .iter_mut()
            .find(|p| p.name == live.name)
        {
            Some(p) => *p = live,
            None => self.entry.processes.push(live),
        }
        let event = SupervisorEvent::Started {
            name: r.name.clone(),
            pid: r.pid,
            restart,
        };
        self.running.push(r);
        self.emit(event);
        Ok(())
    }

    /// Reaps every process that has exited, records and reports it; during the run, schedules
    /// the restart of a crashed participant whose policy allows one.
    pub fn reap(&mut self, during_run: bool) {
        let mut i = 0;
        while i < self.running.len() {
            let Some(status) = self.running[i].try_reap() else {
                i += 1;
                continue;
            };
            let r = self.running.remove(i);
            let index = r.index;
            let exit = r.exit(Some(status), self.elapsed());
            self.pipes.extend(r.finish());
            let allowed = match self.plan.processes[index].restart {
                RestartPolicy::Never => 0,
                RestartPolicy::OnFailure { max_restarts } => max_restarts,
            };
            let restart = during_run
                && exit.crashed
                && exit.role == Role::Participant
                && self.restarts[index] < allowed;
            self.record(exit);
            if restart {
                self.restarts[index] += 1;
                self.due.push((index, Instant::now() + RESTART_DELAY));
            }
        }
    }

    /// Records an exit and reports it.
    pub fn record(&mut self, exit: ProcessExit) {
        if exit.crashed {
            tracing::warn!(process = %exit.name, pid = exit.pid, "{exit}");
        } else {
            tracing::info!(process = %exit.name, pid = exit.pid, "{exit}");
        }
        self.exits.push(exit.clone());
        self.emit(SupervisorEvent::Exited(exit));
    }

    /// Counts an interrupt and reports it.
    pub fn interrupt(&mut self, signal: Option<i32>) {
        self.interrupts += 1;
        tracing::warn!(?signal, count = self.interrupts, "supervisor interrupted");
        self.emit(SupervisorEvent::Interrupted { signal });
    }

    pub fn clock_running(&self) -> bool {
        self.running.iter().any(|r| r.role == Role::Clock)
    }

    /// Watches the run until the Clock has exited (false) or an interrupt arrived (true).
    async fn watch(&mut self) -> bool {
        loop {
            self.reap(true);
            if !self.clock_running() {
                return false;
            }
            if self.interrupts > 0 {
                return true;
            }
            let now = Instant::now();
            let (ready, later): (Vec<_>, Vec<_>) = self.due.drain(..).partition(|d| d.1 <= now);
            self.due = later;
            for (index, _) in ready {
                if let Err(e) = self.start(index) {
                    tracing::error!(error = %e, "restart failed; the process stays down");
                    let name = self.plan.processes[index].name.clone();
                    let error = e.to_string();
                    self.emit(SupervisorEvent::RestartFailed { name, error });
                }
                if let Err(e) = registry::write(&self.plan.registry, &self.entry) {
                    tracing::warn!(error = %e, "cannot update the run registry");
                }
            }
            for name in control::take_restarts(&self.plan.run_dir) {
                self.restart_on_request(&name);
            }
            let next = self.due.iter().map(|d| d.1).min();
            let deadline = next.unwrap_or(now + control::POLL).min(now + control::POLL);
            if let Wake::Interrupt(signal) = self.wakers.next(deadline).await {
                self.interrupt(signal);
            }
        }
    }

    /// `yamor restart`: starts participant `name` again if it is not running.
    fn restart_on_request(&mut self, name: &str) {
        let Some(index) = self
            .plan
            .processes
            .iter()
            .position(|p| p.name == name && p.role == Role::Participant)
        else {
            tracing::warn!(
                process = name,
                "restart requested for an unknown participant"
            );
            return;
        };
        if self.running.iter().any(|r| r.index == index) {
            tracing::warn!(process = name, "restart requested, but it is running");
            return;
        }
        tracing::warn!(process = name, "restart requested: starting it again");
        self.restarts[index] += 1;
        if let Err(e) = self.start(index) {
            let error = e.to_string();
            self.emit(SupervisorEvent::RestartFailed {
                name: name.to_string(),
                error,
            });
        }
        if let Err(e) = registry::write(&self.plan.registry, &self.entry) {
            tracing::warn!(error = %e, "cannot update the run registry");
        }
    }

    /// Stops what was started after a failed start: straight to SIGTERM, then SIGKILL.
    async fn abort(&mut self, term: Duration) {
        self.interrupts_at_stop = self.interrupts;
        self.emit(SupervisorEvent::Stopping);
        let ladder = StopLadder {
            grace: Duration::ZERO,
            term,
        };
        self.ladder(ladder).await;
        self.drain().await;
    }

    fn outcome(&mut self, interrupted: bool) -> RunOutcome {
        let clock = self
            .exits
            .iter()
            .rev()
            .find(|e| e.role == Role::Clock)
            .cloned()
            .unwrap_or_else(|| never_reaped(self.plan, self.elapsed()));
        RunOutcome {
            run_id: self.plan.run_id,
            clock,
            exits: std::mem::take(&mut self.exits),
            interrupted,
            removed_bus_entries: 0,
            wall: self.elapsed(),
        }
    }
}

/// The Clock's record when it was never seen to exit (cannot happen after the ladder's reap).
fn never_reaped(plan: &RunPlan, at: Duration) -> ProcessExit {
    ProcessExit {
        name: plan.clock().map(|c| c.name.clone()).unwrap_or_default(),
        pid: 0,
        role: Role::Clock,
        restart: 0,
        status: None,
        signal: None,
        how: super::outcome::ExitHow::Killed,
        crashed: false,
        at,
    }
}

impl Drop for Fleet<'_> {
    /// A panic (in the caller's event callback, say) unwinds through here: kill every group
    /// still running; the caller's guard then removes the bus and the registry entry.
    fn drop(&mut self) {
        for r in &mut self.running {
            r.signal(Sent::Kill);
        }
    }
}
