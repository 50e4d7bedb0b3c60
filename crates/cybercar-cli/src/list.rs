//! `cybercar list`: the built-in scenarios, or with `--controllers` the controller kinds.

use std::io::Write;

use cybercar_sim::controller::{ControllerSpec, Vehicle, CONTROLLER_KINDS};
use cybercar_sim::scenario::{builtin_names, Scenario};

/// Arguments of `cybercar list`.
#[derive(clap::Args, Debug)]
pub struct ListArgs {
    /// List the `[controller]` kinds (the vehicle each drives, and `reverses` or `forward-only`:
    /// whether it tracks a reverse leg) instead of the scenarios.
    #[arg(long)]
    pub controllers: bool,
}

/// Runs `cybercar list`.
pub fn run(args: &ListArgs) -> anyhow::Result<()> {
    let mut out = String::new();
    if args.controllers {
        for kind in CONTROLLER_KINDS {
            let Some(spec) = ControllerSpec::default_for(kind) else {
                continue;
            };
            let vehicle = match spec.vehicle() {
                Vehicle::Car => "car",
                Vehicle::Agv => "agv",
            };
            let direction = if spec.reverses() {
                "reverses"
            } else {
                "forward-only"
            };
            out.push_str(&format!("{kind:<19} {vehicle:<4} {direction}\n"));
        }
        std::io::stdout().lock().write_all(out.as_bytes())?;
        return Ok(());
    }
    for name in builtin_names() {
        let sc = Scenario::builtin(name)?;
        out.push_str(&format!("{name:<13} {}\n", sc.description));
    }
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(())
}
