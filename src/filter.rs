//! The navigation filter: strapdown INS + 15-state indirect-feedback Kalman filter, fed IMU
//! samples and log readings, asked for its [`Solution`].
//!
//! # Schedule
//!
//! Time runs from 0 at construction. The covariance is propagated on a grid of
//! `kf.period / n` with `n = ⌈kf.period / 1 s⌉` (so the grid step is at most 1 s); the log
//! update runs at every `kf.period`, i.e. on every n-th grid point, when the log reading given
//! with the step that reaches it is valid. [`Filter::step`] splits its `dt` into mechanization
//! sub-steps of at most `imu.max_step` and ends a sub-step exactly on every grid point, so the
//! same held inputs give the same filter whatever the caller's step size.
//!
//! # Feedback
//!
//! After each update the estimated errors are fed back — `V ← V − δV`, `Q ← (Q − δq)/|Q − δq|`,
//! sensor, log and current estimates `+=` their residuals — and the error state is reset to
//! zero. The covariance is kept (the reset removes the estimate, not the uncertainty), with its
//! quaternion rows and columns projected onto the tangent space of the new `Q`.

use crate::aiding::{log_measurement, LogEstimates};
use crate::attitude::{euler_and_jacobian, quat_from_euler, quat_from_euler_jacobian};
use crate::config::{Config, ConfigError, QuaternionBlock, PARAMETERS};
use crate::error_model::{self, Mat15, Nominal};
use crate::kalman;
use crate::state::{BAX, BAY, BGX, BGY, BGZ, CE, CN, LB, N, Q0, SF, VE, VN};
use crate::strapdown::{self, LatitudeMemo, NavState};
use nalgebra::{Matrix4, Vector2, Vector3, Vector4};
use std::fmt;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};

/// The filter's running estimates of the sensor errors and the current (measured = true +
/// error; for the log, measured = (1 + scale factor)·true + bias).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorEstimates {
    /// Accelerometer bias, body x and y [m/s²].
    pub accel_bias: Vector2<f64>,
    /// Gyro bias, body x, y, z [rad/s].
    pub gyro_bias: Vector3<f64>,
    /// Log scale-factor error [-].
    pub log_scale_factor: f64,
    /// Log bias [m/s].
    pub log_bias: f64,
    /// Sea current, the water's velocity over ground, north and east [m/s].
    pub current: Vector2<f64>,
}

/// Navigation outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NavSolution {
    /// Latitude \[rad\].
    pub latitude: f64,
    /// Longitude \[rad\].
    pub longitude: f64,
    /// Height \[m\].
    pub height: f64,
    /// North velocity [m/s].
    pub v_north: f64,
    /// East velocity [m/s].
    pub v_east: f64,
    /// Down velocity [m/s].
    pub v_down: f64,
    /// Roll \[rad\].
    pub roll: f64,
    /// Pitch \[rad\].
    pub pitch: f64,
    /// Heading \[rad\], in (−π, π].
    pub heading: f64,
    /// Body-to-NED quaternion `[q0, q1, q2, q3]`.
    pub q: [f64; 4],
}

/// Estimated sensor errors and current (see [`SensorEstimates`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimateSolution {
    /// Accelerometer bias x [m/s²].
    pub accel_bias_x: f64,
    /// Accelerometer bias y [m/s²].
    pub accel_bias_y: f64,
    /// Gyro bias x [rad/s].
    pub gyro_bias_x: f64,
    /// Gyro bias y [rad/s].
    pub gyro_bias_y: f64,
    /// Gyro bias z [rad/s].
    pub gyro_bias_z: f64,
    /// Log scale-factor error [-].
    pub log_scale_factor: f64,
    /// Log bias [m/s].
    pub log_bias: f64,
    /// Current north [m/s].
    pub current_north: f64,
    /// Current east [m/s].
    pub current_east: f64,
}

/// The filter's 1σ of each error (same units as the estimates; attitude in rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SigmaSolution {
    /// North velocity error [m/s].
    pub v_north: f64,
    /// East velocity error [m/s].
    pub v_east: f64,
    /// Roll error \[rad\].
    pub roll: f64,
    /// Pitch error \[rad\].
    pub pitch: f64,
    /// Heading error \[rad\].
    pub heading: f64,
    /// Accelerometer bias x [m/s²].
    pub accel_bias_x: f64,
    /// Accelerometer bias y [m/s²].
    pub accel_bias_y: f64,
    /// Gyro bias x [rad/s].
    pub gyro_bias_x: f64,
    /// Gyro bias y [rad/s].
    pub gyro_bias_y: f64,
    /// Gyro bias z [rad/s].
    pub gyro_bias_z: f64,
    /// Log scale factor [-].
    pub log_scale_factor: f64,
    /// Log bias [m/s].
    pub log_bias: f64,
    /// Current north [m/s].
    pub current_north: f64,
    /// Current east [m/s].
    pub current_east: f64,
}

/// `kf.status`: normal operation (aligning, or aligned), last update applied.
pub const KF_STATUS_NORMAL: i32 = 0;
/// `kf.status`: coasting: the log was invalid at the last scheduled update.
pub const KF_STATUS_COASTING: i32 = 1;
/// `kf.status`: the last update was rejected by the innovation gate.
pub const KF_STATUS_REJECTED: i32 = 2;
/// `kf.status`: the last update was accepted after `kf.max_rejections` rejections in a row,
/// once the recovery rule had re-inflated the log-bias and current variances to their
/// initial values.
pub const KF_STATUS_INFLATED: i32 = 3;
/// `kf.status`: the covariance was found not positive semi-definite (or not finite) since the
/// last scheduled update and was repaired.
pub const KF_STATUS_REPAIRED: i32 = 4;

/// Kalman-filter counters and the last innovation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KfSolution {
    /// Number of log updates applied (including inflated ones).
    pub updates: u64,
    /// Number of updates rejected by the gate.
    pub rejected: u64,
    /// Consecutive rejections so far.
    pub consecutive_rejections: u64,
    /// Number of covariance repairs.
    pub repairs: u64,
    /// Status code, `KF_STATUS_*`.
    pub status: i32,
    /// Last innovation, north [m/s].
    pub innovation_north: f64,
    /// Last innovation, east [m/s].
    pub innovation_east: f64,
    /// Last normalised innovation squared [-].
    pub nis: f64,
}

/// Everything the filter reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Solution {
    /// Time since the filter started \[s\].
    pub time: f64,
    /// Navigation solution.
    pub nav: NavSolution,
    /// Sensor-error and current estimates.
    pub est: EstimateSolution,
    /// 1σ of the errors.
    pub sigma: SigmaSolution,
    /// Kalman-filter status.
    pub kf: KfSolution,
}

/// A sample the filter refuses; the filter is left exactly as it was.
#[derive(Clone, Debug, PartialEq)]
pub enum InputError {
    /// The step is not in (0, [`MAX_CALL_STEP`]] seconds.
    BadStep(f64),
    /// The step would take the solution out of its valid domain: a non-finite value, or a
    /// latitude beyond ±[`MAX_LATITUDE`] (the NED mechanization is singular at the poles).
    Diverged {
        /// What left the domain.
        what: &'static str,
    },
    /// A named input is NaN or infinite.
    NotFinite {
        /// The input's name (`imu.gyro_x`, ..., `log.speed`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A named input is beyond its physical range (`imu.max_gyro`, `imu.max_accel`,
    /// `log.max_speed`).
    OutOfRange {
        /// The input's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The limit on its magnitude.
        limit: f64,
    },
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::Diverged { what } => write!(
                f,
                "the step would take the {what} out of its valid domain (non-finite, or latitude beyond ±{:.1}°); refused",
                MAX_LATITUDE.to_degrees()
            ),
            InputError::BadStep(dt) => {
                write!(f, "step size {dt} s is not in (0, {MAX_CALL_STEP}] s")
            }
            InputError::NotFinite { name, value } => {
                write!(f, "input {name} = {value} is not finite")
            }
            InputError::OutOfRange { name, value, limit } => {
                write!(
                    f,
                    "input {name} = {value} is beyond the plausible range of ±{limit}"
                )
            }
        }
    }
}

impl std::error::Error for InputError {}

/// The longest step one call of [`Filter::step`] accepts \[s\]: one hour (180,000 sub-steps at
/// 50 Hz). A longer `dt` is almost surely a unit or time-base error, and would keep the caller
/// busy for a long time.
pub const MAX_CALL_STEP: f64 = 3600.0;

/// The largest latitude magnitude the mechanization accepts \[rad\] (89.5°): beyond it the
/// transport rate's tan L and 1/cos L blow up.
pub const MAX_LATITUDE: f64 = 89.5 * std::f64::consts::PI / 180.0;

/// The input names, in the order of [`Filter::step`]'s arguments.
pub const INPUT_NAMES: [&str; 7] = [
    "imu.gyro_x",
    "imu.gyro_y",
    "imu.gyro_z",
    "imu.accel_x",
    "imu.accel_y",
    "imu.accel_z",
    "log.speed",
];

/// What changes between grid points ([`Filter::interval_state`]): navigation state, time
/// since the grid point, ∫f dt, ∫ω dt, ∫log dt and valid-log time.
type IntervalState = (NavState, f64, Vector3<f64>, Vector3<f64>, f64, f64);

/// One mechanization sub-step of `nav`: the reference scheme, or the optimised one with the
/// filter's latitude memo.
#[inline(always)]
fn mechanize(
    reference: bool,
    memo: &mut LatitudeMemo,
    nav: &mut NavState,
    h: f64,
    w: &Vector3<f64>,
    f: &Vector3<f64>,
) {
    if reference {
        strapdown::step_reference(nav, h, w, f);
    } else {
        strapdown::step_cached(nav, memo, h, w, f);
    }
}

/// One call's inputs, as [`Filter::step`] received them, passed between its stages.
#[derive(Clone, Copy)]
struct StepInput<'a> {
    dt: f64,
    gyro: &'a [f64; 3],
    accel: &'a [f64; 3],
    log_speed: f64,
    log_valid: bool,
}

impl<'a> StepInput<'a> {
    /// `(dt, gyro, accel, log_speed, log_valid)`.
    #[inline(always)]
    fn parts(self) -> (f64, &'a [f64; 3], &'a [f64; 3], f64, bool) {
        (
            self.dt,
            self.gyro,
            self.accel,
            self.log_speed,
            self.log_valid,
        )
    }
}

/// The E.M.-log-aided strapdown INS with its 15-state Kalman filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Filter {
    cfg: Config,
    nav: NavState,
    est: SensorEstimates,
    p: Mat15,
    /// Completed grid points since start.
    grid_index: u64,
    /// Grid points per Kalman update.
    grid_per_update: u64,
    /// Grid step \[s\].
    grid_dt: f64,
    /// Time since the last grid point \[s\].
    acc_dt: f64,
    /// ∫ compensated f^b dt since the last grid point [m/s].
    acc_f: Vector3<f64>,
    /// ∫ compensated ω_ib^b dt since the last grid point \[rad\].
    acc_w: Vector3<f64>,
    /// Low-pass-filtered raw log reading [m/s] (time constant `log.smoothing_time`), fed with
    /// the mean reading of each update interval whose update was accepted; NaN until then.
    log_smoothed: f64,
    /// ∫ log reading dt over the valid samples of the current update interval \[m\].
    log_sum: f64,
    /// Valid-log time in the current update interval \[s\].
    log_time: f64,
    kf: KfSolution,
    /// sin/cos memo of the mechanization (a pure cache, not serialised).
    memo: LatitudeMemo,
    /// Use the straightforward reference computations (tests of the optimised path).
    reference: bool,
    /// Run the baseline instruction set even where AVX2 is available (tests that the two
    /// builds of the step give the same bits).
    portable: bool,
}

impl Filter {
    /// A filter that runs the straightforward reference computations
    /// ([`strapdown::step_reference`], dense [`error_model::discretize`] and
    /// [`kalman::propagate`]) instead of the optimised ones: the yardstick of
    /// `tests/optimised.rs`. Not serialised: a decoded filter is always the optimised one.
    pub fn new_reference(cfg: &Config) -> Result<Self, ConfigError> {
        let mut f = Filter::new(cfg)?;
        f.reference = true;
        Ok(f)
    }

    /// This filter, made to run its step with the baseline instruction set only, even on a
    /// CPU with AVX2 (see [`Filter::step`]): the yardstick of the test that both give the
    /// same bits. Not serialised.
    pub fn with_portable_code(mut self) -> Self {
        self.portable = true;
        self
    }

    /// Builds a filter from a configuration, after validating it.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let euler = Vector3::new(cfg.init_roll, cfg.init_pitch, cfg.init_heading);
        let q_bn = quat_from_euler(&euler);
        let nav = NavState {
            lat: cfg.init_latitude,
            lon: cfg.init_longitude,
            h: cfg.init_height,
            v_n: Vector3::new(cfg.init_v_north, cfg.init_v_east, 0.0),
            q_bn,
        };
        let mut p = Mat15::zeros();
        for k in [VN, VE] {
            p[(k, k)] = cfg.sigma0_velocity.powi(2);
        }
        let jq = quat_from_euler_jacobian(&euler);
        let att = nalgebra::Matrix3::from_diagonal(&Vector3::new(
            cfg.sigma0_roll.powi(2),
            cfg.sigma0_pitch.powi(2),
            cfg.sigma0_heading.powi(2),
        ));
        p.fixed_view_mut::<4, 4>(Q0, Q0)
            .copy_from(&(jq * att * jq.transpose()));
        for k in [BAX, BAY] {
            p[(k, k)] = cfg.sigma0_accel_bias.powi(2);
        }
        for k in [BGX, BGY, BGZ] {
            p[(k, k)] = cfg.sigma0_gyro_bias.powi(2);
        }
        p[(SF, SF)] = cfg.sigma0_log_scale_factor.powi(2);
        p[(LB, LB)] = cfg.sigma0_log_bias.powi(2);
        for k in [CN, CE] {
            p[(k, k)] = cfg.sigma0_current.powi(2);
        }
        kalman::symmetrize(&mut p);
        let grid_per_update = (cfg.kf_period - 1e-9).ceil().max(1.0) as u64;
        Ok(Filter {
            cfg: *cfg,
            nav,
            est: SensorEstimates {
                accel_bias: Vector2::zeros(),
                gyro_bias: Vector3::zeros(),
                log_scale_factor: 0.0,
                log_bias: 0.0,
                current: Vector2::zeros(),
            },
            p,
            grid_index: 0,
            grid_per_update,
            grid_dt: cfg.kf_period / grid_per_update as f64,
            acc_dt: 0.0,
            acc_f: Vector3::zeros(),
            acc_w: Vector3::zeros(),
            log_smoothed: f64::NAN,
            log_sum: 0.0,
            log_time: 0.0,
            kf: KfSolution::default(),
            memo: LatitudeMemo::default(),
            reference: false,
            portable: false,
        })
    }

    /// The configuration the filter was built with.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Time since start \[s\].
    pub fn time(&self) -> f64 {
        self.grid_index as f64 * self.grid_dt + self.acc_dt
    }

    /// The INS navigation state.
    pub fn nav(&self) -> &NavState {
        &self.nav
    }

    /// The sensor-error and current estimates.
    pub fn estimates(&self) -> &SensorEstimates {
        &self.est
    }

    /// The 15×15 error covariance (state order of [`crate::state`]).
    pub fn covariance(&self) -> &Mat15 {
        &self.p
    }

    /// Advances the filter by `dt` \[s\] with the body rate `gyro` = ω_ib^b [rad/s] and specific
    /// force `accel` = f^b [m/s²] held over the step, and the log reading `log_speed` [m/s]
    /// (forward speed through water), used by a Kalman update that falls in the step when
    /// `log_valid`.
    ///
    /// A step is a transaction: a `dt` outside (0, [`MAX_CALL_STEP`]], a non-finite or
    /// implausible sample ([`check_inputs`]), or a result outside the valid domain
    /// ([`InputError::Diverged`]) is rejected and leaves the filter exactly as it was; so does
    /// a panic inside the step (restored, then resumed), so a caller that catches it keeps
    /// a usable filter.
    pub fn step(
        &mut self,
        dt: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
        log_speed: f64,
        log_valid: bool,
    ) -> Result<(), InputError> {
        let x = StepInput {
            dt,
            gyro,
            accel,
            log_speed,
            log_valid,
        };
        #[cfg(target_arch = "x86_64")]
        if !self.portable && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.step_avx2(x) };
        }
        self.step_portable(x)
    }

    /// [`Filter::step`] compiled for AVX2 (its 3-operand forms and wider registers), without
    /// FMA: the same IEEE operations in the same order, hence the same bits
    /// (`tests/optimised.rs`), only fewer instructions.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(&mut self, x: StepInput<'_>) -> Result<(), InputError> {
        self.step_portable(x)
    }

    /// The step, for any instruction set (inlined into [`Filter::step`] and its AVX2 build).
    #[inline(always)]
    fn step_portable(&mut self, x: StepInput<'_>) -> Result<(), InputError> {
        let (dt, gyro, accel, log_speed, _) = x.parts();
        if !inputs_plausible(dt, gyro, accel, log_speed, &self.cfg) {
            check_inputs(dt, gyro, accel, log_speed, &self.cfg)?;
        }
        let reaches_grid = self.acc_dt + dt >= self.grid_dt * (1.0 - 1e-9);
        // The common case, with only the navigation state to commit: the conditions under which
        // `advance` makes exactly one sub-step, of `dt`, that does not reach the grid point.
        let tol = 1e-9 * self.grid_dt.min(self.cfg.imu_max_step);
        let h = dt.min(self.cfg.imu_max_step);
        if !reaches_grid && dt > tol && dt - h <= tol && h < (self.grid_dt - self.acc_dt) - tol {
            return self.step_inside_interval(x);
        }
        // A step is a transaction: if its result leaves the valid domain, or if it panics, the
        // filter is put back as it was. Only the mechanization's part changes between grid
        // points, so a full copy is needed only when the step reaches one (every ~1 s).
        let full_backup = reaches_grid.then(|| self.clone());
        let interval_backup = self.interval_state();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            self.advance(x);
            self.check_domain(reaches_grid)
        }));
        if !matches!(outcome, Ok(Ok(()))) {
            match full_backup {
                Some(b) => *self = b,
                None => self.set_interval_state(interval_backup),
            }
        }
        match outcome {
            Ok(r) => r,
            Err(panic) => resume_unwind(panic),
        }
    }

    /// [`Filter::step`] for a step of at most `imu.max_step` that ends before the next grid
    /// point: one mechanization step, committed only if its result is in the valid domain.
    #[inline(always)]
    fn step_inside_interval(&mut self, x: StepInput<'_>) -> Result<(), InputError> {
        let (dt, gyro, accel, log_speed, log_valid) = x.parts();
        let (w, f) = self.compensate(gyro, accel);
        let mut nav = self.nav;
        mechanize(self.reference, &mut self.memo, &mut nav, dt, &w, &f);
        if !nav_in_domain(&nav) {
            return Err(InputError::Diverged {
                what: "navigation solution",
            });
        }
        self.nav = nav;
        self.accumulate(dt, &w, &f, log_speed, log_valid);
        Ok(())
    }

    /// What changes between grid points: the navigation state and the interval's sums.
    #[inline(always)]
    fn interval_state(&self) -> IntervalState {
        (
            self.nav,
            self.acc_dt,
            self.acc_f,
            self.acc_w,
            self.log_sum,
            self.log_time,
        )
    }

    /// Puts back what [`Filter::interval_state`] saved.
    #[inline(always)]
    fn set_interval_state(&mut self, s: IntervalState) {
        (
            self.nav,
            self.acc_dt,
            self.acc_f,
            self.acc_w,
            self.log_sum,
            self.log_time,
        ) = s;
    }

    /// A sample compensated with the estimated sensor biases: `(ω_ib^b, f^b)`.
    #[inline(always)]
    fn compensate(&self, gyro: &[f64; 3], accel: &[f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
        let ba = &self.est.accel_bias;
        (
            Vector3::from_row_slice(gyro) - self.est.gyro_bias,
            Vector3::from_row_slice(accel) - Vector3::new(ba[0], ba[1], 0.0),
        )
    }

    /// Adds a sub-step of `h` \[s\] to the interval's sums (time, ∫f dt, ∫ω dt, log).
    #[inline(always)]
    fn accumulate(
        &mut self,
        h: f64,
        w: &Vector3<f64>,
        f: &Vector3<f64>,
        log_speed: f64,
        log_valid: bool,
    ) {
        self.acc_dt += h;
        self.acc_f += f * h;
        self.acc_w += w * h;
        if log_valid {
            self.log_sum += log_speed * h;
            self.log_time += h;
        }
    }

    /// Whether the state after a step is inside the valid domain (the covariance and the
    /// estimates are checked only when a grid point was passed: they change only there).
    fn check_domain(&self, grid_passed: bool) -> Result<(), InputError> {
        if !nav_in_domain(&self.nav) {
            return Err(InputError::Diverged {
                what: "navigation solution",
            });
        }
        if grid_passed {
            let e = &self.est;
            let est_ok = e
                .accel_bias
                .iter()
                .chain(e.gyro_bias.iter())
                .chain(e.current.iter())
                .all(|v| v.is_finite())
                && e.log_scale_factor > -1.0
                && e.log_bias.is_finite()
                && self.log_smoothed.is_finite() | self.log_smoothed.is_nan()
                && self.kf.nis.is_finite();
            if !est_ok {
                return Err(InputError::Diverged { what: "estimates" });
            }
            if !(0..N).all(|k| self.p[(k, k)].is_finite()) {
                return Err(InputError::Diverged { what: "covariance" });
            }
        }
        Ok(())
    }

    /// The step itself (inputs already checked).
    fn advance(&mut self, x: StepInput<'_>) {
        let (dt, gyro, accel, log_speed, log_valid) = x.parts();
        let max_step = self.cfg.imu_max_step;
        let tol = 1e-9 * self.grid_dt.min(max_step);
        let mut remaining = dt;
        while remaining > tol {
            let to_grid = self.grid_dt - self.acc_dt;
            let mut h = remaining.min(max_step);
            let reach = h >= to_grid - tol;
            if reach {
                h = to_grid;
            } else if remaining - h <= tol {
                h = remaining;
            }
            // (Per sub-step: a grid point's update changes the estimates.)
            let (w, f) = self.compensate(gyro, accel);
            mechanize(self.reference, &mut self.memo, &mut self.nav, h, &w, &f);
            self.accumulate(h, &w, &f, log_speed, log_valid);
            remaining -= h;
            if reach {
                self.grid_point(log_speed, log_valid);
            }
        }
    }

    /// Covariance propagation over the grid interval just completed, then the log update if
    /// one is due.
    fn grid_point(&mut self, log_speed: f64, log_valid: bool) {
        let dt = self.acc_dt;
        let tau = self.cfg.current_tau(self.speed_through_water());
        let nom = Nominal {
            v_n: self.nav.v_n,
            q_bn: self.nav.q_bn,
            f_b: self.acc_f / dt,
            omega_ib_b: self.acc_w / dt,
            lat: self.nav.lat,
            h: self.nav.h,
            tau,
        };
        let f = error_model::system_matrix(&nom, self.cfg.quaternion_block);
        let q = error_model::process_noise_density(
            &nom,
            self.cfg.noise_accel,
            self.cfg.noise_gyro,
            self.cfg.sigma0_current,
        );
        if self.reference {
            let (phi, qd) = error_model::discretize(&f, &q, dt, tau, self.cfg.sigma0_current);
            kalman::propagate(&mut self.p, &phi, &qd);
        } else {
            error_model::propagate_blocked(&mut self.p, &f, &q, dt, tau, self.cfg.sigma0_current);
        }
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        self.est.current *= (-dt / tau).exp();
        self.grid_index += 1;
        self.acc_dt = 0.0;
        self.acc_f = Vector3::zeros();
        self.acc_w = Vector3::zeros();
        // Covariance health: a cheap check of the diagonal on every grid point, the full
        // positive-semi-definiteness check before every scheduled update.
        let update_due = self.grid_index % self.grid_per_update == 0;
        let diagonal_ok = (0..N).all(|k| self.p[(k, k)].is_finite() && self.p[(k, k)] >= 0.0);
        if (!diagonal_ok || update_due) && self.repair_covariance() {
            self.kf.repairs += 1;
            self.kf.status = KF_STATUS_REPAIRED;
        }
        if update_due {
            let repaired = self.kf.status == KF_STATUS_REPAIRED;
            let status = if log_valid {
                self.log_update(log_speed)
            } else {
                KF_STATUS_COASTING
            };
            if (status == KF_STATUS_NORMAL || status == KF_STATUS_INFLATED) && self.log_time > 0.0 {
                let mean = self.log_sum / self.log_time;
                self.log_smoothed = if self.log_smoothed.is_nan() {
                    mean
                } else {
                    let a = 1.0 - (-self.cfg.kf_period / self.cfg.log_smoothing_time).exp();
                    self.log_smoothed + a * (mean - self.log_smoothed)
                };
            }
            self.log_sum = 0.0;
            self.log_time = 0.0;
            self.kf.status = if repaired { KF_STATUS_REPAIRED } else { status };
        }
    }

    /// Checks that P is finite and positive semi-definite; repairs it if not (non-finite: back
    /// to the initial covariance; indefinite: negative eigenvalues clamped to zero). Returns
    /// whether it repaired anything.
    fn repair_covariance(&mut self) -> bool {
        if !self.p.iter().all(|v| v.is_finite()) {
            let attitude = self.nav.q_bn;
            let mut fresh = Filter::new(&self.cfg).expect("validated configuration").p;
            project_norm_direction(&mut fresh, &attitude);
            self.p = fresh;
            return true;
        }
        if is_positive_semidefinite(&self.p) {
            return false;
        }
        let eig = self.p.symmetric_eigen();
        let lambda = eig.eigenvalues.map(|l| l.max(0.0));
        self.p = eig.eigenvectors * Mat15::from_diagonal(&lambda) * eig.eigenvectors.transpose();
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        true
    }

    /// The forward speed through water [m/s] used in H and in τ = d/v: the smoothed log
    /// reading of the accepted update intervals, corrected with the current estimates (before
    /// the first accepted update: the mean reading of the current interval; before any valid
    /// reading: the INS's horizontal speed). Smoothing over past accepted intervals keeps the
    /// reading's noise — and anything correlated with the error state or with a rejected
    /// reading — out of H (see [`crate::aiding`]).
    pub fn speed_through_water(&self) -> f64 {
        let raw = if !self.log_smoothed.is_nan() {
            self.log_smoothed
        } else if self.log_time > 0.0 {
            self.log_sum / self.log_time
        } else {
            return self.nav.v_n[0].hypot(self.nav.v_n[1]);
        };
        (raw - self.est.log_bias) / (1.0 + self.est.log_scale_factor)
    }

    /// The gated log update; returns the `KF_STATUS_*` outcome.
    fn log_update(&mut self, log_speed: f64) -> i32 {
        let est = LogEstimates {
            scale_factor: self.est.log_scale_factor,
            bias: self.est.log_bias,
            current: self.est.current,
        };
        let u_h = self.speed_through_water();
        let m = log_measurement(
            &self.nav.v_n,
            &self.nav.q_bn,
            log_speed,
            u_h,
            &est,
            self.cfg.noise_log,
        );
        // The gain first: the posterior covariance is formed only for an accepted innovation.
        let Some(mut u) = kalman::gain(&self.p, &m.z, &m.h, &m.r) else {
            self.kf.rejected += 1;
            return KF_STATUS_REJECTED;
        };
        self.kf.innovation_north = m.z[0];
        self.kf.innovation_east = m.z[1];
        self.kf.nis = u.nis;
        let mut outcome = KF_STATUS_NORMAL;
        // Hysteresis: once rejecting, accept again only below the (lower) recovery gate, so
        // that a persistent fault is not let in by a noise dip.
        let gate = if self.kf.consecutive_rejections > 0 {
            self.cfg.kf_recovery_gate.min(self.cfg.kf_gate)
        } else {
            self.cfg.kf_gate
        };
        if u.nis > gate {
            if (self.kf.consecutive_rejections as f64) < self.cfg.kf_max_rejections {
                self.kf.rejected += 1;
                self.kf.consecutive_rejections += 1;
                return KF_STATUS_REJECTED;
            }
            // Recovery: a log that disagrees for kf.max_rejections updates in a row most likely
            // means its bias or the current changed. Give those states back their initial
            // uncertainty (the INS's own velocity and attitude keep theirs) and try again with
            // the normal gate; if it still fails, a new run of rejections starts.
            self.p[(LB, LB)] += self.cfg.sigma0_log_bias.powi(2);
            self.p[(CN, CN)] += self.cfg.sigma0_current.powi(2);
            self.p[(CE, CE)] += self.cfg.sigma0_current.powi(2);
            match kalman::gain(&self.p, &m.z, &m.h, &m.r) {
                Some(v) if v.nis <= self.cfg.kf_gate => {
                    self.kf.nis = v.nis;
                    u = v;
                }
                _ => {
                    self.kf.rejected += 1;
                    self.kf.consecutive_rejections = 1;
                    return KF_STATUS_REJECTED;
                }
            }
            outcome = KF_STATUS_INFLATED;
        }
        self.kf.consecutive_rejections = 0;
        let dx = u.dx;
        self.nav.v_n[0] -= dx[VN];
        self.nav.v_n[1] -= dx[VE];
        let q = self.nav.q_bn - Vector4::new(dx[Q0], dx[Q0 + 1], dx[Q0 + 2], dx[Q0 + 3]);
        self.nav.q_bn = q / q.norm();
        self.est.accel_bias += Vector2::new(dx[BAX], dx[BAY]);
        self.est.gyro_bias += Vector3::new(dx[BGX], dx[BGY], dx[BGZ]);
        self.est.log_scale_factor += dx[SF];
        self.est.log_bias += dx[LB];
        self.est.current += Vector2::new(dx[CN], dx[CE]);
        self.p = if self.reference {
            u.joseph(&self.p, &m.h, &m.r)
        } else {
            u.joseph_low_rank(&self.p)
        };
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        self.kf.updates += 1;
        outcome
    }

    /// The current solution: navigation state, estimates, sigmas and Kalman counters.
    pub fn solution(&self) -> Solution {
        let q = self.nav.q_bn;
        let (e, j) = euler_and_jacobian(&q);
        let sd = |k: usize| self.p[(k, k)].max(0.0).sqrt();
        // The diagonal of J P_qq Jᵀ.
        let p_qq = self.p.fixed_view::<4, 4>(Q0, Q0);
        let sa = |k: usize| {
            let jk = j.row(k);
            (jk * p_qq * jk.transpose())[(0, 0)].max(0.0).sqrt()
        };
        Solution {
            time: self.time(),
            nav: NavSolution {
                latitude: self.nav.lat,
                longitude: self.nav.lon,
                height: self.nav.h,
                v_north: self.nav.v_n[0],
                v_east: self.nav.v_n[1],
                v_down: self.nav.v_n[2],
                roll: e[0],
                pitch: e[1],
                heading: e[2],
                q: [q[0], q[1], q[2], q[3]],
            },
            est: EstimateSolution {
                accel_bias_x: self.est.accel_bias[0],
                accel_bias_y: self.est.accel_bias[1],
                gyro_bias_x: self.est.gyro_bias[0],
                gyro_bias_y: self.est.gyro_bias[1],
                gyro_bias_z: self.est.gyro_bias[2],
                log_scale_factor: self.est.log_scale_factor,
                log_bias: self.est.log_bias,
                current_north: self.est.current[0],
                current_east: self.est.current[1],
            },
            sigma: SigmaSolution {
                v_north: sd(VN),
                v_east: sd(VE),
                roll: sa(0),
                pitch: sa(1),
                heading: sa(2),
                accel_bias_x: sd(BAX),
                accel_bias_y: sd(BAY),
                gyro_bias_x: sd(BGX),
                gyro_bias_y: sd(BGY),
                gyro_bias_z: sd(BGZ),
                log_scale_factor: sd(SF),
                log_bias: sd(LB),
                current_north: sd(CN),
                current_east: sd(CE),
            },
            kf: self.kf,
        }
    }
}

/// Checks a step's inputs without touching any state.
pub fn check_inputs(
    dt: f64,
    gyro: &[f64; 3],
    accel: &[f64; 3],
    log_speed: f64,
    cfg: &Config,
) -> Result<(), InputError> {
    if !(dt > 0.0 && dt <= MAX_CALL_STEP) {
        return Err(InputError::BadStep(dt));
    }
    let values = [
        gyro[0], gyro[1], gyro[2], accel[0], accel[1], accel[2], log_speed,
    ];
    for (k, (name, value)) in INPUT_NAMES.iter().zip(values).enumerate() {
        if !value.is_finite() {
            return Err(InputError::NotFinite { name, value });
        }
        let limit = match k {
            0..=2 => cfg.imu_max_gyro,
            3..=5 => cfg.imu_max_accel,
            _ => cfg.log_max_speed,
        };
        if value.abs() > limit {
            return Err(InputError::OutOfRange { name, value, limit });
        }
    }
    Ok(())
}

/// Whether a navigation state is in the valid domain: latitude within ±[`MAX_LATITUDE`],
/// everything finite (one sum checked first; the components only if that sum is not finite).
#[inline(always)]
fn nav_in_domain(n: &NavState) -> bool {
    let (v, q) = (&n.v_n, &n.q_bn);
    let sum = n.lon + v[0] + v[1] + v[2] + q[0] + q[1] + q[2] + q[3];
    n.lat.abs() <= MAX_LATITUDE
        && (sum.is_finite()
            || (n.lon.is_finite()
                && v.iter().all(|x| x.is_finite())
                && q.iter().all(|x| x.is_finite())))
}

/// The common case of [`check_inputs`] in a few comparisons: `true` if every check passes
/// (a NaN fails `<=`; an infinite value fails against a finite limit). On `false`,
/// [`check_inputs`] says which check failed.
#[inline(always)]
fn inputs_plausible(
    dt: f64,
    gyro: &[f64; 3],
    accel: &[f64; 3],
    log_speed: f64,
    cfg: &Config,
) -> bool {
    let (lg, la, ll) = (
        cfg.imu_max_gyro.min(f64::MAX),
        cfg.imu_max_accel.min(f64::MAX),
        cfg.log_max_speed.min(f64::MAX),
    );
    (dt > 0.0 && dt <= MAX_CALL_STEP)
        & (gyro[0].abs() <= lg)
        & (gyro[1].abs() <= lg)
        & (gyro[2].abs() <= lg)
        & (accel[0].abs() <= la)
        & (accel[1].abs() <= la)
        & (accel[2].abs() <= la)
        & (log_speed.abs() <= ll)
}

/// Whether the symmetric `p` is positive semi-definite, judged on its correlation matrix
/// (scale-free) with a 1e-9 tolerance: whether `C + 1e-9 I` (a zero-variance state counted as
/// uncorrelated) has a Cholesky factor. The factorisation runs on the lower triangle in place,
/// stopping at the first pivot that is not positive.
fn is_positive_semidefinite(p: &Mat15) -> bool {
    let mut s = [0.0; N];
    for (k, sk) in s.iter_mut().enumerate() {
        let d = p[(k, k)];
        if d < 0.0 {
            return false;
        }
        *sk = if d > 0.0 { 1.0 / d.sqrt() } else { 0.0 };
    }
    let mut l = [[0.0f64; N]; N];
    for i in 0..N {
        for j in 0..i {
            l[i][j] = p[(i, j)] * s[i] * s[j];
        }
        let unit = if s[i] == 0.0 { 1.0 } else { 0.0 };
        l[i][i] = 1e-9 + p[(i, i)] * s[i] * s[i] + unit;
    }
    for j in 0..N {
        let (row_j, rest) = l.split_at_mut(j + 1);
        let lj = &mut row_j[j];
        let d = lj[..j].iter().fold(lj[j], |d, x| d - x * x);
        // (NaN fails too.)
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ljj = d.sqrt();
        lj[j] = ljj;
        let inv = 1.0 / ljj;
        for li in rest.iter_mut() {
            let v = li[..j]
                .iter()
                .zip(&lj[..j])
                .fold(li[j], |v, (a, b)| v - a * b);
            li[j] = v * inv;
        }
    }
    true
}

/// Projects the quaternion rows and columns of `p` onto the tangent space `I − Q Qᵀ` of the
/// unit quaternion `q`, removing any variance along the norm direction.
fn project_norm_direction(p: &mut Mat15, q: &Vector4<f64>) {
    let t = Matrix4::identity() - q * q.transpose();
    let rows = t * p.fixed_rows::<4>(Q0);
    p.fixed_rows_mut::<4>(Q0).copy_from(&rows);
    let cols = p.fixed_columns::<4>(Q0) * t;
    p.fixed_columns_mut::<4>(Q0).copy_from(&cols);
    kalman::symmetrize(p);
}

// ---------------------------------------------------------------------------------------
// State serialisation.

const MAGIC: &[u8; 4] = b"EMLI";
const FORMAT_VERSION: u32 = 1;

/// A byte string that is not a filter state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// Wrong length for this format version.
    Length {
        /// Bytes expected.
        expected: usize,
        /// Bytes given.
        got: usize,
    },
    /// Does not start with the magic `EMLI`.
    Magic,
    /// A format version this build cannot read.
    Version(u32),
    /// A field holds an impossible value.
    Invalid(&'static str),
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecodeError::Length { expected, got } => {
                write!(f, "filter state has {got} bytes, expected {expected}")
            }
            DecodeError::Magic => write!(f, "not a filter state (bad magic)"),
            DecodeError::Version(v) => {
                write!(f, "filter state format version {v} is not supported")
            }
            DecodeError::Invalid(what) => write!(f, "filter state is corrupt: {what}"),
        }
    }
}

impl std::error::Error for DecodeError {}

struct Writer(Vec<u8>);
impl Writer {
    fn f(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct Reader<'a>(&'a [u8]);
impl Reader<'_> {
    fn u(&mut self) -> u64 {
        let (a, b) = self.0.split_at(8);
        self.0 = b;
        u64::from_le_bytes(a.try_into().expect("8 bytes"))
    }
    fn f(&mut self) -> f64 {
        f64::from_bits(self.u())
    }
}

/// Number of 8-byte words after the 8-byte header.
const WORDS: usize =
    1 + PARAMETERS.len() + 3 + 3 + 4 + 2 + 3 + 2 + 2 + N * N + 1 + 1 + 3 + 3 + 3 + 5 + 3;

impl Filter {
    /// Serialises the whole filter (configuration and state) into a self-describing byte
    /// string: magic `EMLI`, a format version, then little-endian words.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(8 + 8 * WORDS));
        w.0.extend_from_slice(MAGIC);
        w.0.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.u(match self.cfg.quaternion_block {
            QuaternionBlock::Derived => 0,
            QuaternionBlock::AsPrinted => 1,
        });
        for p in PARAMETERS {
            w.f((p.get)(&self.cfg));
        }
        w.f(self.nav.lat);
        w.f(self.nav.lon);
        w.f(self.nav.h);
        for k in 0..3 {
            w.f(self.nav.v_n[k]);
        }
        for k in 0..4 {
            w.f(self.nav.q_bn[k]);
        }
        for k in 0..2 {
            w.f(self.est.accel_bias[k]);
        }
        for k in 0..3 {
            w.f(self.est.gyro_bias[k]);
        }
        w.f(self.est.log_scale_factor);
        w.f(self.est.log_bias);
        for k in 0..2 {
            w.f(self.est.current[k]);
        }
        for v in self.p.iter() {
            w.f(*v);
        }
        w.u(self.grid_index);
        w.f(self.acc_dt);
        for k in 0..3 {
            w.f(self.acc_f[k]);
        }
        for k in 0..3 {
            w.f(self.acc_w[k]);
        }
        w.f(self.log_smoothed);
        w.f(self.log_sum);
        w.f(self.log_time);
        w.u(self.kf.updates);
        w.u(self.kf.rejected);
        w.u(self.kf.consecutive_rejections);
        w.u(self.kf.repairs);
        w.u(self.kf.status as u64);
        w.f(self.kf.innovation_north);
        w.f(self.kf.innovation_east);
        w.f(self.kf.nis);
        debug_assert_eq!(w.0.len(), 8 + 8 * WORDS);
        w.0
    }

    /// Rebuilds a filter from [`Filter::to_bytes`]; a truncated, corrupted or foreign byte
    /// string is rejected.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        let expected = 8 + 8 * WORDS;
        if bytes.len() < 8 || &bytes[..4] != MAGIC {
            return Err(DecodeError::Magic);
        }
        let version = u32::from_le_bytes(bytes[4..8].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(DecodeError::Version(version));
        }
        if bytes.len() != expected {
            return Err(DecodeError::Length {
                expected,
                got: bytes.len(),
            });
        }
        let mut r = Reader(&bytes[8..]);
        let block = match r.u() {
            0 => QuaternionBlock::Derived,
            1 => QuaternionBlock::AsPrinted,
            _ => return Err(DecodeError::Invalid("error-model variant")),
        };
        let mut cfg = Config {
            quaternion_block: block,
            ..Config::default()
        };
        for p in PARAMETERS {
            (p.set)(&mut cfg, r.f());
        }
        let mut filter = Filter::new(&cfg).map_err(|_| DecodeError::Invalid("configuration"))?;
        filter.nav.lat = r.f();
        filter.nav.lon = r.f();
        filter.nav.h = r.f();
        for k in 0..3 {
            filter.nav.v_n[k] = r.f();
        }
        for k in 0..4 {
            filter.nav.q_bn[k] = r.f();
        }
        for k in 0..2 {
            filter.est.accel_bias[k] = r.f();
        }
        for k in 0..3 {
            filter.est.gyro_bias[k] = r.f();
        }
        filter.est.log_scale_factor = r.f();
        filter.est.log_bias = r.f();
        for k in 0..2 {
            filter.est.current[k] = r.f();
        }
        for v in filter.p.iter_mut() {
            *v = r.f();
        }
        filter.grid_index = r.u();
        filter.acc_dt = r.f();
        for k in 0..3 {
            filter.acc_f[k] = r.f();
        }
        for k in 0..3 {
            filter.acc_w[k] = r.f();
        }
        filter.log_smoothed = r.f();
        filter.log_sum = r.f();
        filter.log_time = r.f();
        filter.kf.updates = r.u();
        filter.kf.rejected = r.u();
        filter.kf.consecutive_rejections = r.u();
        filter.kf.repairs = r.u();
        filter.kf.status = match r.u() {
            v @ 0..=4 => v as i32,
            _ => return Err(DecodeError::Invalid("Kalman status")),
        };
        filter.kf.innovation_north = r.f();
        filter.kf.innovation_east = r.f();
        filter.kf.nis = r.f();
        filter.check_consistent()?;
        Ok(filter)
    }

    fn check_consistent(&self) -> Result<(), DecodeError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        // Finite is not enough: the bounds are those of a vehicle the filter can navigate
        // (a state outside them would only produce non-finite outputs later).
        let within = |v: &[f64], limit: f64| v.iter().all(|x| x.abs() <= limit);
        if !finite(&[self.nav.lat, self.nav.lon, self.nav.h])
            || self.nav.lat.abs() > MAX_LATITUDE
            || self.nav.lon.abs() > std::f64::consts::PI
            || self.nav.h.abs() > 1e5
        {
            return Err(DecodeError::Invalid("position"));
        }
        if !within(self.nav.v_n.as_slice(), 1e3) {
            return Err(DecodeError::Invalid("velocity"));
        }
        if !finite(self.nav.q_bn.as_slice()) || (self.nav.q_bn.norm() - 1.0).abs() > 1e-6 {
            return Err(DecodeError::Invalid("attitude quaternion"));
        }
        let e = &self.est;
        let estimates_ok = within(e.accel_bias.as_slice(), self.cfg.imu_max_accel)
            && within(e.gyro_bias.as_slice(), self.cfg.imu_max_gyro)
            && e.log_scale_factor > -1.0
            && e.log_scale_factor <= 10.0
            && within(&[e.log_bias], self.cfg.log_max_speed)
            && within(e.current.as_slice(), 100.0);
        if !estimates_ok {
            return Err(DecodeError::Invalid("estimates"));
        }
        if !finite(self.p.as_slice()) || (self.p - self.p.transpose()).amax() != 0.0 {
            return Err(DecodeError::Invalid("covariance"));
        }
        if (0..N).any(|k| !(0.0..=1e12).contains(&self.p[(k, k)])) {
            return Err(DecodeError::Invalid("covariance diagonal"));
        }
        let schedule_ok = (0.0..=self.grid_dt * (1.0 + 1e-9)).contains(&self.acc_dt)
            && finite(self.acc_f.as_slice())
            && finite(self.acc_w.as_slice())
            && !self.log_smoothed.is_infinite()
            && self.log_sum.is_finite()
            && (0.0..=self.grid_dt * (1.0 + 1e-9) * self.grid_per_update as f64)
                .contains(&self.log_time);
        if !schedule_ok {
            return Err(DecodeError::Invalid("schedule"));
        }
        if !finite(&[
            self.kf.innovation_north,
            self.kf.innovation_east,
            self.kf.nis,
        ]) {
            return Err(DecodeError::Invalid("Kalman counters"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn the_psd_check_agrees_with_nalgebras_cholesky() {
        let by_nalgebra = |p: &Mat15| {
            let s: Vec<f64> = (0..N)
                .map(|k| {
                    let d = p[(k, k)];
                    if d > 0.0 {
                        1.0 / d.sqrt()
                    } else {
                        0.0
                    }
                })
                .collect();
            if (0..N).any(|k| p[(k, k)] < 0.0) {
                return false;
            }
            let c = Mat15::from_fn(|i, j| {
                let unit = if i == j && s[i] == 0.0 { 1.0 } else { 0.0 };
                let eps = if i == j { 1e-9 } else { 0.0 };
                eps + p[(i, j)] * s[i] * s[j] + unit
            });
            c.cholesky().is_some()
        };
        let mut rng = crate::rng::Rng::new(3);
        let mut rnd = || rng.uniform() - 0.5;
        let (mut psd, mut not) = (0, 0);
        for case in 0..400 {
            let a = Mat15::from_fn(|_, _| rnd());
            let mut p = a * a.transpose();
            match case % 4 {
                // Indefinite: one eigen-direction pushed negative.
                1 => {
                    let v = Mat15::from_fn(|i, _| if i == case % N { 1.0 } else { 0.1 * rnd() });
                    let v = v.column(0).into_owned();
                    p -= v * v.transpose() * (2.0 * p.norm());
                }
                // A state with zero variance (and no correlation).
                2 => {
                    let k = case % N;
                    for j in 0..N {
                        p[(k, j)] = 0.0;
                        p[(j, k)] = 0.0;
                    }
                }
                // Rank deficient: within the 1e-9 tolerance.
                3 => {
                    let b = SMatrix::<f64, N, 10>::from_fn(|_, _| rnd());
                    p = b * b.transpose();
                }
                _ => {}
            }
            kalman::symmetrize(&mut p);
            let ours = is_positive_semidefinite(&p);
            assert_eq!(ours, by_nalgebra(&p), "case {case}");
            if ours {
                psd += 1;
            } else {
                not += 1;
            }
        }
        assert!(psd > 100 && not > 50, "{psd} {not}");
    }

    #[test]
    fn a_panic_inside_a_step_leaves_the_filter_unchanged() {
        let step = |f: &mut Filter| f.step(0.02, &[0.0; 3], &[0.0, 0.0, -9.8], 5.0, true);
        let mut f = Filter::new(&Config::default()).unwrap();
        for _ in 0..40 {
            step(&mut f).unwrap();
        }
        // An impossible internal state: the grid point's `grid_index % grid_per_update`
        // panics. The step that reaches it must restore the filter before the panic goes on.
        f.grid_per_update = 0;
        let before = f.clone();
        let mut steps = 0;
        let caught = std::panic::catch_unwind(AssertUnwindSafe(|| loop {
            step(&mut f).unwrap();
            steps += 1;
        }));
        assert!(caught.is_err());
        assert!(steps > 0 && steps < 100, "{steps}");
        // Everything before the panicking step was committed; that step left no trace.
        let mut replay = before.clone();
        for _ in 0..steps {
            step(&mut replay).unwrap();
        }
        assert_eq!(f.to_bytes(), replay.to_bytes());
        assert_eq!(f.grid_per_update, 0);
        assert_eq!(f.acc_dt, replay.acc_dt);
        assert_eq!(f.nav, replay.nav);
    }
}
