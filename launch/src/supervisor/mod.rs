//! The process supervisor of `yamor run`: starts the processes of one run, supervises them and
//! always cleans up (vocabulary after dora-rs: restart policy, stop ladder, per-node logs).
//!
//! - [`spec`]: what to run ([`RunPlan`], [`ProcessSpec`], [`Role`], [`RestartPolicy`],
//!   [`StopLadder`]).
//! - `child`: spawning, environment, process groups, log piping into `<run_dir>/logs/<name>.log`.
//! - `run` and `ladder`: watching the run, restarts, and the stop ladder
//!   (grace, SIGTERM, term, SIGKILL, reap).
//! - [`registry`]: the live-run registry behind `yamor ps` ([`list_runs`], [`PsTable`]).
//! - [`stale`]: run domains left on disk by a killed supervisor, found from their files.
//! - [`BusDomain`] (from `protocol::bus`): the run's own iceoryx2 domain and its removal.
//!
//! [`supervise`] blocks: it runs its own single-threaded tokio runtime, so callers need none.
//! Whatever happens after the plan was accepted (a clean end, a crashed Clock, a failed spawn,
//! Ctrl-C, a panic in the event callback), every child is stopped, and the run's bus resources
//! and registry entry are removed before it returns or unwinds.

mod child;
mod control;
pub mod error;
mod ladder;
pub mod outcome;
pub mod registry;
mod run;
pub mod spec;
pub mod stale;
mod wake;

pub use control::{request_restart, restart_request};
pub use error::{SpawnError, SuperviseError};
pub use outcome::{ExitHow, ProcessExit, RunOutcome, SupervisorEvent};
pub use protocol::bus::BusDomain;
pub use registry::{LiveProcess, LiveRun, PsTable, RegistryError, list_runs};
pub use spec::{PlanError, ProcessSpec, RestartPolicy, Role, RunPlan, StopLadder};
pub use wake::StopHandle;

use std::path::PathBuf;
use std::time::Instant;

/// Environment of every child: the run's iceoryx2 prefix, root folder, run id and run directory.
pub use protocol::bus::{
    ENV_PREFIX as ENV_BUS_PREFIX, ENV_ROOT as ENV_BUS_ROOT, ENV_RUN_DIR, ENV_RUN_ID,
};

/// Runs `plan` to its end and cleans up; `on_event` hears of every start, exit and signal.
///
/// The run ends when the Clock process exits, or when SIGINT/SIGTERM reaches this process: then
/// the Clock gets SIGINT first and `plan.stop.grace` to end the run itself. Either way the stop
/// ladder follows for whatever still runs. A participant's death does not end the run.
///
/// Installs process-wide SIGINT/SIGTERM handlers (tokio's), which stay installed afterwards.
pub fn supervise(
    plan: &RunPlan,
    on_event: impl FnMut(SupervisorEvent),
) -> Result<RunOutcome, SuperviseError> {
    supervise_with(plan, &StopHandle::new(), on_event)
}

/// [`supervise`], interruptible from another thread through `stop` as if by Ctrl-C.
pub fn supervise_with(
    plan: &RunPlan,
    stop: &StopHandle,
    mut on_event: impl FnMut(SupervisorEvent),
) -> Result<RunOutcome, SuperviseError> {
    let started = Instant::now();
    plan.validate()?;
    registry::check_free(&plan.registry, plan.run_id)?;
    // From here on the run's bus resources and registry entry go at the end, whatever happens.
    let mut cleanup = Cleanup {
        plan: Some(plan),
        entry: registry::entry_path(&plan.registry, plan.run_id),
    };
    registry::write(&plan.registry, &run::entry(plan))?;
    private_bus_root(&plan.bus)?;
    tracing::info!(
        run_id = plan.run_id,
        run_dir = %plan.run_dir.display(),
        bus_prefix = %plan.bus.prefix,
        processes = plan.processes.len(),
        "supervising run"
    );
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(SuperviseError::Runtime)?;
    let result = runtime.block_on(run::run(plan, stop.clone(), &mut on_event));
    drop(runtime);
    let removed = cleanup.finish();
    on_event(SupervisorEvent::CleanedUp {
        removed_bus_entries: removed,
    });
    let mut outcome = result?;
    outcome.removed_bus_entries = removed;
    outcome.wall = started.elapsed();
    Ok(outcome)
}

/// Creates the run's bus folder readable, writable and searchable by the run's user only
/// (mode 0700: nothing iceoryx2 puts inside is reachable by another user, whatever its own
/// mode), inside `<tmp>/yamor-bus`, which every user's runs share (created sticky and open to
/// all, as `/tmp` is).
fn private_bus_root(bus: &BusDomain) -> Result<(), SuperviseError> {
    use std::os::unix::fs::{DirBuilderExt, PermissionsExt};
    let io = |path: &std::path::Path| {
        let path = path.to_path_buf();
        move |source| SuperviseError::BusRoot { path, source }
    };
    if let Some(shared) = bus.root.parent()
        && !shared.exists()
    {
        std::fs::DirBuilder::new()
            .recursive(true)
            .create(shared)
            .map_err(io(shared))?;
        // Another run may have created it at the same moment: only set the mode if it is ours.
        let _ = std::fs::set_permissions(shared, std::fs::Permissions::from_mode(0o1777));
    }
    match std::fs::DirBuilder::new().mode(0o700).create(&bus.root) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(io(&bus.root)(e)),
    }
    std::fs::set_permissions(&bus.root, std::fs::Permissions::from_mode(0o700))
        .map_err(io(&bus.root))
}

/// Removes the run's bus resources and registry entry when the run ends, and on the way out of
/// an error or a panic.
struct Cleanup<'a> {
    plan: Option<&'a RunPlan>,
    entry: PathBuf,
}

impl Cleanup<'_> {
    /// Cleans up now; returns how many bus entries were removed.
    fn finish(&mut self) -> usize {
        let Some(plan) = self.plan.take() else {
            return 0;
        };
        if let Err(e) = std::fs::remove_file(&self.entry)
            && e.kind() != std::io::ErrorKind::NotFound
        {
            tracing::warn!(path = %self.entry.display(), error = %e, "cannot remove registry entry");
        }
        match plan.bus.remove_resources() {
            Ok(n) => {
                tracing::info!(run_id = plan.run_id, removed = n, "bus resources removed");
                n
            }
            Err(e) => {
                tracing::error!(run_id = plan.run_id, error = %e, "cannot remove bus resources");
                0
            }
        }
    }
}

impl Drop for Cleanup<'_> {
    fn drop(&mut self) {
        self.finish();
    }
}
