//! A supervisor killed with SIGKILL takes its run with it, and `yamor ps` right after leaves
//! nothing of that run; the run's bus files are its user's alone.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::time::{Duration, Instant};
use yamor_tests::{Sandbox, leftovers, run_domain, text};

const LONG: Duration = Duration::from_secs(120);

fn registry_entries(registry: &Path) -> Vec<String> {
    std::fs::read_dir(registry)
        .map(|e| {
            e.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_supervisor_sigkill_followed_at_once_by_ps_leaves_no_shm_entry_bus_folder_or_registry_entry() {
    let mut sandbox = Sandbox::new();
    let (run, out) = sandbox.start_long_snake_run("killed", 50);
    let live = yamor_tests::Sandbox::wait_for_live_run(&sandbox, 8, LONG);
    let domain = run_domain(&out);
    assert!(!leftovers(&domain).is_empty(), "the run has bus files");
    // SAFETY: plain kill(2) of the yamor process this test started.
    unsafe { libc::kill(sandbox.pid(run) as i32, libc::SIGKILL) };
    let _ = sandbox.wait(run, LONG);
    let ps = sandbox.yamor(&["ps"], LONG);
    assert!(ps.status.success(), "{}", text(&ps));
    assert!(text(&ps).contains("no live runs"), "{}", text(&ps));
    assert_eq!(leftovers(&domain), Vec::<std::path::PathBuf>::new());
    assert!(
        registry_entries(&sandbox.registry()).is_empty(),
        "{:?}",
        registry_entries(&sandbox.registry())
    );
    // Every process of the run died with its supervisor (a zombie waiting for its reaper is
    // dead too).
    let until = Instant::now() + Duration::from_secs(10);
    for p in &live.processes {
        while launch::supervisor::registry::pid_alive(p.pid) {
            assert!(
                Instant::now() < until,
                "{} (pid {}) outlived its supervisor",
                p.name,
                p.pid
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

#[test]
fn the_runs_shared_memory_and_bus_folder_are_readable_and_writable_by_its_user_only() {
    let mut sandbox = Sandbox::new();
    let (run, out) = sandbox.start_long_snake_run("private", 50);
    let domain = run_domain(&out);
    let files = leftovers(&domain);
    assert!(files.len() > 1, "{files:?}");
    for f in &files {
        let mode = std::fs::symlink_metadata(f)
            .expect("stat")
            .permissions()
            .mode()
            & 0o777;
        assert_eq!(mode & 0o077, 0, "{} has mode {mode:o}", f.display());
    }
    let root = std::fs::metadata(&domain.root)
        .expect("the bus folder")
        .permissions()
        .mode();
    assert_eq!(
        root & 0o777,
        0o700,
        "the bus folder has mode {:o}",
        root & 0o777
    );
    // SAFETY: plain kill(2) of the yamor process this test started.
    unsafe { libc::kill(sandbox.pid(run) as i32, libc::SIGINT) };
    let done = sandbox.wait(run, LONG);
    assert!(done.status.success(), "{}", text(&done));
    assert!(leftovers(&domain).is_empty());
}
