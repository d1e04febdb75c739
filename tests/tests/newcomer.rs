//! The README's main command as a newcomer runs it, stderr piped (not a terminal): the end says
//! what was learned, stderr holds no colour codes and none of the per-process lines, which go to
//! the run's `logs/supervisor.log`.

use std::time::Duration;
use yamor_tests::{Sandbox, repo, text};

#[test]
fn the_quickstart_run_ends_with_the_learned_speed_and_keeps_process_lines_in_the_runs_log() {
    let mut sandbox = Sandbox::new();
    let out = sandbox.path("quickstart");
    let scenario = repo().join("scenarios/quickstart.toml");
    let done = sandbox.yamor_as_user(
        &[
            "run",
            scenario.to_str().expect("utf-8"),
            "--duration",
            "30",
            "--out",
            out.to_str().expect("utf-8"),
        ],
        Duration::from_secs(240),
    );
    assert!(done.status.success(), "{}", text(&done));
    let stdout = String::from_utf8_lossy(&done.stdout);
    assert!(stdout.contains("Learned speed: "), "{stdout}");
    assert!(stdout.contains(" Powell iteration"), "{stdout}");
    assert!(
        stdout.contains(&format!("{}/best-robot.toml", out.display())),
        "{stdout}"
    );
    assert!(stdout.contains("logs/ of the 15 processes"), "{stdout}");
    assert!(!done.stdout.contains(&0x1b), "ESC in stdout");
    assert!(!done.stderr.contains(&0x1b), "ESC in stderr");
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(
        stderr.lines().count() <= 6,
        "{} lines on stderr:\n{stderr}",
        stderr.lines().count()
    );
    assert!(!stderr.contains("started"), "{stderr}");
    // It begins by saying what runs, in words, not with a timestamped log line.
    assert!(
        stderr.starts_with("run: robot 'eleven' as 15 processes"),
        "{stderr}"
    );
    assert!(!stderr.contains(" INFO "), "{stderr}");
    let log = std::fs::read_to_string(out.join("logs/supervisor.log")).expect("supervisor.log");
    assert_eq!(
        log.lines()
            .filter(|l| l.contains("started process="))
            .count(),
        15,
        "{log}"
    );
}
