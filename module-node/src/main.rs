//! The module-node process: one YaMoR module's firmware. All logic lives in `module_node::node`.

use clap::Parser;
use module_node::node::{ModuleOptions, run};
use protocol::process::{RunArgs, init_logging, seconds};

/// Runs one module of a run (started by `yamor run`).
#[derive(Debug, Parser)]
#[command(name = "module-node", version)]
struct Args {
    /// This module's index in the robot.
    #[arg(long)]
    module: usize,
    #[command(flatten)]
    run: RunArgs,
    /// Seconds without a tick after which the module gives up.
    #[arg(long, default_value_t = 30.0)]
    silence_timeout: f64,
}

fn main() -> std::process::ExitCode {
    init_logging();
    let args = Args::parse();
    let stop = protocol::signals::install_stop_flag();
    let options = ModuleOptions {
        bus: args.run.domain(),
        run_dir: args.run.run_dir,
        run_id: args.run.run_id,
        module: args.module,
        silence_timeout: seconds(args.silence_timeout),
    };
    match run(&options, stop) {
        Ok(report) => {
            tracing::info!(
                ticks = report.ticks,
                rejected = report.rejected,
                "module done"
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("module-node {}: {e}", options.module);
            std::process::ExitCode::FAILURE
        }
    }
}
