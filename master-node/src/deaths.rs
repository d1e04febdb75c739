//! The master's scheduled deaths (`kill_master` in a scenario's `[faults]`) across its
//! restarts: every scheduled death happens, each once, also after a resume.
//!
//! The schedule's ticks are sorted and at least 2 ticks apart
//! (`protocol::fault::FaultSchedule`): in lockstep the physics server holds the clock after the
//! master's death until its new process says hello, so the new process rejoins at the tick
//! after the death and the next death is still ahead of it. How many deaths are done survives
//! the process in `master.deaths` in the run directory (one number, written atomically just
//! before the death); the in-process runner keeps the same count in memory.

use protocol::message::Tick;
use std::path::Path;

/// The file that counts the scheduled deaths done, in the run directory.
pub const DEATHS_FILE: &str = protocol::run_files::RunFile::MasterDeaths.name();

/// How far through its death schedule the master is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ScheduledDeaths {
    done: usize,
}

impl ScheduledDeaths {
    /// The count in `dir` (none done when the file is missing or unreadable).
    pub fn load(dir: &Path) -> ScheduledDeaths {
        let done = std::fs::read_to_string(dir.join(DEATHS_FILE))
            .ok()
            .and_then(|t| t.trim().parse().ok())
            .unwrap_or(0);
        ScheduledDeaths { done }
    }

    /// How many scheduled deaths happened.
    pub fn done(&self) -> usize {
        self.done
    }

    /// Whether a master that began at tick `began` dies at tick `tick`: the next death not done
    /// is due. Never at its first tick, so that its rejoin is always seen first (a death whose
    /// time passed while the master was down, which only a realtime run allows, happens at the
    /// master's second tick).
    pub fn due(&self, schedule: &[Tick], began: Tick, tick: Tick) -> bool {
        (tick > began || began == 0) && schedule.get(self.done).is_some_and(|&t| t <= tick)
    }

    /// Counts one more death, in memory.
    pub fn count(&mut self) {
        self.done += 1;
    }

    /// Counts one more death and writes the count to `dir` (a temporary file, then a rename).
    pub fn record(&mut self, dir: &Path) -> std::io::Result<()> {
        self.count();
        self.save(dir)
    }

    /// Writes the count to `dir` (a temporary file, then a rename).
    pub fn save(&self, dir: &Path) -> std::io::Result<()> {
        let tmp = dir.join(format!(".{DEATHS_FILE}.tmp"));
        std::fs::write(&tmp, format!("{}\n", self.done))?;
        std::fs::rename(&tmp, dir.join(DEATHS_FILE))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scheduled_death_is_due_once_also_after_a_resume() {
        let dir = tempfile::tempdir().expect("temp dir");
        let schedule = [1000, 2000, 3000];
        // The first process: due at 1000, not before.
        let mut deaths = ScheduledDeaths::load(dir.path());
        assert!(!deaths.due(&schedule, 0, 999));
        assert!(deaths.due(&schedule, 0, 1000));
        deaths.record(dir.path()).expect("writes");
        // Its successor begins at 1001 and dies at 2000, then the next at 3000.
        let mut deaths = ScheduledDeaths::load(dir.path());
        assert!(!deaths.due(&schedule, 1001, 1001));
        assert!(!deaths.due(&schedule, 1001, 1999));
        assert!(deaths.due(&schedule, 1001, 2000));
        deaths.record(dir.path()).expect("writes");
        let mut deaths = ScheduledDeaths::load(dir.path());
        assert!(deaths.due(&schedule, 2001, 3000));
        deaths.record(dir.path()).expect("writes");
        let deaths = ScheduledDeaths::load(dir.path());
        assert_eq!(deaths.done(), 3);
        assert!(!deaths.due(&schedule, 3001, 5000));
    }

    #[test]
    fn a_death_that_fell_while_the_master_was_down_happens_after_its_rejoin() {
        let mut deaths = ScheduledDeaths::default();
        deaths.count();
        // Back at 2500, past the death at 2000: not at its first tick, at the next.
        assert!(!deaths.due(&[1000, 2000], 2500, 2500));
        assert!(deaths.due(&[1000, 2000], 2500, 2501));
    }
}
