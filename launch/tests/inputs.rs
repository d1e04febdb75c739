//! Inputs that used to slip through (issue 13): what `yamor check` accepts, `yamor sim` and
//! `yamor run` accept too; names never leave their folder; errors are one sentence.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn yamor(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_yamor"));
    cmd.args(args)
        .current_dir(dir)
        .env("YAMOR_LOG", "warn")
        .env("YAMOR_RUNS_DIR", dir.join("registry"));
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("yamor runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn snake() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/snake.toml")
}

/// A chain of `n` modules, each bent 1.5 rad on its parent's lever: it curls onto itself.
fn curl(n: usize) -> String {
    let mut t = "name = \"curl\"\n[[module]]\nid = \"m0\"\nenergy = 0.2\n".to_string();
    for i in 1..n {
        t.push_str(&format!(
            "[[module]]\nid = \"m{i}\"\nparent = \"m{}\"\nface = \"lever_front\"\nangle = 1.5\n\
             energy = 0.2\nphase = 0.0\n",
            i - 1
        ));
    }
    t
}

#[test]
fn check_refuses_a_128_module_robot_that_sim_cannot_assemble() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("curl.toml");
    std::fs::write(&path, curl(128)).expect("write");
    let p = path.to_str().expect("utf-8");
    let sim = yamor(&["sim", p, "--duration", "0.1"], dir.path(), &[]);
    assert!(!sim.status.success(), "{}", text(&sim));
    let check = yamor(&["check", p], dir.path(), &[]);
    assert!(!check.status.success(), "{}", text(&check));
    assert!(
        text(&check).contains("cannot be assembled") && text(&check).contains("interpenetrates"),
        "{}",
        text(&check)
    );
}

#[test]
fn a_robot_name_with_a_path_in_it_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let work = dir.path().join("a/b/c");
    std::fs::create_dir_all(&work).expect("mkdir");
    for name in ["../../../x", "/tmp/yamor-h2-absolute"] {
        let path = work.join("bad.toml");
        std::fs::write(
            &path,
            format!("name = {name:?}\n[[module]]\nid = \"a\"\nenergy = 0.2\n"),
        )
        .expect("write");
        let sim = yamor(&["sim", "bad.toml", "--duration", "0.1"], &work, &[]);
        assert!(!sim.status.success(), "{}", text(&sim));
        assert!(text(&sim).contains("field 'name'"), "{}", text(&sim));
    }
    assert!(!dir.path().join("x-seed0").exists());
    assert!(!dir.path().join("runs").exists() && !work.join("runs").exists());
    assert!(!Path::new("/tmp/yamor-h2-absolute-seed0").exists());
}

#[test]
fn an_os_error_is_printed_once_in_one_sentence() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").expect("write");
    let out = file.join("run");
    let sim = yamor(
        &[
            "sim",
            snake().to_str().expect("utf-8"),
            "--duration",
            "0.1",
            "--out",
            out.to_str().expect("utf-8"),
        ],
        dir.path(),
        &[],
    );
    assert!(!sim.status.success());
    let said = String::from_utf8_lossy(&sim.stderr).to_string();
    let error: Vec<&str> = said.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(error.len(), 1, "{said}");
    assert_eq!(error[0].matches("os error").count(), 1, "{said}");
    assert!(error[0].contains("a-file"), "{said}");
}

#[test]
fn a_run_whose_bus_folder_would_be_too_long_for_a_unix_socket_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let long = dir.path().join("t".repeat(60));
    std::fs::create_dir_all(&long).expect("mkdir");
    let out = dir.path().join("run");
    let run = yamor(
        &[
            "run",
            snake().to_str().expect("utf-8"),
            "--duration",
            "0.5",
            "--out",
            out.to_str().expect("utf-8"),
        ],
        dir.path(),
        &[("TMPDIR", long.to_str().expect("utf-8"))],
    );
    assert!(!run.status.success(), "{}", text(&run));
    let said = text(&run);
    assert!(
        said.contains("bus folder") && said.contains("108 bytes") && said.contains("TMPDIR"),
        "{said}"
    );
    assert!(!said.contains("ProcessExit {"), "{said}");
    assert!(!out.join("telemetry.csv").exists());
}

#[test]
fn a_failed_server_is_reported_in_words_not_as_a_struct() {
    use launch::run::RunError;
    use launch::supervisor::{ExitHow, ProcessExit, Role};
    let exit = ProcessExit {
        name: "physics-server".into(),
        pid: 7,
        role: Role::Clock,
        restart: 0,
        status: Some(1),
        signal: None,
        how: ExitHow::Voluntary,
        crashed: true,
        at: std::time::Duration::from_millis(200),
    };
    let e = RunError::ServerFailed {
        status: exit.to_string(),
        reason: Some("cannot create a port on 'yamor/answer'".into()),
        log: "run/logs/physics-server.log".into(),
    };
    assert_eq!(
        e.to_string(),
        "the physics server failed: physics-server (pid 7) exited on its own with code 1, an \
         error it reported: cannot create a port on 'yamor/answer'; see \
         run/logs/physics-server.log"
    );
    // An exit code is not a crash; a signal the process raised on itself is, and one from
    // outside is a kill.
    let said = |status, signal| {
        ProcessExit {
            status,
            signal,
            ..exit.clone()
        }
        .to_string()
    };
    assert!(
        !said(Some(1), None).contains("crash"),
        "{}",
        said(Some(1), None)
    );
    assert_eq!(
        said(None, Some(11)),
        "physics-server (pid 7) crashed: ended by signal 11 (SIGSEGV)"
    );
    assert_eq!(
        said(None, Some(9)),
        "physics-server (pid 7) was ended by signal 9 (SIGKILL) that the supervisor did not send"
    );
    assert_eq!(
        said(Some(101), None),
        "physics-server (pid 7) panicked (exit code 101)"
    );
}

/// A small tmpfs, unmounted when dropped (even when the test fails).
struct SmallDisk(PathBuf);

impl SmallDisk {
    /// Mounts a tmpfs of `size` at `at`; `None` when this test may not mount (not root).
    fn mount(at: &Path, size: &str) -> Option<SmallDisk> {
        std::fs::create_dir_all(at).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| SmallDisk(at.to_path_buf()))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn on_a_full_disk_the_records_end_in_whole_rows_and_run_toml_says_the_run_failed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let Some(disk) = SmallDisk::mount(&dir.path().join("disk"), "192k") else {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    };
    let out = disk.0.join("run");
    let sim = yamor(
        &[
            "sim",
            snake().to_str().expect("utf-8"),
            "--duration",
            "60",
            "--out",
            out.to_str().expect("utf-8"),
        ],
        dir.path(),
        &[],
    );
    assert!(!sim.status.success(), "{}", text(&sim));
    assert!(text(&sim).contains("No space left"), "{}", text(&sim));
    for name in ["telemetry.csv", "poses.csv"] {
        let csv = std::fs::read_to_string(out.join(name)).expect(name);
        let mut lines = csv.lines();
        let columns = lines.next().expect("header").split(',').count();
        assert!(csv.ends_with('\n'), "{name} ends mid-row");
        for line in lines {
            assert_eq!(line.split(',').count(), columns, "{name}: {line}");
        }
    }
    let info = std::fs::read_to_string(out.join("run.toml")).expect("run.toml");
    let info: toml::Table = info.parse().expect("run.toml parses");
    assert_eq!(info["status"].as_str(), Some("failed"), "{info:?}");
    assert!(
        info["reason"]
            .as_str()
            .is_some_and(|r| r.contains("No space left")),
        "{info:?}"
    );
    // No small record is left empty or cut.
    for entry in std::fs::read_dir(&out).expect("list").flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).expect("read");
            assert!(text.parse::<toml::Table>().is_ok(), "{}", path.display());
            assert!(!text.is_empty(), "{} is empty", path.display());
        }
    }
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The lines of `said` that name `needle`.
fn lines_with<'a>(said: &'a str, needle: &str) -> Vec<&'a str> {
    said.lines().filter(|l| l.contains(needle)).collect()
}

/// `yamor sim FILE --duration 1 --out OUT` in `dir`, which succeeds; what it said.
fn one_second(file: &Path, out: &Path, dir: &Path) -> String {
    let args = ["sim", file.to_str().expect("utf-8"), "--duration", "1"];
    let into = ["--out", out.to_str().expect("utf-8")];
    let sim = yamor(&[&args[..], &into[..]].concat(), dir, &[]);
    assert!(sim.status.success(), "{}", text(&sim));
    text(&sim)
}

#[test]
fn a_world_change_past_a_shorter_duration_is_left_out_as_scripted_changes_and_faults_are() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("friction");
    let scenario = repo().join("scenarios/friction-drop.toml");
    let said = one_second(&scenario, &out, dir.path());
    assert_eq!(lines_with(&said, "left out").len(), 1, "{said}");
    assert!(said.contains("1 world change"), "{said}");
    assert!(
        !out.join("world.csv").exists(),
        "a change past the end was applied"
    );

    // Every kind of timed entry past the end, in one scenario: one line names them all.
    let robot = repo().join("robots/snake.toml");
    let body = format!(
        "robot = {robot:?}\nduration = 10.0\n\
         [[change]]\ntime = 0.5\nmodule = \"s1\"\nenergy = 0.2\nphase = 1.0\n\
         [[change]]\ntime = 5.0\nmodule = \"s1\"\nenergy = 0.3\nphase = 1.0\n\
         [world]\n[[world.change]]\ntime = 6.0\nfriction = 0.5\n\
         [faults]\nkill_master = [7.0]\n[[faults.kill]]\ntime = 0.5\nmodule = \"s2\"\nrestart = 8.0\n"
    );
    let path = dir.path().join("late.toml");
    std::fs::write(&path, body).expect("write");
    let check = yamor(&["check", path.to_str().expect("utf-8")], dir.path(), &[]);
    assert!(check.status.success(), "{}", text(&check));
    let out = dir.path().join("late");
    let said = one_second(&path, &out, dir.path());
    let note = lines_with(&said, "left out");
    assert_eq!(note.len(), 1, "{said}");
    assert!(
        note[0].contains("1 world change, 1 scripted change and 2 faults"),
        "{said}"
    );
}

#[test]
fn the_duration_help_says_what_happens_to_entries_past_the_end() {
    let dir = tempfile::tempdir().expect("temp dir");
    for command in ["sim", "run", "optimize"] {
        let help = yamor(&[command, "--help"], dir.path(), &[]);
        let said = text(&help);
        assert!(
            said.contains("[[world.change]]") && said.contains("left out"),
            "{command}: {said}"
        );
    }
}

/// The lines of stderr that start with "error:", asserted to be exactly one, on one line.
fn the_error(o: &Output) -> String {
    let said = String::from_utf8_lossy(&o.stderr).to_string();
    let errors: Vec<&str> = said.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{said}");
    assert_eq!(
        said.lines().filter(|l| !l.trim().is_empty()).count(),
        1,
        "more than the error line: {said}"
    );
    errors[0].to_string()
}

/// `yamor sim FILE --duration 0.1` in `dir`, failing with one error line, and `yamor check`'s
/// line for the same file.
fn sim_and_check(dir: &Path, file: &Path) -> (String, String) {
    let p = file.to_str().expect("utf-8");
    let sim = yamor(&["sim", p, "--duration", "0.1"], dir, &[]);
    assert!(!sim.status.success(), "{}", text(&sim));
    let check = yamor(&["check", p], dir, &[]);
    assert!(!check.status.success(), "{}", text(&check));
    (
        the_error(&sim),
        String::from_utf8_lossy(&check.stdout).trim().to_string(),
    )
}

#[test]
fn a_world_error_gives_its_cause_once_in_sim_as_in_check() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = snake();
    let path = dir.path().join("slope.toml");
    std::fs::write(
        &path,
        format!("robot = {robot:?}\nduration = 1.0\n[world.terrain]\nslope_direction = 1e9\n"),
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert_eq!(said.matches("slope_direction").count(), 1, "{said}");
        assert!(said.contains("1e9"), "{said}");
    }
}

#[test]
fn a_toml_syntax_error_is_one_sentence_with_its_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("broken.toml");
    std::fs::write(
        &path,
        "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = = 0.2\n",
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert!(
            said.contains("broken.toml") && said.contains("line 4, column"),
            "{said}"
        );
        assert!(
            !said.contains('|') && !said.contains('^'),
            "a caret snippet: {said}"
        );
    }
}

#[test]
fn a_scenario_that_does_not_parse_is_called_a_scenario() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = snake();
    let path = dir.path().join("scenario.toml");
    std::fs::write(
        &path,
        format!("robot = {robot:?}\nduration = 1.0\nseed = = 3\n"),
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert!(said.contains("not a valid scenario file"), "{said}");
        assert!(!said.contains("robot file"), "{said}");
        assert!(said.contains("line 3, column"), "{said}");
    }
}

#[test]
fn an_id_with_a_newline_is_escaped_and_cut() {
    let dir = tempfile::tempdir().expect("temp dir");
    let id = format!("a\\nb{}", "z".repeat(300));
    let path = dir.path().join("id.toml");
    std::fs::write(
        &path,
        format!("name = \"x\"\n[[module]]\nid = \"{id}\"\nenergy = 0.2\n"),
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert!(said.contains("'a\\nb") && said.contains("...'"), "{said}");
        assert!(said.len() < 400, "{} characters: {said}", said.len());
    }
}

#[test]
fn a_tiny_deadline_is_quoted_in_scientific_notation() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = snake();
    let path = dir.path().join("deadline.toml");
    std::fs::write(
        &path,
        format!("robot = {robot:?}\nduration = 1.0\ndeadline = 1e-300\n"),
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert!(said.contains("1e-300 s"), "{said}");
        assert!(said.len() < 600, "{} characters: {said}", said.len());
    }
}

#[test]
fn a_deeply_nested_file_is_not_echoed_whole() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("nested.toml");
    let depth = 50_000;
    std::fs::write(
        &path,
        format!("name = {}{}\n", "[".repeat(depth), "]".repeat(depth)),
    )
    .expect("write");
    let (sim, check) = sim_and_check(dir.path(), &path);
    for said in [&sim, &check] {
        assert!(said.contains("nested.toml"), "{said}");
        assert!(said.len() < 600, "{} characters", said.len());
    }
}
