//! `yamor`: the YaMoR simulator's command line. All logic lives in the libraries (`launch`,
//! `in-process`, the process crates); each command here parses, calls and prints.

mod experiments;
mod look;
mod offline;
mod runs;

use clap::Parser;
use launch::cli::{Cli, Command, ExperimentCommand};
use launch::console;

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // Per-evaluation and per-process lines would bury the progress and the result
    // (YAMOR_LOG=info brings them back).
    console::init_logging(console::DEFAULT_FILTER);
    let result = match cli.command {
        Command::Sim(args) => runs::sim(args),
        Command::Optimize(args) => runs::optimize(args),
        Command::Run(args) => runs::run(args),
        Command::Ps => runs::ps(),
        Command::Kill(args) => runs::kill(args),
        Command::Restart(args) => runs::restart(args),
        Command::Check(args) => runs::check(args),
        Command::Bench(args) => offline::bench_command(args),
        Command::Evolve(args) => offline::evolve(args),
        Command::Render(args) => look::render(args),
        Command::View(args) => look::view(args),
        Command::Export(args) => look::export(args),
        Command::Experiment(ExperimentCommand::LinkSweep(args)) => experiments::link_sweep(args),
        Command::Experiment(ExperimentCommand::Table2(args)) => experiments::table2(args),
        Command::Experiment(ExperimentCommand::Sensitivity(args)) => experiments::sensitivity(args),
        Command::Experiment(ExperimentCommand::Learners(args)) => experiments::learners(args),
        Command::Task(args) => experiments::task(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", launch::one_sentence(&e));
            std::process::ExitCode::FAILURE
        }
    }
}
