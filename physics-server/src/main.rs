//! The physics-server process: the clock, the lockstep barrier and the world of one run.
//! All logic lives in `physics_server::node`.

use clap::Parser;
use physics_server::node::{ServerOptions, run};
use protocol::process::{RunArgs, init_logging, seconds};

/// Runs the physics server of one run (started by `yamor run`).
#[derive(Debug, Parser)]
#[command(name = "physics-server", version)]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    /// Seconds to wait for every module and the master to join.
    #[arg(long, default_value_t = 60.0)]
    startup_timeout: f64,
}

fn main() -> std::process::ExitCode {
    init_logging();
    let args = Args::parse();
    let stop = protocol::signals::install_stop_flag();
    let options = ServerOptions {
        bus: args.run.domain(),
        run_dir: args.run.run_dir,
        run_id: args.run.run_id,
        startup_timeout: seconds(args.startup_timeout),
    };
    match run(&options, stop) {
        Ok(summary) => {
            tracing::info!(
                ticks = summary.ticks,
                speed = summary.mean_forward_speed,
                "run complete"
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("physics-server: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
