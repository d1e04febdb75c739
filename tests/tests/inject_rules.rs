//! `yamor kill` and `yamor restart` follow the scenario's rules: the root cannot be killed, and a
//! running process cannot be restarted (both say so and exit non-zero).

use std::time::Duration;
use yamor_tests::{Sandbox, leftovers, run_domain, text};

#[test]
fn killing_the_root_or_restarting_a_running_module_is_refused_and_exits_non_zero() {
    let mut sandbox = Sandbox::new();
    let (run, out) = sandbox.start_long_snake_run("run", 20);
    let o = out.to_str().expect("utf-8");
    let short = Duration::from_secs(30);
    for root in ["head", "module-0"] {
        let killed = sandbox.yamor(&["kill", o, root], short);
        assert!(!killed.status.success(), "{root}: {}", text(&killed));
        assert!(text(&killed).contains("is the root"), "{}", text(&killed));
    }
    let restarted = sandbox.yamor(&["restart", o, "s2"], short);
    assert!(!restarted.status.success(), "{}", text(&restarted));
    assert!(
        text(&restarted).contains("cannot restart module-2: it is running"),
        "{}",
        text(&restarted)
    );
    let master = sandbox.yamor(&["restart", o, "master"], short);
    assert!(!master.status.success(), "{}", text(&master));
    // Nothing was killed: no fault was recorded.
    assert!(
        !out.join("faults.csv").exists() || {
            let f = std::fs::read_to_string(out.join("faults.csv")).unwrap_or_default();
            f.lines().count() <= 1
        }
    );
    // SAFETY: plain kill(2) of a process this test started.
    unsafe { libc::kill(sandbox.pid(run) as i32, libc::SIGINT) };
    let done = sandbox.wait(run, Duration::from_secs(120));
    assert!(done.status.success(), "{}", text(&done));
    assert!(leftovers(&run_domain(&out)).is_empty());
}
