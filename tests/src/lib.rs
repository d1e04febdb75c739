//! Cross-process integration tests of the YaMoR simulator: whole `yamor run`s, each isolated.
//!
//! Every test gets its own [`Sandbox`]: a temp folder for run directories and its own
//! `YAMOR_RUNS_DIR` registry, so concurrent tests never see each other's runs; every run has its
//! own iceoryx2 domain (prefix and root) chosen by `yamor run`. Every wait is bounded. When a test
//! fails, the sandbox's drop stops whatever it started (SIGINT, then SIGKILL) and removes the
//! bus resources of every run it registered.
//!
//! The in-process runner's end-to-end tests live beside the binary (`launch/tests/`).

use in_process::run_dir::{RunInfo, read_info};
use launch::supervisor::{BusDomain, LiveRun, list_runs};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The folder holding `yamor` and the process binaries, built once per test binary with the
/// same cargo and the same engines as the tests (a no-op when CI or the user built the workspace
/// already).
pub fn binaries() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let features: &[&str] = match (cfg!(feature = "mujoco"), cfg!(feature = "ode")) {
            (true, true) => &["--features", "mujoco,ode"],
            (true, false) => &["--features", "mujoco"],
            (false, true) => &["--features", "ode"],
            (false, false) => &[],
        };
        let status = Command::new(cargo)
            .args(["build", "--workspace", "--bins"])
            .args(features)
            .current_dir(repo())
            .status()
            .expect("cargo runs");
        assert!(status.success(), "cargo build --workspace --bins failed");
        // This test binary lives in target/<profile>/deps.
        let exe = std::env::current_exe().expect("test binary path");
        let dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("target/<profile>")
            .to_path_buf();
        assert!(dir.join("yamor").is_file(), "no yamor in {}", dir.display());
        dir
    })
}

/// A private place for a test's runs.
pub struct Sandbox {
    /// Temp folder: run directories, scenario files, the registry.
    pub dir: tempfile::TempDir,
    children: Vec<Child>,
}

impl Default for Sandbox {
    fn default() -> Self {
        Self::new()
    }
}

impl Sandbox {
    /// A new sandbox.
    pub fn new() -> Sandbox {
        Sandbox {
            dir: tempfile::tempdir().expect("temp dir"),
            children: Vec::new(),
        }
    }

    /// The registry folder `yamor` uses in this sandbox.
    pub fn registry(&self) -> PathBuf {
        self.dir.path().join("registry")
    }

    /// A path inside the sandbox.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Writes a scenario for a library robot and returns its path.
    pub fn scenario(&self, name: &str, robot: &str, body: &str) -> PathBuf {
        let robot = repo().join("robots").join(format!("{robot}.toml"));
        let text = format!("robot = {:?}\n{body}", robot.display().to_string());
        let path = self.path(&format!("{name}.toml"));
        std::fs::write(&path, text).expect("write scenario");
        path
    }

    fn command(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new(binaries().join("yamor"));
        cmd.args(args)
            .current_dir(self.dir.path())
            .env("YAMOR_RUNS_DIR", self.registry())
            .env("YAMOR_LOG", "warn")
            .stdin(Stdio::null());
        cmd
    }

    /// Runs `yamor ARGS` to its end, at most `timeout`.
    pub fn yamor(&mut self, args: &[&str], timeout: Duration) -> Output {
        let child = self.spawn(args);
        self.wait(child, timeout)
    }

    /// Runs `scenario` with `yamor optimize` (in one process) into `optimize/` and with `yamor
    /// run` (as processes) into `run/`, each at most `timeout`, and asserts both succeeded.
    /// Returns the two run directories.
    pub fn optimize_and_run(&mut self, scenario: &Path, timeout: Duration) -> (PathBuf, PathBuf) {
        let s = scenario.to_str().expect("utf-8");
        let (one, many) = (self.path("optimize"), self.path("run"));
        for (command, dir) in [("optimize", &one), ("run", &many)] {
            let out = self.yamor(
                &[command, s, "--out", dir.to_str().expect("utf-8")],
                timeout,
            );
            assert!(out.status.success(), "yamor {command}: {}", text(&out));
        }
        (one, many)
    }

    /// Runs `yamor ARGS` as a user would, with its default log filter (no `YAMOR_LOG`), stdout
    /// and stderr piped (not a terminal), to its end, at most `timeout`.
    pub fn yamor_as_user(&mut self, args: &[&str], timeout: Duration) -> Output {
        let child = self
            .command(args)
            .env_remove("YAMOR_LOG")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("yamor starts");
        self.children.push(child);
        self.wait(self.children.len() - 1, timeout)
    }

    /// Starts `yamor ARGS`; returns its index for [`Sandbox::wait`].
    pub fn spawn(&mut self, args: &[&str]) -> usize {
        let child = self
            .command(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("yamor starts");
        self.children.push(child);
        self.children.len() - 1
    }

    /// Pid of a started `yamor`.
    pub fn pid(&self, index: usize) -> u32 {
        self.children[index].id()
    }

    /// Waits for a started `yamor`, at most `timeout`; on timeout it is interrupted and the test
    /// fails.
    pub fn wait(&mut self, index: usize, timeout: Duration) -> Output {
        let until = Instant::now() + timeout;
        loop {
            match self.children[index].try_wait() {
                Ok(Some(_)) => break,
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(50)),
                _ => {
                    stop(&mut self.children[index]);
                    panic!("yamor did not finish within {timeout:?}");
                }
            }
        }
        let child = std::mem::replace(
            &mut self.children[index],
            Command::new("true").spawn().expect("true runs"),
        );
        child.wait_with_output().expect("output")
    }

    /// Runs `yamor sim` and then `yamor run` of `scenario` into `NAME-sim` and `NAME-run`, each
    /// within 5 minutes, and asserts that both succeed; returns the two run directories.
    pub fn sim_and_run(&mut self, scenario: &Path, name: &str) -> (PathBuf, PathBuf) {
        let s = scenario.to_str().expect("utf-8");
        let (sim, run) = (
            self.path(&format!("{name}-sim")),
            self.path(&format!("{name}-run")),
        );
        let timeout = Duration::from_secs(300);
        for (command, dir) in [("sim", &sim), ("run", &run)] {
            let done = self.yamor(
                &[command, s, "--out", dir.to_str().expect("utf-8")],
                timeout,
            );
            assert!(done.status.success(), "{name}: {}", text(&done));
        }
        (sim, run)
    }

    /// Starts `yamor run` of a 10-minute snake run (8 processes) into `name` and waits until it
    /// is live and has run `ticks` ticks; returns its index and run directory.
    pub fn start_long_snake_run(&mut self, name: &str, ticks: usize) -> (usize, PathBuf) {
        let scenario = self.scenario(name, "snake", "duration = 600.0\n");
        let out = self.path(name);
        let run = self.spawn(&[
            "run",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        self.wait_for_live_run(8, Duration::from_secs(60));
        wait_for_ticks(&out, ticks, Duration::from_secs(60));
        (run, out)
    }

    /// Waits until the registry shows a live run with `processes` live processes.
    pub fn wait_for_live_run(&self, processes: usize, timeout: Duration) -> LiveRun {
        let until = Instant::now() + timeout;
        loop {
            if let Some(run) = list_runs(&self.registry())
                .into_iter()
                .find(|r| r.alive() >= processes)
            {
                return run;
            }
            assert!(
                Instant::now() < until,
                "no live run with {processes} processes"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Waits until the run in `run_dir` has recorded `rows` ticks of telemetry.
pub fn wait_for_ticks(run_dir: &Path, rows: usize, timeout: Duration) {
    wait_for_rows(&run_dir.join("telemetry.csv"), rows, timeout);
}

/// Waits until the CSV file `path` has `rows` rows below its header.
pub fn wait_for_rows(path: &Path, rows: usize, timeout: Duration) {
    let until = Instant::now() + timeout;
    loop {
        let have = std::fs::read_to_string(path)
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if have >= rows {
            return;
        }
        assert!(
            Instant::now() < until,
            "{}: only {have} rows, waited for {rows}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// SIGINT, a bounded wait, then SIGKILL.
fn stop(child: &mut Child) {
    // SAFETY: plain kill(2) on our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let until = Instant::now() + Duration::from_secs(10);
    while Instant::now() < until {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
}

impl Drop for Sandbox {
    fn drop(&mut self) {
        for child in &mut self.children {
            if let Ok(None) = child.try_wait() {
                stop(child);
            }
        }
        for run in list_runs(&self.registry()) {
            let bus = BusDomain {
                prefix: run.bus_prefix.clone(),
                root: run.bus_root.clone(),
            };
            let _ = bus.remove_resources();
        }
    }
}

/// The bus domain a finished run used, from its `run.toml`.
pub fn run_domain(run_dir: &Path) -> BusDomain {
    let info: RunInfo = read_info(run_dir).expect("run.toml");
    BusDomain {
        prefix: info.bus_prefix.expect("multi-process run"),
        root: info.bus_root.expect("multi-process run"),
    }
}

/// Files of a bus domain still on the machine: `/dev/shm/<prefix>*` and the root folder.
pub fn leftovers(domain: &BusDomain) -> Vec<PathBuf> {
    let mut left: Vec<PathBuf> = std::fs::read_dir("/dev/shm")
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().starts_with(&domain.prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default();
    if domain.root.exists() {
        left.push(domain.root.clone());
    }
    left
}

/// Both outputs as text.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
