//! `cybercar list`: the built-in scenarios.

use std::io::Write;

use cybercar_sim::scenario::{builtin_names, Scenario};

/// Arguments of `cybercar list`.
#[derive(clap::Args, Debug)]
pub struct ListArgs {}

/// Runs `cybercar list`.
pub fn run(_args: &ListArgs) -> anyhow::Result<()> {
    let mut out = String::new();
    for name in builtin_names() {
        let sc = Scenario::builtin(name)?;
        out.push_str(&format!("{name:<13} {}\n", sc.description));
    }
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(())
}
