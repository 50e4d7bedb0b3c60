//! `cybercar run --figures` on the real binary: for each built-in scenario kind, every expected
//! figure exists and is a PNG of the stated size (1200 x 800 px).

use std::path::Path;
use std::process::Command;

const SIZE: (u32, u32) = (1200, 800);
const CAR: &[&str] = &[
    "accelerations.png",
    "errors.png",
    "path.png",
    "steering.png",
    "velocity.png",
];
const AGV: &[&str] = &["direction.png", "errors.png", "motors.png", "velocity.png"];

fn cybercar() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cybercar"))
}

/// A built-in scenario shortened to `duration_s`, written as TOML into `dir`.
fn short_scenario(dir: &Path, builtin: &str, duration_s: f64) -> std::path::PathBuf {
    let text = cybercar_sim::scenario::builtin_source(builtin).expect("built-in scenario");
    let mut table: toml::Table = text.parse().unwrap();
    table.insert("duration_s".into(), toml::Value::Float(duration_s));
    let path = dir.join(format!("{builtin}.toml"));
    std::fs::write(&path, toml::to_string(&table).unwrap()).unwrap();
    path
}

/// Width and height from the IHDR chunk, after checking the PNG signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

fn check_figures(builtin: &str, expected: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short_scenario(tmp.path(), builtin, 12.0);
    let dir = tmp.path().join("figs");
    let out = cybercar()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--figures",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{builtin}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names, expected,
        "{builtin}: exactly the expected figures, no temp files"
    );
    let mut red_somewhere = false;
    for n in expected {
        let bytes = std::fs::read(dir.join(n)).unwrap();
        assert_eq!(png_size(&bytes), SIZE, "{builtin}/{n}");
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .unwrap()
            .to_rgb8();
        assert_eq!((img.width(), img.height()), SIZE);
        assert_not_blank(&img, &format!("{builtin}/{n}"));
        red_somewhere |= img.pixels().any(|p| p.0 == REAL_RED);
    }
    assert!(
        red_somewhere,
        "{builtin}: the real (simulated) series is drawn"
    );
}

/// The colour of the real (simulated) series, as src/figures/render.rs draws it.
const REAL_RED: [u8; 3] = [210, 30, 30];

/// Something was drawn: a good share of the pixels are not white (axes, text, lines). The
/// threshold is the one of src/figures/tests.rs (an empty 1200 x 800 canvas has 0).
fn assert_not_blank(img: &image::RgbImage, what: &str) {
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(ink > 10_000, "{what}: only {ink} non-white pixels");
}

#[test]
fn car_trajectory_tracking_figures() {
    check_figures("solea-a", CAR);
}

#[test]
fn car_path_following_figures() {
    check_figures("solea-d", CAR);
}

#[test]
fn agv_figures() {
    check_figures("soysal-fig5", AGV);
}

#[test]
fn agv_cascade_figures_add_the_path() {
    let mut expected: Vec<&str> = AGV.to_vec();
    expected.push("path.png");
    expected.sort();
    check_figures("agv-cascade", &expected);
}

#[test]
fn an_unwritable_figure_directory_is_an_error_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let blocker = tmp.path().join("file");
    std::fs::write(&blocker, b"not a directory").unwrap();
    let out = cybercar()
        .args([
            "run",
            "solea-a",
            "--figures",
            blocker.join("figs").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--figures"), "{err}");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
}

#[test]
fn a_figure_error_leaves_no_mcap_either() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short_scenario(tmp.path(), "solea-a", 2.0);
    let blocker = tmp.path().join("file");
    std::fs::write(&blocker, b"not a directory").unwrap();
    let mcap = tmp.path().join("run.mcap");
    let out = cybercar()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
            "--figures",
            blocker.join("figs").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--figures"), "{err}");
    assert!(
        !mcap.exists(),
        "the MCAP file is not written when the figures fail"
    );
}
