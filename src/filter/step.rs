//! The step: a transaction over the mechanization sub-steps and the covariance grid points
//! (the schedule of [`super`]'s documentation), with its AVX2 build.

use super::health::project_norm_direction;
use super::inputs::{
    check_inputs, check_lateral, inputs_plausible, nav_in_domain, InputError, LateralLog,
    INPUT_POLICY_STRICT,
};
#[cfg(doc)]
use super::inputs::{IMU_START, INPUT_POLICY_SUBSTITUTE};
use super::update::{
    KF_STATUS_COASTING, KF_STATUS_INFLATED, KF_STATUS_NORMAL, KF_STATUS_REACQUIRED,
    KF_STATUS_REPAIRED,
};
use super::Filter;
use crate::error_model::{self, Nominal};
use crate::kalman;
use crate::state::N;
use crate::strapdown::{self, LatitudeMemo, NavState};
use nalgebra::Vector3;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};

/// What changes between grid points ([`Filter::interval_state`]): navigation state, time
/// since the grid point, ∫f dt, ∫ω dt, ∫log dt, valid-log time, and the previous step's
/// mean rate, specific force and length (`imu.input = 1`).
type IntervalState = (
    NavState,
    f64,
    Vector3<f64>,
    Vector3<f64>,
    f64,
    f64,
    (Vector3<f64>, Vector3<f64>, f64),
);

/// One mechanization sub-step of `nav`: the reference scheme, or the optimised one with the
/// filter's latitude memo.
#[inline(always)]
fn mechanize<const REFERENCE: bool>(
    memo: &mut LatitudeMemo,
    nav: &mut NavState,
    h: f64,
    w: &Vector3<f64>,
    f: &Vector3<f64>,
) {
    if REFERENCE {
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
    /// A dual-axis log's lateral reading (not valid: a single-axis log).
    lateral: LateralLog,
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

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Advances the filter by `dt` \[s\] with the IMU's rate `gyro` = ω_ib [rad/s] and specific
    /// force `accel` = f [m/s²] — in its case axes, which are the body axes unless
    /// `imu.mount_*` rotate them ([`crate::config::Config::imu_mounting`]); held over the step
    /// with `imu.input = 0`, their means over the step with `imu.input = 1` (then with the
    /// two-sample coning and sculling terms, `docs/sensors.md`) — and the log reading
    /// `log_speed` [m/s] (forward speed through water), used by a Kalman update that falls in
    /// the step when `log_valid`.
    ///
    /// A step is a transaction: a `dt` outside (0, [`MAX_CALL_STEP`](super::MAX_CALL_STEP)], a non-finite or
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
        self.step_with_lateral(
            dt,
            gyro,
            accel,
            log_speed,
            log_valid,
            &LateralLog::default(),
        )
    }

    /// [`Filter::step`] with a dual-axis log: `lateral` is the log's lateral reading, which a
    /// Kalman update falling in the step uses (when `log_valid` and `lateral.valid`) in
    /// place of the zero-lateral-speed constraint, with the noise `noise.log_lateral`
    /// ([`crate::aiding::installed_log_measurement`]). Its speed is checked like `log_speed`
    /// ([`check_lateral`]) whether valid or not. With `lateral.valid` false this is
    /// [`Filter::step`], bit for bit.
    pub fn step_with_lateral(
        &mut self,
        dt: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
        log_speed: f64,
        log_valid: bool,
        lateral: &LateralLog,
    ) -> Result<(), InputError> {
        let x = StepInput {
            dt,
            gyro,
            accel,
            log_speed,
            log_valid,
            lateral: *lateral,
        };
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.step_avx2(x) };
        }
        self.step_portable(x)
    }

    /// [`Filter::step`] under `input.policy` ([`Config::input_policy`]): strict
    /// ([`INPUT_POLICY_STRICT`]) it is [`Filter::step`]; substitute
    /// ([`INPUT_POLICY_SUBSTITUTE`], the default) an implausible or non-finite IMU value
    /// (beyond `imu.max_gyro` / `imu.max_accel`) is replaced by the same input of the last
    /// accepted sample (before any, [`IMU_START`]), and an implausible or non-finite log
    /// reading while `log_valid` makes the step treat the log as invalid. A step with a
    /// substitution counts once in `kf.bad_inputs` and sets `kf.status` to
    /// [`KF_STATUS_BAD_INPUT`](crate::filter::KF_STATUS_BAD_INPUT). Returns the substituted
    /// inputs (bit k: input k of [`INPUT_NAMES`](crate::filter::INPUT_NAMES); 0: none). A bad
    /// `dt` or a diverging step is still refused, changing nothing.
    ///
    /// [`Config::input_policy`]: crate::config::Config::input_policy
    pub fn step_with_policy(
        &mut self,
        dt: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
        log_speed: f64,
        log_valid: bool,
    ) -> Result<u8, InputError> {
        self.step_with_policy_lateral(
            dt,
            gyro,
            accel,
            log_speed,
            log_valid,
            &LateralLog::default(),
        )
    }

    /// [`Filter::step_with_policy`] with a dual-axis log's lateral reading
    /// ([`Filter::step_with_lateral`]): strict, it is [`Filter::step_with_lateral`];
    /// substitute, an implausible or non-finite lateral reading is no reading (the lateral row
    /// falls back to the zero-lateral-speed constraint), counted as a substitution (bit 7 of
    /// the result) when it was flagged valid.
    pub fn step_with_policy_lateral(
        &mut self,
        dt: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
        log_speed: f64,
        log_valid: bool,
        lateral: &LateralLog,
    ) -> Result<u8, InputError> {
        if self.cfg.input_policy == INPUT_POLICY_STRICT {
            return self
                .step_with_lateral(dt, gyro, accel, log_speed, log_valid, lateral)
                .map(|()| 0);
        }
        let mut s = [gyro[0], gyro[1], gyro[2], accel[0], accel[1], accel[2]];
        let mut replaced = 0u8;
        for (k, x) in s.iter_mut().enumerate() {
            let limit = if k < 3 {
                self.cfg.imu_max_gyro
            } else {
                self.cfg.imu_max_accel
            };
            // NaN fails the comparison.
            if x.is_nan() || x.abs() > limit {
                *x = self.last_imu[k];
                replaced |= 1 << k;
            }
        }
        let mut valid = log_valid;
        if log_valid && (log_speed.is_nan() || log_speed.abs() > self.cfg.log_max_speed) {
            valid = false;
            replaced |= 1 << 6;
        }
        let mut lateral = *lateral;
        if lateral.speed.is_nan() || lateral.speed.abs() > self.cfg.log_max_speed {
            if lateral.valid {
                replaced |= 1 << 7;
            }
            lateral = LateralLog::default();
        }
        self.step_with_lateral(
            dt,
            &[s[0], s[1], s[2]],
            &[s[3], s[4], s[5]],
            log_speed,
            valid,
            &lateral,
        )?;
        if replaced != 0 {
            self.kf.bad_inputs += 1;
            self.kf.status = super::KF_STATUS_BAD_INPUT;
        }
        Ok(replaced)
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

    /// [`Filter::step`] with the baseline instruction set only, even on a CPU with AVX2: the
    /// yardstick of the test that both builds give the same bits.
    #[doc(hidden)]
    pub fn step_baseline(
        &mut self,
        dt: f64,
        gyro: &[f64; 3],
        accel: &[f64; 3],
        log_speed: f64,
        log_valid: bool,
    ) -> Result<(), InputError> {
        self.step_portable(StepInput {
            dt,
            gyro,
            accel,
            log_speed,
            log_valid,
            lateral: LateralLog::default(),
        })
    }

    /// The step, for any instruction set (inlined into [`Filter::step`] and its AVX2 build);
    /// an accepted sample becomes the last accepted one (what `input.policy` substitutes from).
    #[inline(always)]
    fn step_portable(&mut self, x: StepInput<'_>) -> Result<(), InputError> {
        let r = self.step_transaction(x);
        if r.is_ok() {
            let (g, a) = (x.gyro, x.accel);
            self.last_imu = [g[0], g[1], g[2], a[0], a[1], a[2]];
        }
        r
    }

    /// The step's transaction ([`Filter::step_portable`] without the last accepted sample).
    #[inline(always)]
    fn step_transaction(&mut self, x: StepInput<'_>) -> Result<(), InputError> {
        let (dt, gyro, accel, log_speed, log_valid) = x.parts();
        // (NaN fails the comparison.)
        let lateral_plausible = x.lateral.speed.abs() <= self.cfg.log_max_speed;
        if !inputs_plausible(dt, gyro, accel, log_speed, log_valid, &self.cfg) || !lateral_plausible
        {
            check_inputs(dt, gyro, accel, log_speed, log_valid, &self.cfg)?;
            check_lateral(&x.lateral, &self.cfg)?;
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
        let increments = self.cfg.imu_increments();
        let (w_step, f_step) = if increments {
            let (dw, df) = self.two_sample_terms(dt, &w, &f);
            (w + dw, f + df)
        } else {
            (w, f)
        };
        let mut nav = self.nav;
        mechanize::<REFERENCE>(&mut self.memo, &mut nav, dt, &w_step, &f_step);
        if !nav_in_domain(&nav) {
            return Err(InputError::Diverged {
                what: "navigation solution",
            });
        }
        self.nav = nav;
        self.accumulate(dt, &w_step, &f_step, log_speed, log_valid);
        if increments {
            (self.prev_w, self.prev_f, self.prev_dt) = (w, f, dt);
        }
        Ok(())
    }

    /// The two-sample coning and sculling terms of a step of `dt` \[s\] whose compensated
    /// mean rate and specific force are `w` = ω̄_k [rad/s] and `f` = f̄_k [m/s²], given the
    /// previous step's (`imu.input = 1`): `(δω, δf)` to add to the means so that, held over
    /// the step, they rotate by `Δθ_k + c Δθ_{k−1} × Δθ_k` and give the velocity increment
    /// `Δv_k + ½ Δθ_k × Δv_k + c (Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k)` in the start-of-step
    /// body axes (the ½ Δθ × Δv rotation term is the mechanization's mid-step attitude), with
    /// `c = h_k² / (6 h_{k−1} (h_{k−1} + h_k))` (1/12 for equal steps): the exact coning
    /// and sculling integrals of rates and specific forces linear in time over the two steps
    /// (`docs/sensors.md`). In mean rates: `δω = k ω̄_{k−1} × ω̄_k`,
    /// `δf = k (ω̄_{k−1} × f̄_k + f̄_{k−1} × ω̄_k)`, `k = h_k² / (6 (h_{k−1} + h_k))`. Zero
    /// before the first step.
    #[inline(always)]
    fn two_sample_terms(
        &self,
        dt: f64,
        w: &Vector3<f64>,
        f: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        if self.prev_dt > 0.0 {
            let k = dt * dt / (6.0 * (self.prev_dt + dt));
            (
                self.prev_w.cross(w) * k,
                (self.prev_w.cross(f) + self.prev_f.cross(w)) * k,
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        }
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
            (self.prev_w, self.prev_f, self.prev_dt),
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
            (self.prev_w, self.prev_f, self.prev_dt),
        ) = s;
    }

    /// A sample in the IMU's case axes, rotated into the body axes (when the IMU is mounted
    /// rotated, [`crate::config::Config::imu_mounting`]) and compensated with the estimated
    /// sensor biases: `(ω_ib^b, f^b)`.
    #[inline(always)]
    fn compensate(&self, gyro: &[f64; 3], accel: &[f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
        let ba = &self.est.accel_bias;
        let (w, f) = (
            Vector3::from_row_slice(gyro),
            Vector3::from_row_slice(accel),
        );
        let (w, f) = match &self.c_cb {
            None => (w, f),
            Some(c_cb) => (c_cb * w, c_cb * f),
        };
        (w - self.est.gyro_bias, f - Vector3::new(ba[0], ba[1], 0.0))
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
        // With increments (`imu.input = 1`) the step's two-sample terms, once per call from
        // the means compensated at its start (a grid point's update inside the call changes
        // the biases, not these second-order terms).
        let two_sample = self.cfg.imu_increments().then(|| {
            let (w, f) = self.compensate(gyro, accel);
            let terms = self.two_sample_terms(dt, &w, &f);
            (self.prev_w, self.prev_f, self.prev_dt) = (w, f, dt);
            terms
        });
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
            let (mut w, mut f) = self.compensate(gyro, accel);
            if let Some((dw, df)) = two_sample {
                w += dw;
                f += df;
            }
            mechanize::<REFERENCE>(&mut self.memo, &mut self.nav, h, &w, &f);
            self.accumulate(h, &w, &f, log_speed, log_valid);
            remaining -= h;
            if reach {
                self.grid_point(log_speed, log_valid, &x.lateral, &w);
            }
        }
    }

    /// Propagates the covariance (and the current estimate's decay) over the time since the
    /// last propagation, `acc_dt − prop_dt`, with the mean compensated sensor values of that
    /// time as the nominal point, and restarts the sums of f and ω.
    pub(super) fn propagate_covariance(&mut self) {
        let dt = self.acc_dt - self.prop_dt;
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
        if REFERENCE {
            let (phi, qd) = error_model::discretize(&f, &q, dt, tau, self.cfg.sigma0_current);
            kalman::propagate(&mut self.p, &phi, &qd);
        } else {
            error_model::propagate_blocked(&mut self.p, &f, &q, dt, tau, self.cfg.sigma0_current);
        }
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        self.est.current *= (-dt / tau).exp();
        self.prop_dt = self.acc_dt;
        self.acc_f = Vector3::zeros();
        self.acc_w = Vector3::zeros();
    }

    /// Covariance propagation over the grid interval just completed, then the log update if
    /// one is due (`lateral`: a dual-axis log's lateral reading; `omega_ib_b`: the
    /// compensated body rate of the sub-step that reached the grid point, for the log's lever
    /// arm).
    fn grid_point(
        &mut self,
        log_speed: f64,
        log_valid: bool,
        lateral: &LateralLog,
        omega_ib_b: &Vector3<f64>,
    ) {
        self.propagate_covariance();
        self.grid_index += 1;
        self.acc_dt = 0.0;
        self.prop_dt = 0.0;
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
                self.log_update(log_speed, lateral, omega_ib_b)
            } else {
                KF_STATUS_COASTING
            };
            let accepted = matches!(
                status,
                KF_STATUS_NORMAL | KF_STATUS_INFLATED | KF_STATUS_REACQUIRED
            );
            if accepted && self.log_time > 0.0 {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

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
