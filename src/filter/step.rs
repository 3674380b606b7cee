//! The step: a transaction over the mechanization sub-steps and the covariance grid points
//! (the schedule of [`super`]'s documentation), with its AVX2 build.

use super::health::project_norm_direction;
use super::inputs::{
    check_inputs, inputs_plausible, nav_in_domain, InputError, INPUT_POLICY_STRICT,
};
#[cfg(doc)]
use super::inputs::{check_step, INPUT_POLICY_SUBSTITUTE};
use super::update::{
    FixOutcome, KF_STATUS_COASTING, KF_STATUS_INFLATED, KF_STATUS_NORMAL, KF_STATUS_REACQUIRED,
    KF_STATUS_REPAIRED,
};
use super::Filter;
use crate::error_model::{self, Nominal};
#[cfg(doc)]
use crate::inputs::IMU_START;
use crate::inputs::{ImuSample, StepInput, Substituted};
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

/// One call's inputs as the step's stages use them: the IMU sample by reference, each
/// reading with its validity.
#[derive(Clone, Copy)]
struct Held<'a> {
    dt: f64,
    gyro: &'a [f64; 3],
    accel: &'a [f64; 3],
    log_speed: f64,
    log_valid: bool,
    /// A dual-axis log's lateral reading (`None`: a single-axis log).
    lateral: Option<f64>,
}

impl<'a> Held<'a> {
    #[inline(always)]
    fn of(x: &'a StepInput) -> Self {
        let (log_speed, log_valid) = match x.log_speed {
            Some(s) => (s, true),
            None => (0.0, false),
        };
        Held {
            dt: x.dt,
            gyro: &x.imu.gyro,
            accel: &x.imu.accel,
            log_speed,
            log_valid,
            lateral: x.log_speed_lateral,
        }
    }

    /// The log reading when valid.
    #[inline(always)]
    fn log_speed_if_valid(&self) -> Option<f64> {
        self.log_valid.then_some(self.log_speed)
    }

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

/// What a step did besides advancing the filter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// The inputs substituted under `input.policy` = 0 (none under 1, strict).
    pub substituted: Substituted,
    /// What became of the step's position fix, if it had one.
    pub fix: Option<FixOutcome>,
}

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Advances the filter by `x.dt` \[s\] with the IMU sample `x.imu` — ω_ib [rad/s] and f
    /// [m/s²] in the IMU's case axes, which are the body axes unless `imu.mount_*` rotate them
    /// ([`crate::config::Config::imu_mounting`]); held over the step with `imu.input = 0`,
    /// their means over the step with `imu.input = 1` (then with the two-sample coning and
    /// sculling terms, `docs/sensors.md`) — and the aiding readings of `x`: the log's forward
    /// speed through the water, used by a Kalman update that falls in the step; a dual-axis
    /// log's lateral reading, used by that update in place of the zero-lateral-speed
    /// constraint with the noise `noise.log_lateral`
    /// ([`crate::aiding::installed_log_measurement`]); a position fix, applied at the end of
    /// the step ([`Filter::fix`]) in the same transaction.
    ///
    /// Under the configuration's `input.policy` ([`Config::input_policy`]):
    /// - substitute ([`INPUT_POLICY_SUBSTITUTE`], the default): an implausible or non-finite
    ///   IMU value (beyond `imu.max_gyro` / `imu.max_accel`) is replaced by the same input of
    ///   the last accepted sample (before any, [`IMU_START`]), an implausible or non-finite log
    ///   or lateral reading is no reading; a step with a substitution counts once in
    ///   `kf.bad_inputs`, sets `kf.status` to
    ///   [`KF_STATUS_BAD_INPUT`](crate::filter::KF_STATUS_BAD_INPUT) and the source's status,
    ///   and says what it substituted ([`StepReport::substituted`]);
    /// - strict ([`INPUT_POLICY_STRICT`]): such a step is refused ([`Filter::step_strict`]).
    ///
    /// A step is a transaction: a `dt` outside (0, [`MAX_CALL_STEP`](super::MAX_CALL_STEP)],
    /// a refused sample ([`check_step`]), a bad position fix ([`check_fix`](super::check_fix)),
    /// or a result outside the valid domain ([`InputError::Diverged`]) is rejected and leaves
    /// the filter exactly as it was; so does a panic inside the step (restored, then resumed),
    /// so a caller that catches it keeps a usable filter.
    ///
    /// [`Config::input_policy`]: crate::config::Config::input_policy
    pub fn step(&mut self, x: &StepInput) -> Result<StepReport, InputError> {
        if self.cfg.input_policy == INPUT_POLICY_STRICT {
            return self.step_strict(x);
        }
        // The common case: nothing to substitute (a bad dt is the transaction's to refuse).
        let h = Held::of(x);
        let lateral_plausible = h
            .lateral
            .map_or(true, |s| s.abs() <= self.cfg.log_max_speed);
        if inputs_plausible(1.0, h.gyro, h.accel, h.log_speed, h.log_valid, &self.cfg)
            && lateral_plausible
        {
            return self.step_checked::<false>(x, Substituted::default());
        }
        let mut s = x.imu.values();
        let mut substituted = Substituted::default();
        for (k, v) in s.iter_mut().enumerate() {
            let limit = if k < 3 {
                self.cfg.imu_max_gyro
            } else {
                self.cfg.imu_max_accel
            };
            // NaN fails the comparison.
            if v.is_nan() || v.abs() > limit {
                *v = self.last_imu[k];
                substituted.imu[k] = true;
            }
        }
        let implausible = |v: f64| v.is_nan() || v.abs() > self.cfg.log_max_speed;
        let mut y = *x;
        if x.log_speed.is_some_and(implausible) {
            y.log_speed = None;
            substituted.log_speed = true;
        }
        if x.log_speed_lateral.is_some_and(implausible) {
            y.log_speed_lateral = None;
            substituted.log_speed_lateral = true;
        }
        if substituted.imu.contains(&true) {
            y.imu = ImuSample::from_values(s);
        }
        self.step_checked::<true>(&y, substituted)
    }

    /// [`Filter::step`] under `input.policy` = 1 (strict) whatever the configuration says: an
    /// implausible or non-finite input refuses the step (the C library's step).
    #[inline(always)]
    pub fn step_strict(&mut self, x: &StepInput) -> Result<StepReport, InputError> {
        self.step_checked::<false>(x, Substituted::default())
    }

    /// The step of `x` (inputs substituted as `substituted` says) and its fix, as one
    /// transaction; with `COUNT`, a substitution is counted once the step is done, before its
    /// fix (without, `substituted` is none: the strict step).
    #[inline(always)]
    fn step_checked<const COUNT: bool>(
        &mut self,
        x: &StepInput,
        substituted: Substituted,
    ) -> Result<StepReport, InputError> {
        let Some(fix) = x.fix else {
            self.step_dispatch(Held::of(x))?;
            if COUNT {
                self.note_substitution(&substituted);
            }
            return Ok(StepReport {
                substituted,
                fix: None,
            });
        };
        let mut next = self.clone();
        next.step_dispatch(Held::of(x))?;
        if COUNT {
            next.note_substitution(&substituted);
        }
        let outcome = next.fix(&fix)?;
        *self = next;
        Ok(StepReport {
            substituted,
            fix: Some(outcome),
        })
    }

    /// Counts a step with substituted inputs (`kf.bad_inputs`, `kf.status`, the sources'
    /// status).
    #[inline(always)]
    fn note_substitution(&mut self, substituted: &Substituted) {
        if substituted.any() {
            self.kf.bad_inputs += 1;
            self.kf.status = super::KF_STATUS_BAD_INPUT;
            self.note_bad_readings(substituted);
        }
    }

    /// The step on the best instruction set of the CPU.
    #[inline(always)]
    fn step_dispatch(&mut self, x: Held<'_>) -> Result<(), InputError> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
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
    unsafe fn step_avx2(&mut self, x: Held<'_>) -> Result<(), InputError> {
        self.step_portable(x)
    }

    /// [`Filter::step_strict`] without its fix, with the baseline instruction set only, even
    /// on a CPU with AVX2: the yardstick of the test that both builds give the same bits.
    #[doc(hidden)]
    pub fn step_baseline(&mut self, x: &StepInput) -> Result<(), InputError> {
        self.step_portable(Held::of(x))
    }

    /// The step, for any instruction set (inlined into [`Filter::step`] and its AVX2 build);
    /// an accepted sample becomes the last accepted one (what `input.policy` substitutes from).
    #[inline(always)]
    fn step_portable(&mut self, x: Held<'_>) -> Result<(), InputError> {
        let r = self.step_transaction(x);
        if r.is_ok() {
            let (g, a) = (x.gyro, x.accel);
            self.last_imu = [g[0], g[1], g[2], a[0], a[1], a[2]];
        }
        r
    }

    /// The step's transaction ([`Filter::step_portable`] without the last accepted sample).
    #[inline(always)]
    fn step_transaction(&mut self, x: Held<'_>) -> Result<(), InputError> {
        let (dt, gyro, accel, log_speed, log_valid) = x.parts();
        // (NaN fails the comparison.)
        // (NaN fails the comparison.)
        let lateral_plausible = x
            .lateral
            .map_or(true, |s| s.abs() <= self.cfg.log_max_speed);
        if !inputs_plausible(dt, gyro, accel, log_speed, log_valid, &self.cfg) || !lateral_plausible
        {
            check_inputs(
                dt,
                gyro,
                accel,
                x.log_speed_if_valid(),
                x.lateral,
                &self.cfg,
            )?;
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
    fn step_inside_interval(&mut self, x: Held<'_>) -> Result<(), InputError> {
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
    fn advance(&mut self, x: Held<'_>) {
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
                self.grid_point(log_speed, log_valid, x.lateral, &w);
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
        lateral: Option<f64>,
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
                self.note_no_log();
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
        let x = StepInput::imu(0.02, [0.0; 3], [0.0, 0.0, -9.8]).with_log(5.0, true);
        let step = |f: &mut Filter| f.step(&x).map(|_| ());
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
