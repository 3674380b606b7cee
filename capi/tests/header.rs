//! The committed header `capi/include/emlog_ins.h` is what cbindgen generates from this crate
//! with `capi/cbindgen.toml`; with `EMLOG_INS_BLESS=1` the test rewrites it instead.
//! Also checks that the header's config struct has one field per parameter.

use emlog_ins::CONFIG_FIELDS;
use emlog_ins_core::config::PARAMETERS;
use std::path::{Path, PathBuf};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn header_path() -> PathBuf {
    crate_dir().join("include").join("emlog_ins.h")
}

/// The header cbindgen generates now.
fn generate() -> String {
    let dir = crate_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src").join("lib.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

#[test]
fn committed_header_is_up_to_date() {
    let fresh = generate();
    let path = header_path();
    if std::env::var_os("EMLOG_INS_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &fresh).expect("write the header");
        return;
    }
    let committed = read(&path);
    if committed != fresh {
        let line = committed
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(committed.lines().count().min(fresh.lines().count()));
        panic!(
            "{} differs from a fresh cbindgen generation (first difference at line {}); \
             regenerate with EMLOG_INS_BLESS=1 cargo test --release -p emlog-ins-capi --test header",
            path.display(),
            line + 1
        );
    }
}

/// The `double` fields of `typedef struct NAME { ... } NAME;` in a header.
fn struct_fields(header: &str, name: &str) -> Vec<String> {
    let start = header
        .find(&format!("typedef struct {name} {{"))
        .unwrap_or_else(|| panic!("struct {name} in the header"));
    let body = &header[start..];
    let end = body.find(&format!("}} {name};")).expect("end of struct");
    body[..end]
        .lines()
        .filter_map(|l| l.trim().strip_prefix("double "))
        .map(|l| l.trim_end_matches(';').to_owned())
        .collect()
}

#[test]
fn header_config_has_one_field_per_parameter_in_order() {
    let fields = struct_fields(&generate(), "EmLogInsConfig");
    let table: Vec<String> = CONFIG_FIELDS.iter().map(|f| f.field.to_owned()).collect();
    assert_eq!(fields, table, "header struct vs the crate's field table");
    // Exactly the core's parameters, in the core's order, `_` for `.`.
    let params: Vec<String> = PARAMETERS
        .iter()
        .map(|p| p.name.replace('.', "_"))
        .collect();
    assert_eq!(fields, params, "header struct vs PARAMETERS");
}

#[test]
fn header_has_the_contract_names() {
    let h = generate();
    for name in [
        "#ifndef EMLOG_INS_H",
        "#include <stdint.h>",
        "#include <stdbool.h>",
        "extern \"C\" {",
        "typedef struct EmLogIns EmLogIns;",
        "EMLOG_INS_OK = 0,",
        "EMLOG_INS_ERROR_NULL_POINTER",
        "EMLOG_INS_ERROR_VERSION_MISMATCH",
        "#define EMLOG_INS_API_VERSION 1",
        "#define EMLOG_INS_CHECK_ABI()",
        "#define EMLOG_INS_KF_STATUS_REPAIRED 4",
        "struct EmLogInsConfig emlog_ins_config_default(void);",
        "enum EmLogInsStatus emlog_ins_new(const struct EmLogInsConfig *cfg, struct EmLogIns **out);",
        "const char *emlog_ins_status_message(int status);",
        "void emlog_ins_free(struct EmLogIns *ins);",
        "uint32_t emlog_ins_api_version(void);",
        "uint32_t struct_size;",
        "uint64_t updates;",
        "int32_t status;",
        "double q[4];",
    ] {
        assert!(h.contains(name), "header lacks {name:?}");
    }
    assert!(
        !h.contains("ConfigField"),
        "internal items leak into the header"
    );
}
