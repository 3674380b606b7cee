//! Monte Carlo: the full nonlinear filter run on drawn scenarios, and what each run records
//! (errors, sigmas and the NEES of every state group).

use super::scenario::{draw_scenario_with, McScenario, ScenarioOptions};
use super::sigma_quantities;
use crate::attitude::{euler_from_quat, euler_jacobian};
use crate::config::{Config, ConfigError};
use crate::earth;
use crate::earth::wrap_pi;
use crate::heading::Navigator;
use crate::sim::{SensorErrors, TruthState};
use crate::solution::{Group, NavSolution, Solution, QUANTITIES};
use crate::state::StateGroup;
use crate::state::Q0;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// Number of error components a Monte Carlo run records: one per sigma quantity.
pub const MC_N: usize = count_sigmas();

const fn count_sigmas() -> usize {
    let mut n = 0;
    let mut k = 0;
    while k < QUANTITIES.len() {
        if matches!(QUANTITIES[k].group, Group::Sigma) {
            n += 1;
        }
        k += 1;
    }
    n
}

/// Number of consistency groups: one per state group.
pub const MC_GROUPS_N: usize = StateGroup::ALL.len();

/// The error components a Monte Carlo run records, in order: the sigma quantities' short
/// names.
pub fn mc_components() -> Vec<&'static str> {
    sigma_quantities().map(|q| q.short_name()).collect()
}

/// The consistency groups: each state group with the indices of its components in
/// [`mc_components`] order.
pub fn mc_groups() -> Vec<(StateGroup, Vec<usize>)> {
    StateGroup::ALL
        .iter()
        .map(|&g| {
            let idx = sigma_quantities()
                .enumerate()
                .filter(|(_, q)| q.state_group == Some(g))
                .map(|(k, _)| k)
                .collect();
            (g, idx)
        })
        .collect()
}

/// Monte Carlo settings.
#[derive(Clone, Debug, PartialEq)]
pub struct McSettings {
    /// Number of runs.
    pub runs: usize,
    /// Seed of run 0 (run i uses a seed derived from `seed` and i).
    pub seed: u64,
    /// Simulated duration \[s\].
    pub duration: f64,
    /// Record interval \[s\].
    pub record_every: f64,
    /// What the truth contains beyond the drawn sensor errors.
    pub options: ScenarioOptions,
}

/// One recorded instant of one run: errors (estimate − truth) and the filter's sigmas, in
/// [`mc_components`] order, and the NEES of every state group ([`mc_groups`] order) with the
/// group's full covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McRecord {
    /// Time \[s\].
    pub t: f64,
    /// Errors.
    pub error: [f64; MC_N],
    /// Sigmas.
    pub sigma: [f64; MC_N],
    /// NEES per state group, `eᵀ P_g⁻¹ e`.
    pub nees: [f64; MC_GROUPS_N],
    /// `kf.consecutive_rejections` at `t` (not carried by the command line's chunk files,
    /// which read it back as 0).
    pub consecutive_rejections: u64,
    /// `kf.status` at `t` (not carried by the chunk files either).
    pub status: i32,
}

/// The seed of run `i` of a campaign seeded with `seed`.
pub fn run_seed(seed: u64, i: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(i as u64 * 0xD1B5_4A32_D192_ED03 + 1)
}

/// Runs one Monte Carlo scenario, recording every `record_every` seconds.
pub fn run_scenario(
    sc: &McScenario,
    duration: f64,
    record_every: f64,
) -> Result<Vec<McRecord>, ConfigError> {
    let cfg = &sc.filter_cfg;
    let mut filter = Navigator::new(cfg)?;
    let rate = 1.0 / cfg.imu_max_step;
    let every = (record_every * rate).round().max(1.0) as u64;
    let total = (duration * rate).round() as u64;
    let sim = sc.samples(rate);
    let mut out = Vec::with_capacity((total / every) as usize + 1);
    out.push(mc_record(&filter, sc, 0.0));
    let mut fixes = sc.fixes.iter().peekable();
    for (k, s) in sim.take(total as usize).enumerate() {
        let x = s.step_input().with_lateral(
            s.log_speed_lateral,
            s.log_lateral_valid && sc.use_lateral_log,
        );
        filter
            .step_strict(&x)
            .expect("simulated samples are finite");
        // A fix is applied at the end of the step that reaches its time.
        while let Some((_, fix)) = fixes.next_if(|(t, _)| *t <= s.t + s.dt + 1e-9) {
            filter.fix(fix).expect("simulated fixes are valid");
        }
        let n = k as u64 + 1;
        if n % every == 0 {
            out.push(mc_record(&filter, sc, n as f64 / rate));
        }
    }
    Ok(out)
}

/// The error (estimate − truth) of the quantity that the sigma `key` bounds.
fn error_of(
    key: &str,
    sol: &Solution,
    truth: &TruthState,
    e: &SensorErrors,
    att: &Vector3<f64>,
) -> f64 {
    let (n, est) = (&sol.nav, &sol.est);
    match key {
        "v_north" => n.v_north - truth.v_n[0],
        "v_east" => n.v_east - truth.v_n[1],
        "roll" => wrap_pi(att[0] - truth.euler[0]),
        "pitch" => wrap_pi(att[1] - truth.euler[1]),
        "heading" => wrap_pi(att[2] - truth.euler[2]),
        "accel_bias_x" => est.accel_bias_x - e.accel_bias[0],
        "accel_bias_y" => est.accel_bias_y - e.accel_bias[1],
        "gyro_bias_x" => est.gyro_bias_x - e.gyro_bias[0],
        "gyro_bias_y" => est.gyro_bias_y - e.gyro_bias[1],
        "gyro_bias_z" => est.gyro_bias_z - e.gyro_bias[2],
        "log_scale_factor" => est.log_scale_factor - e.log_scale_factor,
        "log_bias" => est.log_bias - e.log_bias,
        "current_north" => est.current_north - truth.current[0],
        "current_east" => est.current_east - truth.current[1],
        "position_north" => position_error(n, truth)[0],
        "position_east" => position_error(n, truth)[1],
        "position_horizontal" => position_error(n, truth).norm(),
        _ => panic!("no Monte Carlo error is defined for sigma.{key}"),
    }
}

/// The INS position error (computed − true) north and east \[m\] (the states' definition,
/// [`crate::state::PN`]).
pub fn position_error(n: &NavSolution, truth: &TruthState) -> Vector2<f64> {
    let rm = earth::meridian_radius(truth.lat) + truth.h;
    let rt_cos = (earth::transverse_radius(truth.lat) + truth.h) * truth.lat.cos();
    Vector2::new(
        (n.latitude - truth.lat) * rm,
        wrap_pi(n.longitude - truth.lon) * rt_cos,
    )
}

fn mc_record(nav: &Navigator, sc: &McScenario, t: f64) -> McRecord {
    let truth = sc.truth.state(t);
    let sol = nav.solution();
    let single = nav.single();
    let att = match single {
        Some(f) => euler_from_quat(&f.nav().q_bn),
        None => Vector3::new(sol.nav.roll, sol.nav.pitch, sol.nav.heading),
    };
    let mut error = [0.0; MC_N];
    let mut sigma = [0.0; MC_N];
    for (k, spec) in sigma_quantities().enumerate() {
        error[k] = error_of(spec.short_name(), &sol, &truth, &sc.errors, &att);
        sigma[k] = (spec.get)(&sol);
    }
    let mut nees = [0.0; MC_GROUPS_N];
    let Some(filter) = single else {
        // A mixture has no single error-state covariance: the NEES of its sigmas (the groups'
        // correlations left out).
        for (g, (_, idx)) in mc_groups().into_iter().enumerate() {
            nees[g] = idx.iter().map(|&i| (error[i] / sigma[i]).powi(2)).sum();
        }
        return McRecord {
            t,
            error,
            sigma,
            nees,
            consecutive_rejections: sol.kf.consecutive_rejections,
            status: sol.kf.status,
        };
    };
    // NEES of each group with its full covariance: the P block of its states, for the
    // attitude J P_qq Jᵀ (J = ∂(roll, pitch, heading)/∂q).
    let q = filter.nav().q_bn;
    let p = filter.covariance();
    let j = euler_jacobian(&q);
    for (g, (group, idx)) in mc_groups().into_iter().enumerate() {
        let states: Vec<usize> = group.states().collect();
        let block = |a: usize, b: usize| p[(states[a], states[b])];
        nees[g] = match (group, idx.len()) {
            (StateGroup::Attitude, _) => {
                let p_att: Matrix3<f64> = j * p.fixed_view::<4, 4>(Q0, Q0) * j.transpose();
                nees_of(p_att, Vector3::from_fn(|i, _| error[idx[i]]))
            }
            (_, 2) => nees_of(
                Matrix2::from_fn(block),
                Vector2::from_fn(|i, _| error[idx[i]]),
            ),
            (_, 3) => nees_of(
                Matrix3::from_fn(block),
                Vector3::from_fn(|i, _| error[idx[i]]),
            ),
            (_, k) => panic!("no NEES for a group of {k} components"),
        };
    }
    McRecord {
        t,
        error,
        sigma,
        nees,
        consecutive_rejections: sol.kf.consecutive_rejections,
        status: sol.kf.status,
    }
}

/// `eᵀ M⁻¹ e`, NaN if `M` is singular.
fn nees_of<const D: usize>(m: nalgebra::SMatrix<f64, D, D>, e: nalgebra::SVector<f64, D>) -> f64
where
    nalgebra::Const<D>: nalgebra::ToTypenum,
{
    m.try_inverse()
        .map_or(f64::NAN, |inv| (e.transpose() * inv * e)[(0, 0)])
}

/// Run `i` of a Monte Carlo campaign: its scenario drawn with [`run_seed`]`(settings.seed, i)`
/// and its records. A run depends only on `(cfg, settings, i)`, so the runs of a campaign
/// can be computed in any order, on any number of threads.
pub fn monte_carlo_run(
    cfg: &Config,
    settings: &McSettings,
    i: usize,
) -> Result<Vec<McRecord>, ConfigError> {
    cfg.validate()?;
    settings.options.manoeuvre.validate()?;
    let sc = draw_scenario_with(
        cfg,
        run_seed(settings.seed, i),
        settings.duration,
        &settings.options,
    );
    run_scenario(&sc, settings.duration, settings.record_every)
}

/// Runs a Monte Carlo campaign one run after the other; returns the records of each run.
/// (`emlog-ins-tools montecarlo` runs the same [`monte_carlo_run`]s on a thread pool.)
pub fn monte_carlo(cfg: &Config, settings: &McSettings) -> Result<Vec<Vec<McRecord>>, ConfigError> {
    cfg.validate()?;
    (0..settings.runs)
        .map(|i| monte_carlo_run(cfg, settings, i))
        .collect()
}

/// rms(error/σ) of Monte Carlo component `k` ([`mc_components`] order) over the runs at the
/// record nearest `t` \[s\] (the consistency of one instant; [`consistency`](super::consistency)
/// pools times).
pub fn rms_normalized_at(runs: &[Vec<McRecord>], k: usize, t: f64) -> f64 {
    let (sum, n) = runs
        .iter()
        .filter_map(|run| {
            run.iter()
                .min_by(|x, y| (x.t - t).abs().total_cmp(&(y.t - t).abs()))
        })
        .filter(|r| r.sigma[k] > 0.0)
        .fold((0.0, 0usize), |(s, n), r| {
            (s + (r.error[k] / r.sigma[k]).powi(2), n + 1)
        });
    (sum / n.max(1) as f64).sqrt()
}
