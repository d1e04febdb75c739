//! A scenario's `[world]` section and its changes during the run: the same in `yamor run` and
//! `yamor sim`, recorded at their ticks.

use std::time::Duration;
use yamor_tests::{Sandbox, leftovers, run_domain, text};

const LONG: Duration = Duration::from_secs(240);

fn read(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn a_world_section_and_its_changes_give_bit_identical_runs_and_are_recorded_at_their_ticks() {
    let mut sandbox = Sandbox::new();
    let scenario = sandbox.scenario(
        "world",
        "quadruped",
        "duration = 3.0\nseed = 2\n\
         [world]\nfriction = 0.8\ngravity = 9.0\nbody_mass_fraction = 0.6\ncontact_hz = 150.0\n\
         [world.servo]\nstall_torque = 1.1\n\
         [[world.change]]\ntime = 1.0\nfriction = 0.3\n\
         [[world.change]]\ntime = 2.005\ngravity = 5.0\nfriction = 1.2\n",
    );
    let (sim_dir, run_dir) = sandbox.sim_and_run(&scenario, "world");
    for name in ["telemetry.csv", "poses.csv", "world.csv", "world.toml"] {
        assert!(
            read(&sim_dir, name) == read(&run_dir, name),
            "{name}: yamor run and yamor sim differ"
        );
    }
    // Each field a change set, at the tick nearest its time (2.005 s rounds to tick 200 or 201:
    // 2.005 / 0.01 is 200.49999... in binary, so 200).
    let world = read(&sim_dir, "world.csv");
    let rows: Vec<&str> = world.lines().collect();
    assert_eq!(
        rows,
        [
            "tick,t,field,value",
            "100,1,friction,0.3",
            "200,2,friction,1.2",
            "200,2,gravity,5"
        ],
        "{world}"
    );
    // world.toml records every value in force, defaults filled in.
    let recorded = read(&sim_dir, "world.toml");
    for needle in [
        "engine = \"rapier\"",
        "friction = 0.8",
        "gravity = 9.0",
        "stall_torque = 1.1",
        "no_load_speed = 6.54",
        "solver = \"paper\"",
    ] {
        assert!(
            recorded.contains(needle),
            "{needle} missing from {recorded}"
        );
    }
    assert!(
        leftovers(&run_domain(&run_dir)).is_empty(),
        "bus resources left behind"
    );
}

#[test]
fn a_bad_world_section_is_refused_with_the_field_named() {
    let mut sandbox = Sandbox::new();
    for (body, field) in [
        ("[world]\nfriction = -1.0\n", "world.friction"),
        (
            "[world.servo]\nstall_torque = 0.0\n",
            "world.servo.stall_torque",
        ),
        ("[world]\nfrction = 1.0\n", "frction"),
        (
            "[[world.change]]\ntime = 99.0\nfriction = 0.5\n",
            "world.change.time",
        ),
        ("[world.terrain]\nslope = 45.0\n", "world.terrain.slope"),
        (
            "[world.terrain]\nkind = \"rough\"\namplitude = 1.0\n",
            "world.terrain.amplitude",
        ),
        (
            "[world.terrain]\nkind = \"steps\"\nspacing = 0.001\n",
            "world.terrain.spacing",
        ),
        ("[world.terrain]\nkind = \"hills\"\n", "hills"),
        (
            "[[world.change]]\ntime = 1.0\nterrain = { kind = \"rough\" }\n",
            "world.change.terrain.kind",
        ),
    ] {
        let scenario = sandbox.scenario("bad", "snake", &format!("duration = 3.0\n{body}"));
        let out = sandbox.yamor(&["check", scenario.to_str().expect("utf-8")], LONG);
        assert!(!out.status.success(), "{body} was accepted");
        assert!(text(&out).contains(field), "{body}: {}", text(&out));
    }
}

/// Each terrain, with a slope change during the run: `yamor run` and `yamor sim` give the same
/// records, the change sits at its tick in world.csv, and world.toml records the terrain.
#[test]
fn every_terrain_gives_bit_identical_runs_and_its_slope_change_is_recorded_at_its_tick() {
    let mut sandbox = Sandbox::new();
    for (name, terrain, needle) in [
        (
            "slope",
            "slope = 5.0\nslope_direction = 90.0",
            "slope = 5.0",
        ),
        (
            "rough",
            "kind = \"rough\"\namplitude = 0.01\nwavelength = 0.3\nseed = 3\nextent = 4.0",
            "kind = \"rough\"",
        ),
        (
            "steps",
            "kind = \"steps\"\nheight = 0.01\nspacing = 0.15\nextent = 4.0",
            "kind = \"steps\"",
        ),
    ] {
        let scenario = sandbox.scenario(
            name,
            "snake",
            &format!(
                "duration = 1.0\nseed = 2\n[world]\nsolver = \"fast\"\n[world.terrain]\n{terrain}\n\
                 [[world.change]]\ntime = 0.5\nterrain = {{ slope = 8.0 }}\n"
            ),
        );
        let (sim_dir, run_dir) = sandbox.sim_and_run(&scenario, name);
        for file in ["telemetry.csv", "poses.csv", "world.csv", "world.toml"] {
            assert!(
                read(&sim_dir, file) == read(&run_dir, file),
                "{name}: {file}: yamor run and yamor sim differ"
            );
        }
        let world = read(&sim_dir, "world.csv");
        assert_eq!(
            world.lines().collect::<Vec<_>>(),
            ["tick,t,field,value", "50,0.5,terrain.slope,8"],
            "{name}: {world}"
        );
        let recorded = read(&sim_dir, "world.toml");
        assert!(
            recorded.contains(needle),
            "{name}: {needle} missing from {recorded}"
        );
        assert!(
            leftovers(&run_domain(&run_dir)).is_empty(),
            "{name}: bus resources left behind"
        );
    }
}
