//! The gated log update: the innovation gate with hysteresis, the recovery rule, and the
//! feedback and reset of the estimated errors.

use super::health::project_norm_direction;
use super::Filter;
use crate::aiding::{log_measurement, LogEstimates};
use crate::kalman;
use crate::state::{BAX, BAY, BGX, BGY, BGZ, CE, CN, LB, Q0, Q1, Q2, Q3, SF, VE, VN};
use nalgebra::{Vector2, Vector3, Vector4};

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

    /// The gated log update; returns the `KF_STATUS_*` outcome.
    pub(super) fn log_update(&mut self, log_speed: f64) -> i32 {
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
        let q = self.nav.q_bn - Vector4::new(dx[Q0], dx[Q1], dx[Q2], dx[Q3]);
        self.nav.q_bn = q / q.norm();
        self.est.accel_bias += Vector2::new(dx[BAX], dx[BAY]);
        self.est.gyro_bias += Vector3::new(dx[BGX], dx[BGY], dx[BGZ]);
        self.est.log_scale_factor += dx[SF];
        self.est.log_bias += dx[LB];
        self.est.current += Vector2::new(dx[CN], dx[CE]);
        self.p = if REFERENCE {
            u.joseph(&self.p, &m.h, &m.r)
        } else {
            u.joseph_low_rank(&self.p)
        };
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        self.kf.updates += 1;
        outcome
    }
}
