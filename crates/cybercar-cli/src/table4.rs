//! `cybercar table4 [--json]`: Table 4 cases A-G simulated, beside the paper's values.

use std::io::Write;

use cybercar_sim::metrics::TABLE4_KEYS;
use cybercar_sim::table4::{paper, run_cases, CASES};

use crate::run::fmt_metric;

/// Arguments of `cybercar table4`.
#[derive(clap::Args, Debug)]
pub struct Table4Args {
    /// Print {"cases": {"A": {...}, ...}, "paper": {...}} instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seed of the noise generators of cases C and E (overrides the scenarios' seeds).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// Runs `cybercar table4`.
pub fn run(args: &Table4Args) -> anyhow::Result<()> {
    let cases = run_cases(args.seed).map_err(crate::InputError::from_display)?;
    let paper = paper();
    let mut out = String::new();
    if args.json {
        let obj = serde_json::json!({ "cases": cases, "paper": paper });
        out.push_str(&serde_json::to_string(&obj)?);
        out.push('\n');
    } else {
        let width = TABLE4_KEYS.iter().map(|k| k.len()).max().unwrap_or(0);
        out.push_str("Table 4: simulated (paper)\n");
        out.push_str(&format!("{:<width$}", "metric"));
        for c in CASES {
            out.push_str(&format!("  {c:>17}"));
        }
        out.push('\n');
        for k in TABLE4_KEYS {
            out.push_str(&format!("{k:<width$}"));
            for c in CASES {
                let ours = cases.get(c).and_then(|m| m.get(k).copied().flatten());
                let theirs = paper.get(k).and_then(|m| m.get(c).copied().flatten());
                let cell = format!("{} ({})", fmt_metric(ours), fmt_metric(theirs));
                out.push_str(&format!("  {cell:>17}"));
            }
            out.push('\n');
        }
    }
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(())
}
