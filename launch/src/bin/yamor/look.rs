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
    if !args.mcap {
        bail!("say which format: --mcap");
    }
    let (path, counts) = yamor_viewer::write_mcap(&args.run_dir, args.out.as_deref())
        .with_context(|| format!("yamor export {}", args.run_dir.display()))?;
    let topics: Vec<String> = counts
        .messages
        .iter()
        .map(|(topic, n)| format!("{topic} {n}"))
        .collect();
    println!("{}: {}", path.display(), topics.join(", "));
    Ok(())
}
