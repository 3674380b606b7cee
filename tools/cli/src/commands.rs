//! The subcommands.

use emlog_ins_core::analysis::{
    self, consistency, covariance_analysis, estimation_percent, record_at, sigma_by_key,
    McSettings, PAPER_PERCENT,
};
use emlog_ins_core::config::{Config, QuaternionBlock, PARAMETERS};
use emlog_ins_core::solution::OUTPUTS;
use emlog_ins_core::sim::{SensorErrors, SensorSim};
use emlog_ins_core::units::{ARCMIN, DEG, DEG_PER_HOUR, FOOT};
use emlog_ins_core::Filter;
use serde_json::{json, Map, Value};
use std::fmt::Write as _;
use std::fs;
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

type Result<T> = std::result::Result<T, String>;

const USAGE: &str = "usage:
  emlog-ins-tools paper --out DIR [--set NAME=VALUE]... [--printed-eq12] [--duration S]
  emlog-ins-tools montecarlo --runs N --seed S --out DIR [--duration S] [--threads K] [--sideslip SIGMA] [--set NAME=VALUE]...
  emlog-ins-tools simulate --out DIR [--seed S] [--duration S] [--rate HZ] [--ideal] [--set NAME=VALUE]...
  emlog-ins-tools replay --inputs FILE --params FILE --out FILE";

/// Parsed options: `--key value` pairs, repeated `--set`, and flags.
struct Opts {
    pairs: Vec<(String, String)>,
    flags: Vec<String>,
}

impl Opts {
    fn parse(args: &[String], flags: &[&str]) -> Result<Self> {
        let mut pairs = vec![];
        let mut found = vec![];
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let Some(key) = a.strip_prefix("--") else {
                return Err(format!("unexpected argument {a:?}\n{USAGE}"));
            };
            if flags.contains(&key) {
                found.push(key.to_owned());
                continue;
            }
            let v = it.next().ok_or_else(|| format!("--{key} needs a value"))?;
            pairs.push((key.to_owned(), v.clone()));
        }
        Ok(Opts {
            pairs,
            flags: found,
        })
    }
    fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn require(&self, key: &str) -> Result<&str> {
        self.get(key)
            .ok_or_else(|| format!("--{key} is required\n{USAGE}"))
    }
    fn num<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| format!("--{key}: cannot parse {v:?}")),
        }
    }
    fn flag(&self, f: &str) -> bool {
        self.flags.iter().any(|x| x == f)
    }
    fn check_known(&self, known: &[&str]) -> Result<()> {
        for (k, _) in &self.pairs {
            if k != "set" && !known.contains(&k.as_str()) {
                return Err(format!("unknown option --{k}\n{USAGE}"));
            }
        }
        Ok(())
    }
    /// The configuration: defaults with every `--set NAME=VALUE` applied, validated.
    fn config(&self) -> Result<Config> {
        let mut cfg = Config::default();
        for (k, v) in &self.pairs {
            if k != "set" {
                continue;
            }
            let (name, value) = v
                .split_once('=')
                .ok_or_else(|| format!("--set {v:?}: expected NAME=VALUE"))?;
            let value: f64 = value
                .parse()
                .map_err(|_| format!("--set {name}: cannot parse {value:?}"))?;
            cfg.set(name, value).map_err(|e| e.to_string())?;
        }
        cfg.validate().map_err(|e| e.to_string())?;
        Ok(cfg)
    }
}

/// Runs the command line.
pub fn run(args: &[String]) -> Result<()> {
    let (cmd, rest) = args.split_first().ok_or_else(|| USAGE.to_owned())?;
    match cmd.as_str() {
        "paper" => paper(rest),
        "montecarlo" => montecarlo(rest),
        "simulate" => simulate(rest),
        "replay" => replay(rest),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(format!("unknown command {cmd:?}\n{USAGE}")),
    }
}

fn out_dir(o: &Opts) -> Result<PathBuf> {
    let dir = PathBuf::from(o.require("out")?);
    fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The parameters of a configuration as a JSON object, by name, SI.
fn params_json(cfg: &Config) -> Value {
    let mut m = Map::new();
    for p in PARAMETERS {
        m.insert(p.name.to_owned(), json!((p.get)(cfg)));
    }
    Value::Object(m)
}

fn assumptions(cfg: &Config) -> Value {
    json!({
        "method": "covariance analysis along the exact truth (ideal sensors, filter started on the truth)",
        "latitude_deg": cfg.init_latitude / DEG,
        "longitude_deg": cfg.init_longitude / DEG,
        "initial_heading_deg": cfg.init_heading / DEG,
        "speed_m_s": 15.0 * FOOT,
        "imu_rate_hz": 1.0 / cfg.imu_max_step,
        "kf_period_s": cfg.kf_period,
        "covariance_grid_s": cfg.kf_period / (cfg.kf_period - 1e-9).ceil().max(1.0),
        "current_correlation_distance_m": cfg.current_correlation_distance,
        "noise_accel": "white-noise density, m/s^2/sqrt(Hz) (paper: 3e-5 g)",
        "noise_gyro": "white-noise density, rad/s/sqrt(Hz) (paper: 0.3 deg/h)",
        "noise_log": "1-sigma per update per body axis, m/s (paper: 1 ft/s)",
        "sigma0_velocity_m_s": cfg.sigma0_velocity,
        "quaternion_block": match cfg.quaternion_block {
            QuaternionBlock::Derived => "derived linearisation 1/2(R(w_ib) - L(w_in))",
            QuaternionBlock::AsPrinted => "eq. (12) block as printed (not a valid linearisation)",
        },
        "parameters": params_json(cfg),
    })
}

fn paper(args: &[String]) -> Result<()> {
    let o = Opts::parse(args, &["printed-eq12"])?;
    o.check_known(&["out", "duration"])?;
    let dir = out_dir(&o)?;
    let mut cfg = o.config()?;
    if o.flag("printed-eq12") {
        cfg.quaternion_block = QuaternionBlock::AsPrinted;
    }
    let duration: f64 = o.num("duration", 1500.0)?;
    if duration.is_nan() || duration < 1200.0 {
        return Err(
            "--duration must be at least 1200 s (the paper reports 500 s and 1200 s)".into(),
        );
    }
    let records = covariance_analysis(&cfg, duration, 1.0).map_err(|e| e.to_string())?;
    let s0 = records[0].sigma;
    let mut est = Map::new();
    for t in [500u32, 1200] {
        let r = record_at(&records, t as f64);
        let mut m = Map::new();
        for k in analysis::summary_keys() {
            let p = estimation_percent(
                sigma_by_key(&s0, k).expect("key"),
                sigma_by_key(&r.sigma, k).expect("key"),
            );
            m.insert(k.to_owned(), json!(round3(p)));
        }
        est.insert(t.to_string(), Value::Object(m));
    }
    let mut paper = Map::new();
    for t in [500u32, 1200] {
        let mut m = Map::new();
        for (k, tt, p) in PAPER_PERCENT {
            if tt == t {
                m.insert(k.to_owned(), json!(p));
            }
        }
        paper.insert(t.to_string(), Value::Object(m));
    }
    let summary = json!({
        "estimation_percent": est,
        "paper": paper,
        "assumptions": assumptions(&cfg),
    });
    write_file(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("json"),
    )?;
    write_sigma_csv(&dir.join("sigma.csv"), &records)?;
    print!("{}", paper_table(&summary));
    println!(
        "wrote {} and {}",
        dir.join("summary.json").display(),
        dir.join("sigma.csv").display()
    );
    Ok(())
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The table of ours next to the paper's numbers (from a summary.json value).
pub fn paper_table(summary: &Value) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Estimation 100*(1 - sigma(t)/sigma(0)) [%], the paper's scenario"
    );
    let _ = writeln!(
        s,
        "{:<18} {:>10} {:>10} {:>10} {:>10}",
        "quantity", "paper 500", "ours 500", "paper 1200", "ours 1200"
    );
    for k in analysis::summary_keys() {
        let cell = |src: &str, t: &str| {
            summary[src][t][k]
                .as_f64()
                .map_or("-".to_owned(), |v| format!("{v:.1}"))
        };
        let _ = writeln!(
            s,
            "{:<18} {:>10} {:>10} {:>10} {:>10}",
            k,
            cell("paper", "500"),
            cell("estimation_percent", "500"),
            cell("paper", "1200"),
            cell("estimation_percent", "1200")
        );
    }
    s
}

fn write_sigma_csv(path: &Path, records: &[analysis::SigmaRecord]) -> Result<()> {
    let keys: Vec<(&str, &str)> = analysis::sigma_quantities()
        .map(|q| (q.short_name(), q.unit()))
        .collect();
    let mut s = String::from("t_s");
    for &(k, u) in &keys {
        let _ = write!(s, ",sigma_{k}_{}", u.replace('/', "_per_"));
    }
    s.push_str(",sigma_roll_arcmin,sigma_pitch_arcmin,sigma_heading_arcmin,sigma_gyro_bias_x_deg_per_h,sigma_gyro_bias_y_deg_per_h,sigma_gyro_bias_z_deg_per_h\n");
    for r in records {
        let _ = write!(s, "{}", r.t);
        for &(k, _) in &keys {
            let _ = write!(s, ",{:e}", sigma_by_key(&r.sigma, k).expect("key"));
        }
        let g = &r.sigma;
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{}",
            g.roll / ARCMIN,
            g.pitch / ARCMIN,
            g.heading / ARCMIN,
            g.gyro_bias_x / DEG_PER_HOUR,
            g.gyro_bias_y / DEG_PER_HOUR,
            g.gyro_bias_z / DEG_PER_HOUR
        );
    }
    write_file(path, &s)
}

fn montecarlo(args: &[String]) -> Result<()> {
    let o = Opts::parse(args, &[])?;
    o.check_known(&["runs", "seed", "out", "duration", "threads", "sideslip"])?;
    let dir = out_dir(&o)?;
    let cfg = o.config()?;
    let settings = McSettings {
        runs: o
            .require("runs")?
            .parse()
            .map_err(|_| "--runs: not a number".to_owned())?,
        seed: o
            .require("seed")?
            .parse()
            .map_err(|_| "--seed: not a number".to_owned())?,
        duration: o.num("duration", 1500.0)?,
        record_every: 10.0,
        threads: o.num(
            "threads",
            std::thread::available_parallelism().map_or(1, |n| n.get()),
        )?,
        options: analysis::ScenarioOptions {
            sideslip_sigma: o.num("sideslip", 0.0)?,
        },
    };
    if settings.runs < 2 {
        return Err("--runs must be at least 2".into());
    }
    if settings.duration.is_nan() || settings.duration <= 600.0 {
        return Err("--duration must exceed 600 s (statistics start at 600 s)".into());
    }
    let start = std::time::Instant::now();
    let runs = analysis::monte_carlo(&cfg, &settings).map_err(|e| e.to_string())?;
    let elapsed = start.elapsed().as_secs_f64();
    let mut csv = String::from("run,t_s");
    for c in analysis::mc_components() {
        let _ = write!(csv, ",err_{c}");
    }
    for c in analysis::mc_components() {
        let _ = write!(csv, ",sigma_{c}");
    }
    for (g, _) in analysis::mc_groups() {
        let _ = write!(csv, ",nees_{}", g.name());
    }
    csv.push('\n');
    for (i, run) in runs.iter().enumerate() {
        for r in run {
            let _ = write!(csv, "{i},{}", r.t);
            for v in r.error.iter().chain(r.sigma.iter()) {
                let _ = write!(csv, ",{v:e}");
            }
            for v in r.nees {
                let _ = write!(csv, ",{v:e}");
            }
            csv.push('\n');
        }
    }
    write_file(&dir.join("runs.csv"), &csv)?;
    let nees_times: Vec<f64> = [600.0, 900.0, 1200.0, 1500.0]
        .into_iter()
        .filter(|t| *t <= settings.duration)
        .collect();
    let c = consistency(&runs, 600.0, &nees_times);
    let rms_ok = c
        .rms_normalized
        .iter()
        .all(|(_, v)| (0.7..=1.4).contains(v));
    // The criterion is on the attitude and gyro-bias groups; the others are reported.
    let nees_ok = c
        .nees
        .iter()
        .filter(|g| g.group == "attitude" || g.group == "gyro_bias")
        .all(|g| g.within_band());
    let summary = json!({
        "runs": settings.runs,
        "seed": settings.seed,
        "duration_s": settings.duration,
        "statistics_from_s": 600.0,
        "sideslip_sigma_m_s": settings.options.sideslip_sigma,
        "rms_error_over_sigma": c.rms_normalized.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<Map<_, _>>(),
        "rms_error_over_sigma_by_component": c.rms_normalized_component.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<Map<_, _>>(),
        "mean_nees": c.nees.iter().map(|g| (g.group.clone(), json!({
            "dof": g.dof,
            "band_95": [g.band.0, g.band.1],
            "within_band": g.within_band(),
            "at": g.mean.iter().map(|(t, m)| json!({"t_s": t, "mean": m})).collect::<Vec<_>>(),
        }))).collect::<Map<_, _>>(),
        "rms_within_0.7_1.4": rms_ok,
        "attitude_and_gyro_nees_within_band": nees_ok,
        "wall_time_s": elapsed,
        "parameters": params_json(&cfg),
    });
    write_file(
        &dir.join("consistency.json"),
        &serde_json::to_string_pretty(&summary).expect("json"),
    )?;
    println!(
        "Monte Carlo: {} runs of {} s, seed {}, {:.1} s wall",
        settings.runs, settings.duration, settings.seed, elapsed
    );
    println!("rms(error/sigma) after 600 s, per group (target 0.7..1.4):");
    for (k, v) in &c.rms_normalized {
        println!("  {k:<12} {v:.3}");
    }
    let times: Vec<String> = nees_times.iter().map(|t| format!("{t:>7.0} s")).collect();
    println!(
        "mean NEES per group at {} (two-sided 95 % band):",
        times.join("")
    );
    for g in &c.nees {
        let means: Vec<String> = g.mean.iter().map(|(_, m)| format!("{m:>9.3}")).collect();
        println!(
            "  {:<12} {}   band {:.3}..{:.3} ({} dof){}",
            g.group,
            means.join(""),
            g.band.0,
            g.band.1,
            g.dof,
            if g.within_band() { "" } else { "  outside" }
        );
    }
    println!(
        "consistency: rms {} / attitude and gyro-bias NEES {}",
        if rms_ok { "ok" } else { "OUT OF RANGE" },
        if nees_ok { "ok" } else { "OUT OF BAND" }
    );
    println!(
        "wrote {} and {}",
        dir.join("runs.csv").display(),
        dir.join("consistency.json").display()
    );
    Ok(())
}

/// The column names of an inputs CSV.
pub const INPUT_COLUMNS: [&str; 10] = [
    "time",
    "dt",
    "imu.gyro_x",
    "imu.gyro_y",
    "imu.gyro_z",
    "imu.accel_x",
    "imu.accel_y",
    "imu.accel_z",
    "log.speed",
    "log.valid",
];

fn simulate(args: &[String]) -> Result<()> {
    let o = Opts::parse(args, &["ideal"])?;
    o.check_known(&["out", "seed", "duration", "rate"])?;
    let dir = out_dir(&o)?;
    let cfg = o.config()?;
    let seed: u64 = o.num("seed", 1)?;
    let duration: f64 = o.num("duration", 1500.0)?;
    let rate: f64 = o.num("rate", 1.0 / cfg.imu_max_step)?;
    if !(duration > 0.0 && rate > 0.0 && duration * rate <= 1e8) {
        return Err("--duration and --rate must be positive (at most 1e8 samples)".into());
    }
    let ideal = o.flag("ideal");
    let (truth, errors, filter_cfg, noise_seed) = if ideal {
        let (truth, fc) = analysis::paper_truth(&cfg, duration);
        (truth, SensorErrors::default(), fc, 0)
    } else {
        let sc = analysis::draw_scenario(&cfg, seed, duration);
        (sc.truth, sc.errors, sc.filter_cfg, sc.noise_seed)
    };
    let n = (duration * rate).round() as usize;
    let mut inputs =
        BufWriter::new(fs::File::create(dir.join("inputs.csv")).map_err(|e| e.to_string())?);
    let mut truth_csv =
        BufWriter::new(fs::File::create(dir.join("truth.csv")).map_err(|e| e.to_string())?);
    let io = |e: std::io::Error| e.to_string();
    writeln!(inputs, "{}", INPUT_COLUMNS.join(",")).map_err(io)?;
    writeln!(truth_csv, "time,latitude,longitude,height,v_north,v_east,v_down,roll,pitch,heading,current_north,current_east").map_err(io)?;
    for s in SensorSim::new(&truth, errors, rate, noise_seed).take(n) {
        writeln!(
            inputs,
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
        .map_err(io)?;
        let t = s.t + s.dt;
        let ts = truth.state(t);
        writeln!(
            truth_csv,
            "{t},{},{},{},{},{},{},{},{},{},{},{}",
            ts.lat,
            ts.lon,
            ts.h,
            ts.v_n[0],
            ts.v_n[1],
            ts.v_n[2],
            ts.euler[0],
            ts.euler[1],
            ts.euler[2],
            ts.current[0],
            ts.current[1]
        )
        .map_err(io)?;
    }
    inputs.flush().map_err(io)?;
    truth_csv.flush().map_err(io)?;
    let scenario = json!({
        "seed": seed,
        "ideal": ideal,
        "duration_s": duration,
        "rate_hz": rate,
        "parameters": params_json(&filter_cfg),
        "injected": {
            "gyro_bias": errors.gyro_bias.as_slice(),
            "accel_bias": errors.accel_bias.as_slice(),
            "gyro_noise_density": errors.gyro_noise,
            "accel_noise_density": errors.accel_noise,
            "log_scale_factor": errors.log_scale_factor,
            "log_bias": errors.log_bias,
            "log_noise": errors.log_noise,
        },
        "initial_misalignment_rad": {
            "roll": filter_cfg.init_roll - truth.state(0.0).euler[0],
            "pitch": filter_cfg.init_pitch - truth.state(0.0).euler[1],
            "heading": emlog_ins_core::earth::wrap_pi(filter_cfg.init_heading - truth.state(0.0).euler[2]),
        },
    });
    write_file(
        &dir.join("scenario.json"),
        &serde_json::to_string_pretty(&scenario).expect("json"),
    )?;
    println!("wrote {n} samples to {}", dir.join("inputs.csv").display());
    Ok(())
}

/// Reads an inputs CSV (columns [`INPUT_COLUMNS`]).
pub fn read_inputs(path: &Path) -> Result<Vec<[f64; 10]>> {
    let f = fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let mut rows = vec![];
    for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(|e| e.to_string())?;
        if i == 0 {
            if line.trim() != INPUT_COLUMNS.join(",") {
                return Err(format!(
                    "{}: header must be {}",
                    path.display(),
                    INPUT_COLUMNS.join(",")
                ));
            }
            continue;
        }
        let mut row = [0.0; 10];
        let mut n = 0;
        for (k, v) in line.split(',').enumerate() {
            if k >= 10 {
                return Err(format!("{}:{}: too many columns", path.display(), i + 1));
            }
            row[k] = v
                .trim()
                .parse()
                .map_err(|_| format!("{}:{}: bad number {v:?}", path.display(), i + 1))?;
            n += 1;
        }
        if n != 10 {
            return Err(format!("{}:{}: expected 10 columns", path.display(), i + 1));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Reads a configuration from a JSON file: an object of parameters, or a scenario.json with
/// a "parameters" object. Unknown names are an error.
pub fn read_params(path: &Path) -> Result<Config> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let obj = v
        .get("parameters")
        .unwrap_or(&v)
        .as_object()
        .ok_or("parameters must be a JSON object")?;
    let mut cfg = Config::default();
    for (k, val) in obj {
        let x = val
            .as_f64()
            .ok_or_else(|| format!("parameter {k} is not a number"))?;
        cfg.set(k, x).map_err(|e| e.to_string())?;
    }
    cfg.validate().map_err(|e| e.to_string())?;
    Ok(cfg)
}

fn replay(args: &[String]) -> Result<()> {
    let o = Opts::parse(args, &[])?;
    o.check_known(&["inputs", "params", "out"])?;
    let rows = read_inputs(Path::new(o.require("inputs")?))?;
    let cfg = read_params(Path::new(o.require("params")?))?;
    let mut filter = Filter::new(&cfg).map_err(|e| e.to_string())?;
    let out = o.require("out")?;
    let mut w =
        BufWriter::new(fs::File::create(out).map_err(|e| format!("cannot create {out}: {e}"))?);
    let io = |e: std::io::Error| e.to_string();
    let names: Vec<&str> = OUTPUTS.iter().map(|o| o.name).collect();
    writeln!(w, "time,{}", names.join(",")).map_err(io)?;
    for r in &rows {
        filter
            .step(
                r[1],
                &[r[2], r[3], r[4]],
                &[r[5], r[6], r[7]],
                r[8],
                r[9] != 0.0,
            )
            .map_err(|e| format!("at t = {}: {e}", r[0]))?;
        let sol = filter.solution();
        let mut line = format!("{}", r[0] + r[1]);
        for spec in OUTPUTS {
            let _ = write!(line, ",{:e}", (spec.get)(&sol));
        }
        writeln!(w, "{line}").map_err(io)?;
    }
    w.flush().map_err(io)?;
    println!("replayed {} samples into {out}", rows.len());
    Ok(())
}
