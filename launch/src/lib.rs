//! The `yamor` command's library: everything the binary does, testable without it. The
//! in-process runner it calls (`yamor sim`, the experiments, the GA's evaluations) is the
//! `in-process` crate; this one adds the runs as processes and everything around runs.
//!
//! - [`run`]: `yamor run`, a scenario as one process per module, the master and the physics
//!   server, under the [`supervisor`].
//! - [`evolve`]: `yamor evolve`, the genetic algorithm with in-process evaluations;
//!   [`plot`]: PNG and SVG line plots.
//! - [`bench`]: the speed measurements behind `yamor bench`; [`accuracy`]: its accuracy harness
//!   (`yamor bench --accuracy`).
//! - [`experiment`]: `yamor experiment link-sweep`, the CPG under emulated latency and loss, and
//!   `yamor experiment table2`, the paper's Table II and Fig. 4-6, and `yamor experiment
//!   sensitivity`, Table II's rows over a grid of world parameters.
//! - [`cli`]: the command line; [`console`]: logs and progress on stderr; [`outcome`]: the
//!   last lines of a run.
//! - [`executor`]: where an experiment's runs execute: local threads or Slurm job arrays, and
//!   `yamor task`, one run in its own process.
//! - [`supervisor`]: the process supervisor of a multi-process run (`yamor run`, `yamor ps`).
//! - [`world_figure`]: the fitness figure of a run whose world changed (`[[world.change]]`).

pub mod accuracy;
pub mod bench;
pub mod cli;
pub mod console;
pub mod evolve;
pub mod executor;
pub mod experiment;
pub mod fault_report;
pub mod inject;
pub mod input;
pub mod outcome;
pub mod plot;
pub mod run;
pub mod supervisor;
pub mod world_figure;

/// An error and its causes as the one sentence a user reads: each cause is added only if the
/// text so far does not already hold it (error types that print their source, as most here do,
/// would otherwise show it twice, as `{:#}` does).
pub fn one_sentence(error: &anyhow::Error) -> String {
    sentence_of(error.as_ref())
}

/// [`one_sentence`] of any error and its sources (an experiment run's failure, which crosses to
/// the experiment in its shard as this sentence: `executor::RunFailure`).
pub fn sentence_of(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let cause_text = cause.to_string();
        if !text.contains(&cause_text) {
            text.push_str(": ");
            text.push_str(&cause_text);
        }
        source = cause.source();
    }
    text
}
