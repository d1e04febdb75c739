//! The MCAP export of a hand-made run directory: fault events become a channel when the run has
//! a `faults.csv`, and every record keeps its simulated time.

use std::path::Path;

const ROBOT: &str = "name = \"pair\"\n[[module]]\nid = \"a\"\nenergy = 0.2\n[[module]]\nid = \"b\"\n\
                     parent = \"a\"\nface = \"lever_front\"\nrole = \"rigid\"\n";

fn run_dir(dir: &Path, faults: Option<&str>) {
    std::fs::write(dir.join("robot.toml"), ROBOT).expect("robot");
    let mut header = String::from("t");
    for id in ["a", "b"] {
        for part in ["body", "lever"] {
            for f in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                header.push_str(&format!(",{id}.{part}.{f}"));
            }
        }
    }
    let row = |t: f64| {
        let mut r = format!("{t}");
        for k in 0..4 {
            r.push_str(&format!(",{},0,0.0225,0,0,0,1", 0.047 * f64::from(k) + t));
        }
        r
    };
    let poses = format!("{header}\n{}\n{}\n{}\n", row(0.0), row(0.04), row(0.08));
    std::fs::write(dir.join("poses.csv"), poses).expect("poses");
    let telemetry = "t,root_x,a.angle\n0,0,0.1\n0.01,0.001,0.2\n0.02,0.002,0.3\n0.03,0.003,0.4\n";
    std::fs::write(dir.join("telemetry.csv"), telemetry).expect("telemetry");
    if let Some(text) = faults {
        std::fs::write(dir.join("faults.csv"), text).expect("faults");
    }
}

/// Topic, log time (ns) and JSON of every message.
fn read_back(path: &Path) -> Vec<(String, u64, serde_json::Value)> {
    let bytes = std::fs::read(path).expect("mcap file");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|m| {
            let m = m.expect("message");
            let value = serde_json::from_slice(&m.data).expect("JSON");
            (m.channel.topic.clone(), m.log_time, value)
        })
        .collect()
}

#[test]
fn fault_events_become_a_channel_stamped_with_their_time_when_the_run_has_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    run_dir(
        dir.path(),
        Some("t,event,module\n1.5,killed,b\n2.25,restarted,b\n"),
    );
    let (path, counts) = yamor_viewer::write_mcap(dir.path(), None).expect("exports");
    assert_eq!(path, dir.path().join("run.mcap"));
    let messages = read_back(&path);
    let faults: Vec<_> = messages.iter().filter(|m| m.0 == "/faults").collect();
    assert_eq!(faults.len(), 2);
    assert_eq!(faults[0].1, 1_500_000_000);
    assert_eq!(faults[1].1, 2_250_000_000);
    assert_eq!(faults[0].2["event"], "killed");
    assert_eq!(faults[1].2["module"], "b");
    assert_eq!(counts.messages["/faults"], 2);
    assert_eq!(counts.messages["/telemetry"], 4);
    let scene: Vec<_> = messages.iter().filter(|m| m.0 == "/scene").collect();
    let times: Vec<u64> = scene.iter().map(|m| m.1).collect();
    assert_eq!(times, [0, 40_000_000, 80_000_000]);
    // One cube per part, sized as the part, the rigid module's two dark.
    let cubes = scene[1].2["entities"][0]["cubes"]
        .as_array()
        .expect("cubes");
    assert_eq!(cubes.len(), 4);
    assert!((cubes[0]["size"]["x"].as_f64().expect("size") - 0.047).abs() < 1e-12);
    assert!((cubes[1]["pose"]["position"]["x"].as_f64().expect("x") - 0.087).abs() < 1e-9);
    let red = |k: usize| cubes[k]["color"]["r"].as_f64().expect("r");
    assert!(red(2) < red(0));
    assert_eq!(scene[1].2["entities"][0]["timestamp"]["nsec"], 40_000_000);
}

#[test]
fn a_run_without_faults_or_evaluations_exports_telemetry_and_scene_only() {
    let dir = tempfile::tempdir().expect("temp dir");
    run_dir(dir.path(), None);
    let (path, counts) = yamor_viewer::write_mcap(dir.path(), None).expect("exports");
    let topics: std::collections::BTreeSet<String> =
        read_back(&path).into_iter().map(|m| m.0).collect();
    assert_eq!(
        topics.into_iter().collect::<Vec<_>>(),
        ["/scene", "/telemetry"]
    );
    assert_eq!(counts.messages.len(), 2);
}

#[test]
fn a_faults_file_without_a_time_column_is_refused_with_its_name() {
    let dir = tempfile::tempdir().expect("temp dir");
    run_dir(dir.path(), Some("event,module\nkilled,b\n"));
    let e = yamor_viewer::write_mcap(dir.path(), None)
        .expect_err("no time")
        .to_string();
    assert!(
        e.contains("faults.csv:1") && e.contains("time column"),
        "{e}"
    );
}
