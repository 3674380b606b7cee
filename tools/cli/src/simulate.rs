//! `simulate`: simulated inputs, truth and the filter configuration of one scenario.

use crate::cli::SimulateArgs;
use crate::inputs;
use crate::io::{out_dir, params_json, plain, trajectory_json, write_json, CsvOut};
use anyhow::{ensure, Result};
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::analysis::{draw_scenario_with, scenario_truth, ScenarioOptions};
use emlog_ins_core::earth::wrap_pi;
use emlog_ins_core::inputs::FIX_START;
use emlog_ins_core::sim::{draw_fixes, SensorErrors, SensorSim, TruthState};

/// Reads one truth quantity.
type Get = fn(&TruthState) -> f64;

/// truth.csv after its `time` column: name and value of the truth at the end of each sample.
const TRUTH_COLUMNS: [(&str, Get); 11] = [
    ("latitude", |s| s.lat),
    ("longitude", |s| s.lon),
    ("height", |s| s.h),
    ("v_north", |s| s.v_n[0]),
    ("v_east", |s| s.v_n[1]),
    ("v_down", |s| s.v_n[2]),
    ("roll", |s| s.euler[0]),
    ("pitch", |s| s.euler[1]),
    ("heading", |s| s.euler[2]),
    ("current_north", |s| s.current[0]),
    ("current_east", |s| s.current[1]),
];

/// The seed of the fixes' noise with `--ideal` (which has no drawn scenario to seed them).
const IDEAL_FIX_SEED: u64 = 0x1DEA_F1C5;

/// Slack when comparing a fix's time with a step's end \[s\] (as the Monte Carlo's).
const FIX_TIME_SLACK: f64 = 1e-9;

/// Runs `simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let dir = out_dir(&args.out)?;
    let cfg = args.config.config()?;
    let manoeuvre = args.config.manoeuvre()?;
    let (seed, duration) = (args.seed, args.duration);
    let rate = args.rate.unwrap_or(1.0 / cfg.imu_max_step);
    ensure!(
        duration > 0.0 && rate > 0.0 && duration * rate <= 1e8,
        "--duration and --rate must be positive (at most 1e8 samples)"
    );
    let schedules = args.fixes.schedules()?;
    // The fixes are drawn from a stream of their own: the sensor samples do not depend on them.
    let (truth, errors, filter_cfg, noise_seed, fixes) = if args.ideal {
        let (truth, fc) = scenario_truth(&cfg, &manoeuvre, duration);
        let fixes = draw_fixes(&truth, &schedules, IDEAL_FIX_SEED);
        (truth, SensorErrors::default(), fc, 0, fixes)
    } else {
        let options = ScenarioOptions {
            fixes: schedules.clone(),
            manoeuvre,
            ..ScenarioOptions::default()
        };
        let sc = draw_scenario_with(&cfg, seed, duration, &options);
        (sc.truth, sc.errors, sc.filter_cfg, sc.noise_seed, sc.fixes)
    };
    let with_fix = !schedules.is_empty();
    let n = (duration * rate).round() as usize;
    let inputs_csv = dir.join("inputs.csv");
    let header = if with_fix {
        inputs::fix_columns()
    } else {
        inputs::columns()
    };
    let mut inputs_out = CsvOut::create(&inputs_csv, header)?;
    let mut truth_out = CsvOut::create(
        &dir.join("truth.csv"),
        ["time"].into_iter().chain(TRUTH_COLUMNS.map(|(c, _)| c)),
    )?;
    // The fix each row holds: the latest whose time is at or before the end of its step.
    let mut pending = fixes.iter().peekable();
    let mut held: Option<PositionFix> = None;
    let mut fixes_held = 0usize;
    for s in SensorSim::new(&truth, errors, rate, noise_seed).take(n) {
        if with_fix {
            while let Some((_, fix)) = pending.next_if(|(t, _)| *t <= s.t + s.dt + FIX_TIME_SLACK) {
                held = Some(*fix);
                fixes_held += 1;
            }
            let fix = held.unwrap_or(FIX_START);
            let values = inputs::sample_values(&s, Some((&fix, held.is_some())));
            inputs_out.record(inputs::record(s.t, s.dt, &values, true))?;
        } else {
            let values = inputs::sample_values(&s, None);
            inputs_out.record(inputs::record(s.t, s.dt, &values, false))?;
        }
        let t = s.t + s.dt;
        let ts = truth.state(t);
        truth_out.record(
            [plain(t)]
                .into_iter()
                .chain(TRUTH_COLUMNS.map(|(_, get)| plain(get(&ts)))),
        )?;
    }
    inputs_out.finish()?;
    truth_out.finish()?;
    let t0 = truth.state(0.0);
    let mut scenario = serde_json::json!({
        "seed": seed,
        "ideal": args.ideal,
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
            "roll": filter_cfg.init_roll - t0.euler[0],
            "pitch": filter_cfg.init_pitch - t0.euler[1],
            "heading": wrap_pi(filter_cfg.init_heading - t0.euler[2]),
        },
    });
    if let Some(trajectory) = trajectory_json(&manoeuvre) {
        scenario["trajectory"] = trajectory;
    }
    if with_fix {
        scenario["fixes"] = serde_json::json!({
            "schedules": schedules.iter().map(|f| serde_json::json!({
                "start_s": f.start,
                "end_s": f.end,
                "period_s": f.period,
                "sigma_m": f.sigma,
            })).collect::<Vec<_>>(),
            "drawn": fixes.len(),
            "in_inputs": fixes_held,
        });
    }
    write_json(&dir.join("scenario.json"), &scenario)?;
    outln!("wrote {n} samples to {}", inputs_csv.display())?;
    Ok(())
}
