//! Links the cdylib with `-z nodelete`, so that a host's `dlclose` never unmaps the Rust
//! runtime (thread-local destructors of a still-running thread would crash).

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
