//! The master-node process: the CPG parameters of one run. All logic lives in `master_node::node`.

use clap::Parser;
use master_node::node::{MasterOptions, run};
use protocol::bus::{BusDomain, ENV_PREFIX, ENV_ROOT, ENV_RUN_DIR, ENV_RUN_ID};
use std::path::PathBuf;
use std::time::Duration;

/// Runs the master of a run (started by `yamor run`).
#[derive(Debug, Parser)]
#[command(name = "master-node", version)]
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
    /// Seconds without a tick after which the master gives up.
    #[arg(long, default_value_t = 30.0)]
    silence_timeout: f64,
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
    let options = MasterOptions {
        run_dir: args.run_dir,
        run_id: args.run_id,
        bus: BusDomain {
            prefix: args.bus_prefix,
            root: args.bus_root,
        },
        silence_timeout: Duration::from_secs_f64(args.silence_timeout.clamp(0.1, 3600.0)),
    };
    match run(&options, stop) {
        Ok(report) => {
            tracing::info!(
                ticks = report.ticks,
                vectors = report.vectors,
                rejected = report.rejected,
                "master done"
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("master-node: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
