//! The `cybercar` command-line tool: plan trajectories, run the papers' scenarios, sweep seeds.
//!
//! Errors: bad input (a malformed file, an infeasible waypoint set, an unknown scenario, an output
//! that cannot be written) prints one line `error: ...` on stderr and exits 2; any other failure
//! exits 1.
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

mod compare;
mod figures;
mod list;
mod output;
mod plan;
mod run;
mod run_outputs;
mod sweep;
mod table4;
mod waypoints;

/// `--mcap` and `--live`: the run through Foxglove's SDK (the `cybercar-foxglove` crate).
use cybercar_foxglove as mcap_log;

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
    /// Compare every car law (SMCs and baselines, default tuning) on the paper's and the
    /// built-in paths for Table 4's cases A, B and C.
    Compare(compare::CompareArgs),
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

/// The command line, parsed. Negative numbers are values (`--aw-total -inf`), not flags. A
/// parse error is one line naming the subcommand's `--help` (an [`InputError`]); `--help` and
/// `--version` print as clap prints them.
fn parse() -> Result<Cli, ParseOutcome> {
    let mut cmd = Cli::command();
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    for name in &names {
        cmd = cmd.mut_subcommand(name, |mut c| {
            // A number's value may start with '-' (-1.5, -inf, -1e300): never a flag.
            let numeric: Vec<clap::Id> = c
                .get_arguments()
                .filter(|a| a.get_value_parser().type_id() == std::any::TypeId::of::<f64>())
                .map(|a| a.get_id().clone())
                .collect();
            for id in numeric {
                c = c.mut_arg(id, |a| a.allow_hyphen_values(true));
            }
            c.allow_negative_numbers(true)
        });
    }
    let parsed = cmd
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    parsed.map_err(|e| {
        use clap::error::ErrorKind;
        match e.kind() {
            ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => ParseOutcome::Printed(e),
            _ => {
                // The message's first paragraph, its lines joined (clap lists missing arguments
                // on lines of their own); the usage and tips after it are left out.
                let rendered = e.render().to_string();
                let paragraph: Vec<&str> = rendered
                    .lines()
                    .map(str::trim)
                    .skip_while(|l| l.is_empty())
                    .take_while(|l| !l.is_empty())
                    .collect();
                let joined = paragraph.join(" ");
                let first = joined.strip_prefix("error: ").unwrap_or(&joined);
                let first = if first.is_empty() {
                    "invalid arguments"
                } else {
                    first
                };
                let sub = std::env::args()
                    .nth(1)
                    .filter(|a| names.iter().any(|n| n == a));
                let help = match sub {
                    Some(s) => format!("cybercar {s} --help"),
                    None => "cybercar --help".to_string(),
                };
                ParseOutcome::Invalid(format!("{first} (see `{help}`)"))
            }
        }
    })
}

/// What a failed parse leads to.
enum ParseOutcome {
    /// Help or version text: printed as clap renders it, exit 0.
    Printed(clap::Error),
    /// Bad arguments: one line, exit 2.
    Invalid(String),
}

fn run() -> anyhow::Result<()> {
    let cli = match parse() {
        Ok(cli) => cli,
        Err(ParseOutcome::Printed(e)) => {
            e.print()?;
            return Ok(());
        }
        Err(ParseOutcome::Invalid(msg)) => return Err(anyhow::Error::new(InputError(msg))),
    };
    match cli.command {
        Command::Plan(args) => plan::run(&args),
        Command::Run(args) => run::run(&args),
        Command::List(args) => list::run(&args),
        Command::Table4(args) => table4::run(&args),
        Command::Sweep(args) => sweep::cli::run(&args),
        Command::Compare(args) => compare::run(&args),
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
    output::start_watchdog();
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // The user's input or output is at fault: a bad argument or file, or an output that
            // cannot be written (read-only, not a directory, a full disk, a name too long).
            let input = e.chain().any(|c| {
                c.is::<InputError>() || c.is::<output::OutputError>() || c.is::<std::io::Error>()
            });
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
