//! The `dispersion` binary: parse the command line, call the library, print errors with their
//! chain. Exit codes: 0 ok, 1 failure while running, 2 bad input, 128 + the signal number
//! after an interrupt (130 SIGINT, 143 SIGTERM, 129 SIGHUP).

use clap::Parser;
use dispersion::cli::{Cli, Command, CurvesModel, EvalModel, RunArgs, SimulateModel};
use dispersion::commands;
use dispersion::error::InputError;

fn main() {
    let cli = Cli::parse();
    if let Err(e) = dispersion::lanes::Isa::from_env() {
        eprintln!(
            "error: environment variable {}: {e}",
            dispersion::lanes::ISA_VAR
        );
        std::process::exit(2);
    }
    let result = match cli.command {
        None => commands::run::run_command(&RunArgs::defaults()),
        Some(Command::Run(a)) => commands::run::run_command(&a),
        Some(Command::Eval {
            model: EvalModel::Dualspin(a),
        }) => commands::eval::eval_dualspin(&a).map(|()| 0),
        Some(Command::Eval {
            model: EvalModel::Penetration(a),
        }) => commands::penetration::eval_command(&a).map(|()| 0),
        Some(Command::Curves {
            model: CurvesModel::Penetration(a),
        }) => commands::penetration::curves_command(&a).map(|()| 0),
        Some(Command::Chart(a)) => commands::chart::chart_command(&a).map(|()| 0),
        Some(Command::Bench(a)) => commands::bench::bench_command(&a).map(|()| 0),
        Some(Command::DefaultStudy) => {
            print!("{}", dispersion::study::DEFAULT_STUDY);
            Ok(0)
        }
        Some(Command::Simulate {
            model: SimulateModel::Dualspin(a),
        }) => commands::simulate::simulate_command(&a).map(|()| 0),
        Some(Command::Table1(a)) => commands::table1::table1_command(&a).map(|()| 0),
        Some(Command::Resume(a)) => commands::run::resume_command(&a),
        Some(Command::Merge(a)) => commands::merge::merge_command(&a),
        Some(Command::Status(a)) => commands::merge::status_command(&a),
        Some(Command::Slurm(a)) => commands::slurm::slurm_command(&a),
        Some(Command::Adapters) => commands::adapters::adapters_command(),
        Some(Command::Report(a)) => commands::report::report_command(&a),
        Some(Command::Sample(a)) => commands::sample::sample_command(&a),
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            if let Some(io) = e.downcast_ref::<std::io::Error>()
                && io.kind() == std::io::ErrorKind::BrokenPipe
            {
                std::process::exit(0);
            }
            eprintln!("error: {e:#}");
            let code = if e.downcast_ref::<InputError>().is_some() {
                2
            } else {
                1
            };
            std::process::exit(code);
        }
    }
}
