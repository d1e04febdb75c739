//! What every process of a multi-process run is started with, and its logging.

use crate::bus::{BusDomain, ENV_PREFIX, ENV_ROOT, ENV_RUN_DIR, ENV_RUN_ID};
use std::path::PathBuf;

/// The arguments every process of a run takes (the supervisor passes them in the environment).
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The run directory (holds scenario.toml and robot.toml).
    #[arg(long, env = ENV_RUN_DIR)]
    pub run_dir: PathBuf,
    /// The run id every message carries.
    #[arg(long, env = ENV_RUN_ID)]
    pub run_id: u64,
    /// The run's iceoryx2 prefix.
    #[arg(long, env = ENV_PREFIX)]
    pub bus_prefix: String,
    /// The run's iceoryx2 root folder.
    #[arg(long, env = ENV_ROOT)]
    pub bus_root: PathBuf,
}

impl RunArgs {
    /// The run's bus domain.
    pub fn domain(&self) -> BusDomain {
        BusDomain {
            prefix: self.bus_prefix.clone(),
            root: self.bus_root.clone(),
        }
    }
}

/// Logs to stderr (the supervisor pipes it into the run's `logs/<process>.log`), level from
/// `YAMOR_LOG` (default info); iceoryx2's own log at warnings only.
pub fn init_logging() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("YAMOR_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_ansi(false)
        .with_writer(std::io::stderr)
        .init();
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Warn);
}

/// A duration in seconds from the command line, kept within [0.1 s, 1 h].
pub fn seconds(value: f64) -> std::time::Duration {
    let clamped = if value.is_finite() {
        value.clamp(0.1, 3600.0)
    } else {
        60.0
    };
    std::time::Duration::from_secs_f64(clamped)
}
