//! The solution, group by group ([`crate::solution::Group`]): a caller that needs one group
//! computes only that one; [`Filter::solution`] computes them all.

use super::Filter;
use crate::attitude::{euler_from_quat, euler_jacobian};
use crate::solution::{
    AidSolution, EstimateSolution, Group, KfSolution, NavSolution, SigmaSolution, Solution,
};
use crate::state::{BAX, BAY, BGX, BGY, BGZ, CE, CN, LB, PE, PN, Q0, SF, VE, VN};

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// The current solution: navigation state, estimates, sigmas and Kalman counters.
    pub fn solution(&self) -> Solution {
        Solution {
            time: self.time(),
            nav: self.nav_solution(),
            est: self.estimate_solution(),
            sigma: self.sigma_solution(),
            kf: self.kf_solution(),
            aid: self.aid_solution(),
        }
    }

    /// Writes one group of the solution into `s` (and the time, with the navigation group).
    pub fn solution_group(&self, group: Group, s: &mut Solution) {
        match group {
            Group::Nav => {
                s.time = self.time();
                s.nav = self.nav_solution();
            }
            Group::Estimates => s.est = self.estimate_solution(),
            Group::Sigma => s.sigma = self.sigma_solution(),
            Group::Kf => s.kf = self.kf_solution(),
            Group::Aid => s.aid = self.aid_solution(),
        }
    }

    /// The aiding sources' status records, with their time since the last fused reading.
    pub fn aid_solution(&self) -> AidSolution {
        let now = self.time();
        let mut a = self.aid;
        for r in [&mut a.log, &mut a.log_lateral, &mut a.fix] {
            r.time_since_used = now - r.time_since_used;
        }
        a
    }

    /// The navigation solution: position, velocity, Euler angles and quaternion.
    pub fn nav_solution(&self) -> NavSolution {
        let q = self.nav.q_bn;
        let e = euler_from_quat(&q);
        NavSolution {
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
        }
    }

    /// The sensor-error and current estimates.
    pub fn estimate_solution(&self) -> EstimateSolution {
        let est = &self.est;
        EstimateSolution {
            accel_bias_x: est.accel_bias[0],
            accel_bias_y: est.accel_bias[1],
            gyro_bias_x: est.gyro_bias[0],
            gyro_bias_y: est.gyro_bias[1],
            gyro_bias_z: est.gyro_bias[2],
            log_scale_factor: est.log_scale_factor,
            log_bias: est.log_bias,
            current_north: est.current[0],
            current_east: est.current[1],
        }
    }

    /// A counter of the changes of the covariance, the estimates and the Kalman status:
    /// between two states of this filter with the same epoch (steps that stay inside a grid
    /// interval), [`Filter::estimate_solution`], [`Filter::kf_solution`] but for `kf.aligned`
    /// (which follows the heading sigma) and the sigmas other than the attitude's are the
    /// same, so a cache of them may be kept, the attitude sigmas (which follow the attitude)
    /// refreshed by [`Filter::refresh_attitude_sigmas`].
    pub fn grid_epoch(&self) -> u64 {
        self.grid_index
    }

    /// The 1σ of the errors: the square roots of the covariance's diagonal, and for the
    /// attitude the diagonal of `J P_qq Jᵀ` (J = ∂(roll, pitch, heading)/∂q).
    pub fn sigma_solution(&self) -> SigmaSolution {
        let sd = |k: usize| self.p[(k, k)].max(0.0).sqrt();
        let mut s = SigmaSolution {
            v_north: sd(VN),
            v_east: sd(VE),
            roll: 0.0,
            pitch: 0.0,
            heading: 0.0,
            accel_bias_x: sd(BAX),
            accel_bias_y: sd(BAY),
            gyro_bias_x: sd(BGX),
            gyro_bias_y: sd(BGY),
            gyro_bias_z: sd(BGZ),
            log_scale_factor: sd(SF),
            log_bias: sd(LB),
            current_north: sd(CN),
            current_east: sd(CE),
            position_north: sd(PN),
            position_east: sd(PE),
            position_horizontal: (self.p[(PN, PN)].max(0.0) + self.p[(PE, PE)].max(0.0)).sqrt(),
        };
        self.refresh_attitude_sigmas(&mut s);
        s
    }

    /// Writes the attitude sigmas (roll, pitch, heading) of the current state into `s`.
    pub fn refresh_attitude_sigmas(&self, s: &mut SigmaSolution) {
        let j = euler_jacobian(&self.nav.q_bn);
        s.roll = self.attitude_sigma(&j, 0);
        s.pitch = self.attitude_sigma(&j, 1);
        s.heading = self.attitude_sigma(&j, 2);
    }

    /// The 1σ of Euler angle `k` (0 roll, 1 pitch, 2 heading) from the Jacobian `j` of the
    /// Euler angles by the quaternion: √(j_k P_qq j_kᵀ).
    #[inline]
    fn attitude_sigma(&self, j: &nalgebra::Matrix3x4<f64>, k: usize) -> f64 {
        let p_qq = self.p.fixed_view::<4, 4>(Q0, Q0);
        let jk = j.row(k);
        (jk * p_qq * jk.transpose())[(0, 0)].max(0.0).sqrt()
    }

    /// The Kalman filter's counters, status and last innovation, with what is derived from
    /// the state: one heading hypothesis (this filter), and whether the heading 1σ
    /// (`sigma.heading`, exactly as [`Filter::sigma_solution`] gives it) is below
    /// `align.heading_sigma`. The attitude moves it at every step, so unlike the counters
    /// `kf.aligned` may change inside a grid interval.
    pub fn kf_solution(&self) -> KfSolution {
        let heading_sigma = self.attitude_sigma(&euler_jacobian(&self.nav.q_bn), 2);
        KfSolution {
            heading_hypotheses: 1,
            aligned: heading_sigma < self.cfg.align_heading_sigma,
            ..self.kf
        }
    }
}
