//! The `yamor` binary as a user runs it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn yamor(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args(args)
        .current_dir(dir)
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn check_accepts_every_library_robot() {
    let robots: Vec<String> = std::fs::read_dir(repo().join("robots"))
        .expect("robots/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path().display().to_string())
        .filter(|p| p.ends_with(".toml"))
        .collect();
    assert!(robots.len() >= 4, "{robots:?}");
    let args: Vec<&str> = std::iter::once("check")
        .chain(robots.iter().map(String::as_str))
        .collect();
    let out = yamor(&args, &repo());
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(text(&out).matches(": ok:").count(), robots.len());
}

#[test]
fn check_accepts_every_scenario() {
    let out = yamor(
        &[
            "check",
            "scenarios/quickstart.toml",
            "scenarios/gait-change.toml",
            "scenarios/optimize-snake.toml",
            "scenarios/optimize-eleven.toml",
        ],
        &repo(),
    );
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(
        text(&out).matches("ok: scenario").count(),
        4,
        "{}",
        text(&out)
    );
}

#[test]
fn check_names_the_file_and_field_of_malformed_scenarios() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = repo().join("robots/snake.toml");
    let cases = [
        (
            format!("robot = {robot:?}\nduration = -1.0\n"),
            "'duration'",
        ),
        (
            format!("robot = {robot:?}\nduration = 1.0\nfaults = 3\n"),
            "faults",
        ),
        (
            "robot = \"missing.toml\"\nduration = 1.0\n".to_string(),
            "missing.toml",
        ),
    ];
    for (body, needle) in cases {
        let path = dir.path().join("scenario.toml");
        std::fs::write(&path, &body).expect("write");
        let out = yamor(&["check", path.to_str().expect("utf-8")], dir.path());
        let said = text(&out);
        assert!(!out.status.success(), "{body} accepted: {said}");
        assert!(
            said.contains(needle) && said.contains("scenario.toml"),
            "{needle}: {said}"
        );
    }
}

#[test]
fn check_names_the_file_module_and_field_of_malformed_robots() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases = [
        (
            "unknown.toml",
            "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\nlegs = 4\n",
            vec!["unknown.toml", "legs"],
        ),
        (
            "energy.toml",
            "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 3.0\n",
            vec!["energy.toml", "module 'a'", "'energy'"],
        ),
        (
            "orphan.toml",
            "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\n[[module]]\nid = \"b\"\n\
             parent = \"zz\"\nface = \"lever_front\"\nenergy = 0.1\nphase = 0.0\n",
            vec!["orphan.toml", "module 'b'", "'parent'", "zz"],
        ),
        (
            "face.toml",
            "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\n[[module]]\nid = \"b\"\n\
             parent = \"a\"\nface = \"lever_front\"\nrole = \"rigid\"\n[[module]]\nid = \"c\"\n\
             parent = \"a\"\nface = \"lever_front\"\nrole = \"rigid\"\n",
            vec!["face.toml", "module 'c'", "lever_front", "taken"],
        ),
        ("syntax.toml", "name = \n", vec!["syntax.toml"]),
        ("binary.toml", "\u{0}\u{1}\u{2}", vec!["binary.toml"]),
    ];
    for (name, body, needles) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, body).expect("write");
        let out = yamor(&["check", path.to_str().expect("utf-8")], dir.path());
        let said = text(&out);
        assert!(!out.status.success(), "{name} accepted: {said}");
        assert!(!said.contains("panicked"), "{name}: {said}");
        for needle in needles {
            assert!(said.contains(needle), "{name}: '{needle}' not in: {said}");
        }
    }
    let out = yamor(&["check", "no/such/file.toml"], dir.path());
    assert!(!out.status.success() && text(&out).contains("no/such/file.toml"));
}

#[test]
fn sim_writes_a_run_directory_and_prints_the_distance_over_the_ground() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    let robot = repo().join("robots/snake.toml");
    let out = yamor(
        &[
            "sim",
            robot.to_str().expect("utf-8"),
            "--duration",
            "2",
            "--seed",
            "4",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("m over the ground"), "{}", text(&out));
    for file in ["run.toml", "robot.toml", "telemetry.csv", "summary.toml"] {
        assert!(out_dir.join(file).exists(), "{file} missing");
    }
    let telemetry = std::fs::read_to_string(out_dir.join("telemetry.csv")).expect("telemetry");
    assert_eq!(
        telemetry.lines().count(),
        1 + 200,
        "header and one row per tick"
    );
    // The resolved robot is itself a valid robot file.
    let check = yamor(
        &["check", out_dir.join("robot.toml").to_str().expect("utf-8")],
        dir.path(),
    );
    assert!(check.status.success(), "{}", text(&check));
    // A second run into the same directory is refused and the first run's record is kept.
    let again = yamor(
        &[
            "sim",
            robot.to_str().expect("utf-8"),
            "--duration",
            "1",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ],
        dir.path(),
    );
    assert!(!again.status.success());
    assert!(
        text(&again).contains("already holds a run"),
        "{}",
        text(&again)
    );
    let kept = std::fs::read_to_string(out_dir.join("telemetry.csv")).expect("telemetry");
    assert_eq!(kept, telemetry);
}

#[test]
fn sim_refuses_a_bad_duration_by_name() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = repo().join("robots/snake.toml");
    for bad in ["0", "-3", "nan", "inf"] {
        let out = yamor(
            &[
                "sim",
                robot.to_str().expect("utf-8"),
                &format!("--duration={bad}"),
            ],
            dir.path(),
        );
        assert!(!out.status.success(), "{bad}");
        assert!(text(&out).contains("--duration"), "{bad}: {}", text(&out));
    }
}

#[test]
fn sim_begins_with_a_line_in_words_not_a_log_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    let robot = repo().join("robots/snake.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args([
            "sim",
            robot.to_str().expect("utf-8"),
            "--duration",
            "0.5",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ])
        .current_dir(dir.path())
        .env_remove("YAMOR_LOG")
        .output()
        .expect("yamor runs");
    assert!(out.status.success(), "{}", text(&out));
    let said = String::from_utf8_lossy(&out.stderr).to_string();
    let first = said.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("sim: robot 'snake' (6 modules) in one process"),
        "{said}"
    );
    assert!(
        !said
            .lines()
            .any(|l| l.contains(" INFO ") || l.contains("robot=")),
        "a log line on stderr: {said}"
    );
}
