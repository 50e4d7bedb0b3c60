//! The `cybercar` command-line tool: plan trajectories, run the papers' scenarios, sweep seeds.
//!
//! Errors: bad input (a malformed file, an infeasible waypoint set, an unknown scenario) prints one
//! line `error: ...` on stderr and exits 2; any other failure exits 1.
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod figures;
mod list;
mod mcap_log;
mod output;
mod plan;
mod run;
mod run_outputs;
mod sweep;
mod table4;
mod waypoints;

/// Comfortable trajectory planning and sliding-mode tracking control for cybercars and AGVs.
#[derive(Parser, Debug)]
#[command(name = "cybercar", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan a comfortable trajectory through posed waypoints and print Table 3.
    Plan(plan::PlanArgs),
    /// Run a scenario (a built-in name or a TOML file) and print its metrics.
    Run(run::RunArgs),
    /// List the built-in scenarios.
    List(list::ListArgs),
    /// Run Table 4's cases A-G and print them beside the paper's values.
    Table4(table4::Table4Args),
    /// Run a scenario over many seeds (and swept fields) in parallel; print metric distributions.
    Sweep(sweep::cli::SweepArgs),
}

/// An error caused by the user's input: reported in one line, exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

impl InputError {
    /// Wraps any displayable error as an input error.
    pub fn from_display(e: impl std::fmt::Display) -> anyhow::Error {
        anyhow::Error::new(InputError(e.to_string()))
    }
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Plan(args) => plan::run(&args),
        Command::Run(args) => run::run(&args),
        Command::List(args) => list::run(&args),
        Command::Table4(args) => table4::run(&args),
        Command::Sweep(args) => sweep::cli::run(&args),
    }
}

/// The error's context chain joined by `: `, each cause once: a cause whose text the message so
/// far already ends with (an OS error that its wrapper prints too) is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for c in e.chain() {
        let s = c.to_string();
        if msg.ends_with(&s) {
            continue;
        }
        if !msg.is_empty() {
            msg.push_str(": ");
        }
        msg.push_str(&s);
    }
    msg
}

fn main() -> ExitCode {
    if let Err(e) = output::install_interrupt_handler() {
        eprintln!("error: cannot handle SIGINT, SIGTERM and SIGHUP: {e}");
        return ExitCode::from(1);
    }
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let input = e.chain().any(|c| c.is::<InputError>());
            // One line: the whole context chain joined, so the user sees which input and what is wrong.
            let msg = one_line(&e);
            eprintln!("error: {}", msg.replace('\n', " "));
            if output::interrupted() {
                // 128 + the signal's number, as a shell reports a process ended by it.
                ExitCode::from(output::exit_code_of_signal())
            } else if input {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
