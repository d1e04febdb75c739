use super::*;
use crate::geometry::Face;

const QUAD: &str = r#"
name = "t"
[[module]]
id = "root"
energy = 0.3
[[module]]
id = "spine"
parent = "root"
face = "lever_front"
energy = 0.2
phase = 1.0
[[module]]
id = "leg"
parent = "spine"
face = "body_left"
rotation = 1
angle = 0.5
energy = 0.4
phase = 2.0
mirror = { phase = 5.0 }
[[module]]
id = "foot"
parent = "leg"
face = "lever_front"
role = "rigid"
angle = -0.3
"#;

fn err(text: &str) -> String {
    Robot::from_toml(text, Some(Path::new("bad.toml")))
        .expect_err("should be rejected")
        .to_string()
}

#[test]
fn symmetric_mapping_mirrors_a_limb_sharing_all_but_its_first_phase() {
    let robot = Robot::from_toml(QUAD, None).expect("valid");
    let ids: Vec<_> = robot.modules.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(ids, ["root", "spine", "leg", "foot", "leg-m", "foot-m"]);
    let leg = &robot.modules[2];
    let leg_m = &robot.modules[4];
    let foot_m = &robot.modules[5];
    assert_eq!(leg_m.dock.map(|d| d.face), Some(Face::BodyRight));
    assert_eq!(leg_m.dock.map(|d| d.rotation.0), Some(3));
    assert_eq!(leg_m.dock.map(|d| d.parent), Some(1));
    assert_eq!(foot_m.dock.map(|d| d.parent), Some(4));
    assert_eq!(leg_m.energy, leg.energy);
    assert_eq!(leg_m.angle, leg.angle);
    assert_eq!(leg.phase, 2.0);
    assert_eq!(leg_m.phase, 5.0);
    assert!(leg_m.mirrored && !leg.mirrored);
    assert_eq!(leg_m.gene, leg.gene);
    assert_eq!(foot_m.role, Role::Rigid);
}

#[test]
fn coupling_source_skips_rigid_relays() {
    let robot = Robot::from_toml(QUAD, None).expect("valid");
    // foot is rigid: a child of foot would couple to leg; foot itself couples to leg.
    assert_eq!(robot.coupling_source(3), Some(2));
    assert_eq!(robot.coupling_source(0), None);
    assert_eq!(robot.children(1).collect::<Vec<_>>(), [2, 4]);
}

#[test]
fn explicit_file_resolves_to_the_same_modules() {
    let robot = Robot::from_toml(QUAD, None).expect("valid");
    let text = toml::to_string(&robot.to_explicit_file()).expect("serialises");
    let again = Robot::from_toml(&text, None).expect("re-reads");
    for (a, b) in robot.modules.iter().zip(&again.modules) {
        assert_eq!(
            (&a.id, a.dock, a.angle, a.role),
            (&b.id, b.dock, b.angle, b.role)
        );
        assert_eq!((a.energy, a.phase), (b.energy, b.phase));
    }
}

#[test]
fn unknown_field_is_named() {
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\nwings = 2\n");
    assert!(e.contains("bad.toml") && e.contains("wings"), "{e}");
}

#[test]
fn energy_outside_the_range_is_named() {
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.9\n");
    assert!(e.contains("module 'a'") && e.contains("'energy'"), "{e}");
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = -0.1\n");
    assert!(e.contains("'energy'"), "{e}");
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = nan\n");
    assert!(e.contains("'energy'"), "{e}");
}

#[test]
fn an_energy_below_the_integrators_lower_bound_is_refused_with_the_bound_and_why() {
    for tiny in ["3e-10", "1e-300", "0.0009"] {
        let e = err(&format!(
            "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = {tiny}\n"
        ));
        assert!(e.contains("module 'a'") && e.contains("'energy'"), "{e}");
        assert!(e.contains("0.001") && e.contains("stiff"), "{e}");
    }
    let ok = "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.001\n";
    assert!(Robot::from_toml(ok, None).is_ok());
}

#[test]
fn a_robot_name_that_is_not_a_safe_file_name_is_refused() {
    let long = "n".repeat(MAX_NAME_LENGTH + 1);
    for name in [
        "../../../tmp/x",
        "/tmp/x",
        "a.b",
        "a b",
        "",
        long.as_str(),
        "x\\u0000",
    ] {
        let e = err(&format!(
            "name = \"{name}\"\n[[module]]\nid = \"a\"\nenergy = 0.1\n"
        ));
        assert!(e.contains("field 'name'"), "{name}: {e}");
    }
    let ok = "n".repeat(MAX_NAME_LENGTH);
    let text = format!("name = \"{ok}\"\n[[module]]\nid = \"a\"\nenergy = 0.1\n");
    assert!(Robot::from_toml(&text, None).is_ok());
}

#[test]
fn a_module_may_not_take_a_name_the_tools_reserve() {
    for id in ["master", "physics-server", "module-3", "module-0"] {
        let e = err(&format!(
            "name = \"x\"\n[[module]]\nid = \"{id}\"\nenergy = 0.1\n"
        ));
        assert!(e.contains("'id'") && e.contains("reserved"), "{id}: {e}");
    }
    // Only the exact forms are reserved.
    for id in ["module-x", "masters", "module"] {
        let text = format!("name = \"x\"\n[[module]]\nid = \"{id}\"\nenergy = 0.1\n");
        assert!(Robot::from_toml(&text, None).is_ok(), "{id}");
    }
}

#[test]
fn non_finite_phase_is_named() {
    let text = QUAD.replace("phase = 1.0", "phase = inf");
    let e = err(&text);
    assert!(e.contains("module 'spine'") && e.contains("'phase'"), "{e}");
}

#[test]
fn cycle_orphan_and_two_roots_are_named() {
    let cycle = QUAD.replace(
        "id = \"root\"\nenergy = 0.3",
        "id = \"root\"\nparent = \"foot\"\nface = \"lever_top\"\nenergy = 0.3",
    );
    let e = err(&cycle);
    assert!(e.contains("no root") || e.contains("loops"), "{e}");
    let orphan = QUAD.replace("parent = \"leg\"", "parent = \"knee\"");
    let e = err(&orphan);
    assert!(
        e.contains("'foot'") && e.contains("knee") && e.contains("orphan"),
        "{e}"
    );
    let two = QUAD.replace("parent = \"leg\"\nface = \"lever_front\"\n", "");
    let e = err(&two);
    assert!(e.contains("'foot'") && e.contains("root"), "{e}");
}

#[test]
fn two_modules_on_one_face_are_named() {
    let text = format!(
        "{QUAD}\n[[module]]\nid = \"extra\"\nparent = \"leg\"\nface = \"lever_front\"\nrole = \"rigid\"\n"
    );
    let e = err(&text);
    assert!(
        e.contains("'extra'") && e.contains("lever_front") && e.contains("'foot'"),
        "{e}"
    );
}

#[test]
fn a_mirror_onto_a_taken_face_is_named() {
    let text = format!(
        "{QUAD}\n[[module]]\nid = \"arm\"\nparent = \"spine\"\nface = \"body_right\"\nrole = \"rigid\"\n"
    );
    let e = err(&text);
    assert!(e.contains("body_right") && e.contains("taken"), "{e}");
}

#[test]
fn a_mirror_off_the_plane_of_symmetry_is_refused() {
    let text = QUAD.replace(
        "face = \"lever_front\"\nenergy = 0.2",
        "face = \"lever_front\"\nrotation = 1\nenergy = 0.2",
    );
    let e = err(&text);
    assert!(e.contains("'leg'") && e.contains("mirror"), "{e}");
}

#[test]
fn missing_fields_are_named() {
    let e = err(&QUAD.replace("face = \"body_left\"\n", ""));
    assert!(e.contains("'leg'") && e.contains("'face'"), "{e}");
    let e = err(&QUAD.replace("energy = 0.2\nphase = 1.0\n", "energy = 0.2\n"));
    assert!(e.contains("'spine'") && e.contains("'phase'"), "{e}");
    let e = err("name = \"x\"\n");
    assert!(e.contains("no [[module]]"), "{e}");
}

#[test]
fn wrong_types_and_ranges_are_named() {
    let e = err(&QUAD.replace("rotation = 1", "rotation = 7"));
    assert!(e.contains("'rotation'"), "{e}");
    let e = err(&QUAD.replace("rotation = 1", "rotation = -1"));
    assert!(e.contains("rotation"), "{e}");
    let e = err(&QUAD.replace("angle = 0.5", "angle = 2.5"));
    assert!(e.contains("'leg'") && e.contains("'angle'"), "{e}");
    let e = err(&QUAD.replace("face = \"body_left\"", "face = \"belly\""));
    assert!(e.contains("belly"), "{e}");
    let e = err(&QUAD.replace("role = \"rigid\"", "role = \"floppy\""));
    assert!(e.contains("floppy"), "{e}");
    let e = err(&QUAD.replace("id = \"foot\"", "id = \"fo ot\""));
    assert!(e.contains("'id'"), "{e}");
}

#[test]
fn the_root_cannot_take_a_phase_or_a_face() {
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\nphase = 1.0\n");
    assert!(e.contains("'phase'") && e.contains("root"), "{e}");
    let e = err("name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 0.1\nface = \"body_top\"\n");
    assert!(e.contains("'face'"), "{e}");
}

#[test]
fn garbage_never_panics() {
    let samples = [
        "",
        "=",
        "[[module]]",
        "name = 1",
        "\u{0}\u{1}",
        "[[module]]\nid = []",
        "name = \"x\"\n[[module]]\nid = \"a\"\nenergy = 1e400\n",
        "name = \"x\"\nmodule = 3\n",
    ];
    for s in samples {
        assert!(Robot::from_toml(s, None).is_err(), "{s:?}");
    }
    // Every truncation of a valid file is either valid or a clean error.
    for n in 0..QUAD.len() {
        if QUAD.is_char_boundary(n) {
            let _ = Robot::from_toml(&QUAD[..n], None);
        }
    }
}

#[test]
fn the_library_robots_resolve() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let count = |name: &str| {
        let r = Robot::load(&dir.join(name)).expect("valid");
        (
            r.len(),
            r.modules
                .iter()
                .filter(|m| m.role == Role::Oscillating)
                .count(),
        )
    };
    assert_eq!(
        count("eleven.toml"),
        (13, 11),
        "the 11-DOF robot has 11 oscillating modules"
    );
    assert_eq!(count("snake.toml"), (6, 6));
    assert_eq!(count("crawler.toml").0, 6);
    assert_eq!(count("quadruped.toml").0, 11);
    assert_eq!(
        count("fig2.toml"),
        (13, 11),
        "the Fig. 2-like robot has 11 oscillating modules"
    );
}

#[test]
fn a_provenance_table_is_kept_through_the_explicit_file_and_its_bad_fields_are_named() {
    let provenance = "[provenance]\nspec = \"experiments/evolve-fig2.toml\"\nseed = 1\n\
                      generation = 7\nfitness = 0.125\ncommit = \"4c35921\"\n";
    let text = QUAD.replacen("name = \"t\"\n", &format!("name = \"t\"\n{provenance}"), 1);
    let robot = Robot::from_toml(&text, None).expect("valid");
    let p = robot.genotype.provenance.clone().expect("kept");
    assert_eq!((p.seed, p.generation, p.fitness), (1, 7, 0.125));
    assert_eq!(robot.to_explicit_file().provenance, Some(p));
    let with = |from: &str, to: &str| text.replace(from, to);
    let e = err(&with("fitness = 0.125", "fitness = nan"));
    assert!(e.contains("provenance.fitness"), "{e}");
    let e = err(&with("\"4c35921\"", "\"main\""));
    assert!(e.contains("provenance.commit"), "{e}");
    let e = err(&with("\"experiments/evolve-fig2.toml\"", "\" \""));
    assert!(e.contains("provenance.spec"), "{e}");
    let e = err(&with("seed = 1\n", "seed = 1\nweather = \"fine\"\n"));
    assert!(e.contains("weather"), "{e}");
    let e = err(&with("generation = 7\n", ""));
    assert!(e.contains("generation"), "{e}");
}
