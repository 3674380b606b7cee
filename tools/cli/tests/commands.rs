//! The commands end to end, through the built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tools(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_emlog-ins-tools"))
        .args(args)
        .output()
        .expect("run emlog-ins-tools")
}

fn ok(args: &[&str]) -> String {
    let out = tools(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emlog-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_command_has_help_and_version() {
    let version = format!(" {}\n", env!("CARGO_PKG_VERSION"));
    assert!(ok(&["--version"]).ends_with(&version));
    for (cmd, option) in [
        ("paper", "--printed-eq12"),
        ("montecarlo", "--threads"),
        ("simulate", "--ideal"),
        ("replay", "--params"),
    ] {
        let help = ok(&[cmd, "--help"]);
        assert!(help.contains(option), "{cmd} --help: {help}");
        assert!(ok(&[cmd, "--version"]).ends_with(&version), "{cmd}");
    }
}

#[test]
fn usage_and_runtime_errors_exit_with_2_and_say_why() {
    let dir = scratch("errors");
    let out = dir.to_str().unwrap();
    for (args, why) in [
        (vec![], "Usage"),
        (vec!["bogus"], "unrecognized subcommand 'bogus'"),
        (vec!["paper"], "--out <DIR>"),
        (
            vec!["paper", "--out", out, "--set", "foo=1"],
            "unknown parameter \"foo\"",
        ),
        (
            vec!["paper", "--out", out, "--set", "noise.log"],
            "expected NAME=VALUE",
        ),
        (
            vec!["paper", "--out", out, "--duration", "100"],
            "at least 1200 s",
        ),
        (
            vec!["montecarlo", "--out", out, "--seed", "1", "--runs", "1"],
            "at least 2",
        ),
        (
            vec!["simulate", "--out", out, "--rate", "-1"],
            "must be positive",
        ),
        (
            vec![
                "replay",
                "--inputs",
                "/nonexistent.csv",
                "--params",
                "p",
                "--out",
                "o",
            ],
            "cannot open /nonexistent.csv: ",
        ),
    ] {
        let o = tools(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(why), "{args:?}: {stderr}");
    }
}

#[test]
fn montecarlo_files_do_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let run = |threads: &str| {
        let out = dir.join(threads);
        let args = [
            "montecarlo",
            "--runs",
            "5",
            "--seed",
            "3",
            "--duration",
            "610",
        ];
        ok(&[
            &args[..],
            &["--threads", threads, "--out", out.to_str().unwrap()],
        ]
        .concat());
        let json: serde_json::Value =
            serde_json::from_str(&read(&out.join("consistency.json"))).unwrap();
        let mut json = json.as_object().unwrap().clone();
        assert!(json.remove("wall_time_s").is_some());
        (read(&out.join("runs.csv")), json)
    };
    let one = run("1");
    assert_eq!(one.0.lines().count(), 1 + 5 * 62);
    for threads in ["2", "3"] {
        assert!(run(threads) == one, "{threads} threads");
    }
}

#[test]
fn simulate_then_replay() {
    let dir = scratch("replay");
    let sim = dir.join("sim");
    let replayed = dir.join("replay.csv");
    let stdout = ok(&[
        "simulate",
        "--out",
        sim.to_str().unwrap(),
        "--duration",
        "20",
        "--rate",
        "50",
    ]);
    assert!(stdout.starts_with("wrote 1000 samples to "), "{stdout}");
    let inputs = read(&sim.join("inputs.csv"));
    assert_eq!(inputs.lines().count(), 1001);
    assert_eq!(read(&sim.join("truth.csv")).lines().count(), 1001);
    ok(&[
        "replay",
        "--inputs",
        sim.join("inputs.csv").to_str().unwrap(),
        "--params",
        sim.join("scenario.json").to_str().unwrap(),
        "--out",
        replayed.to_str().unwrap(),
    ]);
    let out = read(&replayed);
    let header = out.lines().next().unwrap();
    assert!(header.starts_with("time,nav.latitude,"), "{header}");
    assert!(
        header.ends_with(",kf.consecutive_rejections,kf.repairs"),
        "{header}"
    );
    assert_eq!(out.lines().count(), 1001);
    let last = out.lines().last().unwrap();
    assert!(
        last.starts_with("20,") || last.starts_with("20.0"),
        "{last}"
    );
}

#[test]
fn paper_writes_the_table_it_prints() {
    let dir = scratch("paper");
    let stdout = ok(&[
        "paper",
        "--out",
        dir.to_str().unwrap(),
        "--duration",
        "1200",
    ]);
    let table = read(&dir.join("paper_table.txt"));
    assert!(table.starts_with("Estimation 100*(1 - sigma(t)/sigma(0))"));
    assert!(stdout.starts_with(&table));
    let sigma = read(&dir.join("sigma.csv"));
    let header = sigma.lines().next().unwrap();
    assert!(header.ends_with(",sigma_current_east_m_per_s,sigma_roll_arcmin,sigma_pitch_arcmin,sigma_heading_arcmin,sigma_gyro_bias_x_deg_per_h,sigma_gyro_bias_y_deg_per_h,sigma_gyro_bias_z_deg_per_h"), "{header}");
    assert_eq!(sigma.lines().count(), 1 + 1201);
}
