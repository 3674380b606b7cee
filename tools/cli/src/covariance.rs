//! `covariance`: the paper's covariance analysis along a trajectory, and when its heading
//! sigma reaches a target (the unit of work of `tools/campaign plan`).

use crate::cli::CovarianceArgs;
use crate::io::params_json;
use anyhow::{ensure, Result};
use emlog_ins_core::analysis::{covariance_analysis_with, SigmaRecord};
use emlog_ins_core::sim::manoeuvre::TRAJECTORY_PARAMETERS;
use serde_json::{json, Map, Value};

/// Times at which the heading sigma is reported \[s\] (those within the duration).
const REPORT_TIMES: [f64; 4] = [600.0, 1200.0, 1500.0, 1800.0];

/// The first record time from which the heading sigma stays at or below `target` to the end
/// of the analysis; `None` if the last record is above it.
pub fn time_to_target(records: &[SigmaRecord], target: f64) -> Option<f64> {
    let mut t = None;
    for r in records.iter().rev() {
        if r.sigma.heading <= target {
            t = Some(r.t);
        } else {
            break;
        }
    }
    t
}

/// Runs `covariance`.
pub fn run(args: &CovarianceArgs) -> Result<()> {
    let cfg = args.config.config()?;
    let manoeuvre = args.config.manoeuvre()?;
    ensure!(
        args.duration > 0.0 && args.duration <= 1e6,
        "--duration must be in (0, 1e6] s"
    );
    ensure!(
        args.target_heading_sigma > 0.0 && args.target_heading_sigma.is_finite(),
        "--target-heading-sigma must be positive (rad)"
    );
    let records = covariance_analysis_with(&cfg, &manoeuvre, args.duration, 1.0)?;
    let at: Map<String, Value> = REPORT_TIMES
        .iter()
        .filter(|&&t| t <= args.duration)
        .map(|&t| {
            let r = emlog_ins_core::analysis::record_at(&records, t);
            (format!("{t}"), json!(r.sigma.heading))
        })
        .collect();
    let trajectory: Map<String, Value> = TRAJECTORY_PARAMETERS
        .iter()
        .map(|p| (p.name.to_owned(), json!((p.get)(&manoeuvre))))
        .collect();
    let doc = json!({
        "duration_s": args.duration,
        "target_heading_sigma_rad": args.target_heading_sigma,
        "time_to_target_s": time_to_target(&records, args.target_heading_sigma),
        "heading_sigma_rad_at": at,
        "final_heading_sigma_rad": records.last().expect("records").sigma.heading,
        "heading_sigma_rad_every_10_s": records
            .iter()
            .filter(|r| (r.t / 10.0).fract() == 0.0)
            .map(|r| json!([r.t, r.sigma.heading]))
            .collect::<Vec<_>>(),
        "trajectory": trajectory,
        "parameters": params_json(&cfg),
    });
    outln!("{}", serde_json::to_string_pretty(&doc)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use emlog_ins_core::solution::SigmaSolution;

    fn rec(t: f64, heading: f64) -> SigmaRecord {
        SigmaRecord {
            t,
            sigma: SigmaSolution {
                heading,
                ..SigmaSolution::default()
            },
        }
    }

    #[test]
    fn the_target_time_is_where_the_sigma_stays_below_it() {
        let r = [
            rec(0.0, 5.0),
            rec(1.0, 0.5),
            rec(2.0, 2.0),
            rec(3.0, 0.9),
            rec(4.0, 0.8),
        ];
        assert_eq!(time_to_target(&r, 1.0), Some(3.0));
        assert_eq!(time_to_target(&r, 0.1), None);
        assert_eq!(time_to_target(&r, 10.0), Some(0.0));
    }
}
