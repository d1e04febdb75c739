//! The master-node process: the CPG parameters of one run. All logic lives in `master_node::node`.

use clap::Parser;
use master_node::node::{MasterOptions, run};
use protocol::process::{RunArgs, init_logging, seconds};

/// Runs the master of a run (started by `yamor run`).
#[derive(Debug, Parser)]
#[command(name = "master-node", version)]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    /// Seconds without a tick after which the master gives up.
    #[arg(long, default_value_t = 30.0)]
    silence_timeout: f64,
}

fn main() -> std::process::ExitCode {
    init_logging();
    let args = Args::parse();
    let stop = protocol::signals::install_stop_flag();
    let options = MasterOptions {
        bus: args.run.domain(),
        run_dir: args.run.run_dir,
        run_id: args.run.run_id,
        silence_timeout: seconds(args.silence_timeout),
    };
    match run(&options, stop) {
        Ok(report) => {
            tracing::info!(
                ticks = report.ticks,
                vectors = report.vectors,
                resends = report.resends,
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
