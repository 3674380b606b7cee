//! 1. Writes the GUID of the model description into `$OUT_DIR/guid.rs` (a string literal,
//!    included as `emlog_ins_fmu::GUID`): computed here, at build time, by the same
//!    model-description crate that writes the packaged `modelDescription.xml`, so binary and
//!    XML cannot disagree and the FMU computes nothing at run time.
//! 2. Links the cdylib with `-z nodelete`, so that a host's `dlclose` never unmaps the Rust
//!    runtime (thread-local destructors of a still-running thread would crash).

use std::path::PathBuf;

fn main() {
    let guid = emlog_ins_model_description::guid();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("guid.rs"), format!("{guid:?}\n")).expect("OUT_DIR is writable");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    }
    // Re-run when this file changes; cargo also re-runs it when the model-description crate
    // (a build-dependency) or the core tables it reads change.
    println!("cargo:rerun-if-changed=build.rs");
}
