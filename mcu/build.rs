//! Link settings of the step ELFs (bare-metal targets only): our memory map, --gc-sections, and
//! each bin's step as its entry point, so the linker keeps exactly what that step reaches.

use std::{env, fs, path::PathBuf};

fn main() {
    let dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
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
