//! The renderings come from the recorded poses: hand-made records in known poses, their boxes
//! found at the pixels the camera projection puts them.

use protocol::geometry::Part;
use protocol::pose::Pose;
use yamor_viewer::animation::{frame_times, render_times, write_gif};
use yamor_viewer::camera::Camera;
use yamor_viewer::palette::{OSCILLATING, RIGID, SHADES};
use yamor_viewer::render::render_frame;
use yamor_viewer::strip::{render_strip, snapshot_times, write_png};
use yamor_viewer::{Frame, PartBox, Recording, View};

const HALF: [f64; 3] = [0.0235, 0.025, 0.0225];

fn one_box(rigid: bool, frames: Vec<Frame>) -> Recording {
    Recording {
        robot: "test".into(),
        parts: vec![PartBox {
            module: 0,
            id: "m".into(),
            part: Part::Body,
            half_extents: HALF,
            rigid,
        }],
        frames,
        ground: Default::default(),
    }
}

fn at(time: f64, position: [f64; 3]) -> Frame {
    Frame {
        time,
        poses: vec![Pose {
            position,
            orientation: [0.0, 0.0, 0.0, 1.0],
        }],
    }
}

#[test]
fn a_box_at_a_known_pose_is_drawn_at_the_pixels_the_projection_puts_it() {
    // Seen from the -y side (azimuth -90 degrees), 30 degrees up, 1000 px/m, looking at the
    // origin: right = +x, up = (0, sin 30, cos 30), so p lands at
    // (200 + 1000 x, 150 - 1000 (y sin 30 + z cos 30)).
    let (s, c) = 30f64.to_radians().sin_cos();
    let camera = Camera::new(
        400,
        300,
        1000.0,
        [0.0; 3],
        -90f64.to_radians(),
        30f64.to_radians(),
    );
    let centre = [0.05, 0.0, 0.04];
    let recording = one_box(false, vec![at(0.0, centre)]);
    let image = render_frame(&recording, 0, &camera);
    let pixel = |p: [f64; 3]| {
        let x = 200.0 + 1000.0 * p[0];
        let y = 150.0 - 1000.0 * (p[1] * s + p[2] * c);
        image
            .get(x.floor() as u32, y.floor() as u32)
            .expect("inside")
    };
    // The light is the unit vector (-0.36, -0.48, 0.8): the front face (normal -y) is lit 0.48,
    // the top face (+z) 0.8, so their shading levels are round(0.48 * 15) = 7 and 12.
    let front = [centre[0], -HALF[1], centre[2]];
    let top = [centre[0], 0.0, centre[2] + HALF[2]];
    assert_eq!(pixel(front), OSCILLATING + 7);
    assert_eq!(pixel(top), OSCILLATING + 12);
    // Near its left and right edges: still the box; just beyond them: not.
    let inside = |dx: f64| pixel([centre[0] + dx, -HALF[1], centre[2]]);
    assert_eq!(inside(HALF[0] - 0.002), OSCILLATING + 7);
    assert_eq!(inside(-HALF[0] + 0.002), OSCILLATING + 7);
    for dx in [HALF[0] + 0.002, -HALF[0] - 0.002] {
        let v = inside(dx);
        assert!(!(RIGID..OSCILLATING + SHADES).contains(&v), "{dx}: {v}");
    }
    // Every robot pixel lies within the box's projected outline (its corners' bounding box).
    let (x0, x1) = (
        200.0 + 1000.0 * (centre[0] - HALF[0]),
        200.0 + 1000.0 * (centre[0] + HALF[0]),
    );
    let y_of = |y: f64, z: f64| 150.0 - 1000.0 * (y * s + z * c);
    let (y0, y1) = (
        y_of(HALF[1], centre[2] + HALF[2]),
        y_of(-HALF[1], centre[2] - HALF[2]),
    );
    let mut robot = 0;
    for j in 0..image.height {
        for i in 0..image.width {
            let v = image.get(i, j).expect("inside");
            if (RIGID..OSCILLATING + SHADES).contains(&v) {
                robot += 1;
                let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
                assert!(
                    x >= x0 && x <= x1 && y >= y0 && y <= y1,
                    "robot pixel at ({i}, {j})"
                );
            }
        }
    }
    // The visible area: front face 47 x 45 mm seen at cos 30, top face 47 x 50 mm at sin 30.
    let expected = 1000.0 * 1000.0 * (2.0 * HALF[0]) * (2.0 * HALF[2] * c + 2.0 * HALF[1] * s);
    assert!(
        (f64::from(robot) - expected).abs() < 0.05 * expected,
        "{robot} px, {expected}"
    );
}

#[test]
fn rigid_modules_are_drawn_dark_and_oscillating_ones_light() {
    let camera = Camera::new(
        200,
        150,
        1000.0,
        [0.0; 3],
        -90f64.to_radians(),
        30f64.to_radians(),
    );
    for (rigid, ramp) in [(true, RIGID), (false, OSCILLATING)] {
        let image = render_frame(&one_box(rigid, vec![at(0.0, [0.0, 0.0, 0.0])]), 0, &camera);
        let v = image.get(100, 75).expect("inside");
        assert!((ramp..ramp + SHADES).contains(&v), "{rigid}: {v}");
    }
    let palette = yamor_viewer::palette::palette();
    let luma = |i: u8| {
        palette[usize::from(i)]
            .iter()
            .map(|&c| u32::from(c))
            .sum::<u32>()
    };
    assert!(luma(RIGID + SHADES - 1) < luma(OSCILLATING));
}

#[test]
fn gif_has_one_frame_per_requested_time() {
    // A box sliding along x at 0.1 m/s, recorded at 25 Hz for 2 s.
    let frames = (0..=50)
        .map(|k| at(k as f64 * 0.04, [0.1 * k as f64 * 0.04, 0.0, 0.0225]))
        .collect();
    let recording = one_box(false, frames);
    let view = View {
        width: 160,
        height: 120,
        ..View::default()
    };
    let times = frame_times(0.5, 1.5, 10.0).expect("valid");
    assert_eq!(times.len(), 11);
    let canvases = render_times(&recording, &view, &times, |_, _| {});
    let mut bytes = Vec::new();
    write_gif(&mut bytes, &canvases, 10.0).expect("encodes");

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options.read_info(bytes.as_slice()).expect("a GIF");
    assert_eq!((decoder.width(), decoder.height()), (160, 120));
    let mut decoded = 0;
    while let Some(frame) = decoder.read_next_frame().expect("frame decodes") {
        assert_eq!(frame.delay, 10, "10 fps is 10 centiseconds a frame");
        assert_eq!(&frame.buffer[..], &canvases[decoded].pixels[..]);
        decoded += 1;
    }
    assert_eq!(decoded, times.len());
    // The camera follows the root: the box stays at the image centre while it moves.
    for canvas in &canvases {
        let v = canvas.get(80, 60).expect("inside");
        assert!((OSCILLATING..OSCILLATING + SHADES).contains(&v), "{v}");
    }
}

#[test]
fn the_strip_has_one_panel_per_snapshot_at_evenly_spaced_times() {
    let frames = (0..=25)
        .map(|k| at(k as f64 * 0.04, [0.0, 0.0, 0.0225]))
        .collect();
    let recording = one_box(true, frames);
    let times = snapshot_times(0.0, 1.0, 5).expect("valid");
    assert_eq!(times, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    let view = View {
        width: 100,
        height: 80,
        ..View::default()
    };
    let strip = render_strip(&recording, &view, &times);
    let mut bytes = Vec::new();
    write_png(&mut bytes, &strip).expect("encodes");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = decoder.read_info().expect("a PNG");
    let info = reader.info();
    assert_eq!((info.width, info.height), (5 * 100 + 4 * 2, 80));
    // A rigid (dark) box in the middle of every panel.
    for k in 0..5 {
        let v = strip.get(k * 102 + 50, 40).expect("inside");
        assert!((RIGID..RIGID + SHADES).contains(&v), "panel {k}: {v}");
    }
}

#[test]
fn a_poses_file_with_a_bad_number_names_the_file_the_line_and_the_column() {
    let robot = protocol::Robot::from_toml(
        "name = \"one\"\n[[module]]\nid = \"a\"\nenergy = 0.2\n",
        None,
    )
    .expect("valid robot");
    let fields = ["x", "y", "z", "qx", "qy", "qz", "qw"];
    let mut header = String::from("t");
    for part in ["body", "lever"] {
        for f in fields {
            header.push_str(&format!(",a.{part}.{f}"));
        }
    }
    let good = "0,0,0,0.02,0,0,0,1,0.04,0,0.02,0,0,0,1";
    let path = std::path::Path::new("run/poses.csv");
    let ok = Recording::from_csv(&robot, &format!("{header}\n{good}\n"), path).expect("parses");
    assert_eq!(ok.frames.len(), 1);
    assert_eq!(ok.frames[0].poses[1].position, [0.04, 0.0, 0.02]);
    let bad = good.replacen("0.04", "oops", 1);
    let e = Recording::from_csv(&robot, &format!("{header}\n{good}\n{bad}\n"), path)
        .expect_err("bad number")
        .to_string();
    assert!(
        e.contains("run/poses.csv:3") && e.contains("a.lever.x"),
        "{e}"
    );
    let e = Recording::from_csv(&robot, "t,a.body.x\n", path)
        .expect_err("short header")
        .to_string();
    assert!(e.contains("run/poses.csv:1"), "{e}");
}
