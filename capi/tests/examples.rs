//! Builds `examples/paper.c` (against the static and the shared library) and
//! `examples/paper.cpp`, with the strict warning flags, runs them over the paper's first 600 s
//! of simulated samples, and compares their final solution with the core filter run
//! in-process over the same CSV rows. Also runs the C example under valgrind (memcheck).
//!
//! The libraries are the ones `cargo test` builds for this crate (`libemlog_ins.a` and
//! `libemlog_ins.so` in the `deps/` directory of the test executable). The shared library's
//! SONAME is `libemlog_ins.so.N` (N the C API version), so the shared build links and runs
//! through a scratch directory holding that name, as an installed prefix does.

mod common;

use emlog_ins::{EmLogInsSolution, EMLOG_INS_API_VERSION};
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::solution::QUANTITIES;
use emlog_ins_core::Filter;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

const HEADER: &str = "time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,log.speed,log.valid";

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The directory holding `libemlog_ins.a` and `.so` built for this test run: `cargo test`
/// writes them into `deps/`, next to the test executable (`cargo build` copies them up to
/// the profile directory, where they may be older).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let dir = exe.parent().expect("deps directory").to_path_buf();
    for lib in ["libemlog_ins.a", "libemlog_ins.so"] {
        assert!(
            dir.join(lib).is_file(),
            "{} is missing: run `cargo test --release -p emlog-ins`, which builds it",
            dir.join(lib).display()
        );
    }
    dir
}

/// A scratch directory for one test, removed when the test passes (kept for a look when it
/// fails).
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("capi-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("scratch directory");
        Scratch(d)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// The samples of a scenario written as the simulator's inputs CSV and the filter's
/// parameters as a `name value` file; returns (inputs.csv, params.txt, config).
fn write_inputs(dir: &Scratch, seed: u64, duration: f64) -> (PathBuf, PathBuf, Config) {
    let (cfg, samples) = common::scenario(seed, duration);
    let mut csv = String::from(HEADER);
    csv.push('\n');
    for s in &samples {
        // `{}` prints the shortest string that reads back as the same f64.
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            s.t,
            s.dt,
            s.gyro[0],
            s.gyro[1],
            s.gyro[2],
            s.accel[0],
            s.accel[1],
            s.accel[2],
            s.log_speed,
            s.log_valid as u8
        )
        .unwrap();
    }
    let mut params = String::from("# filter parameters, SI units\n");
    for p in PARAMETERS {
        writeln!(params, "{} {:e}", p.name, (p.get)(&cfg)).unwrap();
    }
    let inputs = dir.path("inputs.csv");
    let par = dir.path("params.txt");
    std::fs::write(&inputs, csv).unwrap();
    std::fs::write(&par, params).unwrap();
    (inputs, par, cfg)
}

/// The core filter over the rows of an inputs CSV with time < t_end (parsed from the text,
/// as the examples do).
fn reference(inputs: &Path, cfg: &Config, t_end: f64) -> EmLogInsSolution {
    let text = std::fs::read_to_string(inputs).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let mut f = Filter::new(cfg).unwrap();
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 10);
        if v[0] >= t_end {
            break;
        }
        let x = emlog_ins_core::StepInput::imu(v[1], [v[2], v[3], v[4]], [v[5], v[6], v[7]])
            .with_log(v[8], v[9] != 0.0);
        f.step_strict(&x).unwrap();
    }
    EmLogInsSolution::from_core(&f.solution())
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn compiler(var: &str, default: &str) -> String {
    std::env::var(var).unwrap_or_else(|_| default.to_owned())
}

/// How an example is built.
#[derive(Clone, Copy, Debug)]
enum Build {
    /// paper.c, linked with libemlog_ins.a.
    CStatic,
    /// paper.c, linked with libemlog_ins.so (through its SONAME, rpath to it).
    CShared,
    /// paper.cpp, linked with libemlog_ins.a.
    CppStatic,
}

/// Compiles an example with the strict warning flags; returns the executable.
fn build(dir: &Scratch, kind: Build, extra: &[&str]) -> PathBuf {
    let lib = lib_dir();
    let include = crate_dir().join("include");
    let examples = crate_dir().join("examples");
    let exe = dir.path(&format!("paper-{kind:?}"));
    let mut cmd = match kind {
        Build::CStatic | Build::CShared => {
            let mut c = Command::new(compiler("CC", "cc"));
            c.args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror"]);
            c.arg(examples.join("paper.c"));
            c
        }
        Build::CppStatic => {
            let mut c = Command::new(compiler("CXX", "c++"));
            c.args(["-std=c++17", "-Wall", "-Wextra", "-pedantic", "-Werror"]);
            c.arg(examples.join("paper.cpp"));
            c
        }
    };
    cmd.args(extra).arg("-I").arg(&include).arg("-o").arg(&exe);
    match kind {
        Build::CStatic | Build::CppStatic => {
            cmd.arg(lib.join("libemlog_ins.a"))
                .args(["-lpthread", "-ldl", "-lm"]);
        }
        Build::CShared => {
            // The library's SONAME: what the program records and its loader looks for.
            let links = dir.path("lib");
            std::fs::create_dir_all(&links).expect("scratch lib directory");
            let soname = format!("libemlog_ins.so.{EMLOG_INS_API_VERSION}");
            for name in [soname.as_str(), "libemlog_ins.so"] {
                let link = links.join(name);
                let _ = std::fs::remove_file(&link);
                std::os::unix::fs::symlink(lib.join("libemlog_ins.so"), &link)
                    .expect("link to the shared library");
            }
            cmd.arg("-L")
                .arg(&links)
                .arg("-lemlog_ins")
                .arg(format!("-Wl,-rpath,{}", links.display()))
                .arg("-lm");
        }
    }
    run(&mut cmd);
    exe
}

/// Parses the examples' `name value` lines.
fn parse_output(text: &str) -> BTreeMap<String, f64> {
    text.lines()
        .map(|l| {
            let (k, v) = l
                .split_once(' ')
                .unwrap_or_else(|| panic!("bad line {l:?}"));
            (
                k.to_owned(),
                v.parse().unwrap_or_else(|_| panic!("bad value {l:?}")),
            )
        })
        .collect()
}

/// Checks an example's output against the reference: every quantity of the core's table
/// (but the aiding sources' records, which the examples do not print), within 1e-12
/// relative; returns how many are bit-identical.
fn compare(what: &str, got: &BTreeMap<String, f64>, want: &EmLogInsSolution) -> usize {
    let names: Vec<&str> = QUANTITIES
        .iter()
        .filter(|q| q.group != emlog_ins_core::solution::Group::Aid)
        .map(|q| q.name)
        .collect();
    assert_eq!(got.len(), names.len(), "{what}: {:?}", got.keys());
    let mut identical = 0;
    for name in names {
        let g = *got
            .get(name)
            .unwrap_or_else(|| panic!("{what} does not print {name}"));
        let w = want.get(name).unwrap();
        let tol = 1e-12 * w.abs().max(g.abs());
        assert!((g - w).abs() <= tol, "{what}: {name} = {g:e}, core {w:e}");
        identical += usize::from(g.to_bits() == w.to_bits());
    }
    identical
}

#[test]
fn c_and_cpp_examples_match_the_core_on_the_papers_first_600_s() {
    let dir = Scratch::new("paper");
    let (inputs, params, cfg) = write_inputs(&dir, 1, 600.0);
    let want = reference(&inputs, &cfg, 600.0);
    assert_eq!(want.time, 600.0);
    assert_eq!(want.kf.updates, 200, "an update every 3 s");
    for kind in [Build::CStatic, Build::CShared, Build::CppStatic] {
        let exe = build(&dir, kind, &[]);
        // Without cargo's LD_LIBRARY_PATH, so that the shared build finds its library through
        // its rpath, as a user's program would.
        let out = run(Command::new(&exe)
            .env_remove("LD_LIBRARY_PATH")
            .arg(&inputs)
            .arg(&params));
        let got = parse_output(&out);
        let identical = compare(&format!("{kind:?}"), &got, &want);
        eprintln!(
            "{kind:?}: {identical}/{} values bit-identical to the core",
            got.len()
        );
    }
}

#[test]
fn examples_stop_at_t_end_and_report_errors() {
    let dir = Scratch::new("short");
    let (inputs, params, cfg) = write_inputs(&dir, 7, 30.0);
    let exe = build(&dir, Build::CStatic, &[]);
    let out = run(Command::new(&exe).arg(&inputs).arg(&params).arg("12"));
    compare(
        "C, T_END 12",
        &parse_output(&out),
        &reference(&inputs, &cfg, 12.0),
    );
    // A bad parameter file and a bad CSV fail with a message, not a crash.
    let bad = dir.path("bad-params.txt");
    std::fs::write(&bad, "init.latitude 7\n").unwrap();
    let o = Command::new(&exe).arg(&inputs).arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("init.latitude"));
    std::fs::write(&bad, "no.such 1\n").unwrap();
    let o = Command::new(&exe).arg(&inputs).arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let csv = dir.path("bad.csv");
    std::fs::write(&csv, format!("{HEADER}\n0,0.02,nan,0,0,0,0,0,1,1\n")).unwrap();
    let o = Command::new(&exe).arg(&csv).arg(&params).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("imu.gyro_x"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn header_compiles_alone_as_c99_and_cpp17() {
    let dir = Scratch::new("header");
    let include = crate_dir().join("include");
    let src = "#include \"emlog_ins.h\"\n#include \"emlog_ins.h\"\n\
               int check(void);\nint check(void) { return (int)EMLOG_INS_CHECK_ABI(); }\n";
    for (compiler, lang, std) in [
        (compiler("CC", "cc"), "c", "-std=c99"),
        (compiler("CXX", "c++"), "c++", "-std=c++17"),
    ] {
        let file = dir.path(if lang == "c" {
            "header-only.c"
        } else {
            "header-only.cpp"
        });
        std::fs::write(&file, src).unwrap();
        run(Command::new(compiler)
            .args([
                std,
                "-Wall",
                "-Wextra",
                "-pedantic",
                "-Werror",
                "-fsyntax-only",
            ])
            .arg("-I")
            .arg(&include)
            .arg(&file));
    }
}

#[test]
fn c_example_is_clean_under_valgrind() {
    let have = Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var_os("CI").is_none(),
            "valgrind is required in CI (.ci/run installs it)"
        );
        eprintln!("SKIPPED: valgrind is not installed (set CI=1 to make this a failure)");
        return;
    }
    let dir = Scratch::new("valgrind");
    let (inputs, params, cfg) = write_inputs(&dir, 5, 60.0);
    let exe = build(&dir, Build::CStatic, &["-g"]);
    let out = run(Command::new("valgrind")
        .args([
            "--error-exitcode=1",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect,possible",
            "--show-leak-kinds=definite,indirect,possible",
            "--quiet",
        ])
        .arg(&exe)
        .arg(&inputs)
        .arg(&params));
    compare(
        "C under valgrind",
        &parse_output(&out),
        &reference(&inputs, &cfg, 600.0),
    );
}

/// The Boolean parameter and output from C: `bool` fields of the config and of the Kalman
/// part of the solution, set and read as C programs do; a byte other than 0 or 1 in a `bool`
/// field (written by `memset`) is refused as an invalid configuration.
#[test]
fn c_reads_and_writes_the_boolean_fields() {
    let dir = Scratch::new("bool");
    let src = r#"#include "emlog_ins.h"
#include <stdio.h>
#include <string.h>
int main(void) {
    if (EMLOG_INS_CHECK_ABI() != EMLOG_INS_OK) return 1;
    EmLogInsConfig cfg = emlog_ins_config_default();
    if (cfg.init_heading_unknown != false) return 2;
    if (!(cfg.align_heading_sigma > 0.0174 && cfg.align_heading_sigma < 0.0175)) return 3;
    cfg.init_heading_unknown = true;
    double v = -1.0;
    if (emlog_ins_config_get(&cfg, "init.heading_unknown", &v) != EMLOG_INS_OK || v != 1.0) return 4;
    if (emlog_ins_config_set(&cfg, "init_heading_unknown", 0.0) != EMLOG_INS_OK) return 5;
    if (cfg.init_heading_unknown) return 6;
    if (emlog_ins_config_set(&cfg, "init.heading_unknown", 0.5) != EMLOG_INS_ERROR_INVALID_CONFIG) return 7;
    /* A byte that is no bool. */
    EmLogInsConfig bad = cfg;
    memset(&bad.init_heading_unknown, 2, 1);
    char msg[256];
    if (emlog_ins_config_validate(&bad, msg, sizeof msg) != EMLOG_INS_ERROR_INVALID_CONFIG) return 8;
    if (strstr(msg, "init_heading_unknown") == NULL) return 9;
    /* The default heading sigma (5 deg) is above align.heading_sigma (1 deg). */
    EmLogIns *ins = NULL;
    if (emlog_ins_new(&cfg, &ins) != EMLOG_INS_OK) return 10;
    EmLogInsSolution s;
    s.struct_size = sizeof s;
    if (emlog_ins_solution(ins, &s) != EMLOG_INS_OK) return 11;
    if (s.kf.heading_hypotheses != 1 || s.kf.aligned != false) return 12;
    emlog_ins_free(ins);
    cfg.align_heading_sigma = 0.2;
    if (emlog_ins_new(&cfg, &ins) != EMLOG_INS_OK) return 13;
    if (emlog_ins_solution(ins, &s) != EMLOG_INS_OK) return 14;
    if (s.kf.aligned != true) return 15;
    emlog_ins_free(ins);
    printf("ok %s\n", msg);
    return 0;
}
"#;
    let file = dir.path("bool.c");
    std::fs::write(&file, src).unwrap();
    let exe = dir.path("bool");
    run(Command::new(compiler("CC", "cc"))
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror"])
        .arg("-I")
        .arg(crate_dir().join("include"))
        .arg(&file)
        .arg("-o")
        .arg(&exe)
        .arg(lib_dir().join("libemlog_ins.a"))
        .args(["-lpthread", "-ldl", "-lm"]));
    let out = run(&mut Command::new(&exe));
    assert!(out.starts_with("ok "), "{out}");
}
