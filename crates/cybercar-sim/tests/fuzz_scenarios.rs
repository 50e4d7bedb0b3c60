//! The in-project fuzzer: structure-aware proptest generators of whole scenario TOML documents
//! (every field of every section, values inside, across and far beyond their ranges, wrong types,
//! missing and unknown keys, absurd paths), asserting the hostile-input contract:
//!
//! - a document is either rejected with a typed [`SimError`] whose message is one line, or
//!   accepted, and then its work is bounded (control steps x sub-steps within
//!   [`MAX_SUBSTEP_WORK`]) and inside every documented range;
//! - an accepted document whose run is cheap (at most [`RUN_BUDGET`] integration sub-steps) is
//!   run: it finishes with every metric its kind reports finite and every logged value finite,
//!   or stops with a typed error (a non-finite run, a rejected path), never a panic.
//!
//! The cases: `FUZZ_CASES` (default 10 000, what CI runs); proptest's `PROPTEST_RNG_SEED` fixes
//! the generator's seed (CI sets it). Most documents are validated only; the cheap accepted ones
//! are also run; the counts are printed and a minimum share of each kind is asserted, so the
//! property cannot pass by rejecting everything. Every failure proptest finds is persisted under
//! `tests/regressions/` (proptest's seeds) and kept as a TOML file there.

use std::sync::atomic::{AtomicUsize, Ordering};

use cybercar_sim::controller::{ControllerSpec, CONTROLLER_KINDS};
use cybercar_sim::finite::required_metrics;
use cybercar_sim::ranges::MAX_SUBSTEP_WORK;
use cybercar_sim::{runner, Scenario, SimError};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestRunner};

/// Most integration sub-steps of a run the fuzzer executes (debug build: ~10 ms).
const RUN_BUDGET: f64 = 3000.0;

static ACCEPTED: AtomicUsize = AtomicUsize::new(0);
static REJECTED: AtomicUsize = AtomicUsize::new(0);
static RAN_OK: AtomicUsize = AtomicUsize::new(0);
static RAN_ERR: AtomicUsize = AtomicUsize::new(0);

/// Values that break arithmetic, in TOML syntax.
const EDGES: &[&str] = &[
    "0.0",
    "-0.0",
    "-1.0",
    "5e-324",
    "1e-12",
    "1e12",
    "1e300",
    "-1e300",
    "1.7976931348623157e308",
    "inf",
    "-inf",
    "nan",
];
/// Values of the wrong type.
const WRONG: &[&str] = &["\"x\"", "true", "[1.0, 2.0]", "{ a = 1 }", "1979-05-27"];
/// Integer edges.
const INT_EDGES: &[&str] = &[
    "0",
    "-1",
    "1000000",
    "4294967296",
    "9223372036854775807",
    "1.5",
];

thread_local! {
    /// Whether the strategies being built are the hostile ones (edges, wrong types, unknown keys)
    /// or the clean ones (values across the ranges only, a coherent structure).
    static HOSTILE: std::cell::Cell<bool> = const { std::cell::Cell::new(true) };
}

fn hostile() -> bool {
    HOSTILE.with(|h| h.get())
}

/// One of `choices`; the last is invalid and is picked only in hostile documents.
fn pick(choices: &'static [&'static str]) -> BoxedStrategy<String> {
    let n = if hostile() {
        choices.len()
    } else {
        choices.len() - 1
    };
    proptest::sample::select(&choices[..n])
        .prop_map(str::to_string)
        .boxed()
}

/// A float field's value: mostly inside `lo..hi`, sometimes an edge or a wrong type.
fn num(lo: f64, hi: f64) -> BoxedStrategy<String> {
    if !hostile() {
        // Clean documents keep mostly inside: the generator's bounds straddle the documented
        // ranges' ends on purpose, the clean ones mostly stay off them.
        let lo2 = if lo > 0.0 { lo * 3.0 } else { lo * 0.6 };
        let hi2 = if hi > 0.0 { hi * 0.6 } else { hi * 3.0 };
        let (lo, hi) = if lo2 < hi2 { (lo2, hi2) } else { (lo, hi) };
        return (lo..hi).prop_map(|v| format!("{v:?}")).boxed();
    }
    prop_oneof![
        8 => (lo..hi).prop_map(|v| format!("{v:?}")),
        2 => proptest::sample::select(EDGES).prop_map(str::to_string),
        1 => proptest::sample::select(WRONG).prop_map(str::to_string),
    ]
    .boxed()
}

/// An integer field's value: mostly inside `lo..=hi`.
fn int(lo: i64, hi: i64) -> BoxedStrategy<String> {
    if !hostile() {
        return (lo..=hi).prop_map(|v| v.to_string()).boxed();
    }
    prop_oneof![
        8 => (lo..=hi).prop_map(|v| v.to_string()),
        2 => proptest::sample::select(INT_EDGES).prop_map(str::to_string),
        1 => proptest::sample::select(WRONG).prop_map(str::to_string),
    ]
    .boxed()
}

/// `key = value` with probability 0.6 (else the key is missing).
fn field(key: &'static str, v: BoxedStrategy<String>) -> BoxedStrategy<String> {
    prop::option::weighted(0.6, v)
        .prop_map(move |v| v.map_or(String::new(), |v| format!("{key} = {v}\n")))
        .boxed()
}

/// A section's body from its fields, sometimes with an unknown key.
fn body(fields: Vec<BoxedStrategy<String>>) -> BoxedStrategy<String> {
    (
        fields,
        prop::bool::weighted(if hostile() { 0.03 } else { 0.0 }),
    )
        .prop_map(|(f, bogus)| {
            let mut s = f.concat();
            if bogus {
                s.push_str("bogus_key = 1\n");
            }
            s
        })
        .boxed()
}

/// `[name]` and its body with probability `p`.
fn table(name: &'static str, p: f64, b: BoxedStrategy<String>) -> BoxedStrategy<String> {
    prop::option::weighted(p, b)
        .prop_map(move |b| b.map_or(String::new(), |b| format!("[{name}]\n{b}")))
        .boxed()
}

fn waypoint() -> BoxedStrategy<String> {
    (num(-60.0, 60.0), num(-60.0, 60.0), num(-3.2, 3.2))
        .prop_map(|(x, y, t)| format!("[{x}, {y}, {t}]"))
        .boxed()
}

/// A waypoint of any shape: posed, unposed (the planner chooses the heading) or, in hostile
/// documents, with too few or too many numbers (an error naming the waypoint).
fn any_waypoint() -> BoxedStrategy<String> {
    let unposed = (num(-60.0, 60.0), num(-60.0, 60.0))
        .prop_map(|(x, y)| format!("[{x}, {y}]"))
        .boxed();
    if !hostile() {
        return prop_oneof![3 => waypoint(), 1 => unposed, 1 => route_waypoint()].boxed();
    }
    prop_oneof![
        6 => waypoint(),
        3 => unposed,
        3 => route_waypoint(),
        1 => Just("[1.0]".to_string()),
        1 => Just("[1.0, 2.0, 0.0, 4.0]".to_string()),
        1 => Just("[1.0, 2.0, 0.0, 4.0, 5.0, 6.0]".to_string()),
    ]
    .boxed()
}

/// A waypoint as a table with the route fields: a stop with its dwell and name, a speed zone, a
/// leg driven backwards (a cusp where its neighbour's direction differs).
fn route_waypoint() -> BoxedStrategy<String> {
    (
        (num(-60.0, 60.0), num(-60.0, 60.0)),
        body(vec![
            field("theta", num(-3.2, 3.2)),
            field("stop", pick(&["true", "false", "1"])),
            field("dwell_s", num(0.0, 30.0)),
            field("name", pick(&["\"station\"", "\"\"", "3"])),
            field("speed_max", num(1e-3, 20.0)),
            field("reverse", pick(&["true", "false", "\"yes\""])),
        ]),
    )
        .prop_map(|((x, y), rest)| {
            let fields: Vec<String> = rest
                .lines()
                .map(str::to_string)
                .chain([format!("x = {x}"), format!("y = {y}")])
                .collect();
            format!("{{ {} }}", fields.join(", "))
        })
        .boxed()
}

/// The planner's options of a `[path]` table, across and beyond their documented ranges.
fn planner_options() -> BoxedStrategy<String> {
    body(vec![
        field(
            "objective",
            pick(&["\"paper\"", "\"min-time\"", "\"peaks-only\"", "\"fastest\""]),
        ),
        field("aw_total_target", num(1e-3, 1e300)),
        field("speed_max", num(1e-3, 100.0)),
        field("jerk_max", num(1e-3, 100.0)),
        field("steering_max", num(1e-3, 1.5)),
        field("start_speed", num(0.0, 50.0)),
        field("start_accel", num(-10.0, 10.0)),
        field(
            "origin",
            pick(&["[40.2, -8.4]", "[-8.4, 40.2]", "[91.0, 0.0]", "[0.0]"]),
        ),
    ])
}

fn path() -> BoxedStrategy<String> {
    let waypoints = prop_oneof![
        3 => prop::collection::vec(any_waypoint(), 0..6).prop_map(|w| w.join(", ")),
        // Coincident, and absurdly far apart.
        1 => Just("[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], [1e8, 0.0, 0.0], [2e8, 1e8, 0.0]".to_string()),
        // Hard geometry: a hairpin, a kink, a near-cusp, a 1 mm segment, a path past the
        // planner's length bound (refused before any grid is built).
        1 => Just("[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 1.0, 3.14159]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], [10.0, 0.0, 1.5], [10.0, 10.0, 1.5]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], [4.0, 0.0, 2.9]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], [0.001, 0.0, 0.0], [10.0, 0.0, 0.0]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], [90000.0, 0.0, 0.0], [200000.0, 0.0, 0.0]".to_string()),
        // A cusp with a zero-length leg, and reverse on the last waypoint.
        1 => Just("[0.0, 0.0, 0.0], { x = 5.0, y = 0.0, reverse = true }, [5.0, 0.0, 0.0]".to_string()),
        1 => Just("[0.0, 0.0, 0.0], { x = 5.0, y = 0.0, theta = 0.0, reverse = true }".to_string()),
    ]
    .prop_map(|w| format!("waypoints = [{w}]\n"));
    let geographic = prop_oneof![
        1 => Just("waypoints_file = \"/nonexistent.geojson\"\n".to_string()),
        1 => Just("waypoints_file = \"/dev/null\"\n".to_string()),
        2 => Just("builtin = \"campus-shuttle\"\n".to_string()),
    ];
    let builtin = prop_oneof![
        4 => Just("builtin = \"solea\"\n".to_string()),
        1 => Just("builtin = \"nope\"\n".to_string()),
    ];
    let b = prop_oneof![3 => builtin, 3 => waypoints, 1 => geographic, 1 => Just(String::new())];
    let b = (b, planner_options()).prop_map(|(b, o)| b + &o).boxed();
    table("path", 0.85, b)
}

fn car() -> BoxedStrategy<String> {
    body(vec![
        field("wheelbase_m", num(0.05, 25.0)),
        field("steering_damping", num(0.01, 30.0)),
        field("steering_natural_frequency_rad_s", num(0.05, 2000.0)),
        field("steering_limit_rad", num(0.005, 1.6)),
        field("speed_time_constant_s", num(5e-4, 200.0)),
        field("speed_limit_m_s", num(0.005, 150.0)),
    ])
}

fn agv() -> BoxedStrategy<String> {
    body(vec![
        field("wheel_radius_m", num(0.002, 3.0)),
        field("track_m", num(0.01, 12.0)),
        field("reduction_ratio", num(5e-5, 1.2)),
        field("motor_inertia_kg_m2", num(1e-9, 1e-3)),
        field("motor_viscous_nms", num(0.0, 1e-2)),
        field("wheel_inertia_kg_m2", num(0.0, 1.0)),
        field("wheel_viscous_nms", num(0.0, 10.0)),
        field("coulomb_nm", num(0.0, 5.0)),
        field("mass_kg", num(0.05, 2e5)),
        field("torque_limit_nm", num(5e-5, 2e4)),
        field("encoder_counts_per_turn", int(0, 100_000)),
        field("encoder_decoding", int(0, 5)),
        field("speed_window", int(0, 80)),
        field("quantise", pick(&["true", "false", "1"])),
    ])
}

/// The registry's controller kinds (quoted for TOML) that `keep` selects, read once from
/// [`CONTROLLER_KINDS`] so that every law the registry gains is fuzzed.
fn kinds(keep: fn(&ControllerSpec) -> bool) -> &'static [&'static str] {
    let quoted: Vec<&'static str> = CONTROLLER_KINDS
        .iter()
        .filter(|k| ControllerSpec::default_for(k).is_some_and(|c| keep(&c)))
        .map(|k| &*Box::leak(format!("\"{k}\"").into_boxed_str()))
        .collect();
    Box::leak(quoted.into_boxed_slice())
}

/// Every kind, and one the registry does not have.
fn all_kinds() -> &'static [&'static str] {
    let mut k = kinds(|_| true).to_vec();
    k.push("\"pid\"");
    Box::leak(k.into_boxed_slice())
}

fn controller(kinds: &'static [&'static str]) -> BoxedStrategy<String> {
    let kind = proptest::sample::select(kinds).prop_map(|k| format!("kind = {k}\n"));
    // A few gains (the core configs own their ranges; the contract holds whatever they are).
    (
        kind,
        body(vec![
            field("k1", num(0.0, 2.0)),
            field("look_ahead", num(0.0, 3.0)),
        ]),
        prop::bool::weighted(0.8),
    )
        .prop_map(|(k, b, plain)| {
            let b = if plain { String::new() } else { b };
            format!("[controller]\n{k}{b}")
        })
        .boxed()
}

fn signal() -> BoxedStrategy<String> {
    let kind = pick(&["\"sine\"", "\"square\"", "\"constant\"", "\"ramp\""]);
    (
        kind,
        num(-2.0, 2.0),
        num(-1.0, 1.0),
        num(0.005, 20.0),
        num(0.0, 10.0),
    )
        .prop_map(|(k, o, a, p, s)| {
            format!(
                "{{ kind = {k}, offset = {o}, amplitude = {a}, period_s = {p}, start_s = {s} }}"
            )
        })
        .boxed()
}

fn reference() -> BoxedStrategy<String> {
    (signal(), signal(), prop::bool::weighted(0.9))
        .prop_map(|(v, d, both)| {
            if both {
                format!("velocity = {v}\ndirection = {d}\n")
            } else {
                format!("velocity = {v}\n")
            }
        })
        .boxed()
}

fn disturbances() -> BoxedStrategy<String> {
    let one = (
        pick(&["\"step\"", "\"pulse\"", "\"ramp\""]),
        num(0.0, 2.0),
        num(0.0, 1.0),
        num(-10.0, 10.0),
        pick(&["\"right\"", "\"left\"", "\"both\"", "\"front\""]),
    )
        .prop_map(|(k, s, d, t, w)| {
            format!(
                "[[disturbances]]\nkind = {k}\nstart_s = {s}\nduration_s = {d}\ntorque_nm = {t}\nwheel = {w}\n"
            )
        });
    prop::collection::vec(one, 0..3)
        .prop_map(|v| v.concat())
        .boxed()
}

fn loads() -> BoxedStrategy<String> {
    let one = (num(0.0, 2.0), num(0.05, 200.0))
        .prop_map(|(t, m)| format!("[[loads]]\ntime_s = {t}\nmass_kg = {m}\n"));
    prop::collection::vec(one, 0..3)
        .prop_map(|v| v.concat())
        .boxed()
}

/// A whole scenario document: hostile ones (any structure, any values) and clean ones (a
/// coherent vehicle, law, path or reference, values across the ranges), half each.
fn scenario_doc() -> BoxedStrategy<String> {
    let hostile_doc = doc();
    HOSTILE.with(|h| h.set(false));
    let clean = prop_oneof![
        (car(), path_clean(), controller(kinds(|c| !c.is_agv_law())))
            .prop_map(|(c, p, k)| format!("[car]\n{c}{p}{k}")),
        (
            agv(),
            reference(),
            controller(kinds(|c| c.is_agv_law() && !c.reads_path()))
        )
            .prop_map(|(a, r, k)| format!("[agv]\n{a}[reference]\n{r}{k}")),
        (
            agv(),
            path_clean(),
            controller(kinds(|c| c.is_agv_law() && c.reads_path()))
        )
            .prop_map(|(a, p, k)| format!("[agv]\n{a}{p}{k}")),
    ];
    let clean_doc = (top(), clean, disturbances(), loads())
        .prop_map(|(t, c, d, l)| {
            // Disturbances and loads apply to the AGV only.
            if c.starts_with("[car]") {
                t + &c
            } else {
                t + &c + &d + &l
            }
        })
        .boxed();
    HOSTILE.with(|h| h.set(true));
    prop_oneof![hostile_doc, clean_doc].boxed()
}

fn path_clean() -> BoxedStrategy<String> {
    prop_oneof![
        3 => Just("[path]\nbuiltin = \"solea\"\n".to_string()),
        1 => prop::collection::vec(any_waypoint(), 2..5)
            .prop_map(|w| format!("[path]\nwaypoints = [{}]\n", w.join(", "))),
    ]
    .boxed()
}

fn top() -> BoxedStrategy<String> {
    body(vec![
        prop::option::weighted(
            if hostile() { 0.97 } else { 0.9999 },
            Just("\"fuzz\"".to_string()),
        )
        .prop_map(|n| n.map_or(String::new(), |n| format!("name = {n}\n")))
        .boxed(),
        field("description", Just("\"generated\"".to_string()).boxed()),
        // Cheap periods and durations mostly, so that many accepted cases also run.
        // Cheap periods mostly; past 0.25 s the ISO weighting does not apply (and says so).
        field(
            "period_s",
            prop_oneof![19 => num(1e-3, 0.05), 1 => num(0.2, 0.5)].boxed(),
        ),
        field("substeps", int(1, 12)),
        prop::option::weighted(if hostile() { 0.85 } else { 0.97 }, num(0.01, 1.0))
            .prop_map(|d| d.map_or(String::new(), |d| format!("duration_s = {d}\n")))
            .boxed(),
        field("seed", int(0, 1000)),
        field("log_decimation", int(1, 20)),
    ])
}

/// A hostile document: top-level keys, then the tables, in an order TOML accepts.
fn doc() -> BoxedStrategy<String> {
    let top = top();
    let vehicle = prop_oneof![
        5 => car().prop_map(|b| format!("[car]\n{b}")),
        5 => agv().prop_map(|b| format!("[agv]\n{b}")),
        1 => (car(), agv()).prop_map(|(c, a)| format!("[car]\n{c}[agv]\n{a}")),
        1 => Just(String::new()),
    ];
    let pose = body(vec![
        field("x", num(-50.0, 50.0)),
        field("y", num(-50.0, 50.0)),
        field("theta", num(-7.0, 7.0)),
    ]);
    let noise = body(vec![
        field("mean", num(-0.5, 0.5)),
        field("variance", num(0.0, 0.5)),
        field("hold_s", num(1e-3, 0.1)),
        field(
            "entry",
            pick(&["\"steering\"", "\"speed\"", "\"both\"", "\"none\""]),
        ),
        field("position_std_m", num(0.0, 0.5)),
        field("heading_std_rad", num(0.0, 0.2)),
    ]);
    let metrics = body(vec![
        field("converge_position_m", num(1e-4, 1.0)),
        field("converge_velocity_m_s", num(1e-4, 1.0)),
        field("converge_direction_rad", num(1e-4, 1.0)),
    ]);
    (
        top,
        path(),
        vehicle,
        controller(all_kinds()),
        table("initial_pose", 0.3, pose),
        table("noise", 0.3, noise),
        table("reference", 0.6, reference()),
        table("metrics", 0.1, metrics),
        disturbances(),
        loads(),
    )
        .prop_map(|(top, p, v, c, ip, n, r, m, d, l)| [top, p, v, c, ip, n, r, m, d, l].concat())
        .boxed()
}

/// The estimated integration sub-steps of an accepted scenario with an explicit duration.
fn work(sc: &Scenario) -> Option<f64> {
    sc.duration_s
        .map(|d| (d / sc.period_s).round().max(1.0) * sc.substeps as f64)
}

/// The contract for one document.
fn check_doc(doc: &str) -> Result<(), TestCaseError> {
    let sc = match Scenario::from_toml(doc, "fuzz") {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(
                !msg.is_empty() && !msg.contains('\n'),
                "not one line: {msg:?}"
            );
            if std::env::var_os("FUZZ_VERBOSE").is_some() && !doc.contains("bogus") {
                eprintln!("REJECT {msg}");
            }
            REJECTED.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
        Ok(sc) => sc,
    };
    ACCEPTED.fetch_add(1, Ordering::Relaxed);
    prop_assert!(sc.validate_ranges().is_ok());
    if let Some(w) = work(&sc) {
        prop_assert!(w <= MAX_SUBSTEP_WORK as f64, "accepted with {w} sub-steps");
        if w > RUN_BUDGET {
            return Ok(());
        }
    } else {
        // Default duration (trajectory + settling, or 15 s): too long to run here.
        return Ok(());
    }
    match runner::run(&sc) {
        Ok(log) => {
            for key in required_metrics(&sc) {
                let v = log.metrics.get(key).copied().flatten();
                prop_assert!(v.is_some_and(f64::is_finite), "{key} = {v:?}");
            }
            for ch in &log.channels {
                for (f, col) in ch.fields.iter().zip(&ch.data) {
                    prop_assert!(col.iter().all(|v| v.is_finite()), "{} {f}", ch.topic);
                }
            }
            RAN_OK.fetch_add(1, Ordering::Relaxed);
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.contains('\n'), "not one line: {msg:?}");
            prop_assert!(
                matches!(
                    e,
                    SimError::Planner(_)
                        | SimError::NonFinite { .. }
                        | SimError::InvalidParameter { .. }
                        | SimError::Controller(_)
                ),
                "{e:?}"
            );
            RAN_ERR.fetch_add(1, Ordering::Relaxed);
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000)
}

#[test]
fn generated_scenarios_keep_the_contract() {
    let config = Config {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/regressions/fuzz_scenarios.txt",
        ))),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&scenario_doc(), |doc| check_doc(&doc));
    let (acc, rej) = (
        ACCEPTED.load(Ordering::Relaxed),
        REJECTED.load(Ordering::Relaxed),
    );
    let (ok, err) = (
        RAN_OK.load(Ordering::Relaxed),
        RAN_ERR.load(Ordering::Relaxed),
    );
    eprintln!("fuzz: {rej} rejected, {acc} accepted, of which {ok} ran to finite results and {err} stopped with a typed error");
    if let Err(e) = result {
        panic!("{e}");
    }
    let n = acc + rej;
    // Shares the generator is built for (measured: see the report); a generator that drifts
    // into rejecting everything, or running nothing, would make the property empty.
    assert!(n >= cases() as usize, "{n} cases");
    assert!(rej * 10 >= n, "too few rejections: {rej} of {n}");
    assert!(acc * 20 >= n, "too few accepted: {acc} of {n}");
    assert!(ok * 50 >= n, "too few runs: {ok} of {n}");
}

/// Every kept regression document (tests/regressions/*.toml) keeps the contract; its first line
/// says which outcome it must have: `# expect: error` (rejected or a typed run error) or
/// `# expect: finite` (runs to finite metrics).
#[test]
fn kept_regressions_keep_their_outcome() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text.lines().next().unwrap_or("").trim();
        let outcome = Scenario::from_toml(&text, "regression").and_then(|sc| runner::run(&sc));
        match expect {
            "# expect: error" => {
                let e = outcome
                    .err()
                    .unwrap_or_else(|| panic!("{}: accepted", path.display()));
                assert!(!e.to_string().contains('\n'), "{}: {e}", path.display());
            }
            "# expect: finite" => {
                let log = outcome.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert!(log.metrics.values().flatten().all(|v| v.is_finite()));
            }
            other => panic!("{}: first line {other:?}", path.display()),
        }
        n += 1;
    }
    assert!(n >= 10, "{n} regression files");
}
