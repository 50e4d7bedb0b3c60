//! The flash trajectory and the link settings of the step ELFs.
//!
//! - `$OUT_DIR/solea_f32.rs`: the Solea & Nunes trajectory (the planner's defaults, planned in f64
//!   and cast to f32) as the Rust source a firmware keeps in flash (`export::to_rust_source`).
//! - Bare-metal targets only: our memory map, --gc-sections, and each bin's step as its entry
//!   point, so the linker keeps exactly what that step reaches.

use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::export::to_rust_source;
use cybercar_core::planner::{plan, PlannerConfig};
use std::{env, fs, path::PathBuf};

fn main() {
    let dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let traj =
        plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).expect("the Solea waypoints plan");
    let source = to_rust_source(
        &traj.cast::<f32>().view(),
        "The Solea & Nunes (2006) trajectory, PlannerConfig::default(), f32 (mcu/build.rs).",
    );
    fs::write(out.join("solea_f32.rs"), source).expect("OUT_DIR is writable");
    println!("cargo:rerun-if-changed=../crates/cybercar-core/src");
    println!("cargo:rerun-if-changed=mcu.ld");
    println!("cargo:rerun-if-changed=src/bin");
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return;
    }
    println!("cargo:rustc-link-search={}", dir.display());
    println!("cargo:rustc-link-arg-bins=-Tmcu.ld");
    println!("cargo:rustc-link-arg-bins=--gc-sections");
    for entry in fs::read_dir(dir.join("src/bin")).expect("src/bin is readable") {
        let path = entry.expect("src/bin entry").path();
        if path.extension().and_then(|e| e.to_str()) == Some("rs") {
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .expect("UTF-8 bin name");
            println!("cargo:rustc-link-arg-bin={name}=--entry={name}_step");
        }
    }
}
