//! The commands that look at a finished run: `yamor render`, `view` and `export`.

use anyhow::{Context, Result, bail};
use launch::cli::{ExportArgs, RenderArgs, ViewArgs};
use launch::console::{PlainEvery, Progress};

pub(crate) fn render(args: RenderArgs) -> Result<()> {
    if !(args.elevation > 0.0 && args.elevation < 90.0) {
        bail!("--elevation: {} degrees is not in (0, 90)", args.elevation);
    }
    let request = yamor_viewer::RenderRequest {
        from: args.from,
        to: args.to,
        snapshots: args.frames,
        fps: args.fps,
        view: yamor_viewer::View {
            width: args.width,
            height: args.height,
            azimuth: args.azimuth.to_radians(),
            elevation: args.elevation.to_radians(),
        },
        out_dir: args.out,
    };
    let progress = Progress::new(
        "render",
        "{spinner} render {bar:30} {percent}% ({eta} left)",
        PlainEvery::Tenth,
    );
    let bar = progress.bar();
    let rendered = yamor_viewer::render_run(&args.run_dir, &request, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .with_context(|| format!("yamor render {}", args.run_dir.display()))?;
    progress.finish();
    println!(
        "{} ({} frames at {} fps); {} (snapshots at {} s)",
        rendered.gif.display(),
        rendered.gif_frames,
        args.fps,
        rendered.strip.display(),
        rendered
            .snapshot_times
            .iter()
            .map(|t| format!("{t:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

pub(crate) fn view(args: ViewArgs) -> Result<()> {
    let page = yamor_viewer::write_page(&args.run_dir, args.out.as_deref())
        .with_context(|| format!("yamor view {}", args.run_dir.display()))?;
    println!(
        "{} (open it in a browser; it needs no network)",
        page.display()
    );
    Ok(())
}

pub(crate) fn export(args: ExportArgs) -> Result<()> {
    if args.mjcf {
        return export_mjcf(&args);
    }
    if !args.mcap {
        bail!("say which format: --mcap or --mjcf");
    }
    let (path, counts) = yamor_viewer::write_mcap(&args.input, args.out.as_deref())
        .with_context(|| format!("yamor export {}", args.input.display()))?;
    let topics: Vec<String> = counts
        .messages
        .iter()
        .map(|(topic, n)| format!("{topic} {n}"))
        .collect();
    println!("{}: {}", path.display(), topics.join(", "));
    Ok(())
}

/// `yamor export ROBOT.toml|SCENARIO.toml --mjcf`: the robot on the scenario's ground (a robot
/// file: today's world) as MJCF.
fn export_mjcf(args: &ExportArgs) -> Result<()> {
    let file = &args.input;
    let scenario = launch::input::load(file, launch::input::Overrides::default())
        .with_context(|| format!("yamor export {}", file.display()))?;
    let config = physics_server::WorldConfig::from_section(&scenario.world());
    let model = physics_server::mjcf::export(&scenario.robot, &config).with_context(|| {
        format!(
            "yamor export {}: the robot cannot be assembled",
            file.display()
        )
    })?;
    let out = match &args.out {
        Some(out) => out.clone(),
        None => {
            let stem = file.file_stem().unwrap_or(file.as_os_str());
            std::path::PathBuf::from(stem).with_extension("xml")
        }
    };
    std::fs::write(&out, &model.xml).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} bodies, {} hinges, {} actuators, {:.3} kg (open it with python -m mujoco.viewer --mjcf {})",
        out.display(),
        model.bodies,
        model.hinges,
        model.actuators,
        model.mass,
        out.display()
    );
    Ok(())
}
