//! `cybercar sweep`: many seeds (and swept scenario fields) in parallel, and the distribution of
//! every metric (mean, p95, max) as a table, JSON or CSV.
//!
//! Jobs (combination x seed) run on rayon's pool (every core; `RAYON_NUM_THREADS` caps it).
//! Results are collected in job order, so the output does not depend on the thread count.

pub mod cli;
pub mod overrides;

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::Serialize;

use crate::output::{check, Interrupted};

pub use cybercar_sim::log::Metrics;

/// Distribution of one metric over the runs where it applies.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MetricStats {
    /// Runs with a finite value.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// 95th percentile (nearest rank: the ceil(0.95 n)-th smallest value).
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

/// Mean, p95 and max of the finite values; `None` when there are none.
pub fn stats(values: &[f64]) -> Option<MetricStats> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let rank = (0.95 * n as f64).ceil() as usize;
    Some(MetricStats {
        n,
        mean: v.iter().sum::<f64>() / n as f64,
        p95: v[rank.clamp(1, n) - 1],
        max: v[n - 1],
    })
}

/// The outcome of one combination of swept values over all seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComboResult {
    /// The swept `(key, value)` pairs (empty when only seeds vary).
    pub set: BTreeMap<String, String>,
    /// Runs attempted.
    pub runs: usize,
    /// Runs that failed.
    pub failed: usize,
    /// The first few failure messages, with their seeds.
    pub errors: Vec<String>,
    /// Distribution of each metric (`None`: it applied to no run).
    pub metrics: BTreeMap<String, Option<MetricStats>>,
}

/// Everything a sweep produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    /// Scenario name.
    pub scenario: String,
    /// Seeds per combination.
    pub seeds: usize,
    /// First seed (seeds are `first_seed .. first_seed + seeds`).
    pub first_seed: u64,
    /// One entry per combination.
    pub combinations: Vec<ComboResult>,
    /// Wall-clock time, s (not part of the JSON: it varies between runs).
    #[serde(skip)]
    pub elapsed: Duration,
    /// Worker threads used.
    #[serde(skip)]
    pub threads: usize,
}

impl SweepReport {
    /// All runs.
    pub fn total_runs(&self) -> usize {
        self.combinations.iter().map(|c| c.runs).sum()
    }
}

/// Failure messages kept per combination.
const MAX_ERRORS: usize = 5;

/// Runs `run(scenario, seed)` for every combination and seed in parallel and collects the
/// report (what `compare` uses; `cybercar sweep` streams with [`run_streaming`]). `progress`
/// shows a bar on stderr (callers pass whether it is a terminal). Stops early with
/// `Interrupted` when `cancel` is raised. The caller checks that `first_seed + seeds - 1` fits
/// in a u64.
pub fn run_sweep<S, F>(
    scenario_name: &str,
    combos: Vec<(Vec<(String, String)>, S)>,
    seeds: usize,
    first_seed: u64,
    run: F,
    progress: bool,
    cancel: &AtomicBool,
) -> Result<SweepReport, Interrupted>
where
    S: Sync + Send,
    F: Fn(&S, u64) -> Result<Metrics, String> + Sync,
{
    let total = (combos.len() as u64).saturating_mul(seeds as u64);
    let mut combinations = Vec::with_capacity(combos.len());
    let totals = run_streaming(
        combos.into_iter(),
        Jobs {
            seeds,
            first_seed,
            total,
        },
        |_| (),
        |sc, _, seed| run(sc, seed),
        progress,
        cancel,
        |c| {
            combinations.push(c);
            Ok::<(), std::convert::Infallible>(())
        },
    )?;
    let Ok(totals) = totals;
    Ok(SweepReport {
        scenario: scenario_name.to_string(),
        seeds,
        first_seed,
        combinations,
        elapsed: totals.elapsed,
        threads: totals.threads,
    })
}

/// The seeds of every combination and the number of runs in all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Jobs {
    /// Seeds per combination.
    pub seeds: usize,
    /// The first seed (seeds are `first_seed .. first_seed + seeds`).
    pub first_seed: u64,
    /// Runs in all (combinations x seeds: the progress bar's length).
    pub total: u64,
}

/// What a streamed sweep did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamTotals {
    /// Runs attempted.
    pub runs: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Wall-clock time, s.
    pub elapsed: Duration,
    /// Worker threads used.
    pub threads: usize,
}

impl StreamTotals {
    /// Runs per second of wall-clock time.
    pub fn throughput(&self) -> f64 {
        self.runs as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// Combinations in flight at once, at most: with the jobs target below, what bounds the memory
/// of a sweep whatever its number of combinations.
const CHUNK_COMBOS: usize = 256;

/// Runs every combination `combos` yields (taken lazily, a few at a time) with every seed in
/// parallel, handing each combination's summary to `sink` in order, then dropping it: memory
/// does not grow with the number of combinations. `prepare` runs once per combination before
/// its seeds (the work they share: a plan and a precomputed reference, say); `run(scenario,
/// prepared, seed)` is one run. Results do not depend on the thread count. Stops with
/// `Interrupted` once `cancel` is raised (checked before each run and each chunk), and with
/// the sink's error at the first it returns.
#[allow(clippy::too_many_arguments)]
pub fn run_streaming<S, P, I, Prep, F, K, E>(
    combos: I,
    jobs: Jobs,
    prepare: Prep,
    run: F,
    progress: bool,
    cancel: &AtomicBool,
    mut sink: K,
) -> Result<Result<StreamTotals, E>, Interrupted>
where
    I: Iterator<Item = (Vec<(String, String)>, S)>,
    S: Sync + Send,
    P: Sync + Send,
    Prep: Fn(&S) -> P + Sync,
    F: Fn(&S, &P, u64) -> Result<Metrics, String> + Sync,
    K: FnMut(ComboResult) -> Result<(), E>,
{
    let start = Instant::now();
    let threads = rayon::current_num_threads();
    let bar = if progress {
        let b = indicatif::ProgressBar::new(jobs.total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} runs  {per_sec}  eta {eta}",
        ) {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    // Enough jobs per chunk to keep every thread busy past the chunk's slowest run.
    let target_jobs = (4 * threads).max(8);
    let per_chunk = target_jobs
        .div_ceil(jobs.seeds.max(1))
        .clamp(1, CHUNK_COMBOS);
    let mut combos = combos.peekable();
    let (mut runs, mut failed) = (0usize, 0usize);
    while combos.peek().is_some() {
        check(cancel)?;
        let chunk: Vec<(Vec<(String, String)>, S)> = combos.by_ref().take(per_chunk).collect();
        let prepared: Vec<P> = chunk.par_iter().map(|(_, sc)| prepare(sc)).collect();
        let list: Vec<(usize, u64)> = (0..chunk.len())
            .flat_map(|c| (0..jobs.seeds as u64).map(move |k| (c, jobs.first_seed + k)))
            .collect();
        let outcomes: Vec<Result<Result<Metrics, String>, Interrupted>> = list
            .par_iter()
            .map(|&(c, seed)| {
                check(cancel)?;
                let r =
                    run(&chunk[c].1, &prepared[c], seed).map_err(|e| format!("seed {seed}: {e}"));
                bar.inc(1);
                Ok(r)
            })
            .collect();
        check(cancel)?;
        let mut per_combo: Vec<Vec<Result<Metrics, String>>> = chunk
            .iter()
            .map(|_| Vec::with_capacity(jobs.seeds))
            .collect();
        for (&(c, _), outcome) in list.iter().zip(outcomes) {
            per_combo[c].push(outcome?);
        }
        for ((set, _), results) in chunk.iter().zip(per_combo) {
            let summary = summarise(set, &results);
            runs += summary.runs;
            failed += summary.failed;
            if let Err(e) = sink(summary) {
                bar.finish_and_clear();
                return Ok(Err(e));
            }
        }
    }
    bar.finish_and_clear();
    Ok(Ok(StreamTotals {
        runs,
        failed,
        elapsed: start.elapsed(),
        threads,
    }))
}

fn summarise(set: &[(String, String)], results: &[Result<Metrics, String>]) -> ComboResult {
    let mut columns: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut errors = Vec::new();
    let mut failed = 0;
    for r in results {
        match r {
            Ok(m) => {
                for (k, v) in m {
                    let col = columns.entry(k.clone()).or_default();
                    if let Some(v) = v {
                        col.push(*v);
                    }
                }
            }
            Err(e) => {
                failed += 1;
                if errors.len() < MAX_ERRORS {
                    errors.push(e.clone());
                }
            }
        }
    }
    ComboResult {
        set: set.iter().cloned().collect(),
        runs: results.len(),
        failed,
        errors,
        metrics: columns.into_iter().map(|(k, v)| (k, stats(&v))).collect(),
    }
}

/// Whether stderr is a terminal (the progress bar is shown only then).
pub fn stderr_is_terminal() -> bool {
    std::io::stderr().is_terminal()
}

pub(crate) fn combo_label(set: &BTreeMap<String, String>) -> String {
    if set.is_empty() {
        "(scenario as defined)".to_string()
    } else {
        set.iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A number in a table cell: 6 significant digits, fixed or exponent form by magnitude.
fn cell(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-3..1e6).contains(&a) {
        let digits = (5 - a.log10().floor().max(0.0) as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.5e}")
    }
}

/// The aligned text table (one block per combination): the whole report at once, what the
/// streamed [`table_head`] and [`table_block`] write (tested).
#[cfg(test)]
pub fn format_table(r: &SweepReport) -> String {
    let mut out = table_head(
        &r.scenario,
        r.seeds,
        r.first_seed,
        r.combinations.len() as u64,
        r.total_runs() as u64,
    );
    for c in &r.combinations {
        out.push_str(&table_block(c));
    }
    out
}

/// The table's first line.
pub fn table_head(
    scenario: &str,
    seeds: usize,
    first_seed: u64,
    combinations: u64,
    runs: u64,
) -> String {
    format!("{scenario}: {seeds} seeds (from {first_seed}) x {combinations} combination(s) = {runs} runs\n")
}

/// One combination's block of the table.
pub fn table_block(c: &ComboResult) -> String {
    let mut out = format!(
        "\n{}  ({} runs, {} failed)\n",
        combo_label(&c.set),
        c.runs,
        c.failed
    );
    for e in &c.errors {
        out.push_str(&format!("  error: {e}\n"));
    }
    let width = c.metrics.keys().map(|k| k.len()).max().unwrap_or(6).max(6);
    out.push_str(&format!(
        "  {:<width$} {:>6} {:>12} {:>12} {:>12}\n",
        "metric", "n", "mean", "p95", "max"
    ));
    for (k, s) in &c.metrics {
        match s {
            Some(s) => out.push_str(&format!(
                "  {:<width$} {:>6} {:>12} {:>12} {:>12}\n",
                k,
                s.n,
                cell(s.mean),
                cell(s.p95),
                cell(s.max)
            )),
            None => out.push_str(&format!(
                "  {:<width$} {:>6} {:>12} {:>12} {:>12}\n",
                k, 0, "-", "-", "-"
            )),
        }
    }
    out
}

/// The report as one JSON object: what the streamed [`json_head`], [`json_combo`] and
/// [`JSON_TAIL`] write (tested).
#[cfg(test)]
pub fn format_json(r: &SweepReport) -> String {
    serde_json::to_string_pretty(r).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// What the whole report's JSON (serde's pretty form of the `SweepReport`) has before the first
/// combination (the streamed form: then [`json_combo`] for each, and [`JSON_TAIL`]; the same
/// bytes as the whole report's, without its closing newline).
pub fn json_head(scenario: &str, seeds: usize, first_seed: u64) -> String {
    let name = serde_json::to_string(scenario).unwrap_or_else(|_| "\"\"".to_string());
    format!(
        "{{\n  \"scenario\": {name},\n  \"seeds\": {seeds},\n  \"first_seed\": {first_seed},\n  \"combinations\": ["
    )
}

/// One combination of the streamed JSON (`first`: no comma before it), indented as inside the
/// whole report's array.
pub fn json_combo(c: &ComboResult, first: bool) -> String {
    let body =
        serde_json::to_string_pretty(c).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    let mut out = String::from(if first { "\n" } else { ",\n" });
    for (i, line) in body.lines().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str("    ");
        out.push_str(line);
    }
    out
}

/// The end of the streamed JSON (after at least one combination).
pub const JSON_TAIL: &str = "\n  ]\n}";

/// The report as CSV: `combination,metric,n,mean,p95,max` (empty cells where not applicable). A
/// combination with failed runs has a row `failed_runs` with their count in `n` (and no other
/// rows when every run failed), so a failed combination is never silently missing.
#[cfg(test)]
pub fn format_csv(r: &SweepReport) -> String {
    let mut out = String::from(CSV_HEAD);
    for c in &r.combinations {
        out.push_str(&csv_rows(c));
    }
    out
}

/// The CSV's header line.
pub const CSV_HEAD: &str = "combination,metric,n,mean,p95,max\n";

/// One combination's CSV rows.
pub fn csv_rows(c: &ComboResult) -> String {
    let mut out = String::new();
    let label = c
        .set
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(";");
    let label = if label.contains([',', '"']) {
        format!("\"{}\"", label.replace('"', "\"\""))
    } else {
        label
    };
    for (k, s) in &c.metrics {
        match s {
            Some(s) => out.push_str(&format!(
                "{label},{k},{},{},{},{}\n",
                s.n, s.mean, s.p95, s.max
            )),
            None => out.push_str(&format!("{label},{k},0,,,\n")),
        }
    }
    if c.failed > 0 {
        out.push_str(&format!("{label},failed_runs,{},,,\n", c.failed));
    }
    out
}

#[cfg(test)]
mod tests;
