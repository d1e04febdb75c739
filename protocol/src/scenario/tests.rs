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
        (
            "robot = \"bot.toml\"\nduration = 1.0\n[[change]]\ntime = 0.5\nmodule = \"b\"\nenergy = 3e-10\nphase = 0.0\n",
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
fn a_deadline_shorter_than_the_lower_bound_is_refused_with_the_bound_and_why() {
    for deadline in ["1e-300", "0.05", "0.0"] {
        let text = format!("robot = \"bot.toml\"\nduration = 1.0\ndeadline = {deadline}\n");
        let e = load(&text).expect_err(&text).to_string();
        assert!(e.contains("'deadline'") && e.contains("[0.1, 600]"), "{e}");
        assert!(e.contains("counts as lost"), "{e}");
    }
    assert!(load("robot = \"bot.toml\"\nduration = 1.0\ndeadline = 0.1\n").is_ok());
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

const LINKED: &str = "robot = \"bot.toml\"\nduration = 1.0\nseed = 9\n[link]\nlatency = 20.0\n\
                      loss = 0.1\nburst = { p = 0.02, r = 0.25 }\n[[link.override]]\n\
                      from = \"master\"\nto = \"b\"\nloss = 0.5\n[[link.override]]\n\
                      from = \"a\"\nto = \"b\"\nlatency = 100.0\n";

#[test]
fn a_link_section_gives_every_directed_link_its_defaults_or_its_override() {
    use crate::link::{Endpoint, GilbertElliott, LinkSpec};
    let s = load(LINKED).expect("valid");
    let (a, b) = (Endpoint::Module(0), Endpoint::Module(1));
    let burst = Some(GilbertElliott {
        p: 0.02,
        r: 0.25,
        loss_good: 0.0,
        loss_bad: 1.0,
    });
    let default = LinkSpec {
        latency: 20.0,
        loss: 0.1,
        burst,
        ..LinkSpec::default()
    };
    assert_eq!(s.links.run_seed, 9);
    assert_eq!(s.links.spec(Endpoint::Master, a), default);
    assert_eq!(s.links.spec(b, Endpoint::Master), default);
    assert_eq!(
        s.links.spec(Endpoint::Master, b),
        LinkSpec {
            loss: 0.5,
            ..default
        }
    );
    assert_eq!(
        s.links.spec(a, b),
        LinkSpec {
            latency: 100.0,
            ..default
        }
    );
    assert!(
        load("robot = \"bot.toml\"\nduration = 1.0\n")
            .expect("valid")
            .links
            .is_plain()
    );
}

#[test]
fn bad_link_sections_name_the_field_and_the_override() {
    let base = "robot = \"bot.toml\"\nduration = 1.0\n";
    let cases = [
        ("[link]\nlos = 0.1\n", "los"),
        ("[link]\nloss = 1.5\n", "'link.loss'"),
        ("[link]\nlatency = -3.0\n", "'link.latency'"),
        ("[link]\nburst = { p = 0.1, r = 0.0 }\n", "'link.burst'"),
        (
            "[[link.override]]\nfrom = \"zz\"\nto = \"b\"\n",
            "override #1 ('zz' -> 'b'): field 'from'",
        ),
        (
            "[[link.override]]\nfrom = \"b\"\nto = \"a\"\n",
            "no messages travel",
        ),
        (
            "[[link.override]]\nfrom = \"master\"\nto = \"a\"\nreorder = 2.0\n",
            "field 'reorder'",
        ),
        (
            "[[link.override]]\nfrom = \"a\"\nto = \"b\"\n[[link.override]]\nfrom = \"a\"\nto = \"b\"\n",
            "override #2",
        ),
        (
            "[[link.override]]\nfrom = \"a\"\nto = \"b\"\nspeed = 1.0\n",
            "speed",
        ),
    ];
    for (section, needle) in cases {
        let text = format!("{base}{section}");
        let e = load(&text).expect_err(&text).to_string();
        assert!(e.contains(needle) && e.contains("s.toml"), "{text}: {e}");
    }
}

#[test]
fn without_a_firmware_section_the_policy_is_hold_and_the_run_directory_records_it() {
    let s = load("robot = \"bot.toml\"\nduration = 1.0\n").expect("valid");
    assert_eq!(s.timing().parent_state, crate::clock::ParentState::Hold);
    assert!(s.clocks.is_ideal());
    let written = toml::to_string(&s.resolved_file(Path::new("robot.toml"))).expect("encodes");
    assert!(
        written.contains("[firmware]") && written.contains("parent_state = \"hold\""),
        "{written}"
    );
    let back: ScenarioFile = toml::from_str(&written).expect("reads back");
    assert_eq!(back.firmware, Some(FirmwareSection::default()));
}

#[test]
fn every_policy_name_is_read_from_the_firmware_section() {
    for p in crate::clock::ParentState::ALL {
        let text =
            format!("robot = \"bot.toml\"\nduration = 1.0\n[firmware]\nparent_state = \"{p}\"\n");
        assert_eq!(load(&text).expect("valid").timing().parent_state, p);
    }
}

#[test]
fn clocks_are_drawn_per_module_within_the_stated_ppm_and_the_same_for_the_same_seed() {
    let text =
        "robot = \"bot.toml\"\nduration = 1.0\nseed = 9\n[clocks]\nppm = 50.0\noffset = 2.0\n";
    let a = load(text).expect("valid").clocks;
    let b = load(text).expect("valid").clocks;
    assert_eq!(a, b);
    assert_eq!(a.clocks.len(), 2);
    for c in &a.clocks {
        assert!(
            c.rate.abs() <= 50.0 && (0.0..=2.0).contains(&c.offset),
            "{c:?}"
        );
    }
    assert_ne!(a.clocks[0], a.clocks[1]);
    let other = load(&text.replace("seed = 9", "seed = 10"))
        .expect("valid")
        .clocks;
    assert_ne!(a, other);
    let given = load(&format!(
        "{text}[[clocks.module]]\nid = \"b\"\nppm = -100.0\n"
    ))
    .expect("valid")
    .clocks;
    assert_eq!(given.clocks[0], a.clocks[0]);
    assert_eq!(given.clocks[1].rate, -100.0);
    assert_eq!(given.clocks[1].offset, a.clocks[1].offset);
}

#[test]
fn bad_firmware_and_clocks_sections_name_the_field() {
    let base = "robot = \"bot.toml\"\nduration = 1.0\n";
    let cases = [
        (
            "[firmware]\nparent_state = \"guess\"\n",
            "firmware.parent_state",
        ),
        ("[firmware]\nparent = \"hold\"\n", "parent"),
        ("[clocks]\nppm = -1.0\n", "'clocks.ppm'"),
        ("[clocks]\nppm = 1e6\n", "'clocks.ppm'"),
        ("[clocks]\noffset = nan\n", "'clocks.offset'"),
        ("[clocks]\ndrift = 3.0\n", "drift"),
        ("[[clocks.module]]\nid = \"zz\"\n", "'clocks.module.id'"),
        (
            "[[clocks.module]]\nid = \"a\"\n[[clocks.module]]\nid = \"a\"\n",
            "'clocks.module.id'",
        ),
        (
            "[[clocks.module]]\nid = \"a\"\nppm = 20000.0\n",
            "'clocks.module.ppm'",
        ),
        (
            "[[clocks.module]]\nid = \"b\"\noffset = -1.0\n",
            "'clocks.module.offset'",
        ),
    ];
    for (section, needle) in cases {
        let text = format!("{base}{section}");
        let e = load(&text).expect_err(&text).to_string();
        assert!(e.contains(needle) && e.contains("s.toml"), "{text}: {e}");
    }
}

#[test]
fn an_unknown_learner_or_a_learner_setting_out_of_range_is_refused_with_the_field_named() {
    let base = "robot = \"bot.toml\"\nduration = 10.0\n[optimizer]\n";
    let cases = [
        ("learner = \"annealing\"\n", "learner"),
        (
            "learner = \"distributed\"\n[optimizer.distributed]\nstep = 0.0\n",
            "'optimizer.distributed.step'",
        ),
        (
            "learner = \"distributed\"\n[optimizer.distributed]\nstep = 0.1\nmin_step = 0.2\n",
            "'optimizer.distributed.min_step'",
        ),
        (
            "learner = \"distributed\"\n[optimizer.distributed]\ndecay = 1.5\n",
            "'optimizer.distributed.decay'",
        ),
        (
            "learner = \"distributed\"\n[optimizer.distributed]\nreevaluation = 21\n",
            "'optimizer.distributed.reevaluation'",
        ),
        (
            "learner = \"distributed\"\n[optimizer.distributed]\nstepp = 0.1\n",
            "stepp",
        ),
        (
            "[optimizer.distributed]\nstep = 0.1\n",
            "'optimizer.distributed'",
        ),
        (
            "learner = \"cmaes\"\n[optimizer.cmaes]\nsigma = 2.0\n",
            "'optimizer.cmaes.sigma'",
        ),
        (
            "learner = \"cmaes\"\n[optimizer.cmaes]\npopulation = 2\n",
            "'optimizer.cmaes.population'",
        ),
        (
            "learner = \"spsa\"\n[optimizer.spsa]\nreevaluation = 0\n",
            "'optimizer.spsa.reevaluation'",
        ),
        (
            "learner = \"spsa\"\n[optimizer.spsa]\ngain = -1.0\n",
            "'optimizer.spsa.gain'",
        ),
        ("[optimizer.spsa]\ngain = 1.0\n", "'optimizer.spsa'"),
        (
            "learner = \"cmaes\"\n[optimizer.cmaes]\nsigmaa = 0.2\n",
            "sigmaa",
        ),
    ];
    for (extra, named) in cases {
        let e = load(&format!("{base}{extra}")).expect_err(extra);
        assert!(e.to_string().contains(named), "{extra}: {e}");
    }
    let s = load(&format!(
        "{base}learner = \"spsa\"\n[optimizer.spsa]\ngain = 1.5\n"
    ))
    .expect("valid");
    let spec = s.file.optimizer.expect("an optimizer").learner_spec();
    assert_eq!(spec.learner, LearnerKind::Spsa);
    assert_eq!(spec.spsa.map(|s| s.gain), Some(1.5));
    assert_eq!(spec.spsa.map(|s| s.reevaluation), Some(4), "the default k");
    let powell = load(base).expect("valid");
    assert_eq!(
        powell.file.optimizer.expect("an optimizer").learner,
        LearnerKind::Powell,
        "Powell's method is the default"
    );
}
