//! The physics-server process: the clock, the lockstep barrier and the world of one run.
//! All logic lives in `physics_server::node`.

use clap::Parser;
use physics_server::node::{ServerOptions, run};
use protocol::bus::{BusDomain, ENV_PREFIX, ENV_ROOT, ENV_RUN_DIR, ENV_RUN_ID};
use std::path::PathBuf;
use std::time::Duration;

/// Runs the physics server of one run (started by `yamor run`).
#[derive(Debug, Parser)]
#[command(name = "physics-server", version)]
struct Args {
    /// The run directory (holds scenario.toml and robot.toml).
    #[arg(long, env = ENV_RUN_DIR)]
    run_dir: PathBuf,
    /// The run id every message carries.
    #[arg(long, env = ENV_RUN_ID)]
    run_id: u64,
    /// The run's iceoryx2 prefix.
    #[arg(long, env = ENV_PREFIX)]
    bus_prefix: String,
    /// The run's iceoryx2 root folder.
    #[arg(long, env = ENV_ROOT)]
    bus_root: PathBuf,
    /// Seconds to wait for every module and the master to join.
    #[arg(long, default_value_t = 60.0)]
    startup_timeout: f64,
}

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("YAMOR_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_ansi(false)
        .init();
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Warn);
    let args = Args::parse();
    let stop = protocol::signals::install_stop_flag();
    let options = ServerOptions {
        run_dir: args.run_dir,
        run_id: args.run_id,
        bus: BusDomain {
            prefix: args.bus_prefix,
            root: args.bus_root,
        },
        startup_timeout: Duration::from_secs_f64(args.startup_timeout.clamp(0.1, 3600.0)),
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
