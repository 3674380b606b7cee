//! `paper`: the paper's covariance analysis.

use crate::cli::PaperArgs;
use crate::io::{
    out_dir, params_json, plain, sci, trajectory_json, write_json, write_text, CsvOut,
};
use crate::summary::{self, AtTimes, Percentages, DEFAULT_TITLE, TABLE_TIMES};
use anyhow::{ensure, Result};
use emlog_ins_core::analysis::{
    covariance_analysis_with, record_at, sigma_by_key, sigma_quantities, SigmaRecord,
};
use emlog_ins_core::config::{Config, Quantity, QuaternionBlock};
use emlog_ins_core::sim::manoeuvre::Manoeuvre;
use emlog_ins_core::solution::{QuantityKind, QuantitySpec, SigmaSolution};
use emlog_ins_core::units::{ARCMIN, DEG, DEG_PER_HOUR};
use serde_json::{json, Map, Value};
use std::path::Path;

/// Runs `paper`.
pub fn run(args: &PaperArgs) -> Result<()> {
    let dir = out_dir(&args.out)?;
    let mut cfg = args.config.config()?;
    if args.printed_eq12 {
        cfg.quaternion_block = QuaternionBlock::AsPrinted;
    }
    ensure!(
        args.duration >= 1200.0,
        "--duration must be at least 1200 s (the paper reports 500 s and 1200 s)"
    );
    let manoeuvre = args.config.manoeuvre()?;
    let records = covariance_analysis_with(&cfg, &manoeuvre, args.duration, 1.0)?;
    let ours = estimation(&records);
    let summary = summary_json(&cfg, &manoeuvre, &ours);
    let table = summary::table(DEFAULT_TITLE, &ours);
    let paths = ["summary.json", "sigma.csv", "paper_table.txt"].map(|f| dir.join(f));
    write_json(&paths[0], &summary)?;
    write_sigma_csv(&paths[1], &records)?;
    write_text(&paths[2], &table)?;
    out!("{table}")?;
    outln!(
        "wrote {}, {} and {}",
        paths[0].display(),
        paths[1].display(),
        paths[2].display()
    )?;
    Ok(())
}

/// Our estimation percentages at the table's times, σ(0) the first record's.
fn estimation(records: &[SigmaRecord]) -> AtTimes {
    fn by_key(s: &SigmaSolution, k: &str) -> f64 {
        sigma_by_key(s, k).expect("summary key")
    }
    let s0 = records[0].sigma;
    TABLE_TIMES
        .iter()
        .map(|&t| {
            let r = record_at(records, t as f64);
            (
                t,
                summary::percentages(|k| by_key(&s0, k), |k| by_key(&r.sigma, k)),
            )
        })
        .collect()
}

/// Percentages at times as a JSON object of objects, by time then key.
fn at_times_json(at: &AtTimes) -> Value {
    let obj =
        |m: &Percentages| Value::Object(m.iter().map(|&(k, p)| (k.to_owned(), json!(p))).collect());
    Value::Object(
        at.iter()
            .map(|(t, m)| (t.to_string(), obj(m)))
            .collect::<Map<_, _>>(),
    )
}

/// The summary.json document: our estimation percentages, the paper's, the assumptions.
fn summary_json(cfg: &Config, manoeuvre: &Manoeuvre, ours: &AtTimes) -> Value {
    json!({
        "estimation_percent": at_times_json(ours),
        "paper": at_times_json(&summary::paper_figures()),
        "assumptions": assumptions(cfg, manoeuvre),
    })
}

fn assumptions(cfg: &Config, manoeuvre: &Manoeuvre) -> Value {
    let mut doc = json!({
        "method": "covariance analysis along the exact truth (ideal sensors, filter started on the truth)",
        "latitude_deg": cfg.init_latitude / DEG,
        "longitude_deg": cfg.init_longitude / DEG,
        "initial_heading_deg": cfg.init_heading / DEG,
        "speed_m_s": manoeuvre.speed,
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
    });
    if let Some(trajectory) = trajectory_json(manoeuvre) {
        doc["trajectory"] = trajectory;
    }
    doc
}

/// The display units of sigma.csv's extra columns, after the SI ones: every sigma of a
/// quantity listed here again in its display unit, by `{}` of `sigma / factor`.
const DISPLAY_UNITS: [(Quantity, &str, f64); 2] = [
    (Quantity::Angle, "arcmin", ARCMIN),
    (Quantity::AngularRate, "deg_per_h", DEG_PER_HOUR),
];

/// The sigma.csv column of a quantity in a unit (`sigma_roll_rad`; `/` spelled `_per_`).
fn sigma_column(q: &QuantitySpec, unit: &str) -> String {
    format!("sigma_{}_{}", q.short_name(), unit.replace('/', "_per_"))
}

fn write_sigma_csv(path: &Path, records: &[SigmaRecord]) -> Result<()> {
    let si: Vec<&QuantitySpec> = sigma_quantities().collect();
    let display: Vec<(&QuantitySpec, &str, f64)> = DISPLAY_UNITS
        .iter()
        .flat_map(|&(quantity, unit, factor)| {
            sigma_quantities()
                .filter(move |q| q.kind == QuantityKind::Real(quantity))
                .map(move |q| (q, unit, factor))
        })
        .collect();
    let header = ["t_s".to_owned()]
        .into_iter()
        .chain(si.iter().map(|q| sigma_column(q, q.unit())))
        .chain(display.iter().map(|(q, unit, _)| sigma_column(q, unit)));
    let mut out = CsvOut::create(path, header)?;
    for r in records {
        let sigma = |q: &QuantitySpec| sigma_by_key(&r.sigma, q.short_name()).expect("key");
        let fields = [plain(r.t)]
            .into_iter()
            .chain(si.iter().map(|q| sci(sigma(q))))
            .chain(display.iter().map(|(q, _, f)| plain(sigma(q) / f)));
        out.record(fields)?;
    }
    out.finish()
}
