//! `cybercar sweep SCENARIO --seeds N [--set key=v1,v2,...] [--json | --csv]`.

use std::io::Write;

use cybercar_core::trajectory::{SampledReference, MAX_TABLE_BYTES};
use cybercar_sim::plan::Plan;
use cybercar_sim::runner::Simulation;
use cybercar_sim::Scenario;

use super::overrides::{apply, combination_count, combinations, parse_set};
use super::{
    csv_rows, json_combo, json_head, run_streaming, stderr_is_terminal, table_block, table_head,
    Jobs, Metrics, CSV_HEAD, JSON_TAIL,
};
use crate::output::{check, interrupt_flag};

/// Arguments of `cybercar sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// A built-in scenario name (see `cybercar list`) or a path to a scenario TOML file.
    pub scenario: String,
    /// Runs per combination, with seeds FIRST_SEED .. FIRST_SEED + N (1 to 1 000 000).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=MAX_SEEDS))]
    pub seeds: u64,
    /// The first seed; the last one, FIRST_SEED + N - 1, must fit in a u64.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Sweep a scenario field by its dotted key, e.g. `--set noise.variance=0,0.05,0.1`
    /// (repeatable: every combination runs).
    #[arg(long = "set", value_name = "KEY=V1,V2,...")]
    pub set: Vec<String>,
    /// Print the distributions as one JSON object.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print the distributions as CSV.
    #[arg(long)]
    pub csv: bool,
    /// Exit 0 even when some runs failed (they are still reported, and counted in the output).
    #[arg(long)]
    pub keep_going: bool,
}

/// Failed runs named on stderr, at most.
pub const MAX_FAILURE_LINES: usize = 20;

/// The largest `--seeds`.
pub const MAX_SEEDS: u64 = 1_000_000;
/// The largest number of runs (combinations x seeds) of one sweep. The combinations are
/// generated lazily and each is summarised, printed and dropped as it finishes, so a sweep's
/// memory does not grow with their number; this bounds its time.
pub const MAX_RUNS: u64 = 10_000_000;

/// Checks that the seeds FIRST_SEED .. FIRST_SEED + N fit in a u64 and that the sweep's run count
/// (the product of the `--set` value counts, times N) is at most [`MAX_RUNS`], before any
/// combination is generated.
fn check_size(
    specs: &[super::overrides::SetSpec],
    seeds: u64,
    first_seed: u64,
) -> anyhow::Result<()> {
    if first_seed.checked_add(seeds.saturating_sub(1)).is_none() {
        return Err(crate::InputError::from_display(format!(
            "--first-seed {first_seed} with --seeds {seeds}: the last seed exceeds {}",
            u64::MAX
        )));
    }
    let runs = combination_count(specs)
        .and_then(|n| n.checked_mul(seeds))
        .filter(|&n| n <= MAX_RUNS);
    if runs.is_none() {
        return Err(crate::InputError::from_display(format!(
            "--seeds {seeds} times the --set combinations exceeds {MAX_RUNS} runs"
        )));
    }
    Ok(())
}

/// What the seeds of one combination share: its plan, and its reference precomputed at the
/// control rate when more than one seed reads it and it fits in
/// [`cybercar_core::trajectory::MAX_TABLE_BYTES`].
struct Shared {
    plan: Result<Option<Plan>, String>,
    table: Option<SampledReference<f64>>,
}

/// The combination's scenario as each of its runs has it: the metrics only (the log keeps one
/// sample, metrics use every step whatever the decimation).
fn metrics_only(base: &Scenario, seed: u64) -> Scenario {
    let mut sc = base.clone();
    sc.seed = seed;
    // The largest decimation the ranges allow: the log keeps a sample per 1e6 steps.
    sc.log_decimation = cybercar_sim::range_of!(Scenario, log_decimation).hi as usize;
    sc
}

/// Plans a combination once, and samples its reference once for its `seeds` runs.
fn prepare(sc: &Scenario, seeds: usize) -> Shared {
    let plan = Plan::for_scenario(sc).map_err(|e| e.to_string());
    let table = match &plan {
        Ok(Some(p)) if seeds > 1 => {
            let sc = metrics_only(sc, sc.seed);
            Simulation::new(&sc, Some(p)).ok().and_then(|sim| {
                let view = p.trajectory().view();
                SampledReference::new(view, sc.period_s, sim.steps(), MAX_TABLE_BYTES)
            })
        }
        _ => None,
    };
    Shared { plan, table }
}

/// One run of a sweep: the metrics of `runner::run` on the combination's scenario with `seed`,
/// from the combination's shared plan and reference (the same numbers, bit for bit).
fn run_one(base: &Scenario, shared: &Shared, seed: u64) -> Result<Metrics, String> {
    let sc = metrics_only(base, seed);
    let plan = shared.plan.as_ref().map_err(Clone::clone)?;
    let sim = Simulation::new(&sc, plan.as_ref()).map_err(|e| e.to_string())?;
    let sim = match &shared.table {
        Some(t) => sim.share_reference(t).map_err(|e| e.to_string())?,
        None => sim,
    };
    sim.run_to_end()
        .map(|log| log.metrics)
        .map_err(|e| e.to_string())
}

/// The combination of `set` applied to `base` and validated (a one-line input error naming the
/// values otherwise).
fn combination_scenario(base: &Scenario, set: &[(String, String)]) -> anyhow::Result<Scenario> {
    let sc = apply(base, set).map_err(crate::InputError::from_display)?;
    sc.validate().map_err(|e| {
        let set: Vec<String> = set.iter().map(|(k, v)| format!("{k}={v}")).collect();
        crate::InputError::from_display(format!("--set {}: {e}", set.join(" ")))
    })?;
    Ok(sc)
}

/// The output format, streamed one combination at a time.
#[derive(Clone, Copy)]
enum Format {
    Table,
    Json,
    Csv,
}

/// Runs `cybercar sweep`: every combination is checked before any run, then generated again
/// lazily and run; each combination's block is printed as it finishes (the same bytes as the
/// whole report printed at once).
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    let base = Scenario::load(&args.scenario).map_err(crate::InputError::from_display)?;
    let specs = args
        .set
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(crate::InputError::from_display)?;
    check_size(&specs, args.seeds, args.first_seed)?;
    let count = combination_count(&specs).unwrap_or(0);
    let cancel = interrupt_flag();
    for c in combinations(&specs) {
        check(cancel)?;
        combination_scenario(&base, &c)?;
    }
    let seeds = args.seeds as usize;
    let format = if args.json {
        Format::Json
    } else if args.csv {
        Format::Csv
    } else {
        Format::Table
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    out.write_all(
        match format {
            Format::Table => table_head(
                &base.name,
                seeds,
                args.first_seed,
                count,
                count.saturating_mul(args.seeds),
            ),
            Format::Json => json_head(&base.name, seeds, args.first_seed),
            Format::Csv => CSV_HEAD.to_string(),
        }
        .as_bytes(),
    )?;
    let mut failures = Failures::default();
    let mut first = true;
    let combos = combinations(&specs).map(|c| {
        let sc = combination_scenario(&base, &c).map_err(|e| e.to_string());
        (c, sc)
    });
    let totals = run_streaming(
        combos,
        Jobs {
            seeds,
            first_seed: args.first_seed,
            total: count.saturating_mul(args.seeds),
        },
        |sc| sc.as_ref().ok().map(|sc| prepare(sc, seeds)),
        |sc, shared, seed| match (sc, shared) {
            (Ok(sc), Some(shared)) => run_one(sc, shared, seed),
            (Err(e), _) => Err(e.clone()),
            (Ok(_), None) => Err("the combination was not prepared".to_string()),
        },
        stderr_is_terminal(),
        cancel,
        |c| {
            failures.note(&c);
            let text = match format {
                Format::Table => table_block(&c),
                Format::Json => json_combo(&c, std::mem::replace(&mut first, false)),
                Format::Csv => csv_rows(&c),
            };
            out.write_all(text.as_bytes())
        },
    )??;
    if let Format::Json = format {
        out.write_all(JSON_TAIL.as_bytes())?;
        out.write_all(b"\n")?;
    }
    out.flush()?;
    drop(out);
    eprintln!(
        "sweep: {} runs in {:.2} s ({:.1} runs/s) on {} threads",
        totals.runs,
        totals.elapsed.as_secs_f64(),
        totals.throughput(),
        totals.threads
    );
    failures.report(totals.failed, totals.runs, args.keep_going)
}

/// The failed runs a sweep names on stderr: the first [`MAX_FAILURE_LINES`] messages.
#[derive(Default)]
struct Failures {
    lines: Vec<String>,
}

impl Failures {
    /// Keeps the messages of `c`'s failed runs while fewer than [`MAX_FAILURE_LINES`] are kept.
    fn note(&mut self, c: &super::ComboResult) {
        if c.errors.is_empty() {
            return;
        }
        let label = super::combo_label(&c.set);
        for e in &c.errors {
            if self.lines.len() < MAX_FAILURE_LINES {
                self.lines
                    .push(format!("sweep: failed: {label}: {}", e.replace('\n', " ")));
            }
        }
    }

    /// One stderr line per kept failure, then a count of the rest, and an input error unless
    /// `keep_going`: a sweep whose runs failed does not exit 0 by default.
    fn report(&self, failed: usize, runs: usize, keep_going: bool) -> anyhow::Result<()> {
        if failed == 0 {
            return Ok(());
        }
        for l in &self.lines {
            eprintln!("{l}");
        }
        let shown = self.lines.len();
        if failed > shown {
            eprintln!("sweep: ... and {} more failed runs", failed - shown);
        }
        if keep_going {
            return Ok(());
        }
        Err(crate::InputError::from_display(format!(
            "{failed} of {runs} runs failed (--keep-going to exit 0 anyway)"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cybercar_sim::runner;

    #[test]
    fn shared_plans_and_references_give_the_serial_runs_bit_for_bit() {
        for name in ["solea-c", "solea-d", "agv-cascade"] {
            let mut base = Scenario::builtin(name).unwrap();
            base.duration_s = Some(12.0);
            let shared = prepare(&base, 3);
            assert!(shared.table.is_some(), "{name}: a table for 3 seeds");
            let alone = prepare(&base, 1);
            assert!(alone.table.is_none());
            for seed in [0, 1, 41] {
                let serial = runner::run(&metrics_only(&base, seed)).unwrap().metrics;
                let got = run_one(&base, &shared, seed).unwrap();
                let bits = |m: &Metrics| -> Vec<(String, Option<u64>)> {
                    m.iter()
                        .map(|(k, v)| (k.clone(), v.map(f64::to_bits)))
                        .collect()
                };
                assert_eq!(bits(&got), bits(&serial), "{name} seed {seed}");
                assert_eq!(bits(&run_one(&base, &alone, seed).unwrap()), bits(&serial));
            }
        }
    }

    #[test]
    fn runs_are_bounded_by_combinations_times_seeds() {
        let spec = |n: usize| {
            let values: Vec<String> = (0..n).map(|i| i.to_string()).collect();
            parse_set(&format!("seed={}", values.join(","))).unwrap()
        };
        // 1e4 x 1e3 = 1e7 runs: at the bound; one more seed each is past it.
        assert!(check_size(&[spec(10_000)], 1000, 0).is_ok());
        let err = check_size(&[spec(10_000)], 1001, 0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "--seeds 1001 times the --set combinations exceeds 10000000 runs"
        );
        assert!(check_size(&[spec(10_000), spec(1001)], 1, 0).is_err());
        assert!(check_size(&[], 1, u64::MAX).is_ok());
        assert!(check_size(&[], 2, u64::MAX).is_err());
    }
}
