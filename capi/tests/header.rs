//! The committed header `capi/include/emlog_ins.h` is what cbindgen generates from this crate
//! with `capi/cbindgen.toml`; with `EMLOG_INS_BLESS=1` the test rewrites it instead.
//!
//! cbindgen cannot see the structs written by macros: `EmLogInsConfig` (from the core's
//! parameter list) and the core's solution groups that `EmLogInsSolution` holds. For them this
//! test writes Rust declarations from the core's tables ([`PARAMETERS`], [`GROUPS`] and
//! [`QUANTITIES`]), documented from the tables (description, unit, range), and gives them to
//! cbindgen with the crate's sources; `cbindgen.toml` names the groups in C (`export.rename`).
//! The layout test compiles a C program against the committed header that prints the offset
//! and size of every field, and compares them with the Rust structs.

use emlog_ins::{EmLogInsConfig, EmLogInsSolution};
use emlog_ins_core::config::{ParamSpec, ParamType, Quantity, PARAMETERS};
use emlog_ins_core::solution::{
    find_quantity, QuantityKind, QuantitySpec, AID_STATUS_FIELDS, GROUPS, QUANTITIES,
};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::mem::{offset_of, size_of, size_of_val};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn header_path() -> PathBuf {
    crate_dir().join("include").join("emlog_ins.h")
}

fn cbindgen_config() -> cbindgen::Config {
    cbindgen::Config::from_file(crate_dir().join("cbindgen.toml")).expect("cbindgen.toml")
}

// ---------------------------------------------------------------------------------------
// The declarations written from the core's tables.

/// Width of the documentation text (the header's lines stay within 100 columns).
const DOC_WIDTH: usize = 90;

/// What C users are told in addition to a table row, by quantity or parameter name.
const C_NOTES: &[(&str, &str)] = &[
    ("kf.status", "One of the `EMLOG_INS_KF_STATUS_*` codes."),
    ("imu.max_step", "`emlog_ins_step()` splits longer steps."),
    (
        "imu.max_gyro",
        "`emlog_ins_step()` refuses such a sample with `EMLOG_INS_ERROR_OUT_OF_RANGE`.",
    ),
    (
        "imu.max_accel",
        "`emlog_ins_step()` refuses such a sample with `EMLOG_INS_ERROR_OUT_OF_RANGE`.",
    ),
    (
        "log.max_speed",
        "`emlog_ins_step()` refuses such a reading with `EMLOG_INS_ERROR_OUT_OF_RANGE`.",
    ),
];

const CONFIG_DOC: &str = "\
The filter parameters, SI units: one field per parameter of the core (and of the FMU), in \
the core's order, named like the parameter with `_` for `.` (`init.latitude` is \
`init_latitude`).

Get one with the paper's defaults from `emlog_ins_config_default()`, change fields, then pass \
it to `emlog_ins_new()`, which validates every field against its range. Frames: body b \
(x forward, y starboard, z down), local-level NED n.";

const STRUCT_SIZE_DOC: &str = "\
Size of this struct in bytes, `sizeof(EmLogInsConfig)`; set by `emlog_ins_config_default()`. \
Functions taking the struct refuse another value with `EMLOG_INS_ERROR_VERSION_MISMATCH` (an \
uninitialised struct or a mismatched header).";

const AID_STATUS_DOC: &str = "\
The status of one aiding source, the same record for every source (the `aid` member of \
`EmLogInsSolution`): readings fused and refused, what became of the last one \
(`EMLOG_INS_AID_STATUS_*`), its innovation with its predicted sigma, its test ratio and the \
time since the source was last fused.";

/// The header's text is ASCII: the core's documentation may use Greek letters and symbols.
fn ascii(text: &str) -> String {
    text.replace("1σ", "1-sigma")
        .replace('σ', "sigma")
        .replace('τ', "tau")
        .replace('·', "*")
        .replace('²', "^2")
        .replace('√', "sqrt")
}

/// A unit as written in the header (`m/s^2` for the FMI's `m/s2`).
fn unit_text(unit: &str) -> String {
    unit.replace("s2", "s^2")
}

/// A number of a range, briefly (six significant digits).
fn number(x: f64) -> String {
    if x == 0.0 {
        return "0".to_owned();
    }
    if !(1e-3..1e5).contains(&x.abs()) {
        return format!("{x:e}");
    }
    let digits = 5 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits.max(0));
    format!("{}", (x * scale).round() / scale)
}

fn note(name: &str) -> Option<&'static str> {
    C_NOTES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The words of `text`, a range (`[0, 10]`) counting as one.
fn words(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for w in text.split_whitespace() {
        match out.last_mut() {
            Some(last) if last.starts_with('[') && last.ends_with(',') => {
                last.push(' ');
                last.push_str(w);
            }
            _ => out.push(w.to_owned()),
        }
    }
    out
}

/// Appends `text` (paragraphs separated by blank lines, lines joined) as `///` lines.
fn doc(out: &mut String, indent: &str, text: &str) {
    for (i, paragraph) in text.trim().split("\n\n").enumerate() {
        if i > 0 {
            writeln!(out, "{indent}///").unwrap();
        }
        let mut line = String::new();
        for word in words(&ascii(paragraph)) {
            if !line.is_empty() && line.len() + 1 + word.len() > DOC_WIDTH {
                writeln!(out, "{indent}/// {line}").unwrap();
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(&word);
        }
        writeln!(out, "{indent}/// {line}").unwrap();
    }
}

/// The documentation of a parameter: name, description, unit, valid range, note.
fn parameter_doc(p: &ParamSpec) -> String {
    let range = match p.quantity {
        _ if p.ty == ParamType::Boolean => {
            format!("false or true (default {})", p.default_value() != 0.0)
        }
        Quantity::Angle => {
            let deg = |x: f64| format!("{} deg", number(x.to_degrees()));
            format!("[{}, {}]", deg(p.min), deg(p.max))
        }
        _ => format!("[{}, {}]", number(p.min), number(p.max)),
    };
    let mut text = if p.ty == ParamType::Boolean {
        format!("`{}`: {}, {range}.", p.name, p.description)
    } else {
        format!(
            "`{}`: {} [{}], in {range}.",
            p.name,
            p.description,
            unit_text(p.unit())
        )
    };
    if let Some(n) = note(p.name) {
        write!(text, " {n}").unwrap();
    }
    text
}

/// The documentation of a quantity: name (and array element), description, unit, note.
fn quantity_doc(q: &QuantitySpec, element: bool) -> String {
    let mut text = format!("`{}`", q.name);
    if element {
        write!(text, " (`{}`)", q.field).unwrap();
    }
    write!(text, ": {}", q.description).unwrap();
    if let QuantityKind::Real(_) = q.kind {
        write!(text, " [{}]", unit_text(q.unit())).unwrap();
    }
    text.push('.');
    if let Some(n) = note(q.name) {
        write!(text, " {n}").unwrap();
    }
    text
}

/// The Rust type of a parameter's field (`f64` for Real, `i32` for Integer, `bool` for
/// Boolean).
fn rust_type(p: &ParamSpec) -> &'static str {
    match p.ty {
        ParamType::Real => "f64",
        ParamType::Integer => "i32",
        ParamType::Boolean => "bool",
    }
}

/// Rust declarations of `EmLogInsConfig` and of the solution groups, for cbindgen.
fn table_declarations() -> String {
    let mut out = String::from("// Written by capi/tests/header.rs from the core's tables.\n\n");
    doc(&mut out, "", CONFIG_DOC);
    out.push_str("#[repr(C)]\npub struct EmLogInsConfig {\n");
    doc(&mut out, "    ", STRUCT_SIZE_DOC);
    out.push_str("    pub struct_size: u32,\n");
    for p in PARAMETERS {
        doc(&mut out, "    ", &parameter_doc(p));
        writeln!(
            out,
            "    pub {}: {},",
            p.name.replace('.', "_"),
            rust_type(p)
        )
        .unwrap();
    }
    out.push_str("}\n");
    out.push('\n');
    doc(&mut out, "", AID_STATUS_DOC);
    out.push_str("#[repr(C)]\npub struct AidStatus {\n");
    for (name, rust_type, _, description) in AID_STATUS_FIELDS {
        doc(
            &mut out,
            "    ",
            &format!("{description} (`aid.<source>.{name}`)."),
        );
        writeln!(out, "    pub {name}: {rust_type},").unwrap();
    }
    out.push_str("}\n");
    for g in GROUPS {
        out.push('\n');
        doc(&mut out, "", &g.doc.replace('\n', " "));
        writeln!(out, "#[repr(C)]\npub struct {} {{", g.rust_name).unwrap();
        for f in g.fields {
            let element = f.quantities.len() > 1;
            let text: Vec<String> = f
                .quantities
                .iter()
                .map(|name| quantity_doc(find_quantity(name).expect("a quantity"), element))
                .collect();
            doc(&mut out, "    ", &text.join("\n\n"));
            writeln!(out, "    pub {}: {},", f.name, f.rust_type).unwrap();
        }
        out.push_str("}\n");
    }
    out
}

/// The header cbindgen generates now (once per test process).
fn generate() -> &'static str {
    static HEADER: OnceLock<String> = OnceLock::new();
    HEADER.get_or_init(|| {
        let tables = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("emlog_ins_tables_{}.rs", std::process::id()));
        std::fs::write(&tables, table_declarations()).expect("write the declarations");
        let bindings = cbindgen::Builder::new()
            .with_config(cbindgen_config())
            .with_src(crate_dir().join("src").join("lib.rs"))
            .with_src(&tables)
            .generate()
            .expect("cbindgen generates the header");
        let _ = std::fs::remove_file(&tables);
        let mut out = Vec::new();
        bindings.write(&mut out);
        String::from_utf8(out).expect("UTF-8 header")
    })
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

#[test]
fn committed_header_is_up_to_date() {
    let fresh = generate();
    let path = header_path();
    if std::env::var_os("EMLOG_INS_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, fresh).expect("write the header");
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
             regenerate with EMLOG_INS_BLESS=1 cargo test --release -p emlog-ins --test header",
            path.display(),
            line + 1
        );
    }
}

// ---------------------------------------------------------------------------------------
// The header's structs are the tables'.

/// The `(type, name)` fields of `typedef struct NAME { ... } NAME;` in a header.
fn struct_fields(header: &str, name: &str) -> Vec<(String, String)> {
    let start = header
        .find(&format!("typedef struct {name} {{"))
        .unwrap_or_else(|| panic!("struct {name} in the header"));
    let body = &header[start..];
    let end = body.find(&format!("}} {name};")).expect("end of struct");
    body[..end]
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| !l.starts_with('*') && !l.starts_with("/*"))
        .filter_map(|l| l.strip_suffix(';'))
        .map(|l| {
            let (ty, field) = l.rsplit_once(' ').expect("type and name");
            (ty.to_owned(), field.to_owned())
        })
        .collect()
}

/// The C name of a Rust struct (`cbindgen.toml`'s `export.rename`).
fn c_name(rust_name: &str) -> String {
    let config = cbindgen_config();
    config
        .export
        .rename
        .get(rust_name)
        .cloned()
        .unwrap_or_else(|| panic!("cbindgen.toml renames {rust_name}"))
}

/// A field declaration of the table (`f64 q[4]` from `[f64; 4]`) as C.
fn c_field(rust_type: &str, name: &str) -> (String, String) {
    let scalar = |t: &str| match t {
        "f64" => "double",
        "u64" => "uint64_t",
        "u32" => "uint32_t",
        "i32" => "int32_t",
        "bool" => "bool",
        "AidStatus" => "struct EmLogInsAidStatus",
        other => panic!("no C type for {other}"),
    };
    match rust_type
        .strip_prefix('[')
        .and_then(|t| t.strip_suffix(']'))
    {
        Some(array) => {
            let (t, n) = array.split_once(';').expect("[T; N]");
            (scalar(t.trim()).to_owned(), format!("{name}[{}]", n.trim()))
        }
        None => (scalar(rust_type).to_owned(), name.to_owned()),
    }
}

#[test]
fn header_config_has_one_field_per_parameter_in_order() {
    let fields = struct_fields(generate(), "EmLogInsConfig");
    let mut table = vec![("uint32_t".to_owned(), "struct_size".to_owned())];
    table.extend(
        PARAMETERS
            .iter()
            .map(|p| c_field(rust_type(p), &p.name.replace('.', "_"))),
    );
    assert_eq!(fields, table);
}

#[test]
fn header_solution_groups_are_the_tables_structs() {
    let header = generate();
    let solution = struct_fields(header, "EmLogInsSolution");
    let mut expected = vec![
        ("uint32_t".to_owned(), "struct_size".to_owned()),
        ("double".to_owned(), "time".to_owned()),
    ];
    for g in GROUPS {
        let name = c_name(g.rust_name);
        expected.push((format!("struct {name}"), g.prefix.to_owned()));
        let table: Vec<_> = g
            .fields
            .iter()
            .map(|f| c_field(f.rust_type, f.name))
            .collect();
        assert_eq!(struct_fields(header, &name), table, "{name}");
    }
    assert_eq!(solution, expected);
    // Every quantity of a group is documented by name at its field.
    for q in QUANTITIES.iter().filter(|q| q.name != "time") {
        assert!(header.contains(&format!(" * `{}`", q.name)), "{}", q.name);
    }
}

#[test]
fn header_is_ascii_and_notes_name_known_items() {
    let header = generate();
    assert!(header.is_ascii(), "non-ASCII text in the header");
    assert!(
        header.lines().all(|l| l.len() <= 100),
        "a line beyond 100 columns"
    );
    for (name, _) in C_NOTES {
        assert!(
            find_quantity(name).is_some() || PARAMETERS.iter().any(|p| p.name == *name),
            "note on unknown {name}"
        );
    }
    assert_eq!(number(-85.00000000000001), "-85");
    assert_eq!(number(1e8), "1e8");
    assert_eq!(number(0.0058839900000001), "0.00588399");
    assert_eq!(number(12_000.0), "12000");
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
        "#define EMLOG_INS_API_VERSION 9",
        "#define EMLOG_INS_AID_STATUS_FUSED 1",
        "typedef struct EmLogInsAidStatus {",
        "#define EMLOG_INS_CHECK_ABI()",
        "#define EMLOG_INS_KF_STATUS_REPAIRED 4",
        "#define EMLOG_INS_KF_STATUS_FIX_REJECTED 5",
        "#define EMLOG_INS_KF_STATUS_REACQUIRED 6",
        "#define EMLOG_INS_KF_STATUS_LOG_INCONSISTENT 7",
        "enum EmLogInsStatus emlog_ins_fix(struct EmLogIns *ins,",
        "enum EmLogInsStatus emlog_ins_step_dual(struct EmLogIns *ins,",
        "typedef struct EmLogInsNav {",
        "typedef struct EmLogInsEstimates {",
        "typedef struct EmLogInsSigma {",
        "typedef struct EmLogInsKf {",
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
    for internal in [
        "NavSolution",
        "EstimateSolution",
        "SigmaSolution",
        "KfSolution",
    ] {
        assert!(!h.contains(internal), "{internal} leaks into the header");
    }
}

// ---------------------------------------------------------------------------------------
// Layout: the C compiler's offsets and sizes are the Rust structs'.

/// `(offset, size)` of each value `read` gets from a `T`, found by setting one byte at a time
/// of an otherwise zero `T`: the bytes that make a value nonzero are its field.
fn probe<T: Copy>(
    names: &[&str],
    read: impl Fn(&T, &str) -> f64,
) -> BTreeMap<String, (usize, usize)> {
    let words = size_of::<T>().div_ceil(8);
    let mut found: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for byte in 0..size_of::<T>() {
        let mut buf = vec![0u64; words];
        // SAFETY: `buf` holds at least `size_of::<T>()` bytes.
        unsafe { buf.as_mut_ptr().cast::<u8>().add(byte).write(1) };
        // SAFETY: `buf` is 8-aligned and initialised; `T` (integers and doubles) is valid for
        // any bytes.
        let value: T = unsafe { buf.as_ptr().cast::<T>().read() };
        for name in names {
            if read(&value, name) != 0.0 {
                found.entry((*name).to_owned()).or_default().push(byte);
            }
        }
    }
    names
        .iter()
        .map(|name| {
            let bytes = &found[*name];
            let (first, n) = (bytes[0], bytes.len());
            assert_eq!(
                bytes.last(),
                Some(&(first + n - 1)),
                "{name}: bytes {bytes:?}"
            );
            ((*name).to_owned(), (first, n))
        })
        .collect()
}

/// `(offset, size)` of every field of both structs as Rust lays them out, keyed
/// `Struct.member` (`EmLogInsSolution.nav.q[0]`).
fn rust_layout() -> BTreeMap<String, (usize, usize)> {
    let mut out = BTreeMap::new();
    let params: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
    let offsets = probe::<EmLogInsConfig>(&params, |c, name| c.get(name).unwrap());
    for p in PARAMETERS {
        let member = p.name.replace('.', "_");
        out.insert(format!("EmLogInsConfig.{member}"), offsets[p.name]);
    }
    let quantities: Vec<&str> = QUANTITIES.iter().map(|q| q.name).collect();
    let offsets = probe::<EmLogInsSolution>(&quantities, |s, name| s.get(name).unwrap());
    for q in QUANTITIES {
        // In the group struct that holds it, or (time) in the solution itself.
        let holder = GROUPS
            .iter()
            .find(|g| g.fields.iter().any(|f| f.quantities.contains(&q.name)));
        let member = match holder {
            Some(g) => format!("{}.{}", g.prefix, q.field),
            None => q.field.to_owned(),
        };
        out.insert(format!("EmLogInsSolution.{member}"), offsets[q.name]);
    }
    // The members written in this crate, and the struct sizes.
    let (c, s) = (
        emlog_ins::emlog_ins_config_default(),
        EmLogInsSolution::default(),
    );
    macro_rules! member {
        ($value:ident: $t:ident.$m:ident) => {
            (
                concat!(stringify!($t), ".", stringify!($m)),
                offset_of!($t, $m),
                size_of_val(&$value.$m),
            )
        };
    }
    for (member, offset, size) in [
        member!(c: EmLogInsConfig.struct_size),
        ("EmLogInsConfig", 0, size_of::<EmLogInsConfig>()),
        member!(s: EmLogInsSolution.struct_size),
        member!(s: EmLogInsSolution.time),
        member!(s: EmLogInsSolution.nav),
        member!(s: EmLogInsSolution.est),
        member!(s: EmLogInsSolution.sigma),
        member!(s: EmLogInsSolution.kf),
        member!(s: EmLogInsSolution.aid),
        ("EmLogInsSolution", 0, size_of::<EmLogInsSolution>()),
    ] {
        let probed = out.insert(member.to_owned(), (offset, size));
        assert!(
            probed.is_none() || probed == Some((offset, size)),
            "{member}"
        );
    }
    out
}

/// A C program printing `Struct.member offset size` for every key of [`rust_layout`].
fn layout_program(keys: &[&String]) -> String {
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdio.h>\n#include \"emlog_ins.h\"\n\
         #define SHOW(T, M) printf(\"%s.%s %zu %zu\\n\", #T, #M, offsetof(T, M), sizeof(((T *)0)->M))\n\
         int main(void) {\n",
    );
    for key in keys {
        match key.split_once('.') {
            Some((ty, member)) => writeln!(c, "    SHOW({ty}, {member});").unwrap(),
            None => writeln!(c, "    printf(\"{key} 0 %zu\\n\", sizeof({key}));").unwrap(),
        }
    }
    c.push_str("    return 0;\n}\n");
    c
}

#[test]
fn c_layout_is_the_rust_layout() {
    let rust = rust_layout();
    let keys: Vec<&String> = rust.keys().collect();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let (src, exe) = (
        dir.join(format!("layout-{}.c", std::process::id())),
        dir.join(format!("layout-{}", std::process::id())),
    );
    std::fs::write(&src, layout_program(&keys)).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let out = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Werror", "-I"])
        .arg(crate_dir().join("include"))
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("{cc}: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().expect("run the layout program");
    assert!(run.status.success());
    let _ = (std::fs::remove_file(&src), std::fs::remove_file(&exe));
    let c: BTreeMap<String, (usize, usize)> = String::from_utf8(run.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<&str> = l.split(' ').collect();
            (
                v[0].to_owned(),
                (v[1].parse().unwrap(), v[2].parse().unwrap()),
            )
        })
        .collect();
    assert_eq!(c, rust);
}

/// The README's status table has one row per status, in code order, with its value
/// (`| \`EMLOG_INS_...\` | N | ... |`), and says the one-hour limit of a step.
#[test]
fn readme_status_table_lists_every_status_and_the_step_limit() {
    use emlog_ins::status::ALL_STATUSES;
    let readme = read(&crate_dir().join("README.md"));
    let rows: Vec<(String, i32)> = readme
        .lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let name = cells
                .get(1)?
                .strip_prefix("`EMLOG_INS_")?
                .strip_suffix('`')?;
            if name.starts_with("KF_") {
                return None;
            }
            Some((format!("EMLOG_INS_{name}"), cells.get(2)?.parse().ok()?))
        })
        .collect();
    let statuses: Vec<(String, i32)> = ALL_STATUSES
        .iter()
        .map(|s| (format!("{s:?}"), *s as i32))
        .collect();
    assert_eq!(rows, statuses, "capi/README.md's status table");
    let bad_step = readme
        .lines()
        .find(|l| l.starts_with("| `EMLOG_INS_ERROR_BAD_STEP` |"))
        .expect("a BAD_STEP row");
    assert!(
        bad_step.contains("3600") && bad_step.contains("one-hour"),
        "{bad_step}"
    );
}
