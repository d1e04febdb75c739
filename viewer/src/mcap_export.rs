//! `yamor export --mcap`: a run directory as one MCAP file that robotics viewers open.
//!
//! Channels, every message JSON (message encoding `json`, schemas `jsonschema`), log and publish
//! times the simulated time of the record, ns:
//!
//! | topic | schema | one message per |
//! |---|---|---|
//! | `/telemetry` | `yamor.Telemetry`: every `telemetry.csv` column by name, numbers | tick (10 ms) |
//! | `/scene` | `foxglove.SceneUpdate`: entity `robot` in frame `world`, a cube per module part; with the first row and at each slope change also entity `ground`, the ground's triangles | `poses.csv` row |
//!
//! Frame `world` is level (`z` up): on a slope the recorded poses and the ground are turned by
//! the map of `crate::ground`.
//! | `/evaluations` | `yamor.Evaluation`: the columns of `evaluations.csv` (at the evaluation's end) | evaluation, if the run optimised |
//! | `/faults` | `yamor.Fault`: the columns of `faults.csv` (time column `t`, `time` or `time_s`) | fault event, if the file exists |

use crate::error::ViewerError;
use crate::evaluations::{self, Evaluation};
use crate::ground::{self, Facet};
use crate::palette::{OSCILLATING_RGB, RIGID_RGB};
use crate::recording::{Recording, part_name};
use crate::vector::Affine;
use protocol::run_files::RunFile;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

/// Topic of the telemetry channel.
pub const TELEMETRY_TOPIC: &str = "/telemetry";
/// Topic of the 3-D scene channel.
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the optimiser's evaluations.
pub const EVALUATIONS_TOPIC: &str = "/evaluations";
/// Topic of fault events.
pub const FAULTS_TOPIC: &str = "/faults";

/// How many messages went to each topic.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ExportCounts {
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
}

/// Seconds to MCAP nanoseconds (negative times clamp to 0).
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// Exports the run directory `run_dir` to `out`.
pub fn export<W: Write + Seek>(run_dir: &Path, out: W) -> Result<ExportCounts, ViewerError> {
    let out_error = |e: mcap::McapError| ViewerError::Request {
        what: "MCAP",
        problem: e.to_string(),
    };
    let recording = Recording::load(run_dir)?;
    let telemetry_path = RunFile::Telemetry.path(run_dir);
    let telemetry = std::fs::read_to_string(&telemetry_path)
        .map_err(|e| ViewerError::io(&telemetry_path, e))?;
    let evaluations = evaluations::load(run_dir)?;
    let faults_path = RunFile::Faults.path(run_dir);
    let faults = match std::fs::read_to_string(&faults_path) {
        Ok(text) => Some(text),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(ViewerError::io(&faults_path, e)),
    };

    let mut writer = mcap::Writer::new(out).map_err(out_error)?;
    let mut counts = ExportCounts::default();
    let channel = |w: &mut mcap::Writer<W>, topic: &str, schema: &str, text: Value| {
        let bytes = serde_json::to_vec(&text).unwrap_or_default();
        let id = w.add_schema(schema, "jsonschema", &bytes)?;
        w.add_channel(id, topic, "json", &BTreeMap::new())
    };

    // Telemetry: a flat object of the CSV's columns.
    let mut lines = telemetry.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut properties = Map::new();
    for name in &header {
        properties.insert((*name).to_string(), json!({"type": "number"}));
    }
    let schema = json!({"title": "yamor.Telemetry", "description": "One 10 ms tick of telemetry.csv: t in s, positions in m, angles in rad", "type": "object", "properties": properties});
    let id = channel(&mut writer, TELEMETRY_TOPIC, "yamor.Telemetry", schema).map_err(out_error)?;
    let mut seq = 0;
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut object = Map::new();
        let mut time = 0.0;
        for (k, field) in line.split(',').enumerate() {
            let name = header.get(k).ok_or_else(|| ViewerError::Line {
                path: telemetry_path.clone(),
                line: n + 2,
                problem: "more fields than the header".into(),
            })?;
            // An empty field (a module's parent_age before its first parent state) is left out.
            if field.is_empty() {
                continue;
            }
            let v: f64 = field.parse().map_err(|_| ViewerError::Line {
                path: telemetry_path.clone(),
                line: n + 2,
                problem: format!("column '{name}': '{field}' is not a number"),
            })?;
            if k == 0 {
                time = v;
            }
            object.insert((*name).to_string(), json!(v));
        }
        write(&mut writer, id, &mut seq, time, &Value::Object(object)).map_err(out_error)?;
    }
    counts.messages.insert(TELEMETRY_TOPIC.into(), seq as u64);

    // The 3-D scene.
    let id = channel(
        &mut writer,
        SCENE_TOPIC,
        "foxglove.SceneUpdate",
        scene_schema(),
    )
    .map_err(out_error)?;
    let mut seq = 0;
    let facets = ground::recording_facets(
        &recording.ground,
        (0..recording.frames.len()).map(|k| recording.root(k)),
        200,
    );
    let mut shown: Option<Affine> = None;
    for frame in &recording.frames {
        let mut message = scene_update(&recording, frame.time, &frame.poses);
        let map = recording.ground.map_at(frame.time);
        if shown != Some(map) {
            shown = Some(map);
            if let Some(entities) = message["entities"].as_array_mut() {
                entities.push(ground_entity(&facets, &map, frame.time));
            }
        }
        write(&mut writer, id, &mut seq, frame.time, &message).map_err(out_error)?;
    }
    counts.messages.insert(SCENE_TOPIC.into(), seq as u64);

    if let Some(list) = evaluations {
        let id = channel(
            &mut writer,
            EVALUATIONS_TOPIC,
            "yamor.Evaluation",
            evaluation_schema(),
        )
        .map_err(out_error)?;
        let mut seq = 0;
        for e in &list {
            write(&mut writer, id, &mut seq, e.ended, &evaluation_json(e)).map_err(out_error)?;
        }
        counts.messages.insert(EVALUATIONS_TOPIC.into(), seq as u64);
    }

    if let Some(text) = faults {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
        let time_column = header
            .iter()
            .position(|h| matches!(*h, "t" | "time" | "time_s"))
            .ok_or_else(|| ViewerError::Line {
                path: faults_path.clone(),
                line: 1,
                problem: "no time column (t, time or time_s)".into(),
            })?;
        let mut properties = Map::new();
        for name in &header {
            properties.insert(
                (*name).to_string(),
                json!({"type": ["number", "string", "boolean"]}),
            );
        }
        let schema = json!({"title": "yamor.Fault", "description": "One fault or restart event of faults.csv", "type": "object", "properties": properties});
        let id = channel(&mut writer, FAULTS_TOPIC, "yamor.Fault", schema).map_err(out_error)?;
        let mut seq = 0;
        for (n, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            let time: f64 = fields
                .get(time_column)
                .and_then(|f| f.parse().ok())
                .ok_or_else(|| ViewerError::Line {
                    path: faults_path.clone(),
                    line: n + 2,
                    problem: format!("column '{}' is not a time", header[time_column]),
                })?;
            let mut object = Map::new();
            for (name, field) in header.iter().zip(&fields) {
                let value = match (field.parse::<f64>(), *field) {
                    (Ok(v), _) if v.is_finite() => json!(v),
                    (_, "true") => json!(true),
                    (_, "false") => json!(false),
                    _ => json!(field),
                };
                object.insert((*name).to_string(), value);
            }
            write(&mut writer, id, &mut seq, time, &Value::Object(object)).map_err(out_error)?;
        }
        counts.messages.insert(FAULTS_TOPIC.into(), seq as u64);
    }

    let mut metadata = BTreeMap::new();
    metadata.insert("robot".to_string(), recording.robot.clone());
    metadata.insert("source".to_string(), "yamor export --mcap".to_string());
    writer
        .write_metadata(&mcap::records::Metadata {
            name: "yamor.run".into(),
            metadata,
        })
        .map_err(out_error)?;
    writer.finish().map_err(out_error)?;
    Ok(counts)
}

fn write<W: Write + Seek>(
    writer: &mut mcap::Writer<W>,
    channel_id: u16,
    sequence: &mut u32,
    time: f64,
    message: &Value,
) -> Result<(), mcap::McapError> {
    let bytes = serde_json::to_vec(message).unwrap_or_default();
    let header = mcap::records::MessageHeader {
        channel_id,
        sequence: *sequence,
        log_time: nanos(time),
        publish_time: nanos(time),
    };
    *sequence += 1;
    writer.write_to_known_channel(&header, &bytes)
}

fn evaluation_json(e: &Evaluation) -> Value {
    json!({
        "index": e.index,
        "started_s": e.started,
        "ended_s": e.ended,
        "iteration": e.iteration,
        "fitness": e.fitness,
        "settled": e.settled,
        "best": e.best,
        "estimates": e.estimates,
        "vector": e.vector,
    })
}

fn evaluation_schema() -> Value {
    let number = |d: &str| json!({"type": "number", "description": d});
    json!({
        "title": "yamor.Evaluation",
        "description": "One fitness evaluation of the online optimisation (Powell's method)",
        "type": "object",
        "properties": {
            "index": {"type": "integer", "description": "evaluation number, from 0"},
            "started_s": number("when the gait was set, s"),
            "ended_s": number("when its fitness was accepted, s"),
            "iteration": {"type": "integer", "description": "Powell iteration"},
            "fitness": number("root ground-plane speed, m/s"),
            "settled": {"type": "boolean", "description": "the last three period estimates agreed"},
            "best": number("best fitness so far, m/s"),
            "estimates": {"type": "array", "items": {"type": "number"}, "description": "per-period speed estimates, m/s"},
            "vector": {"type": "array", "items": {"type": "number"}, "description": "parameters evaluated: E in rad^2, phi in rad"}
        }
    })
}

/// A `foxglove.SceneUpdate` with one entity, the robot: a cube per part at time `t`, s.
pub fn scene_update(recording: &Recording, t: f64, poses: &[protocol::pose::Pose]) -> Value {
    let stamp = nanos(t);
    let timestamp = json!({"sec": stamp / 1_000_000_000, "nsec": stamp % 1_000_000_000});
    let map = recording.ground.map_at(t);
    let cubes: Vec<Value> = recording
        .parts
        .iter()
        .zip(poses)
        .map(|(part, pose)| {
            let [x, y, z] = map.apply(pose.position);
            let [qx, qy, qz, qw] = map.orient(pose.orientation);
            let h = part.half_extents;
            let rgb = if part.rigid { RIGID_RGB } else { OSCILLATING_RGB };
            let c = |v: u8| f64::from(v) / 255.0;
            json!({
                "pose": {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}},
                "size": {"x": 2.0 * h[0], "y": 2.0 * h[1], "z": 2.0 * h[2]},
                "color": {"r": c(rgb[0]), "g": c(rgb[1]), "b": c(rgb[2]), "a": 1.0}
            })
        })
        .collect();
    let metadata: Vec<Value> = recording
        .parts
        .iter()
        .enumerate()
        .map(|(k, p)| json!({"key": format!("cube{k}"), "value": format!("{}.{}", p.id, part_name(p.part))}))
        .collect();
    json!({
        "deletions": [],
        "entities": [{
            "timestamp": timestamp,
            "frame_id": "world",
            "id": "robot",
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": false,
            "metadata": metadata,
            "arrows": [], "cubes": cubes, "spheres": [], "cylinders": [],
            "lines": [], "triangles": [], "texts": [], "models": []
        }]
    })
}

/// The `ground` entity: the facets as a triangle list in the level world (two triangles per
/// facet), shaded by each facet's normal, at time `t`, s.
pub fn ground_entity(facets: &[Facet], map: &Affine, t: f64) -> Value {
    let stamp = nanos(t);
    let timestamp = json!({"sec": stamp / 1_000_000_000, "nsec": stamp % 1_000_000_000});
    let light: [f64; 3] = [-0.36, -0.48, 0.8];
    let norm = light[0] * light[0] + light[1] * light[1] + light[2] * light[2];
    let (mut points, mut colors) = (Vec::new(), Vec::new());
    for f in facets {
        let n = map.rotate(f.normal);
        let k = 0.45
            + 0.55 * ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / norm.sqrt()).max(0.0);
        let c = [224.0 * k / 255.0, 230.0 * k / 255.0, 214.0 * k / 255.0];
        for i in [0, 1, 2, 0, 2, 3] {
            let [x, y, z] = map.apply(f.corners[i]);
            points.push(json!({"x": x, "y": y, "z": z}));
            colors.push(json!({"r": c[0], "g": c[1], "b": c[2], "a": 1.0}));
        }
    }
    json!({
        "timestamp": timestamp,
        "frame_id": "world",
        "id": "ground",
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": false,
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [],
        "triangles": [{
            "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "points": points,
            "color": {"r": 0.88, "g": 0.9, "b": 0.84, "a": 1.0},
            "colors": colors,
            "indices": []
        }],
        "texts": [], "models": []
    })
}

/// The JSON schema of the `foxglove.SceneUpdate` messages written here (the fields used).
pub fn scene_schema() -> Value {
    let time = json!({"type": "object", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0}}});
    let vector3 = json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}});
    let quaternion = json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}});
    let color = json!({"type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}});
    let pose =
        json!({"type": "object", "properties": {"position": vector3, "orientation": quaternion}});
    let cube = json!({"type": "object", "title": "foxglove.CubePrimitive", "properties": {"pose": pose, "size": vector3, "color": color}});
    let any = json!({"type": "array", "items": {"type": "object"}});
    let entity = json!({
        "type": "object",
        "title": "foxglove.SceneEntity",
        "properties": {
            "timestamp": time, "frame_id": {"type": "string"}, "id": {"type": "string"},
            "lifetime": time, "frame_locked": {"type": "boolean"},
            "metadata": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}}}},
            "arrows": any, "cubes": {"type": "array", "items": cube}, "spheres": any, "cylinders": any,
            "lines": any, "triangles": any, "texts": any, "models": any
        }
    });
    json!({
        "title": "foxglove.SceneUpdate",
        "description": "An update to the entities of a 3-D scene",
        "type": "object",
        "properties": {
            "deletions": {"type": "array", "items": {"type": "object"}},
            "entities": {"type": "array", "items": entity}
        }
    })
}
