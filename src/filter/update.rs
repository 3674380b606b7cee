//! The gated updates — the log's (with the innovation gate's hysteresis and the recovery
//! rule) and the position fix's — and the feedback and reset of the estimated errors.

use super::health::project_norm_direction;
use super::inputs::{nav_in_domain, InputError, MAX_LATITUDE};
use super::Filter;
use crate::aiding::{
    installed_log_measurement, position_fix_measurement, LateralReading, LeverArm, LogEstimates,
    Measurement, PositionFix,
};
use crate::earth;
use crate::inputs::{Input, Substituted, FIX_INPUTS};
use crate::kalman::{self, Gain, VecN};
use crate::solution::{
    AidStatus, AID_STATUS_BAD_INPUT, AID_STATUS_FUSED, AID_STATUS_NO_READING, AID_STATUS_REFUSED,
};
use crate::state::{BAX, BAY, BGX, BGY, BGZ, CE, CN, LB, N, PE, PN, Q0, Q1, Q2, Q3, SF, VE, VN};
use nalgebra::{Vector2, Vector3, Vector4};

/// The largest 1σ a position fix may state \[m\] (a larger one is almost surely a unit error;
/// it would carry no information anyway).
pub const MAX_FIX_SIGMA: f64 = 1e5;

/// What became of a position fix that passed the input checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixOutcome {
    /// Applied: the position (and, through their correlations, the other states) corrected.
    Applied {
        /// Normalised innovation squared of the fix.
        nis: f64,
    },
    /// Refused by the gate (`fix.gate`): the navigation solution, estimates and covariance are
    /// unchanged; `kf.fix_rejected` counts it and `kf.status` says so.
    Rejected {
        /// Normalised innovation squared of the fix.
        nis: f64,
    },
}

/// The growth of the innovation's norm, from the first refusal of a run of refusals, from
/// which the run is taken for INS drift (re-acquisition) although it did not start after a
/// free-inertial gap: a wrong log shows its error at the first refusal, and it stays (plus the
/// INS's own slow drift); a free-running INS whose error was already beyond its covariance
/// (a gross tilt or heading error in the alignment) makes an innovation that grows with the
/// velocity error, from the size that was last refused.
pub const DRIFT_GROWTH: f64 = 2.0;

/// `kf.status`: normal operation (aligning, or aligned), last update applied.
pub const KF_STATUS_NORMAL: i32 = 0;
/// `kf.status`: coasting: the log was invalid at the last scheduled update.
pub const KF_STATUS_COASTING: i32 = 1;
/// `kf.status`: the last update was rejected by the innovation gate.
pub const KF_STATUS_REJECTED: i32 = 2;
/// `kf.status`: the last update was accepted after `kf.max_rejections` rejections in a row
/// (or a multiple), once the recovery rule had re-inflated the log-bias and current variances
/// by their initial values, with the log bias and current it implies plausible.
pub const KF_STATUS_INFLATED: i32 = 3;
/// `kf.status`: the covariance was found not positive semi-definite (or not finite) since the
/// last scheduled update and was repaired.
pub const KF_STATUS_REPAIRED: i32 = 4;
/// `kf.status`: the last position fix was refused by its gate (`fix.gate`); the next
/// scheduled log update sets the status anew.
pub const KF_STATUS_FIX_REJECTED: i32 = 5;
/// `kf.status`: the last update re-acquired the log after a free-inertial gap: rejected
/// `kf.reacquire_rejections` times in a row after the gap, it was accepted once the
/// velocity, attitude and position covariance had been rescaled to the innovation (by at most
/// `kf.plausibility` in sigma).
pub const KF_STATUS_REACQUIRED: i32 = 6;
/// `kf.status`: the log is refused as inconsistent: the recovery rule found no log bias and
/// current within `kf.plausibility` prior sigmas that explain it (and no re-acquisition
/// did); it stays refused, the rule retried after every further `kf.max_rejections`
/// rejections, until an update is accepted (the covariance, untouched, keeps growing with the
/// free-inertial time meanwhile).
pub const KF_STATUS_LOG_INCONSISTENT: i32 = 7;
/// `kf.status`: the last step had an implausible or non-finite input substituted
/// (`input.policy` = 0, counted in `kf.bad_inputs`); the next scheduled log update sets the
/// status anew.
pub const KF_STATUS_BAD_INPUT: i32 = 8;
/// Every `kf.status` value, in order (0, 1, …).
pub const KF_STATUS_VALUES: [i32; 9] = [
    KF_STATUS_NORMAL,
    KF_STATUS_COASTING,
    KF_STATUS_REJECTED,
    KF_STATUS_INFLATED,
    KF_STATUS_REPAIRED,
    KF_STATUS_FIX_REJECTED,
    KF_STATUS_REACQUIRED,
    KF_STATUS_LOG_INCONSISTENT,
    KF_STATUS_BAD_INPUT,
];

impl<const REFERENCE: bool> Filter<REFERENCE> {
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

    /// The log's lever arm `r^b` \[m\] (`log.lever_arm_x`, `_y`, `_z`).
    pub fn lever_arm(&self) -> Vector3<f64> {
        Vector3::new(
            self.cfg.log_lever_arm_x,
            self.cfg.log_lever_arm_y,
            self.cfg.log_lever_arm_z,
        )
    }

    /// The gated log update with a dual-axis log's lateral reading `lateral` (used when
    /// valid) and the compensated body rate `omega_ib_b` [rad/s] of the sub-step that reached
    /// the update (for the lever arm, [`installed_log_measurement`]); returns the
    /// `KF_STATUS_*` outcome.
    ///
    /// An innovation inside the gate is applied. A run of rejections is classified at its
    /// first rejection: **INS drift** when it starts after a free-inertial gap of at least
    /// `kf.reacquire_gap` (or within `kf.max_rejections` updates of the end of such a gap),
    /// otherwise **log wrong**. In a drift run, from the `kf.reacquire_rejections`-th
    /// rejection on, the log is re-acquired ([`Filter::reacquire`]) when the rescaling it needs
    /// is plausible. In either run, after `kf.max_rejections` rejections the recovery rule
    /// ([`Filter::recover`]) tries the log-bias and current hypothesis, bounded by its
    /// plausibility, and again after every further `kf.max_rejections`; once it has failed,
    /// the log is refused as inconsistent ([`KF_STATUS_LOG_INCONSISTENT`]) until an update is
    /// accepted.
    pub(super) fn log_update(
        &mut self,
        log_speed: f64,
        lateral: Option<f64>,
        omega_ib_b: &Vector3<f64>,
    ) -> i32 {
        let mut tested = None;
        let status = self.log_update_gated(log_speed, lateral, omega_ib_b, &mut tested);
        if let Some(t) = tested {
            let fused = matches!(
                status,
                KF_STATUS_NORMAL | KF_STATUS_INFLATED | KF_STATUS_REACQUIRED
            );
            self.note_log(Some(&t), lateral.is_some(), fused, self.time());
        }
        status
    }

    /// [`Filter::log_update`] without the sources' records: it leaves in `tested` the
    /// innovation, its covariance and the gate of its decision.
    fn log_update_gated(
        &mut self,
        log_speed: f64,
        lateral: Option<f64>,
        omega_ib_b: &Vector3<f64>,
        tested: &mut Option<Tested>,
    ) -> i32 {
        let est = LogEstimates {
            scale_factor: self.est.log_scale_factor,
            bias: self.est.log_bias,
            current: self.est.current,
        };
        let u_h = self.speed_through_water();
        let lever = LeverArm {
            r_b: self.lever_arm(),
            omega_ib_b: *omega_ib_b,
            omega_ie_n: earth::omega_ie_n(self.nav.lat),
        };
        let m = installed_log_measurement(
            &self.nav.v_n,
            &self.nav.q_bn,
            log_speed,
            u_h,
            &est,
            self.cfg.noise_log,
            &lever,
            lateral
                .map(|speed| LateralReading {
                    speed,
                    sigma: self.cfg.noise_log_lateral,
                })
                .as_ref(),
        );
        let now = self.time();
        // The gain first: the posterior covariance is formed only for an accepted innovation.
        let Some(u) = kalman::gain(&self.p, &m.z, &m.h, &m.r) else {
            self.note_log(None, lateral.is_some(), false, now);
            return self.refuse();
        };
        self.kf.innovation_north = m.z[0];
        self.kf.innovation_east = m.z[1];
        self.kf.nis = u.nis;
        self.add_likelihood(&u);
        // Hysteresis: once rejecting, accept again only below the (lower) recovery gate, so
        // that a persistent fault is not let in by a noise dip.
        let gate = if self.kf.consecutive_rejections > 0 {
            self.cfg.kf_recovery_gate.min(self.cfg.kf_gate)
        } else {
            self.cfg.kf_gate
        };
        *tested = Some(Tested::of(&m, &u, gate));
        if u.nis <= gate {
            self.accept(&u, &m, now, true);
            return KF_STATUS_NORMAL;
        }
        let c = self.kf.consecutive_rejections as f64;
        let innovation = m.z.norm();
        if c == 0.0 {
            // A new run of rejections: INS drift after a free-inertial gap, or a wrong log?
            let h = &self.aiding;
            let window = f64::from(self.cfg.kf_max_rejections) * self.cfg.kf_period;
            self.aiding.drift_run = now - h.last_aided >= self.cfg.kf_reacquire_gap
                || (h.gap_before_streak >= self.cfg.kf_reacquire_gap
                    && now - h.streak_start < window);
            self.aiding.first_rejected_innovation = innovation;
        } else if innovation >= DRIFT_GROWTH * self.aiding.first_rejected_innovation {
            // The innovation grew while the log was refused: a wrong log is a step (its
            // innovation is there at the first refusal), the free-running INS's error grows.
            self.aiding.drift_run = true;
        }
        if self.aiding.drift_run && c + 1.0 >= f64::from(self.cfg.kf_reacquire_rejections) {
            if let Some(v) = self.reacquire(&m) {
                self.kf.nis = v.nis;
                *tested = Some(Tested::of(&m, &v, self.cfg.kf_gate));
                // (Not an aiding that ends the drift: `last_aided` stays before the gap.)
                self.accept(&v, &m, now, false);
                return KF_STATUS_REACQUIRED;
            }
        }
        let max = f64::from(self.cfg.kf_max_rejections);
        if c >= max && (c - max) % max == 0.0 {
            if let Some((p, v)) = self.recover(&m) {
                self.kf.nis = v.nis;
                *tested = Some(Tested::of(&m, &v, self.cfg.kf_gate));
                self.p = p;
                self.accept(&v, &m, now, true);
                return KF_STATUS_INFLATED;
            }
            self.aiding.log_inconsistent = true;
        }
        self.refuse()
    }

    /// Counts a refused log update; returns its status.
    fn refuse(&mut self) -> i32 {
        self.kf.rejected += 1;
        self.kf.consecutive_rejections += 1;
        if self.aiding.log_inconsistent {
            KF_STATUS_LOG_INCONSISTENT
        } else {
            KF_STATUS_REJECTED
        }
    }

    /// Applies an accepted log update and records it in the aiding history (`aided`: whether
    /// it ends a free-inertial gap).
    fn accept(&mut self, u: &Gain, m: &Measurement, now: f64, aided: bool) {
        self.kf.consecutive_rejections = 0;
        self.aiding.log_inconsistent = false;
        if aided {
            self.mark_aided(now);
        }
        self.apply(u, m);
        self.kf.updates += 1;
    }

    /// Records an accepted aiding (log update or position fix) at `now`.
    fn mark_aided(&mut self, now: f64) {
        let h = &mut self.aiding;
        let gap = now - h.last_aided;
        // A gap longer than two update periods ends a run of accepted updates.
        if gap > 2.0 * self.cfg.kf_period * (1.0 + 1e-9) {
            h.gap_before_streak = gap;
            h.streak_start = now;
        }
        h.last_aided = now;
    }

    /// The recovery rule (the log is wrong): the log bias or the current changed. Gives
    /// those states their initial variance on top of what they have (the INS's own velocity
    /// and attitude keep theirs) and retries the update with the normal gate. The log is let
    /// in only if it is plausible: if the log bias and current needed to explain it stay
    /// within `k = kf.plausibility` prior sigmas (`sigma0.log_bias`, `sigma0.current`) — the
    /// estimates `b̂ + δb`, `ĉ + δc` of the same update with `(k σ₀)²` added to those states
    /// instead (a prior that lets them go as far as the bound), each within `k σ₀`. Returns
    /// the inflated covariance and the gain, or `None` (the covariance is then left as it
    /// was).
    fn recover(&self, m: &Measurement) -> Option<(crate::error_model::MatN, Gain)> {
        let inflated = |k: f64| {
            let mut p = self.p;
            p[(LB, LB)] += (k * self.cfg.sigma0_log_bias).powi(2);
            p[(CN, CN)] += (k * self.cfg.sigma0_current).powi(2);
            p[(CE, CE)] += (k * self.cfg.sigma0_current).powi(2);
            p
        };
        let k = self.cfg.kf_plausibility;
        let needed = kalman::gain(&inflated(k), &m.z, &m.h, &m.r)?;
        let bias = self.est.log_bias + needed.dx[LB];
        let current = self.est.current + Vector2::new(needed.dx[CN], needed.dx[CE]);
        let plausible = bias.abs() <= k * self.cfg.sigma0_log_bias
            && current
                .iter()
                .all(|c| c.abs() <= k * self.cfg.sigma0_current);
        let p = inflated(1.0);
        let v = kalman::gain(&p, &m.z, &m.h, &m.r)?;
        (v.nis <= self.cfg.kf_gate && plausible).then_some((p, v))
    }

    /// Re-acquisition after a free-inertial gap (the INS drifted): the innovation says the
    /// velocity, attitude and position errors grew beyond their covariance, so the INS error
    /// model (the navigation errors and the IMU biases that drive their growth) was
    /// overconfident. Scales that block of P (rows and columns of δV, δq, δp, B_a, δω) by the smallest `s² ∈ [1, kf.plausibility²]` —
    /// `P ← D P D`, `D = diag(s I₁₃, I₄)`, which keeps P positive semi-definite and the
    /// correlations with the sensor states — for which the innovation's NIS falls to its
    /// expected value 2 (or to `kf.recovery_gate` at the bound), and commits it. Returns the
    /// gain with the scaled covariance, or `None` (nothing changed) if even the bound does not
    /// bring the NIS below `kf.recovery_gate`.
    fn reacquire(&mut self, m: &Measurement) -> Option<Gain> {
        // The INS states: velocity, attitude, position and the IMU biases that drive them.
        const D: usize = BGZ + 1;
        let scaled = |s: f64| {
            let mut p = self.p;
            for i in 0..N {
                for j in 0..N {
                    let f = (if i < D { s } else { 1.0 }) * (if j < D { s } else { 1.0 });
                    p[(i, j)] *= f;
                }
            }
            p
        };
        let nis =
            |s: f64| kalman::gain(&scaled(s), &m.z, &m.h, &m.r).map_or(f64::INFINITY, |g| g.nis);
        let s_max = self.cfg.kf_plausibility;
        let target = 2.0;
        let s = if nis(s_max) > target {
            s_max
        } else {
            // Bisection for the smallest scale with NIS ≤ 2 (the NIS falls as s grows).
            let (mut lo, mut hi) = (1.0, s_max);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if nis(mid) > target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        let p = scaled(s);
        let g = kalman::gain(&p, &m.z, &m.h, &m.r)?;
        if g.nis > self.cfg.kf_recovery_gate.max(target) {
            return None;
        }
        self.p = p;
        Some(g)
    }
    /// Applies an accepted update: feedback of `K z` and reset of the error state, the
    /// Joseph-form posterior, the tangent projection of the quaternion block.
    fn apply(&mut self, u: &Gain, m: &Measurement) {
        self.feed_back(&u.dx);
        self.p = if REFERENCE {
            u.joseph(&self.p, &m.h, &m.r)
        } else {
            u.joseph_low_rank(&self.p)
        };
        project_norm_direction(&mut self.p, &self.nav.q_bn);
    }

    /// Feeds the estimated errors `dx` back into the navigation solution and the estimates
    /// (signs of [`crate::state`]).
    fn feed_back(&mut self, dx: &VecN) {
        let nav = &mut self.nav;
        let rm = earth::meridian_radius(nav.lat) + nav.h;
        let rt_cos = (earth::transverse_radius(nav.lat) + nav.h) * nav.lat.cos();
        nav.lat -= dx[PN] / rm;
        nav.lon = earth::wrap_pi(nav.lon - dx[PE] / rt_cos);
        nav.v_n[0] -= dx[VN];
        nav.v_n[1] -= dx[VE];
        let q = nav.q_bn - Vector4::new(dx[Q0], dx[Q1], dx[Q2], dx[Q3]);
        nav.q_bn = q / q.norm();
        self.est.accel_bias += Vector2::new(dx[BAX], dx[BAY]);
        self.est.gyro_bias += Vector3::new(dx[BGX], dx[BGY], dx[BGZ]);
        self.est.log_scale_factor += dx[SF];
        self.est.log_bias += dx[LB];
        self.est.current += Vector2::new(dx[CN], dx[CE]);
    }

    /// Applies a position fix now: its time of validity is the filter's current time
    /// ([`Filter::time`]). The covariance is first propagated from the last grid point to now,
    /// then the fix's innovation is gated against `fix.gate`.
    ///
    /// A fix with a non-finite value, a latitude beyond ±[`MAX_LATITUDE`], a longitude beyond
    /// ±π or a σ outside (0, [`MAX_FIX_SIGMA`]] is an [`InputError`] and changes nothing; so
    /// does one whose correction would leave the valid domain. A fix refused by the gate
    /// changes only the counters and the status ([`FixOutcome::Rejected`]).
    pub fn fix(&mut self, fix: &PositionFix) -> Result<FixOutcome, InputError> {
        check_fix(fix)?;
        let mut next = self.clone();
        // (At a grid point the covariance is already the current one.)
        if next.acc_dt > next.prop_dt {
            next.propagate_covariance();
        }
        let m = position_fix_measurement(next.nav.lat, next.nav.lon, next.nav.h, fix);
        let gain = kalman::gain(&next.p, &m.z, &m.h, &m.r);
        let gated = gain.filter(|u| u.nis <= self.cfg.fix_gate);
        let Some(u) = gated else {
            let refused = gain;
            if let Some(u) = &refused {
                self.add_likelihood(u);
            }
            let nis = refused.as_ref().map_or(f64::INFINITY, |u| u.nis);
            self.kf.fix_rejected += 1;
            self.kf.status = KF_STATUS_FIX_REJECTED;
            let tested = refused.map(|u| Tested::of(&m, &u, self.cfg.fix_gate));
            note(&mut self.aid.fix, tested.as_ref(), false, next.time());
            return Ok(FixOutcome::Rejected { nis });
        };
        next.add_likelihood(&u);
        next.apply(&u, &m);
        next.kf.fix_updates += 1;
        let now = next.time();
        let tested = Tested::of(&m, &u, next.cfg.fix_gate);
        note(&mut next.aid.fix, Some(&tested), true, now);
        next.mark_aided(now);
        if !nav_in_domain(&next.nav) || !(0..crate::state::N).all(|k| next.p[(k, k)].is_finite()) {
            return Err(InputError::Diverged {
                what: "navigation solution",
            });
        }
        *self = next;
        Ok(FixOutcome::Applied { nis: u.nis })
    }
}

/// The start value of `fix.sigma` \[m\] where an interface holds one.
pub const FIX_SIGMA_START: f64 = 5.0;

/// Checks a position fix's values without touching any state.
pub fn check_fix(fix: &PositionFix) -> Result<(), InputError> {
    let [lat, lon, sigma] = FIX_INPUTS.map(Input::name);
    let checks = [
        (lat, fix.latitude, MAX_LATITUDE),
        (lon, fix.longitude, std::f64::consts::PI),
        (sigma, fix.sigma, MAX_FIX_SIGMA),
    ];
    for (name, value, limit) in checks {
        if !value.is_finite() {
            return Err(InputError::NotFinite { name, value });
        }
        if value.abs() > limit {
            return Err(InputError::OutOfRange { name, value, limit });
        }
    }
    if fix.sigma <= 0.0 {
        return Err(InputError::NotPositive {
            name: sigma,
            value: fix.sigma,
        });
    }
    Ok(())
}

/// A reading's innovation as its gate tested it: `z`, its covariance `S`, its NIS and the
/// gate.
pub(super) struct Tested {
    z: Vector2<f64>,
    s: nalgebra::Matrix2<f64>,
    nis: f64,
    gate: f64,
}

impl Tested {
    /// The innovation of `m` with the gain `u` (its `S` and NIS), tested against `gate`.
    fn of(m: &Measurement, u: &Gain, gate: f64) -> Self {
        Tested {
            z: m.z,
            s: u.s,
            nis: u.nis,
            gate,
        }
    }
}

/// Records a reading of a source in its status record: `tested` its innovation (`None`: no
/// innovation could be formed, the last one stays), whether it was fused, at time `now` \[s\].
fn note(rec: &mut AidStatus, tested: Option<&Tested>, fused: bool, now: f64) {
    if let Some(t) = tested {
        rec.innovation_north = t.z[0];
        rec.innovation_east = t.z[1];
        rec.innovation_sigma_north = t.s[(0, 0)].max(0.0).sqrt();
        rec.innovation_sigma_east = t.s[(1, 1)].max(0.0).sqrt();
        rec.test_ratio = t.nis / t.gate;
    }
    count(rec, fused, now);
}

/// Counts a reading fused or refused at `now` in a source's record.
fn count(rec: &mut AidStatus, fused: bool, now: f64) {
    if fused {
        rec.used += 1;
        rec.status = AID_STATUS_FUSED;
        rec.time_since_used = now;
    } else {
        rec.refused += 1;
        rec.status = AID_STATUS_REFUSED;
    }
}

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Records a log update in the log's record and, when `with_lateral`, in the lateral
    /// reading's (the part of the innovation along the body's starboard axis, with its σ;
    /// the update's test ratio); without, the lateral reading was not there when due.
    fn note_log(&mut self, tested: Option<&Tested>, with_lateral: bool, fused: bool, now: f64) {
        note(&mut self.aid.log, tested, fused, now);
        if !with_lateral {
            self.aid.log_lateral.status = AID_STATUS_NO_READING;
            return;
        }
        let lateral = tested.map(|t| {
            // The body's starboard axis in the horizontal plane, as a unit N, E vector.
            let c = crate::attitude::dcm(&self.nav.q_bn);
            let y = Vector2::new(c[(0, 1)], c[(1, 1)]);
            let y = y / y.norm().max(f64::MIN_POSITIVE);
            let (z_y, var_y) = (y.dot(&t.z), (y.transpose() * t.s * y)[(0, 0)]);
            (y * z_y, y.abs() * var_y.max(0.0).sqrt())
        });
        let rec = &mut self.aid.log_lateral;
        if let Some((z_y, sigma_y)) = lateral {
            rec.innovation_north = z_y[0];
            rec.innovation_east = z_y[1];
            rec.innovation_sigma_north = sigma_y[0];
            rec.innovation_sigma_east = sigma_y[1];
            rec.test_ratio = self.aid.log.test_ratio;
        }
        count(rec, fused, now);
    }

    /// Adds an innovation's log-likelihood to [`Filter::log_likelihood`]: `−½ (min(NIS,
    /// kf.gate) + ln det(2π S))`, its NIS capped at the gate so that one outlier (which the
    /// gate refuses) weighs like a refused innovation, not more.
    fn add_likelihood(&mut self, u: &Gain) {
        let det = u.s.determinant().max(f64::MIN_POSITIVE);
        let two_pi = 2.0 * std::f64::consts::PI;
        self.log_likelihood -= 0.5 * (u.nis.min(self.cfg.kf_gate) + (two_pi * two_pi * det).ln());
    }

    /// The sum of the log-likelihoods of every innovation the filter formed (log updates,
    /// accepted or refused, and position fixes), each `−½ (min(NIS, kf.gate) + ln det(2π S))`:
    /// how well the filter's predictions have explained its aiding, the weight of a heading
    /// hypothesis ([`crate::heading`]).
    pub fn log_likelihood(&self) -> f64 {
        self.log_likelihood
    }

    /// Records a due log update without a valid log reading.
    pub(super) fn note_no_log(&mut self) {
        self.aid.log.status = AID_STATUS_NO_READING;
        self.aid.log_lateral.status = AID_STATUS_NO_READING;
    }

    /// Records the sources whose reading a step found implausible.
    pub(super) fn note_bad_readings(&mut self, substituted: &Substituted) {
        if substituted.log_speed {
            self.aid.log.status = AID_STATUS_BAD_INPUT;
        }
        if substituted.log_speed_lateral {
            self.aid.log_lateral.status = AID_STATUS_BAD_INPUT;
        }
    }
}
