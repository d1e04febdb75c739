//! What a newcomer sees at the end of `yamor optimize`, with stderr not a terminal (as in CI, a
//! pipe or a log file): the result in plain words, no colour codes, few lines.

use master_node::setup::OptimizationSummary;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One `yamor optimize` of the snake for 200 s, as a user runs it (default log filter, stdout and
/// stderr piped), shared by the tests of this file.
fn optimize_run() -> &'static (tempfile::TempDir, Output) {
    static RUN: OnceLock<(tempfile::TempDir, Output)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join("snake");
        let scenario = repo().join("scenarios/optimize-snake.toml");
        let done = Command::new(env!("CARGO_BIN_EXE_yamor"))
            .args(["optimize", scenario.to_str().expect("utf-8")])
            .args(["--duration", "200", "--out", out.to_str().expect("utf-8")])
            .env_remove("YAMOR_LOG")
            .current_dir(dir.path())
            .output()
            .expect("yamor runs");
        assert!(
            done.status.success(),
            "{}",
            String::from_utf8_lossy(&done.stderr)
        );
        (dir, done)
    })
}

#[test]
fn an_optimising_run_ends_by_saying_what_it_learned_where_the_best_gait_is_and_how_to_see_it() {
    let (dir, done) = optimize_run();
    let out = dir.path().join("snake");
    let text = String::from_utf8_lossy(&done.stdout);
    let summary: OptimizationSummary = toml::from_str(
        &std::fs::read_to_string(out.join("optimization.toml")).expect("optimization.toml"),
    )
    .expect("optimization.toml parses");
    // The speeds as the fitness measures them (ground-plane speed of the root), initial -> best.
    let learned = format!(
        "Learned speed: {:.4} -> {:.4} m/s",
        summary.initial_speed, summary.speed_after_powell
    );
    assert!(text.contains(&learned), "no `{learned}` in:\n{text}");
    assert!(text.contains("the root's speed over the ground"), "{text}");
    let iterations = match summary.powell_iterations {
        1 => "1 Powell iteration".to_string(),
        n => format!("{n} Powell iterations"),
    };
    let counts = format!(
        "{} fitness evaluations, {iterations}, {:.1} simulated minutes",
        summary.fitness_evaluations, summary.minutes
    );
    assert!(text.contains(&counts), "no `{counts}` in:\n{text}");
    // Where the best gait is, and the commands that show it.
    let best = out.join("best-robot.toml");
    assert!(best.is_file());
    assert!(
        text.contains(&format!("Best gait:     {}", best.display())),
        "{text}"
    );
    assert!(
        text.contains(&format!(" view {} ", out.display())),
        "{text}"
    );
    assert!(
        text.contains(&format!(" sim {} ", best.display())),
        "{text}"
    );
    // No raw TOML dump, no world-x "forward speed" that reads as walking backwards.
    assert!(!text.contains("initial_speed ="), "{text}");
    assert!(!text.contains("forward speed"), "{text}");
}

#[test]
fn without_a_terminal_there_are_no_colour_codes_and_a_plain_progress_line_every_ten_evaluations() {
    let (dir, done) = optimize_run();
    assert!(!done.stdout.contains(&0x1b), "ESC in stdout");
    assert!(!done.stderr.contains(&0x1b), "ESC in stderr");
    let stderr = String::from_utf8_lossy(&done.stderr);
    let summary: OptimizationSummary = toml::from_str(
        &std::fs::read_to_string(dir.path().join("snake/optimization.toml")).expect("summary"),
    )
    .expect("parses");
    assert!(summary.fitness_evaluations >= 20, "{summary:?}");
    // At most one line per 10 evaluations (and the end's), not one per evaluation.
    let lines: Vec<&str> = stderr.lines().collect();
    assert!(
        lines.len() <= summary.fitness_evaluations / 10 + 2,
        "{} lines for {} evaluations:\n{stderr}",
        lines.len(),
        summary.fitness_evaluations
    );
    let progress: Vec<&&str> = lines
        .iter()
        .filter(|l| l.starts_with("optimize: iteration "))
        .collect();
    assert!(!progress.is_empty(), "no plain progress line:\n{stderr}");
    for line in progress {
        let n = launch::console::evaluations_in(line).expect("an evaluation count");
        assert!(n >= 10 && n <= summary.fitness_evaluations, "{line}");
    }
}

#[test]
fn ci_runs_exactly_the_readmes_test_command_and_that_command_installs_chromium_itself() {
    let read = |file: &str| std::fs::read_to_string(repo().join(file)).expect(file);
    let readme = read("README.md");
    assert!(readme.contains("```sh\nscripts/test.sh\n```"), "README");
    // .ci/run installs nothing and runs the README's command, nothing else.
    let ci = read(".ci/run");
    let commands: Vec<&str> = ci
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter(|l| !l.starts_with("set ") && !l.starts_with("cd "))
        .collect();
    assert_eq!(commands, ["exec scripts/test.sh"], "{ci}");
    // The script brings Debian's chromium when /usr/bin/chromium is missing, then tests.
    let script = read("scripts/test.sh");
    for needed in [
        "[ ! -x /usr/bin/chromium ]",
        "apt_install chromium",
        "apt-get -o DPkg::Lock::Timeout=600 update",
        "cargo build --workspace --all-targets --locked",
        "cargo test --workspace --locked",
    ] {
        assert!(script.contains(needed), "scripts/test.sh lacks `{needed}`");
    }
}
