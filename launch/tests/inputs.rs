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
        "the physics server failed: physics-server (pid 7) exited with code 1 on its own \
         (crashed): cannot create a port on 'yamor/answer'; see run/logs/physics-server.log"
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
