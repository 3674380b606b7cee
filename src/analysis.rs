//! Analysis: the paper's covariance analysis, estimation percentages, and the Monte Carlo of
//! the full nonlinear filter on simulated sensors with consistency statistics.

use crate::aiding::PositionFix;
use crate::attitude::{euler_from_quat, euler_jacobian};
use crate::config::{Config, ConfigError};
use crate::earth;
use crate::earth::wrap_pi;
use crate::filter::Filter;
use crate::sim::manoeuvre::Manoeuvre;
use crate::sim::rng::Rng;
use crate::sim::{
    draw_fixes, FixSchedule, LogInstallation, Sample, SensorErrors, SensorSim, TrajectorySpec,
    Truth, TruthState, Turn,
};
use crate::solution::{
    quantities_of, Group, NavSolution, QuantitySpec, SigmaSolution, Solution, QUANTITIES,
};
use crate::state::StateGroup;
use crate::state::Q0;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// The state groups of the paper's table, in its order.
const PAPER_GROUP_ORDER: [StateGroup; 5] = [
    StateGroup::GyroBias,
    StateGroup::AccelBias,
    StateGroup::Current,
    StateGroup::Log,
    StateGroup::Attitude,
];

/// The sigma quantities of [`crate::solution::QUANTITIES`], in table order.
pub fn sigma_quantities() -> impl Iterator<Item = &'static QuantitySpec> {
    quantities_of(Group::Sigma)
}

/// The quantities the reports use (`summary.json` keys, the paper's table): the sigmas of the
/// paper's state groups in the paper's order, by short name (`gyro_bias_x`).
pub fn summary_keys() -> Vec<&'static str> {
    PAPER_GROUP_ORDER
        .iter()
        .flat_map(|&g| sigma_quantities().filter(move |q| q.state_group == Some(g)))
        .map(|q| q.short_name())
        .collect()
}

/// Reads a sigma by its short name (`heading` for `sigma.heading`).
pub fn sigma_by_key(s: &SigmaSolution, key: &str) -> Option<f64> {
    let q = sigma_quantities().find(|q| q.short_name() == key)?;
    Some((q.get)(&Solution {
        sigma: *s,
        ..Solution::default()
    }))
}

/// The paper's figures, `(key, time \[s\], percent)`; its text gives "accelerometer bias",
/// "gyro x, y", "sea current" without an axis, so both axes carry the same figure.
pub const PAPER_PERCENT: [(&str, u32, f64); 8] = [
    ("gyro_bias_x", 500, 90.0),
    ("gyro_bias_y", 500, 90.0),
    ("current_north", 500, 50.0),
    ("current_east", 500, 50.0),
    ("accel_bias_x", 500, 33.0),
    ("accel_bias_y", 500, 33.0),
    ("gyro_bias_z", 500, 10.0),
    ("gyro_bias_z", 1200, 50.0),
];

/// Estimation percentage `100·(1 − σ(t)/σ(0))`.
pub fn estimation_percent(sigma0: f64, sigma_t: f64) -> f64 {
    100.0 * (1.0 - sigma_t / sigma0)
}

/// One row of a sigma time series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmaRecord {
    /// Time \[s\].
    pub t: f64,
    /// The filter's sigmas at `t`.
    pub sigma: SigmaSolution,
}

/// The paper's scenario for a configuration: its truth and the filter configuration whose
/// initial velocity is the truth's (speed 4.572 m/s along `init.heading`).
pub fn paper_truth(cfg: &Config, duration: f64) -> (Truth, Config) {
    scenario_truth(cfg, &Manoeuvre::default(), duration)
}

/// The exact truth of a manoeuvre ([`Manoeuvre`]) and the filter configuration whose initial
/// velocity is the truth's (the manoeuvre's speed along `init.heading`).
pub fn scenario_truth(cfg: &Config, manoeuvre: &Manoeuvre, duration: f64) -> (Truth, Config) {
    let spec = TrajectorySpec::with_manoeuvre(cfg, manoeuvre, duration);
    let mut filter_cfg = *cfg;
    filter_cfg.init_v_north = spec.speed * spec.heading0.cos();
    filter_cfg.init_v_east = spec.speed * spec.heading0.sin();
    (Truth::new(spec), filter_cfg)
}

/// The paper's method: the filter's covariance along the exact truth (ideal sensors, the
/// filter started on the truth), recorded every `record_every` seconds from 0 to `duration`.
pub fn covariance_analysis(
    cfg: &Config,
    duration: f64,
    record_every: f64,
) -> Result<Vec<SigmaRecord>, ConfigError> {
    covariance_analysis_with(cfg, &Manoeuvre::default(), duration, record_every)
}

/// [`covariance_analysis`] along the trajectory of a manoeuvre (the paper's at
/// [`Manoeuvre::default`]).
pub fn covariance_analysis_with(
    cfg: &Config,
    manoeuvre: &Manoeuvre,
    duration: f64,
    record_every: f64,
) -> Result<Vec<SigmaRecord>, ConfigError> {
    manoeuvre.validate()?;
    let (truth, filter_cfg) = scenario_truth(cfg, manoeuvre, duration);
    let mut filter = Filter::new(&filter_cfg)?;
    let rate = 1.0 / cfg.imu_max_step;
    let samples = SensorSim::new(&truth, SensorErrors::default(), rate, 0);
    let every = (record_every * rate).round().max(1.0) as u64;
    let total = (duration * rate).round() as u64;
    let mut out = vec![SigmaRecord {
        t: 0.0,
        sigma: filter.solution().sigma,
    }];
    for (k, s) in samples.take(total as usize).enumerate() {
        filter
            .step_strict(&s.step_input())
            .expect("simulated samples are finite");
        if (k as u64 + 1) % every == 0 {
            out.push(SigmaRecord {
                t: (k as u64 + 1) as f64 / rate,
                sigma: filter.solution().sigma,
            });
        }
    }
    Ok(out)
}

/// The record closest to time `t`.
pub fn record_at(records: &[SigmaRecord], t: f64) -> &SigmaRecord {
    records
        .iter()
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
        .expect("non-empty records")
}

// ---------------------------------------------------------------------------------------
// Monte Carlo.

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

/// A Monte Carlo draw of the paper's scenario: the truth (with Markov current and sideslip),
/// the injected sensor errors, and the filter configuration whose initial solution carries a
/// misalignment and velocity error drawn from the initial sigmas.
#[derive(Clone, Debug)]
pub struct McScenario {
    /// The truth.
    pub truth: Truth,
    /// Injected sensor errors.
    pub errors: SensorErrors,
    /// Filter configuration (the INS's initial solution = truth + drawn errors).
    pub filter_cfg: Config,
    /// Seed for the sensor noise.
    pub noise_seed: u64,
    /// The position fixes the filter is given: (time \[s\], fix), sorted by time.
    pub fixes: Vec<(f64, PositionFix)>,
    /// How the simulated log is installed.
    pub log_install: LogInstallation,
    /// Log outages `[start, end)` \[s\] ([`ScenarioOptions::log_outages`]).
    pub log_outages: Vec<(f64, f64)>,
    /// Log faults `(start, end, offset)` ([`ScenarioOptions::log_faults`]).
    pub log_faults: Vec<(f64, f64, f64)>,
    /// Whether the filter is given the lateral readings of a dual-axis log.
    pub use_lateral_log: bool,
}

impl McScenario {
    /// The sensor samples the filter is given: the simulator's, with the scenario's log
    /// outages and faults applied (by the sample's start time).
    pub fn samples(&self, rate: f64) -> impl Iterator<Item = Sample> + '_ {
        SensorSim::new(&self.truth, self.errors, rate, self.noise_seed)
            .with_log_installation(self.log_install)
            .map(move |mut s| {
                if self.log_outages.iter().any(|&(a, b)| s.t >= a && s.t < b) {
                    s.log_valid = false;
                    s.log_lateral_valid = false;
                }
                for &(a, b, offset) in &self.log_faults {
                    if s.t >= a && s.t < b {
                        s.log_speed += offset;
                    }
                }
                s
            })
    }

    /// Whether the log is faulty (a [`ScenarioOptions::log_faults`] window) at `t` \[s\].
    pub fn log_faulty_at(&self, t: f64) -> bool {
        self.log_faults.iter().any(|&(a, b, _)| t >= a && t < b)
    }
}

/// What a Monte Carlo scenario contains beyond the drawn sensor errors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScenarioOptions {
    /// 1σ of a physical white sideslip (lateral speed through water) at the update times
    /// [m/s]; 0 for none.
    pub sideslip_sigma: f64,
    /// Position-fix schedules (none: log only).
    pub fixes: Vec<FixSchedule>,
    /// The trajectory's turns instead of those of `manoeuvre` (none: the manoeuvre's).
    pub turns: Option<Vec<Turn>>,
    /// Lever arm of the simulated log: its sensor's position relative to the IMU, body axes
    /// \[m\] (the filter's own `log.lever_arm_*` are in its configuration: set them to the
    /// same values for a filter that knows the installation).
    pub log_lever_arm: Vector3<f64>,
    /// The trajectory's manoeuvre (default: the paper's).
    pub manoeuvre: Manoeuvre,
    /// The initial heading error of the INS (its initial heading − the true one) \[rad\], forced
    /// instead of drawn from `sigma0.heading` (the other initial errors are drawn as usual, and
    /// the random streams stay those of the unforced scenario); `None`: drawn.
    pub heading_error: Option<f64>,
    /// Log outages: in each `[start, end)` \[s\] the log reading is invalid.
    pub log_outages: Vec<(f64, f64)>,
    /// Log faults: in each `(start, end, offset)` the reading is off by `offset` [m/s] (still
    /// flagged valid): a failed log.
    pub log_faults: Vec<(f64, f64, f64)>,
    /// The forward speed through the water [m/s] instead of the paper's 4.572 m/s (the
    /// filter's initial velocity follows it); `None`: the paper's.
    pub speed: Option<f64>,
    /// The sideslip of the turns: the pivot point's distance ahead of the IMU \[m\]
    /// ([`TrajectorySpec::with_turn_sideslip`]: lateral speed `−pivot_x·ψ̇` at the IMU); 0 for
    /// none.
    pub pivot_x: f64,
    /// A dual-axis simulated log: the 1σ white noise of its lateral reading [m/s]; `None`: a
    /// single-axis log.
    pub lateral_log_noise: Option<f64>,
    /// Whether the filter is given the lateral readings (`log.lateral_valid`); false runs the
    /// single-axis filter on the same samples.
    pub use_lateral_log: bool,
}

/// Seeds the fixes' noise stream from the sensor-noise seed (a stream of their own, so the
/// sensor samples are the same with and without fixes).
fn fix_seed(noise_seed: u64) -> u64 {
    noise_seed ^ 0xF1C5_0F1C_5EED_0001
}

/// Draws one Monte Carlo scenario from `cfg` with `seed`.
pub fn draw_scenario(cfg: &Config, seed: u64, duration: f64) -> McScenario {
    draw_scenario_with(cfg, seed, duration, &ScenarioOptions::default())
}

/// Draws one Monte Carlo scenario from `cfg` with `seed` and explicit options.
pub fn draw_scenario_with(
    cfg: &Config,
    seed: u64,
    duration: f64,
    options: &ScenarioOptions,
) -> McScenario {
    let mut rng = Rng::new(seed);
    let mut spec = TrajectorySpec::with_manoeuvre(cfg, &options.manoeuvre, duration);
    if let Some(turns) = &options.turns {
        spec.turns = turns.clone();
    }
    if let Some(speed) = options.speed {
        spec.speed = speed;
    }
    let spec = spec
        .with_disturbances(
            &mut rng,
            cfg.sigma0_current,
            cfg.current_correlation_distance,
            30.0,
            options.sideslip_sigma,
            cfg.kf_period,
        )
        .with_turn_sideslip(options.pivot_x);
    let truth = Truth::new(spec);
    let errors = SensorErrors::draw(cfg, &mut rng);
    let t0 = truth.state(0.0);
    let mut filter_cfg = *cfg;
    filter_cfg.init_latitude = t0.lat;
    filter_cfg.init_longitude = t0.lon;
    filter_cfg.init_v_north = t0.v_n[0] + cfg.sigma0_velocity * rng.normal();
    filter_cfg.init_v_east = t0.v_n[1] + cfg.sigma0_velocity * rng.normal();
    filter_cfg.init_roll = t0.euler[0] + cfg.sigma0_roll * rng.normal();
    filter_cfg.init_pitch = t0.euler[1] + cfg.sigma0_pitch * rng.normal();
    let heading_draw = cfg.sigma0_heading * rng.normal();
    filter_cfg.init_heading = wrap_pi(t0.euler[2] + options.heading_error.unwrap_or(heading_draw));
    if cfg.sigma0_position > 0.0 {
        // (Drawn only when asked for, so that the default campaigns keep their streams.)
        let rm = earth::meridian_radius(t0.lat) + t0.h;
        let rt_cos = (earth::transverse_radius(t0.lat) + t0.h) * t0.lat.cos();
        filter_cfg.init_latitude += cfg.sigma0_position * rng.normal() / rm;
        filter_cfg.init_longitude = wrap_pi(t0.lon + cfg.sigma0_position * rng.normal() / rt_cos);
    }
    let noise_seed = rng.next_u64();
    let fixes = draw_fixes(&truth, &options.fixes, fix_seed(noise_seed));
    McScenario {
        truth,
        errors,
        filter_cfg,
        noise_seed,
        fixes,
        log_install: LogInstallation {
            lever_arm_b: options.log_lever_arm,
            lateral_noise: options.lateral_log_noise,
        },
        log_outages: options.log_outages.clone(),
        log_faults: options.log_faults.clone(),
        use_lateral_log: options.use_lateral_log,
    }
}

/// Runs one Monte Carlo scenario, recording every `record_every` seconds.
pub fn run_scenario(
    sc: &McScenario,
    duration: f64,
    record_every: f64,
) -> Result<Vec<McRecord>, ConfigError> {
    let cfg = &sc.filter_cfg;
    let mut filter = Filter::new(cfg)?;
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

fn mc_record(filter: &Filter, sc: &McScenario, t: f64) -> McRecord {
    let truth = sc.truth.state(t);
    let sol = filter.solution();
    let q = filter.nav().q_bn;
    let att = euler_from_quat(&q);
    let mut error = [0.0; MC_N];
    let mut sigma = [0.0; MC_N];
    for (k, spec) in sigma_quantities().enumerate() {
        error[k] = error_of(spec.short_name(), &sol, &truth, &sc.errors, &att);
        sigma[k] = (spec.get)(&sol);
    }
    // NEES of each group with its full covariance: the P block of its states, for the
    // attitude J P_qq Jᵀ (J = ∂(roll, pitch, heading)/∂q).
    let p = filter.covariance();
    let j = euler_jacobian(&q);
    let mut nees = [0.0; MC_GROUPS_N];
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
/// record nearest `t` \[s\] (the consistency of one instant; [`consistency`] pools times).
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

/// Consistency of a campaign from `t_from` on.
#[derive(Clone, Debug, PartialEq)]
pub struct Consistency {
    /// Number of runs.
    pub runs: usize,
    /// Time the statistics start \[s\].
    pub t_from: f64,
    /// rms(error/σ) per group ([`mc_groups`] order), over runs, times and components.
    pub rms_normalized: Vec<(String, f64)>,
    /// rms(error/σ) per component ([`mc_components`] order).
    pub rms_normalized_component: Vec<(String, f64)>,
    /// Mean NEES per group ([`mc_groups`] order) at the checked times.
    pub nees: Vec<GroupNees>,
}

/// The mean NEES of one state group over the runs, at the checked times.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupNees {
    /// Group name.
    pub group: String,
    /// Degrees of freedom (the group's size).
    pub dof: usize,
    /// Two-sided 95 % band of the mean NEES over the campaign's runs.
    pub band: (f64, f64),
    /// (time \[s\], mean NEES).
    pub mean: Vec<(f64, f64)>,
}

impl GroupNees {
    /// Whether the mean NEES is inside the band at every checked time.
    pub fn within_band(&self) -> bool {
        self.mean
            .iter()
            .all(|(_, m)| (self.band.0..=self.band.1).contains(m))
    }
}

/// Quantile of χ²(k) at the standard-normal quantile `z` (Wilson–Hilferty).
pub fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Consistency statistics of a campaign from `t_from` \[s\] on; the NEES is checked at
/// `nees_times`.
pub fn consistency(runs: &[Vec<McRecord>], t_from: f64, nees_times: &[f64]) -> Consistency {
    let mut acc = ConsistencyAccumulator::new(t_from, nees_times);
    for run in runs {
        acc.add_run(run);
    }
    acc.finish()
}

/// The sums behind [`consistency`], accumulated run by run in campaign order, so that a
/// campaign too large to hold in memory (its runs read from files one after the other) gets
/// the same statistics, bit for bit, as [`consistency`] of all its runs.
#[derive(Clone, Debug)]
pub struct ConsistencyAccumulator {
    t_from: f64,
    nees_times: Vec<f64>,
    /// Per component: Σ (error/σ)² and the count.
    comp: Vec<(f64, usize)>,
    /// Per group and checked time: Σ NEES over the runs.
    nees_sum: Vec<Vec<f64>>,
    runs: usize,
}

impl ConsistencyAccumulator {
    /// No run yet; statistics from `t_from` \[s\] on, the NEES checked at `nees_times`.
    pub fn new(t_from: f64, nees_times: &[f64]) -> Self {
        ConsistencyAccumulator {
            t_from,
            nees_times: nees_times.to_vec(),
            comp: vec![(0.0, 0); MC_N],
            nees_sum: vec![vec![0.0; nees_times.len()]; MC_GROUPS_N],
            runs: 0,
        }
    }

    /// Adds the records of the next run (in campaign order; at least one record).
    pub fn add_run(&mut self, run: &[McRecord]) {
        for r in run.iter().filter(|r| r.t >= self.t_from - 1e-9) {
            for (k, c) in self.comp.iter_mut().enumerate() {
                if r.sigma[k] > 0.0 {
                    c.0 += (r.error[k] / r.sigma[k]).powi(2);
                    c.1 += 1;
                }
            }
        }
        for (g, sums) in self.nees_sum.iter_mut().enumerate() {
            for (sum, &t) in sums.iter_mut().zip(&self.nees_times) {
                *sum += run
                    .iter()
                    .min_by(|x, y| (x.t - t).abs().total_cmp(&(y.t - t).abs()))
                    .expect("records")
                    .nees[g];
            }
        }
        self.runs += 1;
    }

    /// The number of runs added.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The statistics of the runs added.
    pub fn finish(&self) -> Consistency {
        let comp = &self.comp;
        let rms = |idx: &[usize]| {
            let (s, n) = idx.iter().fold((0.0, 0usize), |acc, &k| {
                (acc.0 + comp[k].0, acc.1 + comp[k].1)
            });
            (s / n.max(1) as f64).sqrt()
        };
        let n = self.runs;
        let groups = mc_groups();
        let nees = groups
            .iter()
            .enumerate()
            .map(|(g, (group, idx))| {
                let mean = self
                    .nees_times
                    .iter()
                    .zip(&self.nees_sum[g])
                    .map(|(&t, &sum)| (t, sum / n as f64))
                    .collect();
                let k = (idx.len() * n) as f64;
                GroupNees {
                    group: group.name().to_string(),
                    dof: idx.len(),
                    band: (
                        chi2_quantile(k, -1.959_964) / n as f64,
                        chi2_quantile(k, 1.959_964) / n as f64,
                    ),
                    mean,
                }
            })
            .collect();
        Consistency {
            runs: n,
            t_from: self.t_from,
            rms_normalized: groups
                .iter()
                .map(|(g, idx)| (g.name().to_string(), rms(idx)))
                .collect(),
            rms_normalized_component: mc_components()
                .iter()
                .enumerate()
                .map(|(k, c)| (c.to_string(), rms(&[k])))
                .collect(),
            nees,
        }
    }
}
