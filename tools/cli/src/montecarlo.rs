//! `montecarlo`: a Monte Carlo campaign of the running filter on a rayon pool.

use crate::cli::MontecarloArgs;
use crate::io::{out_dir, params_json, plain, sci, trajectory_json, write_json, CsvOut};
use anyhow::{ensure, Context, Result};
use emlog_ins_core::analysis::{
    consistency, mc_components, mc_groups, monte_carlo_run, Consistency, McRecord, McSettings,
    ScenarioOptions,
};
use emlog_ins_core::config::{Config, ConfigError};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::path::Path;

/// Statistics start here \[s\].
pub const STATISTICS_FROM: f64 = 600.0;
/// The times of the mean NEES \[s\] (those within the duration).
const NEES_TIMES: [f64; 4] = [600.0, 900.0, 1200.0, 1500.0];
/// The band of rms(error/sigma) per group.
const RMS_BAND: std::ops::RangeInclusive<f64> = 0.7..=1.4;

/// The times of the mean NEES within a campaign of runs of `duration` \[s\].
pub fn nees_times(duration: f64) -> Vec<f64> {
    NEES_TIMES.into_iter().filter(|t| *t <= duration).collect()
}

/// Runs the campaign's runs on `threads` workers; the runs in order, bit for bit the same
/// whatever `threads` (each run depends only on the seed and its index).
pub fn campaign(cfg: &Config, settings: &McSettings, threads: usize) -> Result<Vec<Vec<McRecord>>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("cannot start the worker threads")?;
    let runs: Result<Vec<_>, ConfigError> = pool.install(|| {
        (0..settings.runs)
            .into_par_iter()
            .map(|i| monte_carlo_run(cfg, settings, i))
            .collect()
    });
    Ok(runs?)
}

/// Runs `montecarlo`.
pub fn run(args: &MontecarloArgs) -> Result<()> {
    let dir = out_dir(&args.out)?;
    let cfg = args.heading.apply(args.config.config()?);
    let settings = McSettings {
        runs: args.runs,
        seed: args.seed,
        duration: args.duration,
        record_every: 10.0,
        options: ScenarioOptions {
            sideslip_sigma: args.sideslip,
            fixes: args.fixes.schedules()?,
            manoeuvre: args.config.manoeuvre()?,
            ..ScenarioOptions::default()
        },
    };
    ensure!(settings.runs >= 2, "--runs must be at least 2");
    ensure!(
        settings.duration > STATISTICS_FROM,
        "--duration must exceed 600 s (statistics start at 600 s)"
    );
    let start = std::time::Instant::now();
    let runs = campaign(&cfg, &settings, args.threads())?;
    let elapsed = start.elapsed().as_secs_f64();
    let runs_csv = dir.join("runs.csv");
    write_runs_csv(&runs_csv, &runs)?;
    let nees_times = nees_times(settings.duration);
    let c = consistency(&runs, STATISTICS_FROM, &nees_times);
    let verdict = Verdict::of(&c);
    let consistency_json = dir.join("consistency.json");
    write_json(
        &consistency_json,
        &consistency_doc(&cfg, &settings, &c, verdict, elapsed),
    )?;
    print_report(&settings, &c, verdict, &nees_times, elapsed)?;
    outln!(
        "wrote {} and {}",
        runs_csv.display(),
        consistency_json.display()
    )?;
    Ok(())
}

/// runs.csv: per run and recorded instant, the errors, the sigmas and the NEES per group.
fn write_runs_csv(path: &Path, runs: &[Vec<McRecord>]) -> Result<()> {
    let components = mc_components();
    let header = ["run".to_owned(), "t_s".to_owned()]
        .into_iter()
        .chain(components.iter().map(|c| format!("err_{c}")))
        .chain(components.iter().map(|c| format!("sigma_{c}")))
        .chain(
            mc_groups()
                .into_iter()
                .map(|(g, _)| format!("nees_{}", g.name())),
        );
    let mut out = CsvOut::create(path, header)?;
    for (i, run) in runs.iter().enumerate() {
        for r in run {
            let values = r.error.iter().chain(&r.sigma).chain(&r.nees);
            out.record(
                [i.to_string(), plain(r.t)]
                    .into_iter()
                    .chain(values.map(|&v| sci(v))),
            )?;
        }
    }
    out.finish()
}

/// The campaign's pass/fail criteria.
#[derive(Clone, Copy)]
pub struct Verdict {
    /// rms(error/sigma) of every group within [`RMS_BAND`].
    rms_ok: bool,
    /// The mean NEES of the attitude and gyro-bias groups within their 95 % bands (the
    /// issue's criterion; the other groups are reported).
    nees_ok: bool,
}

impl Verdict {
    /// The verdict on a campaign's statistics.
    pub fn of(c: &Consistency) -> Self {
        Verdict {
            rms_ok: c.rms_normalized.iter().all(|(_, v)| RMS_BAND.contains(v)),
            nees_ok: c
                .nees
                .iter()
                .filter(|g| g.group == "attitude" || g.group == "gyro_bias")
                .all(|g| g.within_band()),
        }
    }
}

/// The statistics of consistency.json (its keys from `rms_error_over_sigma` to
/// `attitude_and_gyro_nees_within_band`), shared with the campaign tools' `consistency`.
pub fn statistics_json(c: &Consistency, verdict: Verdict) -> Map<String, Value> {
    let by_name = |v: &[(String, f64)]| -> Map<String, Value> {
        v.iter().map(|(k, v)| (k.clone(), json!(v))).collect()
    };
    let doc = json!({
        "rms_error_over_sigma": by_name(&c.rms_normalized),
        "rms_error_over_sigma_by_component": by_name(&c.rms_normalized_component),
        "mean_nees": c.nees.iter().map(|g| (g.group.clone(), json!({
            "dof": g.dof,
            "band_95": [g.band.0, g.band.1],
            "within_band": g.within_band(),
            "at": g.mean.iter().map(|(t, m)| json!({"t_s": t, "mean": m})).collect::<Vec<_>>(),
        }))).collect::<Map<_, _>>(),
        "rms_within_0.7_1.4": verdict.rms_ok,
        "attitude_and_gyro_nees_within_band": verdict.nees_ok,
    });
    match doc {
        Value::Object(m) => m,
        _ => unreachable!("an object"),
    }
}

/// consistency.json.
fn consistency_doc(
    cfg: &Config,
    settings: &McSettings,
    c: &Consistency,
    verdict: Verdict,
    elapsed: f64,
) -> Value {
    let mut doc = Map::new();
    doc.insert("runs".into(), json!(settings.runs));
    doc.insert("seed".into(), json!(settings.seed));
    doc.insert("duration_s".into(), json!(settings.duration));
    doc.insert("statistics_from_s".into(), json!(STATISTICS_FROM));
    doc.insert(
        "sideslip_sigma_m_s".into(),
        json!(settings.options.sideslip_sigma),
    );
    doc.extend(statistics_json(c, verdict));
    doc.insert("wall_time_s".into(), json!(elapsed));
    doc.insert("parameters".into(), params_json(cfg));
    let mut doc = Value::Object(doc);
    if let Some(trajectory) = trajectory_json(&settings.options.manoeuvre) {
        doc["trajectory"] = trajectory;
    }
    // (Only with fixes, so that a log-only campaign's file is unchanged.)
    if !settings.options.fixes.is_empty() {
        doc["fix_schedules"] = settings
            .options
            .fixes
            .iter()
            .map(|f| {
                json!({
                    "start_s": f.start,
                    "end_s": f.end,
                    "period_s": f.period,
                    "sigma_m": f.sigma,
                })
            })
            .collect();
    }
    doc
}

fn print_report(
    settings: &McSettings,
    c: &Consistency,
    verdict: Verdict,
    nees_times: &[f64],
    elapsed: f64,
) -> std::io::Result<()> {
    outln!(
        "Monte Carlo: {} runs of {} s, seed {}, {:.1} s wall",
        settings.runs,
        settings.duration,
        settings.seed,
        elapsed
    )?;
    for f in &settings.options.fixes {
        outln!(
            "position fixes every {} s from {} s to {} s, sigma {} m",
            f.period,
            f.start,
            f.end,
            f.sigma
        )?;
    }
    outln!("rms(error/sigma) after 600 s, per group (target 0.7..1.4):")?;
    for (k, v) in &c.rms_normalized {
        outln!("  {k:<12} {v:.3}")?;
    }
    let times: Vec<String> = nees_times.iter().map(|t| format!("{t:>7.0} s")).collect();
    outln!(
        "mean NEES per group at {} (two-sided 95 % band):",
        times.join("")
    )?;
    for g in &c.nees {
        let means: Vec<String> = g.mean.iter().map(|(_, m)| format!("{m:>9.3}")).collect();
        outln!(
            "  {:<12} {}   band {:.3}..{:.3} ({} dof){}",
            g.group,
            means.join(""),
            g.band.0,
            g.band.1,
            g.dof,
            if g.within_band() { "" } else { "  outside" }
        )?;
    }
    outln!(
        "consistency: rms {} / attitude and gyro-bias NEES {}",
        if verdict.rms_ok { "ok" } else { "OUT OF RANGE" },
        if verdict.nees_ok { "ok" } else { "OUT OF BAND" }
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use emlog_ins_core::analysis::monte_carlo;

    #[test]
    fn the_pool_gives_the_sequential_campaign_bit_for_bit_whatever_the_threads() {
        let settings = McSettings {
            runs: 5,
            seed: 11,
            duration: 40.0,
            record_every: 10.0,
            options: ScenarioOptions {
                sideslip_sigma: 0.05,
                ..ScenarioOptions::default()
            },
        };
        let cfg = Config::default();
        let bits = |runs: &[Vec<McRecord>]| -> Vec<u64> {
            let values = runs.iter().flatten().flat_map(|r| {
                [r.t]
                    .into_iter()
                    .chain(r.error)
                    .chain(r.sigma)
                    .chain(r.nees)
            });
            values.map(f64::to_bits).collect()
        };
        let sequential = bits(&monte_carlo(&cfg, &settings).unwrap());
        for threads in [1, 2, 3, 8] {
            let pooled = campaign(&cfg, &settings, threads).unwrap();
            assert_eq!(pooled.len(), settings.runs);
            assert_eq!(bits(&pooled), sequential, "{threads} threads");
        }
    }

    #[test]
    fn an_invalid_configuration_is_an_error() {
        let cfg = Config {
            noise_log: f64::NAN,
            ..Config::default()
        };
        let settings = McSettings {
            runs: 2,
            seed: 1,
            duration: 10.0,
            record_every: 10.0,
            options: ScenarioOptions::default(),
        };
        assert!(campaign(&cfg, &settings, 2).is_err());
    }
}
