use super::*;
use std::sync::atomic::Ordering;

fn toy_run(scale: &f64, seed: u64) -> Result<Metrics, String> {
    if seed == 13 {
        return Err("diverged".into());
    }
    let mut m = Metrics::new();
    m.insert("err".into(), Some(scale * seed as f64));
    m.insert("never".into(), None);
    Ok(m)
}

#[test]
fn stats_are_mean_nearest_rank_p95_and_max() {
    let v: Vec<f64> = (1..=100).map(f64::from).collect();
    let s = stats(&v).unwrap();
    assert_eq!(
        s,
        MetricStats {
            n: 100,
            mean: 50.5,
            p95: 95.0,
            max: 100.0
        }
    );
    let s = stats(&[2.0]).unwrap();
    assert_eq!((s.mean, s.p95, s.max), (2.0, 2.0, 2.0));
    // ceil(0.95 * 3) = 3: the largest of three.
    assert_eq!(stats(&[3.0, 1.0, 2.0]).unwrap().p95, 3.0);
    assert_eq!(stats(&[f64::NAN]), None);
    assert_eq!(stats(&[]), None);
}

#[test]
fn a_sweep_summarises_each_combination_in_job_order() {
    let combos = vec![
        (vec![("k".to_string(), "1".to_string())], 1.0),
        (vec![("k".to_string(), "2".to_string())], 2.0),
    ];
    let r = run_sweep(
        "toy",
        combos,
        20,
        0,
        toy_run,
        false,
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(r.total_runs(), 40);
    let c = &r.combinations[1];
    assert_eq!(c.set["k"], "2");
    assert_eq!((c.runs, c.failed), (20, 1));
    assert_eq!(c.errors, vec!["seed 13: diverged".to_string()]);
    let err = c.metrics["err"].unwrap();
    // Seeds 0..20 without 13, times 2: sum 2 * (190 - 13) over 19 runs.
    assert_eq!(err.n, 19);
    assert!((err.mean - 2.0 * 177.0 / 19.0).abs() < 1e-12);
    assert_eq!(err.max, 38.0);
    assert_eq!(c.metrics["never"], None);
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let go = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            run_sweep(
                "toy",
                vec![(vec![], 0.5)],
                50,
                7,
                toy_run,
                false,
                &AtomicBool::new(false),
            )
            .unwrap()
        })
    };
    let (a, b) = (go(1), go(2));
    assert_eq!(a.combinations, b.combinations);
    assert_eq!(format_json(&a), format_json(&b));
}

#[test]
fn an_interrupt_stops_the_sweep() {
    let flag = AtomicBool::new(false);
    flag.store(true, Ordering::SeqCst);
    let r = run_sweep("toy", vec![(vec![], 1.0)], 10, 0, toy_run, false, &flag);
    assert_eq!(r, Err(Interrupted));
}

#[test]
fn table_json_and_csv_carry_the_same_numbers() {
    let r = run_sweep(
        "toy",
        vec![(vec![("a.b".to_string(), "x".to_string())], 1.0)],
        10,
        0,
        toy_run,
        false,
        &AtomicBool::new(false),
    )
    .unwrap();
    let table = format_table(&r);
    assert!(table.contains("a.b=x  (10 runs, 0 failed)"), "{table}");
    // Seeds 0..9: mean 4.5, p95 = 10th smallest = 9, max 9.
    let row = table
        .lines()
        .find(|l| l.trim_start().starts_with("err"))
        .unwrap();
    let cols: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cols, vec!["err", "10", "4.50000", "9.00000", "9.00000"]);
    let json: serde_json::Value = serde_json::from_str(&format_json(&r)).unwrap();
    assert_eq!(json["combinations"][0]["metrics"]["err"]["mean"], 4.5);
    assert_eq!(
        json["combinations"][0]["metrics"]["never"],
        serde_json::Value::Null
    );
    let csv = format_csv(&r);
    assert_eq!(
        csv,
        "combination,metric,n,mean,p95,max\na.b=x,err,10,4.5,9,9\na.b=x,never,0,,,\n"
    );
}

#[test]
fn cells_keep_six_significant_digits() {
    assert_eq!(cell(0.123456789), "0.12346");
    assert_eq!(cell(12.3456789), "12.3457");
    assert_eq!(cell(0.0), "0.00000");
    assert_eq!(cell(1.5e-5), "1.50000e-5");
}

#[test]
fn streamed_output_is_the_whole_report_byte_for_byte() {
    let combos = || {
        vec![
            (vec![("k".to_string(), "1".to_string())], 1.0),
            (vec![("k".to_string(), "a,\"b".to_string())], 2.0),
            (vec![("k".to_string(), "3".to_string())], 3.0),
        ]
    };
    let r = run_sweep(
        "toy",
        combos(),
        20,
        0,
        toy_run,
        false,
        &AtomicBool::new(false),
    )
    .unwrap();
    let (mut table, mut json, mut csv) = (
        table_head("toy", 20, 0, 3, 60),
        json_head("toy", 20, 0),
        CSV_HEAD.to_string(),
    );
    let mut first = true;
    let totals = run_streaming(
        combos().into_iter(),
        Jobs {
            seeds: 20,
            first_seed: 0,
            total: 60,
        },
        |scale| *scale * 10.0,
        |scale, ten, seed| {
            assert_eq!(*ten, *scale * 10.0);
            toy_run(scale, seed)
        },
        false,
        &AtomicBool::new(false),
        |c| {
            table.push_str(&table_block(&c));
            json.push_str(&json_combo(&c, std::mem::replace(&mut first, false)));
            csv.push_str(&csv_rows(&c));
            Ok::<(), ()>(())
        },
    )
    .unwrap()
    .unwrap();
    json.push_str(JSON_TAIL);
    assert_eq!((totals.runs, totals.failed), (60, 3));
    assert_eq!(table, format_table(&r));
    assert_eq!(json, format_json(&r));
    assert_eq!(csv, format_csv(&r));
}

#[test]
fn a_streamed_sweep_takes_combinations_a_few_at_a_time() {
    // An endless iterator of combinations: the sink stops the sweep after 5, so nothing holds
    // them all.
    let taken = std::cell::Cell::new(0usize);
    let combos = (0u64..).map(|i| {
        taken.set(taken.get() + 1);
        (vec![("i".to_string(), i.to_string())], 1.0)
    });
    let mut seen = 0;
    let r = run_streaming(
        combos,
        Jobs {
            seeds: 1,
            first_seed: 0,
            total: u64::MAX,
        },
        |_| (),
        |scale, _, seed| toy_run(scale, seed),
        false,
        &AtomicBool::new(false),
        |_| {
            seen += 1;
            if seen == 5 {
                Err("enough")
            } else {
                Ok(())
            }
        },
    )
    .unwrap();
    assert_eq!(r, Err("enough"));
    // One chunk was generated (at most CHUNK_COMBOS), not the endless rest.
    assert!(
        taken.get() >= 5 && taken.get() <= CHUNK_COMBOS,
        "{}",
        taken.get()
    );
}
