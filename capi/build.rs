//! Gives the shared library its SONAME, `libemlog_ins.so.N` with N the C API version
//! `EMLOG_INS_API_VERSION` (read from `src/lib.rs`, where the header's `#define` comes from):
//! a program linked against the library records that name, and so loads only a library of
//! the same C API. Installed with its version links by `tools/install-capi`.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/lib.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux") {
        return;
    }
    let dir =
        std::path::PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let lib = std::fs::read_to_string(dir.join("src/lib.rs")).expect("capi/src/lib.rs is readable");
    const DECLARATION: &str = "pub const EMLOG_INS_API_VERSION: u32 = ";
    let version: u32 = lib
        .lines()
        .find_map(|l| l.strip_prefix(DECLARATION))
        .and_then(|rest| rest.strip_suffix(';'))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("capi/src/lib.rs has no line `{DECLARATION}N;`"));
    println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libemlog_ins.so.{version}");
}
