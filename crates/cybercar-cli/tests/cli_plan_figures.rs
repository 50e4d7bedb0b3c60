//! `cybercar plan --figures DIR` on the real binary: the planner's three figures as PNGs of the
//! stated size, next to the usual table.

use std::process::Command;

#[test]
fn plan_writes_path_velocity_and_acceleration_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plan");
    let out = Command::new(env!("CARGO_BIN_EXE_cybercar"))
        .args([
            "plan",
            "--example",
            "solea",
            "--figures",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("t_fin"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "accelerations.png",
            "path.png",
            "speed_profiles.png",
            "velocity.png"
        ]
    );
    for n in &names {
        let img = image::open(dir.join(n)).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), (1200, 800), "{n}");
        // Something was drawn: the threshold of src/figures/tests.rs (a blank canvas has 0).
        let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(ink > 10_000, "{n}: only {ink} non-white pixels");
    }
}

#[test]
fn plan_figures_into_a_file_path_fail_without_output() {
    let tmp = tempfile::tempdir().unwrap();
    let blocker = tmp.path().join("f");
    std::fs::write(&blocker, b"x").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cybercar"))
        .args([
            "plan",
            "--example",
            "solea",
            "--figures",
            blocker.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        out.stdout.is_empty(),
        "no table printed when the figures failed"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("--figures"));
}
