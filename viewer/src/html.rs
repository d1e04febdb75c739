//! `yamor view`: one self-contained HTML page that replays a run in 3-D.
//!
//! The page has no external resources: the poses are embedded as JSON in a
//! `<script type="application/json">` element and a small canvas-2D renderer (perspective
//! projection, painter's algorithm over back-face-culled, flat-shaded box faces, a ground grid or
//! the relief's facets, tilted by the slope: `crate::ground`) is inline. Controls: play/pause, a time slider, a speed selector, an orbit camera (drag to turn,
//! wheel to zoom) that follows the root. Beside the picture: the time, the root's ground-plane
//! speed and, for an optimising run, the current fitness evaluation.
//!
//! For tests and links the page reads its URL fragment: `#t=2.5` pauses at 2.5 s; `yaw=` and
//! `pitch=` (degrees) set the camera. After every drawing it writes its state into
//! `<pre id="status">`: `data-errors` counts script errors and `console.error` calls
//! (captured from the very first script), `data-frame` the frame shown, `data-faces` the box
//! faces drawn.

use crate::evaluations::Evaluation;
use crate::ground::recording_facets;
use crate::recording::{Recording, part_name};
use std::fmt::Write as _;

/// Root speed window of the readout, s: one CPG period, the paper's fitness measure.
pub const SPEED_WINDOW: f64 = 2.0;

/// The page for a recording and, if the run optimised, its evaluations.
pub fn page(recording: &Recording, evaluations: Option<&[Evaluation]>) -> String {
    let data = data_json(recording, evaluations).replace("</", "<\\/");
    let title = escape(&recording.robot);
    TEMPLATE
        .replace("{{TITLE}}", &title)
        .replace("{{DATA}}", &data)
        .replace("{{SCRIPT}}", SCRIPT)
}

/// The embedded data: parts, times, flat poses (7 numbers per part per frame), root speeds,
/// evaluations.
pub fn data_json(recording: &Recording, evaluations: Option<&[Evaluation]>) -> String {
    let mut s = String::with_capacity(64 * recording.frames.len() * recording.parts.len());
    s.push_str("{\"robot\":");
    s.push_str(&json_string(&recording.robot));
    s.push_str(",\"parts\":[");
    for (k, p) in recording.parts.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let _ = write!(
            s,
            "{{\"id\":{},\"part\":\"{}\",\"half\":[{},{},{}],\"rigid\":{}}}",
            json_string(&p.id),
            part_name(p.part),
            p.half_extents[0],
            p.half_extents[1],
            p.half_extents[2],
            p.rigid
        );
    }
    s.push_str("],\"times\":[");
    for (k, f) in recording.frames.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let _ = write!(s, "{}", round(f.time, 4));
    }
    s.push_str("],\"poses\":[");
    let mut first = true;
    for f in &recording.frames {
        for pose in &f.poses {
            for v in pose.position.iter().chain(&pose.orientation) {
                if !first {
                    s.push(',');
                }
                first = false;
                // 10 micrometres and 1e-5 of a quaternion: far below a pixel.
                let _ = write!(s, "{}", round(*v, 5));
            }
        }
    }
    s.push_str("],\"speed\":[");
    for k in 0..recording.frames.len() {
        if k > 0 {
            s.push(',');
        }
        let _ = write!(s, "{}", round(recording.root_speed(k, SPEED_WINDOW), 5));
    }
    let _ = write!(s, "],\"speedWindow\":{SPEED_WINDOW},\"ground\":");
    ground_json(&mut s, recording);
    s.push_str(",\"evaluations\":");
    match evaluations {
        None => s.push_str("null"),
        Some(list) => {
            s.push('[');
            for (k, e) in list.iter().enumerate() {
                if k > 0 {
                    s.push(',');
                }
                let _ = write!(
                    s,
                    "{{\"index\":{},\"started\":{},\"ended\":{},\"iteration\":{},\"fitness\":{},\"best\":{}}}",
                    e.index,
                    e.started,
                    e.ended,
                    e.iteration,
                    finite(e.fitness),
                    finite(e.best)
                );
            }
            s.push(']');
        }
    }
    s.push('}');
    s
}

/// The ground: `relief` (whether there are facets to draw instead of the plane and grid),
/// `facets` (ground frame: four corners then the normal, 15 numbers each) and `maps` (from
/// time `t`, s, or from the start for `null`: the rows of the rotation `m` and the offset `o` to
/// the level world, `crate::ground`).
fn ground_json(s: &mut String, recording: &Recording) {
    let ground = &recording.ground;
    let _ = write!(s, "{{\"relief\":{},\"facets\":[", ground.has_relief());
    if ground.has_relief() {
        let facets = recording_facets(
            ground,
            (0..recording.frames.len()).map(|k| recording.root(k)),
            150,
        );
        for (k, f) in facets.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            s.push('[');
            for (i, v) in f.corners.iter().flatten().chain(&f.normal).enumerate() {
                if i > 0 {
                    s.push(',');
                }
                let _ = write!(s, "{}", round(*v, 5));
            }
            s.push(']');
        }
    }
    s.push_str("],\"maps\":[");
    for (k, (t, map)) in ground.maps.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let from = if t.is_finite() {
            format!("{t}")
        } else {
            "null".into()
        };
        let m: Vec<String> = map.m.iter().flatten().map(|v| format!("{v}")).collect();
        let o: Vec<String> = map.offset.iter().map(|v| format!("{v}")).collect();
        let _ = write!(
            s,
            "{{\"t\":{from},\"m\":[{}],\"o\":[{}]}}",
            m.join(","),
            o.join(",")
        );
    }
    s.push_str("]}");
}

fn round(v: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    let r = (v * k).round() / k;
    if r == 0.0 { 0.0 } else { r }
}

fn finite(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

const TEMPLATE: &str = r#"<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>YaMoR replay: {{TITLE}}</title>
<script>
window.yamorErrors = [];
function yamorError(message) {
  window.yamorErrors.push(String(message));
  var s = document.getElementById('status');
  if (s) { s.setAttribute('data-errors', String(window.yamorErrors.length)); s.textContent = 'errors: ' + window.yamorErrors.join(' | '); }
}
window.onerror = function (message, source, line) { yamorError(message + ' (line ' + line + ')'); };
window.addEventListener('unhandledrejection', function (e) { yamorError('unhandled rejection: ' + e.reason); });
(function () { var original = console.error; console.error = function () { yamorError(Array.prototype.join.call(arguments, ' ')); original.apply(console, arguments); }; })();
</script>
<style>
body { font: 14px sans-serif; margin: 0; background: #f4f4f1; color: #222; }
#bar { padding: 8px; display: flex; gap: 10px; align-items: center; flex-wrap: wrap; }
#time { width: 420px; }
#view { display: block; background: #f6f6f3; cursor: grab; border-top: 1px solid #ccc; border-bottom: 1px solid #ccc; }
#info { padding: 8px; display: flex; gap: 24px; }
#status { padding: 0 8px; color: #666; font-size: 12px; }
</style>
</head>
<body>
<div id="bar">
  <strong>{{TITLE}}</strong>
  <button id="play" type="button">Pause</button>
  <input id="time" type="range" min="0" max="0" step="1" value="0">
  <span id="clock">t = 0.00 s</span>
  <label>speed <select id="rate">
    <option value="0.25">0.25x</option><option value="0.5">0.5x</option>
    <option value="1" selected>1x</option><option value="2">2x</option><option value="4">4x</option>
  </select></label>
  <span>drag to orbit, wheel to zoom; light: oscillating, dark: rigid</span>
</div>
<canvas id="view" width="960" height="560"></canvas>
<div id="info">
  <span id="speed">root speed</span>
  <span id="fitness"></span>
</div>
<pre id="status" data-errors="0" data-frame="-1" data-faces="0">errors: 0</pre>
<script id="data" type="application/json">{{DATA}}</script>
<script>
{{SCRIPT}}
</script>
</body>
</html>
"#;

const SCRIPT: &str = r#"'use strict';
(function () {
  var data = JSON.parse(document.getElementById('data').textContent);
  var canvas = document.getElementById('view');
  var ctx = canvas.getContext('2d');
  var slider = document.getElementById('time');
  var playButton = document.getElementById('play');
  var rateSelect = document.getElementById('rate');
  var status = document.getElementById('status');
  var nParts = data.parts.length;
  var nFrames = data.times.length;
  slider.max = String(Math.max(0, nFrames - 1));
  var camera = { yaw: -70 * Math.PI / 180, pitch: 25 * Math.PI / 180, distance: 0.9 };
  var state = { frame: 0, playing: true, time: data.times[0] || 0, last: null };
  // Frame the robot: the camera distance from its size around the root in the first frame.
  (function () {
    if (!nFrames) return;
    var root = pose(0, 0).pos, radius = 0.05;
    for (var p = 0; p < nParts; p++) {
      var q = pose(0, p).pos;
      radius = Math.max(radius, Math.hypot(q[0] - root[0], q[1] - root[1], q[2] - root[2]) + 0.05);
    }
    camera.distance = Math.max(0.3, Math.min(5, 3.2 * radius));
  })();
  var LIGHT = norm([-0.36, -0.48, 0.8]);
  var RIGID = [70, 82, 104], OSCILLATING = [246, 206, 132];
  var FACES = [[[0, 2, 6, 4], 0, -1], [[1, 3, 7, 5], 0, 1], [[0, 1, 5, 4], 1, -1],
               [[2, 3, 7, 6], 1, 1], [[0, 1, 3, 2], 2, -1], [[4, 5, 7, 6], 2, 1]];

  function norm(v) { var n = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / n, v[1] / n, v[2] / n]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function rotate(q, v) {
    var u = [q[0], q[1], q[2]], w = q[3];
    var t = cross(u, v), t2 = cross(u, t);
    return [v[0] + 2 * (w * t[0] + t2[0]), v[1] + 2 * (w * t[1] + t2[1]), v[2] + 2 * (w * t[2] + t2[2])];
  }
  function pose(frame, part) {
    var o = (frame * nParts + part) * 7, p = data.poses;
    return { pos: [p[o], p[o + 1], p[o + 2]], q: [p[o + 3], p[o + 4], p[o + 5], p[o + 6]] };
  }
  function frameAt(t) {
    var lo = 0, hi = nFrames - 1;
    if (nFrames === 0 || t <= data.times[0]) return 0;
    while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (data.times[mid] <= t + 1e-9) lo = mid; else hi = mid - 1; }
    return lo;
  }

  function view(target) {
    var cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
    var back = [cp * Math.cos(camera.yaw), cp * Math.sin(camera.yaw), sp];
    var eye = [target[0] + camera.distance * back[0], target[1] + camera.distance * back[1], target[2] + camera.distance * back[2]];
    var f = [-back[0], -back[1], -back[2]];
    var r = norm(cross(f, [0, 0, 1]));
    var u = cross(r, f);
    var focal = 0.5 * canvas.height / Math.tan(0.5 * 40 * Math.PI / 180);
    return {
      eye: eye, f: f, r: r, u: u,
      toCamera: function (p) { var d = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]]; return [dot(d, r), dot(d, u), dot(d, f)]; },
      screen: function (c) { return [canvas.width / 2 + focal * c[0] / c[2], canvas.height / 2 - focal * c[1] / c[2]]; }
    };
  }

  var NEAR = 0.02;
  function clipNear(points) {
    var out = [];
    for (var i = 0; i < points.length; i++) {
      var a = points[i], b = points[(i + 1) % points.length];
      var ina = a[2] >= NEAR, inb = b[2] >= NEAR;
      if (ina) out.push(a);
      if (ina !== inb) {
        var s = (NEAR - a[2]) / (b[2] - a[2]);
        out.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), NEAR]);
      }
    }
    return out;
  }
  function polygon(v, cameraPoints, fill, stroke) {
    var pts = clipNear(cameraPoints);
    if (pts.length < 3) return false;
    ctx.beginPath();
    for (var i = 0; i < pts.length; i++) {
      var s = v.screen(pts[i]);
      if (i === 0) ctx.moveTo(s[0], s[1]); else ctx.lineTo(s[0], s[1]);
    }
    ctx.closePath();
    ctx.fillStyle = fill; ctx.fill();
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1; ctx.stroke(); }
    return true;
  }
  function shade(base, k) { return 'rgb(' + Math.round(base[0] * k) + ',' + Math.round(base[1] * k) + ',' + Math.round(base[2] * k) + ')'; }

  // The map from the ground's frame to the level world in force at time t.
  function mapAt(t) {
    var m = data.ground.maps[0];
    data.ground.maps.forEach(function (x) { if (x.t === null || x.t <= t + 1e-9) m = x; });
    return m;
  }
  var GROUND = [224, 230, 214];

  function draw() {
    var frame = state.frame;
    var map = mapAt(data.times[frame] || 0), M = map.m, O = map.o;
    var lr = function (p) { return [M[0] * p[0] + M[1] * p[1] + M[2] * p[2], M[3] * p[0] + M[4] * p[1] + M[5] * p[2], M[6] * p[0] + M[7] * p[1] + M[8] * p[2]]; };
    var lv = function (p) { var r = lr(p); return [r[0] + O[0], r[1] + O[1], r[2] + O[2]]; };
    var level = data.ground.maps.length === 1 && !data.ground.relief && M[0] === 1 && M[4] === 1 && M[8] === 1;
    var rootHere = nFrames ? pose(frame, 0).pos : [0, 0, 0];
    var root = level ? rootHere : lv(rootHere);
    var target = level ? [root[0], root[1], 0.03] : root;
    var v = view(target);
    ctx.fillStyle = '#f6f6f3';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (data.ground.relief) {
      // The relief: its facets within 3 m of the root, far to near, shaded by their normals.
      var near = [];
      data.ground.facets.forEach(function (f) {
        var cx = (f[0] + f[6]) / 2, cy = (f[1] + f[7]) / 2;
        if (Math.abs(cx - rootHere[0]) > 3 && Math.abs(cx - rootHere[0]) > Math.abs(f[6] - f[0])) return;
        if (Math.abs(cy - rootHere[1]) > 3 && Math.abs(cy - rootHere[1]) > Math.abs(f[7] - f[1])) return;
        var cam = [0, 3, 6, 9].map(function (o) { return v.toCamera(lv([f[o], f[o + 1], f[o + 2]])); });
        var depth = cam.reduce(function (m, x) { return m + x[2]; }, 0) / 4;
        var k = 0.45 + 0.55 * Math.max(0, dot(lr([f[12], f[13], f[14]]), LIGHT));
        near.push({ cam: cam, depth: depth, fill: shade(GROUND, k) });
      });
      near.sort(function (a, b) { return b.depth - a.depth; });
      near.forEach(function (f) { polygon(v, f.cam, f.fill, null); });
    } else {
    // Ground: a 6 m square around the root, clipped at the near plane, with a 10 cm grid.
    var gx = rootHere[0], gy = rootHere[1];
    var R = 3, g = [[-R, -R], [R, -R], [R, R], [-R, R]].map(function (c) { return v.toCamera(lv([gx + c[0], gy + c[1], 0])); });
    polygon(v, g, '#d6dccd', null);
    ctx.strokeStyle = '#bac2b0'; ctx.lineWidth = 1;
    var cx = Math.round(gx * 10) / 10, cy = Math.round(gy * 10) / 10;
    for (var k = -15; k <= 15; k++) {
      var o = k * 0.1;
      [[[cx + o, cy - 1.5, 0], [cx + o, cy + 1.5, 0]], [[cx - 1.5, cy + o, 0], [cx + 1.5, cy + o, 0]]].forEach(function (l) {
        var line = clipNear([v.toCamera(lv(l[0])), v.toCamera(lv(l[1]))]);
        if (line.length < 2) return;
        var a = v.screen(line[0]), b = v.screen(line[1]);
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      });
    }
    }
    // Boxes: faces towards the eye, far to near.
    var faces = [];
    for (var p = 0; p < nParts; p++) {
      var part = data.parts[p], pp = pose(frame, p), h = part.half;
      var axes = [lr(rotate(pp.q, [1, 0, 0])), lr(rotate(pp.q, [0, 1, 0])), lr(rotate(pp.q, [0, 0, 1]))];
      var corners = [];
      for (var c = 0; c < 8; c++) {
        var w = lv(pp.pos);
        for (var a = 0; a < 3; a++) {
          var s = (c & (1 << a)) ? h[a] : -h[a];
          w[0] += s * axes[a][0]; w[1] += s * axes[a][1]; w[2] += s * axes[a][2];
        }
        corners.push(w);
      }
      FACES.forEach(function (face) {
        var n = axes[face[1]].map(function (x) { return x * face[2]; });
        var centre = [0, 0, 0];
        face[0].forEach(function (i) { centre[0] += corners[i][0] / 4; centre[1] += corners[i][1] / 4; centre[2] += corners[i][2] / 4; });
        var toEye = [v.eye[0] - centre[0], v.eye[1] - centre[1], v.eye[2] - centre[2]];
        if (dot(n, toEye) <= 0) return;
        var cam = face[0].map(function (i) { return v.toCamera(corners[i]); });
        var depth = cam.reduce(function (m, x) { return m + x[2]; }, 0) / 4;
        var k = 0.45 + 0.55 * Math.max(0, dot(n, LIGHT));
        faces.push({ cam: cam, depth: depth, fill: shade(part.rigid ? RIGID : OSCILLATING, k), stroke: shade(part.rigid ? RIGID : OSCILLATING, 0.35) });
      });
    }
    faces.sort(function (a, b) { return b.depth - a.depth; });
    var drawn = 0;
    faces.forEach(function (f) { if (polygon(v, f.cam, f.fill, f.stroke)) drawn++; });
    readouts(frame);
    status.setAttribute('data-frame', String(frame));
    status.setAttribute('data-faces', String(drawn));
    status.setAttribute('data-rendered', '1');
    if (window.yamorErrors.length === 0) status.textContent = 'errors: 0; frame ' + frame + ' of ' + nFrames + '; ' + drawn + ' faces drawn';
  }

  function readouts(frame) {
    var t = data.times[frame] || 0;
    document.getElementById('clock').textContent = 't = ' + t.toFixed(2) + ' s';
    document.getElementById('speed').textContent = 'root speed ' + (data.speed[frame] || 0).toFixed(3) + ' m/s (ground plane, over the last ' + data.speedWindow + ' s)';
    var fit = document.getElementById('fitness');
    if (!data.evaluations) { fit.textContent = ''; return; }
    var current = null, previous = null;
    data.evaluations.forEach(function (e) { if (e.started <= t && t < e.ended) current = e; if (e.ended <= t) previous = e; });
    var text = current ? 'evaluation ' + current.index + ' (Powell iteration ' + current.iteration + '): fitness ' + current.fitness.toFixed(3) + ' m/s' : 'no evaluation running';
    if (previous) text += '; best so far ' + previous.best.toFixed(3) + ' m/s';
    fit.textContent = text;
  }

  function setFrame(frame) {
    state.frame = Math.max(0, Math.min(nFrames - 1, frame));
    slider.value = String(state.frame);
    draw();
  }
  function setPlaying(on) { state.playing = on; playButton.textContent = on ? 'Pause' : 'Play'; state.last = null; }

  // Playback runs on a 20 ms timer measured with performance.now(), so it also advances under a
  // headless browser's virtual time.
  function tick() {
    var now = window.performance.now();
    if (state.playing && nFrames > 1) {
      if (state.last !== null) {
        state.time += (now - state.last) / 1000 * Number(rateSelect.value);
        if (state.time > data.times[nFrames - 1]) state.time = data.times[0];
      }
      state.last = now;
      var f = frameAt(state.time);
      if (f !== state.frame) setFrame(f);
    }
  }

  playButton.addEventListener('click', function () { setPlaying(!state.playing); });
  slider.addEventListener('input', function () { setPlaying(false); state.time = data.times[Number(slider.value)] || 0; setFrame(Number(slider.value)); });
  var drag = null;
  canvas.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', function () { drag = null; });
  canvas.addEventListener('pointermove', function (e) {
    if (!drag) return;
    camera.yaw -= (e.clientX - drag[0]) * 0.01;
    camera.pitch = Math.max(0.05, Math.min(1.5, camera.pitch + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    camera.distance = Math.max(0.2, Math.min(5, camera.distance * Math.exp(e.deltaY * 0.001)));
    draw();
  }, { passive: false });

  var hash = {};
  window.location.hash.replace(/^#/, '').split('&').forEach(function (kv) { var p = kv.split('='); if (p[0]) hash[p[0]] = decodeURIComponent(p[1] || ''); });
  if (hash.yaw) camera.yaw = Number(hash.yaw) * Math.PI / 180;
  if (hash.pitch) camera.pitch = Number(hash.pitch) * Math.PI / 180;
  if (hash.t !== undefined) { setPlaying(false); state.time = Number(hash.t); setFrame(frameAt(state.time)); }
  else setFrame(0);
  window.setInterval(tick, 20);
})();
"#;
