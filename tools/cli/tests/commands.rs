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
        ("summarize", "--sigma0"),
        ("chunk", "--record-every"),
        ("consistency", "--duration"),
        ("covariance", "--target-heading-sigma"),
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
        header.contains(",kf.consecutive_rejections,kf.repairs,sigma.position_north,sigma.position_east,sigma.position_horizontal,kf.fix_updates,kf.fix_rejected,kf.bad_inputs,aid.log.used,")
            && header.ends_with(
                ",aid.fix.test_ratio,aid.fix.time_since_used,kf.heading_hypotheses,kf.aligned"
            ),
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
    assert!(header.ends_with(",sigma_current_east_m_per_s,sigma_position_north_m,sigma_position_east_m,sigma_position_horizontal_m,sigma_roll_arcmin,sigma_pitch_arcmin,sigma_heading_arcmin,sigma_gyro_bias_x_deg_per_h,sigma_gyro_bias_y_deg_per_h,sigma_gyro_bias_z_deg_per_h"), "{header}");
    assert_eq!(sigma.lines().count(), 1 + 1201);
}

/// The summary keys, in the table's order.
const SUMMARY_KEYS: [&str; 12] = [
    "gyro_bias_x",
    "gyro_bias_y",
    "gyro_bias_z",
    "accel_bias_x",
    "accel_bias_y",
    "current_north",
    "current_east",
    "log_scale_factor",
    "log_bias",
    "roll",
    "pitch",
    "heading",
];

/// A CSV of `time`, an unused output, every `sigma.KEY`: one row per (time, sigma of every
/// key but gyro_bias_z, sigma of gyro_bias_z).
fn sigma_csv(path: &Path, rows: &[(f64, f64, f64)]) {
    let header: Vec<String> = ["time".to_owned(), "nav.latitude".to_owned()]
        .into_iter()
        .chain(SUMMARY_KEYS.iter().map(|k| format!("sigma.{k}")))
        .collect();
    let mut text = header.join(",") + "\n";
    for &(t, s, z) in rows {
        let fields: Vec<String> = [t, 0.5]
            .into_iter()
            .chain(
                SUMMARY_KEYS
                    .iter()
                    .map(|&k| if k == "gyro_bias_z" { z } else { s }),
            )
            .map(|x| format!("{x:.17e}"))
            .collect();
        text += &(fields.join(",") + "\n");
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn summarize_writes_the_summary_of_a_time_series() {
    let dir = scratch("summarize");
    let (ts, s0, a, out) = (
        dir.join("ts.csv"),
        dir.join("s0.csv"),
        dir.join("a.json"),
        dir.join("summary.json"),
    );
    // The rows nearest 500 s and 1200 s are those at 499 s and 1199.5 s.
    sigma_csv(
        &ts,
        &[
            (250.0, 9.0, 9.0),
            (499.0, 1.5, 2.0 / 3.0),
            (501.5, 9.0, 9.0),
            (1000.0, 9.0, 9.0),
            (1199.5, 0.5, 1.0),
            (1300.0, 9.0, 9.0),
        ],
    );
    sigma_csv(&s0, &[(0.0, 2.0, 2.0)]);
    // The assumptions keep their text: order, spelling of numbers, nesting.
    std::fs::write(&a, "{\n  \"z\": 1e-05,\n  \"a\": [\n    1.0\n  ]\n}\n").unwrap();
    let base = [
        "summarize",
        "--timeseries",
        ts.to_str().unwrap(),
        "--sigma0",
        s0.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    // A later option overrides an earlier one.
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [base, extra].concat()
    }
    let stdout = ok(&with(
        &base,
        &["--assumptions", a.to_str().unwrap(), "--title", "a run"],
    ));
    let ours = |p500: &str, p1200: &str| {
        let m = |z: &str, p: &str| {
            SUMMARY_KEYS
                .iter()
                .map(|&k| format!("      \"{k}\": {}", if k == "gyro_bias_z" { z } else { p }))
                .collect::<Vec<_>>()
                .join(",\n")
        };
        format!(
            "    \"500\": {{\n{}\n    }},\n    \"1200\": {{\n{}\n    }}",
            m("66.667", p500),
            m("50.0", p1200)
        )
    };
    let expect = format!(
        "{{\n  \"estimation_percent\": {{\n{}\n  }},\n  \"paper\": {{\n    \"500\": {{\n      \
         \"gyro_bias_x\": 90.0,\n      \"gyro_bias_y\": 90.0,\n      \"current_north\": 50.0,\n      \
         \"current_east\": 50.0,\n      \"accel_bias_x\": 33.0,\n      \"accel_bias_y\": 33.0,\n      \
         \"gyro_bias_z\": 10.0\n    }},\n    \"1200\": {{\n      \"gyro_bias_z\": 50.0\n    }}\n  }},\n  \
         \"assumptions\": {{\n    \"z\": 1e-05,\n    \"a\": [\n      1.0\n    ]\n  }}\n}}\n",
        ours("25.0", "75.0")
    );
    assert_eq!(read(&out), expect);
    let mut lines = stdout.lines();
    assert_eq!(
        lines.next(),
        Some("Estimation 100*(1 - sigma(t)/sigma(0)) [%], a run")
    );
    assert_eq!(
        lines.next(),
        Some("quantity            paper 500   ours 500 paper 1200  ours 1200")
    );
    assert_eq!(
        lines.next(),
        Some("gyro_bias_x              90.0       25.0          -       75.0")
    );
    assert_eq!(lines.count(), SUMMARY_KEYS.len() - 1);

    // Without assumptions, no "assumptions"; the default title is `paper`'s.
    let stdout = ok(&with(&base, &[]));
    assert!(
        stdout.starts_with("Estimation 100*(1 - sigma(t)/sigma(0)) [%], the paper's scenario\n")
    );
    let json: serde_json::Value = serde_json::from_str(&read(&out)).unwrap();
    assert!(json.get("assumptions").is_none());
    assert_eq!(json["estimation_percent"]["1200"]["heading"], 75.0);

    // A run that ends more than a sampling interval before 1200 s, a missing column, more
    // than one row of sigma(0).
    let short = dir.join("short.csv");
    let rows: Vec<_> = (0..=10).map(|i| (100.0 * i as f64, 1.0, 1.0)).collect();
    sigma_csv(&short, &rows);
    let only_roll = dir.join("only_roll.csv");
    std::fs::write(&only_roll, "time,sigma.roll\n0,1\n").unwrap();
    let (short, only_roll) = (short.to_str().unwrap(), only_roll.to_str().unwrap());
    for (extra, why) in [
        (
            vec!["--timeseries", short],
            "covers 0..1000 s, not t = 1200 s",
        ),
        (vec!["--sigma0", only_roll], "no column sigma.gyro_bias_x"),
        (
            vec!["--sigma0", short],
            "expected one row (the sigmas at time 0), found 11",
        ),
    ] {
        let o = tools(&with(&base, &extra));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(why), "{extra:?}: {stderr}");
    }
}

/// The last row of a CSV as (header name → field).
fn last_row(text: &str) -> std::collections::HashMap<String, String> {
    let header = text.lines().next().unwrap().split(',');
    let last = text.lines().last().unwrap().split(',');
    header
        .map(str::to_owned)
        .zip(last.map(str::to_owned))
        .collect()
}

#[test]
fn simulate_with_fixes_then_replay_applies_each_fix_once_as_the_monte_carlo_does() {
    use emlog_ins_core::analysis::{draw_scenario_with, ScenarioOptions};
    use emlog_ins_core::config::Config;
    use emlog_ins_core::sim::{FixSchedule, SensorSim};
    use emlog_ins_core::Filter;

    let dir = scratch("fixes");
    let (plain, fixed) = (dir.join("plain"), dir.join("fixed"));
    let sim = |out: &Path, extra: &[&str]| {
        let args = [
            "simulate",
            "--out",
            out.to_str().unwrap(),
            "--duration",
            "30",
        ];
        ok(&[&args[..], extra].concat());
    };
    sim(&plain, &[]);
    sim(
        &fixed,
        &["--fix", "0:10:1", "--fix", "20:24:2", "--fix-sigma", "4"],
    );
    let (a, b) = (
        read(&plain.join("inputs.csv")),
        read(&fixed.join("inputs.csv")),
    );
    // The samples are those without fixes; the fix columns follow the log's (in the table
    // of inputs' order, before the lateral log's).
    assert_eq!(a.lines().count(), b.lines().count());
    for (x, y) in a.lines().zip(b.lines()) {
        let fields: Vec<&str> = y.split(',').collect();
        assert_eq!(fields.len(), 16);
        assert_eq!([&fields[..10], &fields[14..]].concat().join(","), x);
    }
    assert!(b.lines().next().unwrap().ends_with(
        ",log.valid,fix.latitude,fix.longitude,fix.sigma,fix.valid,log.speed_lateral,log.lateral_valid"
    ));
    // Valid from the first fix (at 0 s: due by the end of the first step) on.
    assert!(b.lines().nth(1).unwrap().ends_with(",4,1,0,0"));
    assert_eq!(
        read(&plain.join("truth.csv")),
        read(&fixed.join("truth.csv"))
    );
    let scenario: serde_json::Value =
        serde_json::from_str(&read(&fixed.join("scenario.json"))).unwrap();
    assert_eq!(scenario["fixes"]["drawn"], 14);
    assert!(read(&plain.join("scenario.json")).find("fixes").is_none());

    let replayed = dir.join("replay.csv");
    ok(&[
        "replay",
        "--inputs",
        fixed.join("inputs.csv").to_str().unwrap(),
        "--params",
        fixed.join("scenario.json").to_str().unwrap(),
        "--out",
        replayed.to_str().unwrap(),
    ]);
    let last = last_row(&read(&replayed));
    assert_eq!(last["kf.fix_updates"], "1.4e1");
    assert_eq!(last["kf.fix_rejected"], "0e0");

    // The same as the Monte Carlo's loop on the same draw: every fix applied at the end of
    // the step that reaches its time.
    let schedules = [(0.0, 10.0, 1.0), (20.0, 24.0, 2.0)].map(|(start, end, period)| FixSchedule {
        start,
        end,
        period,
        sigma: 4.0,
    });
    let options = ScenarioOptions {
        fixes: schedules.to_vec(),
        ..ScenarioOptions::default()
    };
    let cfg = Config::default();
    let sc = draw_scenario_with(&cfg, 1, 30.0, &options);
    let mut filter = Filter::new(&sc.filter_cfg).unwrap();
    let mut fixes = sc.fixes.iter().peekable();
    for s in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed).take(1500) {
        filter.step_strict(&s.step_input()).unwrap();
        while let Some((_, fix)) = fixes.next_if(|(t, _)| *t <= s.t + s.dt + 1e-9) {
            filter.fix(fix).unwrap();
        }
    }
    let sol = filter.solution();
    for o in emlog_ins_core::solution::OUTPUTS.iter() {
        let want = match o.kind {
            // (A Boolean output as 0 or 1.)
            emlog_ins_core::solution::QuantityKind::Boolean => format!("{}", (o.get)(&sol)),
            _ => format!("{:e}", (o.get)(&sol)),
        };
        assert_eq!(last[o.name], want, "{}", o.name);
    }
}

#[test]
fn fix_options_are_checked_and_montecarlo_takes_them() {
    let dir = scratch("fix-options");
    let out = dir.to_str().unwrap();
    for (extra, why) in [
        (vec!["--fix", "10:5:1"], "must be 0 <= START <= END"),
        (vec!["--fix", "1:2"], "expected START:END:PERIOD"),
        (vec!["--fix", "0:x:1"], "END: cannot parse"),
        (
            vec!["--fix", "0:1:1", "--fix-sigma", "0"],
            "--fix-sigma must be in",
        ),
    ] {
        let args = [&["simulate", "--out", out][..], &extra].concat();
        let o = tools(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(why), "{args:?}: {stderr}");
    }
    let mc = dir.join("mc");
    let stdout = ok(&[
        "montecarlo",
        "--runs",
        "2",
        "--seed",
        "4",
        "--duration",
        "610",
        "--fix",
        "0:60:1",
        "--fix-sigma",
        "3",
        "--out",
        mc.to_str().unwrap(),
    ]);
    assert!(
        stdout.contains("position fixes every 1 s from 0 s to 60 s, sigma 3 m"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&read(&mc.join("consistency.json"))).unwrap();
    assert_eq!(json["fix_schedules"][0]["sigma_m"], 3.0);
    assert_eq!(json["fix_schedules"][0]["period_s"], 1.0);
}

/// The frames of a `chunk` stream: (run, status, payload), after its header.
fn frames(stream: &[u8]) -> (usize, Vec<(u64, u32, Vec<u8>)>) {
    assert_eq!(&stream[..8], b"EMLGCHK1");
    let n = u32::from_le_bytes(stream[8..12].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&stream[12..12 + n]).unwrap();
    let ncols = header["columns"].as_array().unwrap().len();
    let mut pos = 12 + n;
    let mut out = Vec::new();
    while pos < stream.len() {
        let run = u64::from_le_bytes(stream[pos..pos + 8].try_into().unwrap());
        let status = u32::from_le_bytes(stream[pos + 8..pos + 12].try_into().unwrap());
        let k = u32::from_le_bytes(stream[pos + 12..pos + 16].try_into().unwrap()) as usize;
        let len = if status == 0 { k * ncols * 8 } else { k };
        out.push((run, status, stream[pos + 16..pos + 16 + len].to_vec()));
        pos += 16 + len;
    }
    (12 + n, out)
}

#[test]
fn chunks_are_the_montecarlo_runs_bit_for_bit_and_their_consistency_is_montecarlos() {
    let dir = scratch("chunks");
    let options = [
        "--seed",
        "3",
        "--duration",
        "610",
        "--sideslip",
        "0.05",
        "--set",
        "turn.rate=0.03",
        "--set",
        "noise.log=0.2",
    ];
    let mc = dir.join("mc");
    ok(&[
        &["montecarlo", "--runs", "4", "--out", mc.to_str().unwrap()][..],
        &options[..],
    ]
    .concat());
    let runs_csv = read(&mc.join("runs.csv"));
    let chunk = |first: &str, count: &str| {
        let out = tools(
            &[
                &["chunk", "--first", first, "--count", count][..],
                &options[..],
            ]
            .concat(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let (a, b) = (chunk("0", "3"), chunk("3", "1"));
    let (header_len, mut all) = frames(&a);
    all.extend(frames(&b).1);
    // Every number of runs.csv, `{:e}` of the chunk's f64 (the shortest round trip).
    let mut rows = Vec::new();
    for (run, status, payload) in &all {
        assert_eq!(*status, 0);
        let values: Vec<f64> = payload
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let ncols = values.len() / 62;
        for rec in values.chunks_exact(ncols) {
            let fields: Vec<String> = [run.to_string(), format!("{}", rec[0])]
                .into_iter()
                .chain(rec[1..].iter().map(|v| format!("{v:e}")))
                .collect();
            rows.push(fields.join(","));
        }
    }
    let csv_rows: Vec<&str> = runs_csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 4 * 62);
    assert_eq!(rows, csv_rows);
    // The consistency of the concatenated stream is montecarlo's.
    let ncols = all[0].2.len() / 8 / 62;
    let mut stream = a[..header_len].to_vec();
    for (run, status, payload) in &all {
        stream.extend(run.to_le_bytes());
        stream.extend(status.to_le_bytes());
        stream.extend(((payload.len() / 8 / ncols) as u32).to_le_bytes());
        stream.extend(payload);
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_emlog-ins-tools"))
        .args(["consistency", "--duration", "610"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(&mut child.stdin.take().unwrap(), &stream).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let want: serde_json::Value =
        serde_json::from_str(&read(&mc.join("consistency.json"))).unwrap();
    for key in [
        "rms_error_over_sigma",
        "rms_error_over_sigma_by_component",
        "mean_nees",
        "rms_within_0.7_1.4",
        "attitude_and_gyro_nees_within_band",
        "statistics_from_s",
    ] {
        assert_eq!(got[key], want[key], "{key}");
    }
    assert_eq!(got["runs"], 4);
    assert_eq!(got["failed_runs"], 0);
    assert!(want["trajectory"]["turn.rate"] == 0.03);
}

#[test]
fn a_failing_run_is_a_frame_with_its_error_and_the_chunk_goes_on() {
    // A gyro limit below the turn's rate: every sample of the turn is refused, the run fails.
    let out = tools(&[
        "chunk",
        "--seed",
        "1",
        "--first",
        "5",
        "--count",
        "2",
        "--duration",
        "200",
        "--set",
        "imu.max_gyro=0.01",
    ]);
    assert!(out.status.success());
    let (_, all) = frames(&out.stdout);
    assert_eq!(all.len(), 2);
    for (k, (run, status, payload)) in all.iter().enumerate() {
        assert_eq!((*run, *status), (5 + k as u64, 1));
        let text = String::from_utf8(payload.clone()).unwrap();
        assert!(text.starts_with("panicked: "), "{text}");
    }
    // A bad option is the command's error, before any run.
    let bad = tools(&[
        "chunk",
        "--seed",
        "1",
        "--first",
        "0",
        "--count",
        "1",
        "--set",
        "turn.count=1.5",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("turn.count"));
}

#[test]
fn covariance_reports_when_the_heading_sigma_reaches_a_target() {
    let text = ok(&[
        "covariance",
        "--duration",
        "600",
        "--target-heading-sigma",
        "0.05",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let t = doc["time_to_target_s"].as_f64().unwrap();
    assert!(t > 180.0 && t < 600.0, "{t}");
    assert_eq!(doc["trajectory"]["turn.start"], 180.0);
    let never = ok(&[
        "covariance",
        "--duration",
        "300",
        "--target-heading-sigma",
        "1e-6",
    ]);
    assert!(never.contains("\"time_to_target_s\": null"), "{never}");
}

/// Output into a pipe whose reader has gone (`emlog-ins-tools paper | head -1`): the command
/// ends quietly with status 141, no panic message on stderr.
#[test]
fn a_closed_output_pipe_ends_the_command_quietly() {
    let dir = scratch("closed-pipe");
    let mut child = Command::new(env!("CARGO_BIN_EXE_emlog-ins-tools"))
        .args([
            "paper",
            "--out",
            dir.to_str().unwrap(),
            "--duration",
            "1200",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run emlog-ins-tools");
    drop(child.stdout.take()); // the reader goes before the first line is written
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}
