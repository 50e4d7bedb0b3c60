//! `cybercar run SCENARIO [--json] [--seed N]`: one simulated run, its metrics printed.

use std::io::Write;

use cybercar_sim::Scenario;

/// Arguments of `cybercar run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// A built-in scenario name (see `cybercar list`) or a path to a scenario TOML file.
    pub scenario: String,
    /// Print one JSON object {"scenario": NAME, "metrics": {...}, "comfort_class": {...}} instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seed of the noise generators (overrides the scenario's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// --mcap, --signals, --figures, --decimate, --live, --port, --speed.
    #[command(flatten)]
    pub outputs: crate::run_outputs::OutputArgs,
}

/// Loads the scenario named on the command line and applies `--seed`.
pub fn load(name: &str, seed: Option<u64>) -> anyhow::Result<Scenario> {
    let mut sc = Scenario::load(name).map_err(crate::InputError::from_display)?;
    if let Some(s) = seed {
        sc.seed = s;
    }
    Ok(sc)
}

/// Formats a metric for the table (`-` where it does not apply).
pub fn fmt_metric(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.4}"))
}

/// The Table 4 column a scenario reproduces (`solea-a` .. `solea-g`: "A" .. "G"), if any.
pub fn paper_case(name: &str) -> Option<&'static str> {
    let letter = name.strip_prefix("solea-")?;
    cybercar_sim::table4::CASES
        .iter()
        .copied()
        .find(|c| c.eq_ignore_ascii_case(letter))
}

/// The metrics that apply to the run (those with a value: after the run's finite check, every
/// metric its kind reports has one), one a line, with the paper's Table 4 value beside each
/// where the scenario reproduces a paper case and the paper prints one.
pub fn metrics_table(name: &str, metrics: &cybercar_sim::table4::Metrics) -> String {
    let case = paper_case(name);
    let paper = case.map(|_| cybercar_sim::table4::paper());
    let rows: Vec<(&String, f64)> = metrics
        .iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect();
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(6).max(6);
    let mut out = String::new();
    if let Some(c) = case {
        out.push_str(&format!(
            "  {:<width$}  {:>12}  {:>12}\n",
            "metric",
            "value",
            format!("paper ({c})")
        ));
    }
    for (k, v) in rows {
        let theirs = match (&paper, case) {
            (Some(p), Some(c)) => p.get(k.as_str()).and_then(|col| col[c]),
            _ => None,
        };
        match theirs {
            Some(t) => out.push_str(&format!(
                "  {k:<width$}  {:>12}  {:>12}\n",
                fmt_metric(Some(v)),
                fmt_metric(Some(t))
            )),
            None => out.push_str(&format!("  {k:<width$}  {:>12}\n", fmt_metric(Some(v)))),
        }
    }
    out
}

/// Runs `cybercar run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let sc = load(&args.scenario, args.seed)?;
    let log = crate::run_outputs::simulate(&sc)?;
    crate::run_outputs::write(&args.outputs, &log)?;
    let mut out = String::new();
    if args.json {
        // `comfort_class`: the ISO 2631-1 Annex C labels of the overall values (text, so beside
        // the numeric `metrics`; their indices are the `comfort_class_index_*` metrics).
        let classes = cybercar_sim::iso2631::comfort_classes(&log.metrics);
        // `legs`: the planned route's legs (between rests) and the error when each ends.
        let obj = serde_json::json!({
            "scenario": sc.name,
            "metrics": log.metrics,
            "comfort_class": classes,
            "legs": log.legs,
        });
        out.push_str(&serde_json::to_string(&obj)?);
        out.push('\n');
    } else {
        out.push_str(&format!("scenario {}: {}\n", sc.name, sc.description));
        out.push_str(&metrics_table(&sc.name, &log.metrics));
        for (axis, label) in cybercar_sim::iso2631::comfort_classes(&log.metrics) {
            out.push_str(&format!("  comfort_class ({axis}): {label}\n"));
        }
        if log.legs.len() > 1 {
            for (i, l) in log.legs.iter().enumerate() {
                let err = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3e}"));
                out.push_str(&format!(
                    "  leg {i} ({}): {:.3} s to {:.3} s, final position error {} m, heading error {} rad\n",
                    if l.reverse { "reverse" } else { "forward" },
                    l.start_s,
                    l.end_s,
                    err(l.final_position_error_m),
                    err(l.final_heading_error_rad),
                ));
            }
        }
    }
    // One write of the whole output: nothing partial on stdout if formatting failed above. With
    // an output on stdout (`--mcap -`, `--signals -`) the metrics go to stderr, so that stdout
    // holds only that file's bytes.
    if args.outputs.uses_stdout() {
        std::io::stderr().lock().write_all(out.as_bytes())?;
    } else {
        std::io::stdout().lock().write_all(out.as_bytes())?;
    }
    Ok(())
}
