//! `yamor run` with emulated Bluetooth links against `yamor sim`: the same draws, the same
//! deliveries, the same resends, bit for bit.

use yamor_tests::Sandbox;

#[test]
fn yamor_run_and_yamor_sim_with_lossy_late_bursty_links_give_bit_identical_telemetry() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "links",
        "eleven",
        "duration = 3.0\nseed = 7\n\
         [[change]]\ntime = 0.5\nmodule = \"elbow\"\nenergy = 0.2\nphase = 1.0\n\
         [[change]]\ntime = 1.5\nmodule = \"elbow\"\nenergy = 0.5\nphase = 2.0\n\
         [link]\nlatency = 30.0\njitter = 10.0\nloss = 0.2\nduplicate = 0.05\nreorder = 0.05\n\
         burst = { p = 0.05, r = 0.3 }\n\
         [[link.override]]\nfrom = \"master\"\nto = \"elbow\"\nloss = 0.6\n",
    );
    let (sim_dir, run_dir) = sandbox.sim_and_run(&scenario, "lossy");
    let read = |dir: &std::path::Path, name: &str| {
        std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let (a, b) = (
        read(&sim_dir, "telemetry.csv"),
        read(&run_dir, "telemetry.csv"),
    );
    assert_eq!(a.lines().count(), 301, "header and 300 ticks");
    assert!(
        a.lines()
            .next()
            .is_some_and(|h| h.contains("elbow.parent_age"))
    );
    assert!(a == b, "yamor run and yamor sim differ with links on");
    let broadcast = read(&sim_dir, "broadcast.toml");
    assert_eq!(broadcast, read(&run_dir, "broadcast.toml"));
    assert!(!broadcast.contains("resends = 0\n"), "{broadcast}");
}

/// Every policy with per-module clocks (drawn and given) and late, lossy links: `yamor run`
/// (every module its own process, each reading its clock from the run directory's scenario) and
/// `yamor sim` agree bit for bit, and both record the policy and the clocks.
#[test]
fn yamor_run_and_yamor_sim_agree_bit_for_bit_with_module_clocks_under_every_policy() {
    let mut sandbox = Sandbox::new();
    for policy in ["hold", "extrapolate-local", "extrapolate-synced"] {
        let scenario = sandbox.scenario(
            &format!("clocks-{policy}"),
            "snake",
            &format!(
                "duration = 2.0\nseed = 3\n\
                 [link]\nlatency = 40.0\nloss = 0.1\nburst = {{ p = 0.05, r = 0.3 }}\n\
                 [firmware]\nparent_state = \"{policy}\"\n\
                 [clocks]\nppm = 80.0\noffset = 0.5\n\
                 [[clocks.module]]\nid = \"s2\"\nppm = -100.0\n"
            ),
        );
        let (sim_dir, run_dir) = sandbox.sim_and_run(&scenario, policy);
        let read = |dir: &std::path::Path, name: &str| {
            std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
        };
        let (a, b) = (
            read(&sim_dir, "telemetry.csv"),
            read(&run_dir, "telemetry.csv"),
        );
        assert_eq!(a.lines().count(), 201, "header and 200 ticks");
        assert!(
            a == b,
            "{policy}: yamor run and yamor sim differ with clocks on"
        );
        let recorded = read(&run_dir, "scenario.toml");
        assert!(
            recorded.contains(&format!("parent_state = \"{policy}\"")),
            "{recorded}"
        );
        let clocks = read(&run_dir, "clocks.toml");
        assert_eq!(clocks, read(&sim_dir, "clocks.toml"));
        assert!(clocks.contains("ppm = -100.0"), "{clocks}");
    }
}
