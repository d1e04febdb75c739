//! `yamor bench --chain N,N,...`: how the multi-process run scales with the robot. For each N, a
//! chain of N modules (a snake: pitch joints, a travelling wave) runs the same simulated time in
//! one process and as N + 2 processes, and the run's memory is sampled while it goes: the
//! proportional set size (PSS, from `/proc/PID/smaps_rollup`) of every process the run started,
//! and the files the run's bus holds in `/dev/shm`. The engine is the caller's (`--engine`).

use super::{ProcessBenchError, ProcessBenchReport, bench_processes};
use physics_server::EngineKind;
use protocol::Robot;
use protocol::scenario::{Scenario, WorldSection};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// One row of the N table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRow {
    /// `yamor sim` against `yamor run` on the chain.
    pub report: ProcessBenchReport,
    /// Wall seconds of the in-process sim's tick loop.
    pub sim_wall: f64,
    /// Wall seconds of the multi-process run's tick loop.
    pub run_wall: f64,
    /// The largest total PSS of the run's processes seen, MiB.
    pub pss_total_mib: f64,
    /// The largest PSS of one module process seen, MiB.
    pub pss_module_max_mib: f64,
    /// The most files the run's bus held in `/dev/shm` at once.
    pub shm_files: usize,
}

impl ChainRow {
    /// The multi-process run's extra wall time per process per tick, us.
    pub fn bus_per_process_tick_us(&self) -> f64 {
        self.report.bus_overhead_per_tick_us() / (self.report.modules + 2) as f64
    }

    /// Simulated seconds of the run per wall second (1 = real time).
    pub fn run_real_time(&self) -> f64 {
        self.report.run
    }
}

/// The N table.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainReport {
    /// The physics engine of every run.
    pub engine: EngineKind,
    /// Simulated seconds of each run.
    pub seconds: f64,
    /// One row per chain length.
    pub rows: Vec<ChainRow>,
}

impl std::fmt::Display for ChainReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: chains of N modules, {} simulated s, yamor sim against yamor run (N + 2 \
             processes):",
            self.engine, self.seconds
        )?;
        writeln!(
            f,
            "   N   sim s   run s  run/sim  x real time  us/process/tick  PSS all MiB  PSS module max MiB  shm files"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:4} {:7.2} {:7.2} {:8.3} {:12.2} {:16.1} {:12.1} {:19.1} {:10}",
                r.report.modules,
                r.sim_wall,
                r.run_wall,
                r.report.run / r.report.sim,
                r.run_real_time(),
                r.bus_per_process_tick_us(),
                r.pss_total_mib,
                r.pss_module_max_mib,
                r.shm_files
            )?;
        }
        Ok(())
    }
}

/// The chain bench could not run.
#[derive(Debug, thiserror::Error)]
pub enum ChainBenchError {
    /// A chain length below 2 (a chain needs a parent and a child).
    #[error("--chain: {0} modules is no chain (2 or more)")]
    TooShort(usize),
    /// The scratch folder or the chain's robot file could not be written.
    #[error("the chain's robot file {path}: {source}")]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    /// The generated robot or its scenario was refused.
    #[error("the generated chain: {0}")]
    Robot(String),
    /// A run failed (boxed: a run's error is large, and this one is returned on every path).
    #[error(transparent)]
    Run(Box<ProcessBenchError>),
}

impl From<ProcessBenchError> for ChainBenchError {
    fn from(e: ProcessBenchError) -> Self {
        ChainBenchError::Run(Box::new(e))
    }
}

/// The robot file of a chain of `n` modules, head first: every hinge a pitch joint, every
/// module's phase 1 rad behind its parent's (the snake's gait).
pub fn chain_robot_toml(n: usize) -> String {
    let mut out = format!(
        "name = \"chain-{n}\"\ndescription = \"{n} modules in a chain, pitch joints (yamor bench --chain)\"\n"
    );
    for i in 0..n {
        out.push_str(&format!("\n[[module]]\nid = \"m{i}\"\nenergy = 0.3\n"));
        if i > 0 {
            out.push_str(&format!(
                "parent = \"m{}\"\nface = \"lever_front\"\nphase = 1.0\n",
                i - 1
            ));
        }
    }
    out
}

/// Measures each chain length of `lengths` over `seconds` of simulated time under `engine`, in
/// `scratch`.
pub fn bench_chains(
    lengths: &[usize],
    seconds: f64,
    engine: EngineKind,
    scratch: &Path,
) -> Result<ChainReport, ChainBenchError> {
    let mut rows = Vec::new();
    for &n in lengths {
        if n < 2 {
            return Err(ChainBenchError::TooShort(n));
        }
        let path = scratch.join(format!("chain-{n}.toml"));
        let write = |e| ChainBenchError::Write {
            path: path.clone(),
            source: e,
        };
        std::fs::create_dir_all(scratch).map_err(write)?;
        std::fs::write(&path, chain_robot_toml(n)).map_err(write)?;
        let robot = Robot::load(&path).map_err(|e| ChainBenchError::Robot(e.to_string()))?;
        let mut scenario = Scenario::for_robot(robot, path.clone(), seconds, 0)
            .map_err(|e| ChainBenchError::Robot(e.to_string()))?;
        scenario.file.world = Some(WorldSection {
            engine: Some(engine),
            ..WorldSection::default()
        });
        let sampler = MemorySampler::start();
        let report = bench_processes(&scenario, &path);
        let memory = sampler.stop();
        let report = report?;
        let wall = |speed: f64| report.ticks as f64 * protocol::units::TICK / speed;
        rows.push(ChainRow {
            report,
            sim_wall: wall(report.sim),
            run_wall: wall(report.run),
            pss_total_mib: memory.pss_total_kib as f64 / 1024.0,
            pss_module_max_mib: memory.pss_max_kib as f64 / 1024.0,
            shm_files: memory.shm_files,
        });
    }
    Ok(ChainReport {
        engine,
        seconds,
        rows,
    })
}

/// The peaks a [`MemorySampler`] saw.
#[derive(Debug, Clone, Copy, Default)]
struct MemoryPeak {
    pss_total_kib: u64,
    pss_max_kib: u64,
    shm_files: usize,
}

/// Samples, every 50 ms, the PSS of this process's children and the run's files in `/dev/shm`.
struct MemorySampler {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<MemoryPeak>,
}

impl MemorySampler {
    fn start() -> MemorySampler {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let before = shm_files();
        let thread = std::thread::spawn(move || {
            let me = std::process::id();
            let mut peak = MemoryPeak::default();
            while !flag.load(Ordering::Relaxed) {
                let pss: Vec<u64> = children(me).into_iter().filter_map(pss_kib).collect();
                peak.pss_total_kib = peak.pss_total_kib.max(pss.iter().sum());
                peak.pss_max_kib = peak.pss_max_kib.max(pss.iter().copied().max().unwrap_or(0));
                peak.shm_files = peak.shm_files.max(shm_files().saturating_sub(before));
                std::thread::sleep(Duration::from_millis(50));
            }
            peak
        });
        MemorySampler { stop, thread }
    }

    fn stop(self) -> MemoryPeak {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or_default()
    }
}

/// The processes whose parent is `parent`.
fn children(parent: u32) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            std::fs::read_to_string(format!("/proc/{pid}/stat"))
                .ok()
                .and_then(|s| {
                    // pid (comm) state ppid ...: comm may hold spaces, so split after its ')'.
                    let rest = &s[s.rfind(')')? + 1..];
                    rest.split_whitespace().nth(1)?.parse::<u32>().ok()
                })
                == Some(parent)
        })
        .collect()
}

/// A process's proportional set size, KiB.
fn pss_kib(pid: u32) -> Option<u64> {
    let rollup = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")).ok()?;
    rollup
        .lines()
        .find_map(|l| l.strip_prefix("Pss:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

/// Files in `/dev/shm`.
fn shm_files() -> usize {
    std::fs::read_dir("/dev/shm").map_or(0, |d| d.count())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_generated_chain_is_a_valid_robot_with_each_module_the_child_of_the_one_before() {
        let dir = std::env::temp_dir().join(format!("yamor-chain-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("chain.toml");
        std::fs::write(&path, chain_robot_toml(5)).unwrap();
        let robot = Robot::load(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(robot.len(), 5);
        for i in 1..5 {
            assert_eq!(robot.modules[i].parent(), Some(i - 1));
        }
    }

    #[test]
    fn this_process_s_own_pss_is_read() {
        assert!(pss_kib(std::process::id()).is_some_and(|k| k > 0));
    }
}
