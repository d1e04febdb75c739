use super::*;

fn dir_with_robot() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("bot.toml"),
        "name = \"bot\"\n[[module]]\nid = \"a\"\nenergy = 0.2\n[[module]]\nid = \"b\"\n\
         parent = \"a\"\nface = \"lever_front\"\nenergy = 0.2\nphase = 1.0\n",
    )
    .expect("write robot");
    let path = dir.path().join("s.toml");
    (dir, path)
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    let (dir, path) = dir_with_robot();
    std::fs::write(&path, text).expect("write scenario");
    let result = Scenario::load(&path);
    drop(dir);
    result
}

#[test]
fn a_scenario_resolves_its_robot_relative_to_itself() {
    let s = load("robot = \"bot.toml\"\nduration = 3.0\nseed = 4\n[[change]]\ntime = 1.0\nmodule = \"b\"\nenergy = 0.1\nphase = 7.0\n")
        .expect("valid");
    assert_eq!(s.robot.len(), 2);
    assert_eq!(s.ticks(), 300);
    let changes = s.parameter_changes();
    assert_eq!(changes.len(), 1);
    assert_eq!(changes[0].0, 100);
    assert_eq!(changes[0].1.module, 1);
    assert!((changes[0].1.phase - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
}

#[test]
fn bad_scenarios_name_the_field() {
    let cases = [
        ("robot = \"bot.toml\"\nduration = 0.0\n", "'duration'"),
        ("robot = \"bot.toml\"\nduration = 1.0\nspeed = 3\n", "speed"),
        ("robot = \"nope.toml\"\nduration = 1.0\n", "'robot'"),
        (
            "robot = \"bot.toml\"\nduration = 1.0\nclock = \"fast\"\n",
            "fast",
        ),
        (
            "robot = \"bot.toml\"\nduration = 1.0\n[[change]]\ntime = 2.0\nmodule = \"b\"\nenergy = 0.1\nphase = 0.0\n",
            "'change.time'",
        ),
        (
            "robot = \"bot.toml\"\nduration = 1.0\n[[change]]\ntime = 0.5\nmodule = \"zz\"\nenergy = 0.1\nphase = 0.0\n",
            "'change.module'",
        ),
        (
            "robot = \"bot.toml\"\nduration = 1.0\n[[change]]\ntime = 0.5\nmodule = \"b\"\nenergy = 1.1\nphase = 0.0\n",
            "'change.energy'",
        ),
        ("duration = 1.0\n", "robot"),
        (
            "robot = \"bot.toml\"\nduration = 1.0\npose_rate = 30.0\n",
            "'pose_rate'",
        ),
        (
            "robot = \"bot.toml\"\nduration = 1.0\npose_rate = 0.0\n",
            "'pose_rate'",
        ),
    ];
    for (text, needle) in cases {
        let e = load(text).expect_err(text).to_string();
        assert!(e.contains(needle) && e.contains("s.toml"), "{text}: {e}");
    }
}

#[test]
fn poses_are_recorded_every_4th_tick_by_default_and_at_any_rate_that_divides_100_hz() {
    let s = load("robot = \"bot.toml\"\nduration = 1.0\n").expect("valid");
    assert_eq!(s.file.pose_rate, 25.0);
    assert_eq!(s.pose_interval(), 4);
    assert_eq!(pose_interval(100.0), Some(1));
    assert_eq!(pose_interval(20.0), Some(5));
    assert_eq!(pose_interval(0.5), Some(200));
    assert_eq!(pose_interval(30.0), None);
    assert_eq!(pose_interval(200.0), None);
    assert_eq!(pose_interval(f64::NAN), None);
}
