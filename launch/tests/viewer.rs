//! `yamor render`, `yamor export --mcap` and `yamor view` on a real run: a short online
//! optimisation of the snake made once with `yamor optimize` (so it has evaluations too).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `yamor ARGS`, at most `timeout`.
fn yamor(args: &[&str], timeout: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args(args)
        .env("YAMOR_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("yamor starts");
    let until = Instant::now() + timeout;
    while child.try_wait().expect("wait").is_none() {
        if Instant::now() > until {
            let _ = child.kill();
            let _ = child.wait();
            panic!("yamor {args:?} did not finish within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    assert!(
        out.status.success(),
        "yamor {args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The snake optimising for 24 s (so that at least one evaluation ends: the estimator's bound is
/// 10 periods of 2 s), recorded once per test binary.
fn run() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-run");
        let _ = std::fs::remove_dir_all(&dir);
        let scenario = repo().join("scenarios/optimize-snake.toml");
        yamor(
            &[
                "optimize",
                scenario.to_str().expect("utf-8"),
                "--duration",
                "24",
                "--out",
                dir.to_str().expect("utf-8"),
            ],
            Duration::from_secs(300),
        );
        dir
    })
}

fn rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

#[test]
fn a_run_records_every_module_part_s_pose_at_25_hz() {
    let dir = run();
    let poses = rows(&dir.join("poses.csv"));
    let telemetry = rows(&dir.join("telemetry.csv"));
    assert_eq!(telemetry.len(), 2400);
    assert_eq!(poses.len(), 600, "every 4th of 2400 ticks");
    // The root's body box centre sits half a body length behind the root frame's origin,
    // along the root's x axis (body box centre at x = -23.5 mm in the module frame).
    for (pose, tele) in poses.iter().zip(telemetry.iter().step_by(4)) {
        let p: Vec<f64> = pose
            .split(',')
            .map(|v| v.parse().expect("number"))
            .collect();
        // (The parent_age columns at the end are empty before a module's first parent state.)
        let t: Vec<f64> = tele
            .split(',')
            .take(8)
            .map(|v| v.parse().expect("number"))
            .collect();
        assert_eq!(p[0], t[0], "same tick");
        let root = protocol::pose::Pose {
            position: [t[1], t[2], t[3]],
            orientation: [t[4], t[5], t[6], t[7]],
        };
        let back = root.rotate([-0.0235, 0.0, 0.0]);
        for k in 0..3 {
            assert!(
                (p[1 + k] - (root.position[k] + back[k])).abs() < 1e-5,
                "t = {}: body centre {:?}, root {:?}",
                t[0],
                &p[1..4],
                root.position
            );
        }
    }
}

#[test]
fn yamor_render_writes_a_gif_of_the_asked_frames_and_a_strip_of_snapshots() {
    let dir = run();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-render");
    let _ = std::fs::remove_dir_all(&out);
    let d = dir.to_str().expect("utf-8");
    let o = out.to_str().expect("utf-8");
    let args = [
        "render", d, "--from", "2", "--to", "6", "--fps", "10", "--frames", "5", "--width", "200",
        "--height", "140", "--out", o,
    ];
    let done = yamor(&args, Duration::from_secs(120));
    let said = String::from_utf8_lossy(&done.stdout);
    assert!(said.contains("41 frames"), "{said}");
    let file = std::fs::File::open(out.join("run.gif")).expect("run.gif");
    let mut decoder = gif::DecodeOptions::new()
        .read_info(std::io::BufReader::new(file))
        .expect("a GIF");
    let mut frames = 0;
    while decoder.read_next_frame().expect("decodes").is_some() {
        frames += 1;
    }
    assert_eq!(frames, 41, "2 s to 6 s at 10 fps");
    let strip = std::fs::File::open(out.join("strip.png")).expect("strip.png");
    let reader = png::Decoder::new(std::io::BufReader::new(strip))
        .read_info()
        .expect("a PNG");
    assert_eq!(
        (reader.info().width, reader.info().height),
        (5 * 200 + 4 * 2, 140)
    );
}

#[test]
fn the_mcap_export_reads_back_with_the_run_s_channels_counts_and_times() {
    let dir = run();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-export.mcap");
    let d = dir.to_str().expect("utf-8");
    yamor(
        &["export", d, "--mcap", "--out", out.to_str().expect("utf-8")],
        Duration::from_secs(120),
    );
    let bytes = std::fs::read(&out).expect("run.mcap");
    let times = |rows: Vec<String>, column: usize| -> Vec<u64> {
        rows.iter()
            .map(|r| {
                let v: f64 = r
                    .split(',')
                    .nth(column)
                    .expect("column")
                    .parse()
                    .expect("number");
                (v * 1e9).round() as u64
            })
            .collect()
    };
    let expected = [
        ("/telemetry", times(rows(&dir.join("telemetry.csv")), 0)),
        ("/scene", times(rows(&dir.join("poses.csv")), 0)),
        ("/evaluations", times(rows(&dir.join("evaluations.csv")), 2)),
    ];
    assert!(!expected[2].1.is_empty(), "the run made evaluations");
    let mut seen: std::collections::BTreeMap<String, Vec<u64>> = Default::default();
    let mut scene_cubes = 0;
    for message in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let message = message.expect("message reads");
        assert_eq!(message.channel.message_encoding, "json");
        let schema = message.channel.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let value: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON");
        if message.channel.topic == "/scene" {
            assert_eq!(schema.name, "foxglove.SceneUpdate");
            scene_cubes = value["entities"][0]["cubes"]
                .as_array()
                .expect("cubes")
                .len();
        }
        assert_eq!(message.log_time, message.publish_time);
        seen.entry(message.channel.topic.clone())
            .or_default()
            .push(message.log_time);
    }
    assert_eq!(
        seen.len(),
        3,
        "no faults.csv, no /faults: {:?}",
        seen.keys()
    );
    for (topic, times) in expected {
        let got = seen.get(topic).unwrap_or_else(|| panic!("no {topic}"));
        assert_eq!(got.len(), times.len(), "{topic} message count");
        assert_eq!(got, &times, "{topic} time stamps");
    }
    assert_eq!(
        scene_cubes, 12,
        "two boxes per module of the six-module snake"
    );
}

/// Headless Chromium, Debian's package, as `scripts/test.sh` (the README's test command)
/// installs it.
const CHROMIUM: &str = "/usr/bin/chromium";

/// Runs headless Chromium on `url` with `extra` flags, stdout into `stdout`, at most 90 s.
fn chromium(url: &str, extra: &[String], stdout: &Path) {
    assert!(
        Path::new(CHROMIUM).is_file(),
        "{CHROMIUM} is missing: this test drives the replay page in headless Chromium; run the \
         tests with scripts/test.sh, which installs it, or install it yourself \
         (apt-get install -y chromium)"
    );
    let profile = tempfile::tempdir().expect("temp dir");
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(stdout).expect("stdout file"))
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    let timeout = Duration::from_secs(90);
    let until = Instant::now() + timeout;
    loop {
        match child.try_wait().expect("wait") {
            Some(status) => {
                assert!(status.success(), "chromium failed: {status}");
                return;
            }
            None if Instant::now() > until => {
                let _ = child.kill();
                let _ = child.wait();
                panic!("chromium did not finish within {timeout:?}");
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// The value of attribute `name` in the first tag that starts with `tag`.
fn attribute(dom: &str, tag: &str, name: &str) -> Option<String> {
    let start = dom.find(tag)?;
    let end = start + dom[start..].find('>')?;
    let element = &dom[start..end];
    let key = format!("{name}=\"");
    let at = element.find(&key)? + key.len();
    let len = element[at..].find('"')?;
    Some(element[at..at + len].to_string())
}

#[test]
fn the_replay_page_plays_in_headless_chromium_steps_to_a_time_and_draws_the_robot() {
    let dir = run();
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-page");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("dir");
    let page = tmp.join("view.html");
    let d = dir.to_str().expect("utf-8");
    yamor(
        &["view", d, "--out", page.to_str().expect("utf-8")],
        Duration::from_secs(60),
    );
    let html = std::fs::read_to_string(&page).expect("page");
    assert!(
        !html.contains("http://") && !html.contains("https://") && !html.contains(" src="),
        "the page loads nothing from elsewhere"
    );
    // Step the slider to 8 s through the URL fragment: frame 200 at 25 Hz.
    let url = format!("file://{}#t=8", page.display());
    let dom = tmp.join("dom.html");
    chromium(&url, &["--dump-dom".to_string()], &dom);
    let dom = std::fs::read_to_string(&dom).expect("dumped DOM");
    let status = |name: &str| attribute(&dom, "<pre id=\"status\"", name);
    assert_eq!(
        status("data-rendered").as_deref(),
        Some("1"),
        "the page drew"
    );
    assert_eq!(
        status("data-errors").as_deref(),
        Some("0"),
        "script errors: {:?}",
        dom.find("id=\"status\"")
            .map(|i| &dom[i..(i + 400).min(dom.len())])
    );
    assert_eq!(status("data-frame").as_deref(), Some("200"));
    let faces: usize = status("data-faces")
        .and_then(|f| f.parse().ok())
        .expect("face count");
    assert!(faces >= 12, "{faces} faces drawn for 12 boxes");
    // Beside the picture: the root speed, and the evaluation running at 8 s with its fitness.
    assert!(dom.contains("root speed "), "speed readout");
    let running = rows(&dir.join("evaluations.csv"))
        .into_iter()
        .map(|r| r.split(',').map(str::to_string).collect::<Vec<_>>())
        .find(|f| {
            f[1].parse::<f64>().expect("start") <= 8.0 && 8.0 < f[2].parse::<f64>().expect("end")
        })
        .expect("an evaluation runs at 8 s");
    let fitness: f64 = running[5].parse().expect("fitness");
    let readout = format!(
        "evaluation {} (Powell iteration {}): fitness {fitness:.3} m/s",
        running[0], running[3]
    );
    assert!(dom.contains(&readout), "no '{readout}' in the page");

    // Without a time in the URL it plays: after 2 s of (virtual) time it is about 50 frames on.
    let played = tmp.join("played.html");
    let plain = format!("file://{}", page.display());
    chromium(
        &plain,
        &[
            "--virtual-time-budget=2000".to_string(),
            "--dump-dom".to_string(),
        ],
        &played,
    );
    let played = std::fs::read_to_string(&played).expect("dumped DOM");
    let frame: usize = attribute(&played, "<pre id=\"status\"", "data-frame")
        .and_then(|f| f.parse().ok())
        .expect("frame shown");
    assert!(frame >= 10, "the page played to frame {frame} only");
    assert_eq!(
        attribute(&played, "<pre id=\"status\"", "data-errors").as_deref(),
        Some("0")
    );

    let shot = tmp.join("shot.png");
    chromium(
        &url,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1000,700".to_string(),
        ],
        &tmp.join("screenshot.log"),
    );
    let file = std::fs::File::open(&shot).expect("screenshot written");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    let mut buffer = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buffer).expect("decodes");
    let channels = info.color_type.samples();
    assert!(channels >= 3, "colour screenshot");
    let pixels = &buffer[..info.buffer_size()];
    // The oscillating modules' warm light colour (246, 206, 132) shaded, against the grey-green
    // ground and the off-white background, which are neutral.
    let warm = pixels
        .chunks_exact(channels)
        .filter(|p| {
            let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
            r > 100 && r - b > 50 && g > b
        })
        .count();
    assert!(
        warm > 1000,
        "{warm} robot-coloured pixels in the screenshot"
    );
}

/// A short run on rough ground that tilts during the run: `yamor render` draws the relief (its
/// shaded ramp appears in the strip), the replay page draws it without script errors, and the
/// MCAP scene carries a `ground` entity at the start and again at the slope change.
#[test]
fn a_run_on_a_tilting_rough_ground_is_drawn_rendered_and_exported_with_its_ground() {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-terrain");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("dir");
    let scenario = tmp.join("rough.toml");
    let robot = repo().join("robots/snake.toml");
    std::fs::write(
        &scenario,
        format!(
            "robot = {:?}\nduration = 2.0\nseed = 1\n[world]\nsolver = \"fast\"\n\
             [world.terrain]\nkind = \"rough\"\namplitude = 0.01\nwavelength = 0.3\n\
             extent = 4.0\nslope = 5.0\n[[world.change]]\ntime = 1.0\n\
             terrain = {{ slope = 10.0, slope_direction = 90.0 }}\n",
            robot.to_str().expect("utf-8")
        ),
    )
    .expect("scenario");
    let dir = tmp.join("run");
    let d = dir.to_str().expect("utf-8");
    yamor(
        &["sim", scenario.to_str().expect("utf-8"), "--out", d],
        Duration::from_secs(120),
    );
    yamor(&["render", d, "--frames", "2"], Duration::from_secs(120));
    let strip = std::fs::read(dir.join("strip.png")).expect("strip.png");
    let mut decoder = png::Decoder::new(std::io::Cursor::new(strip));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder.read_info().expect("png");
    let mut pixels = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut pixels).expect("frame");
    let ramp = yamor_viewer::palette::GROUND_RAMP;
    let relief = pixels[..info.buffer_size()]
        .iter()
        .filter(|&&p| (ramp..ramp + yamor_viewer::palette::SHADES).contains(&p))
        .count();
    assert!(
        relief > pixels.len() / 10,
        "{relief} of {} strip pixels show the relief",
        pixels.len()
    );

    let page = tmp.join("view.html");
    yamor(
        &["view", d, "--out", page.to_str().expect("utf-8")],
        Duration::from_secs(60),
    );
    let dom = tmp.join("dom.html");
    chromium(
        &format!("file://{}#t=1.5", page.display()),
        &["--dump-dom".to_string()],
        &dom,
    );
    let dom = std::fs::read_to_string(&dom).expect("dumped DOM");
    let status = |name: &str| attribute(&dom, "<pre id=\"status\"", name);
    assert_eq!(
        status("data-rendered").as_deref(),
        Some("1"),
        "the page drew"
    );
    assert_eq!(
        status("data-errors").as_deref(),
        Some("0"),
        "script errors: {:?}",
        dom.find("id=\"status\"")
            .map(|i| &dom[i..(i + 400).min(dom.len())])
    );
    let faces: usize = status("data-faces")
        .and_then(|f| f.parse().ok())
        .expect("face count");
    assert!(faces >= 10, "{faces} faces drawn");

    let mcap = tmp.join("run.mcap");
    yamor(
        &[
            "export",
            d,
            "--mcap",
            "--out",
            mcap.to_str().expect("utf-8"),
        ],
        Duration::from_secs(60),
    );
    let bytes = std::fs::read(&mcap).expect("mcap");
    let mut grounds = Vec::new();
    for message in mcap::MessageStream::new(&bytes).expect("stream") {
        let message = message.expect("message");
        if message.channel.topic == "/scene" {
            let value: serde_json::Value = serde_json::from_slice(&message.data).expect("json");
            if value["entities"][1]["id"] == "ground" {
                let triangles = value["entities"][1]["triangles"][0]["points"]
                    .as_array()
                    .map_or(0, Vec::len);
                grounds.push((message.log_time, triangles));
            }
        }
    }
    assert_eq!(grounds.len(), 2, "{grounds:?}");
    assert_eq!(grounds[0].0, 0);
    assert_eq!(
        grounds[1].0, 1_000_000_000,
        "the ground turns at the change"
    );
    assert!(grounds[0].1 > 600, "{} ground points", grounds[0].1);
}
