//! Oscillating motions about a fixed station — classical coning and classical sculling — with
//! their exact IMU increments: the yardsticks of the increment input's coning and sculling
//! compensation (`imu.input = 1`, [`crate::filter`]; derivation in `docs/sensors.md`).
//!
//! The vehicle is at latitude `lat0`, longitude `lon0`, height `h`, at rest on average, and
//! its attitude and position are closed-form functions of time; the IMU's true ω_ib^b and f^b
//! follow from them by the mechanization's own equations (eqs. 1–4: `f^n = dV^n/dt +
//! (2ω_ie^n + ω_en^n) × V^n − g^n`, `ω_ib^b = ω_nb^b + C_n^b (ω_ie^n + ω_en^n)`), so an ideal
//! IMU and a perfect integration would reproduce the truth exactly. The increments
//! `Δθ = ∫ω_ib^b dt` and `Δv = ∫f^b dt` over a sample period are integrated by 8-point
//! Gauss–Legendre quadrature, exact to rounding for these smooth signals (its error is of
//! order (πfh)¹⁶/16! for a sample period h and a frequency f).

use super::Sample;
use crate::attitude::{dcm, euler_from_quat, quat_from_euler, Quat};
use crate::config::Config;
use crate::earth;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Which oscillation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Oscillation {
    /// Classical coning: the body z axis is tilted by `half_angle` \[rad\] from down and its
    /// tilt axis turns about down at `frequency` \[Hz\], the body-to-NED quaternion being
    /// `[cos(α/2), sin(α/2) cos Ωt, sin(α/2) sin Ωt, 0]` (Ω = 2π·frequency). The body rate is
    /// `ω_nb^b = Ω [−sin α sin Ωt, sin α cos Ωt, −(1 − cos α)]`: two rates in quadrature whose
    /// non-commutativity turns the body about z by exactly the opposite of the third.
    Coning {
        /// Cone half-angle α \[rad\].
        half_angle: f64,
        /// Coning frequency \[Hz\].
        frequency: f64,
    },
    /// Classical sculling: the heading oscillates as `ψ₀ sin Ωt` (level) while the vehicle
    /// moves north and back as `X sin Ωt`; the body sees a rate `ψ₀Ω cos Ωt` about z and a
    /// specific force `−XΩ² sin Ωt` along x, whose product rectifies into a steady body-y
    /// specific force that the rotation of x exactly cancels in NED.
    Sculling {
        /// Heading amplitude ψ₀ \[rad\].
        heading_amplitude: f64,
        /// North displacement amplitude X \[m\].
        displacement: f64,
        /// Frequency \[Hz\].
        frequency: f64,
    },
}

/// A truth oscillating about a station (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillatingTruth {
    /// Mean latitude \[rad\].
    pub lat0: f64,
    /// Longitude \[rad\].
    pub lon0: f64,
    /// Height (held) \[m\].
    pub h: f64,
    /// The motion.
    pub motion: Oscillation,
}

/// The n-point Gauss–Legendre nodes and weights on [−1, 1] (Newton on the Legendre
/// polynomial from the Chebyshev guess, to rounding).
fn gauss_legendre<const N: usize>() -> [(f64, f64); N] {
    let mut out = [(0.0, 0.0); N];
    for (i, o) in out.iter_mut().enumerate() {
        let mut x = (PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=N {
                let k = k as f64;
                (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
            }
            dp = N as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        *o = (x, 2.0 / ((1.0 - x * x) * dp * dp));
    }
    out
}

impl OscillatingTruth {
    /// Ω = 2π·frequency \[rad/s\].
    fn omega(&self) -> f64 {
        let f = match self.motion {
            Oscillation::Coning { frequency, .. } | Oscillation::Sculling { frequency, .. } => {
                frequency
            }
        };
        2.0 * PI * f
    }

    /// The north displacement's latitude amplitude \[rad\] (0 for coning).
    fn lat_amplitude(&self) -> f64 {
        match self.motion {
            Oscillation::Coning { .. } => 0.0,
            Oscillation::Sculling { displacement, .. } => {
                displacement / (earth::meridian_radius(self.lat0) + self.h)
            }
        }
    }

    /// The true body-to-NED attitude at `t` \[s\].
    pub fn attitude(&self, t: f64) -> Quat {
        let w = self.omega();
        match self.motion {
            Oscillation::Coning { half_angle, .. } => {
                let (s, c) = (0.5 * half_angle).sin_cos();
                Quat::new(c, s * (w * t).cos(), s * (w * t).sin(), 0.0)
            }
            Oscillation::Sculling {
                heading_amplitude, ..
            } => quat_from_euler(&Vector3::new(0.0, 0.0, heading_amplitude * (w * t).sin())),
        }
    }

    /// The true body rate relative to NED, ω_nb^b [rad/s], at `t`.
    fn omega_nb_b(&self, t: f64) -> Vector3<f64> {
        let w = self.omega();
        match self.motion {
            Oscillation::Coning { half_angle, .. } => {
                let sa = half_angle.sin();
                Vector3::new(
                    -w * sa * (w * t).sin(),
                    w * sa * (w * t).cos(),
                    -w * (1.0 - half_angle.cos()),
                )
            }
            Oscillation::Sculling {
                heading_amplitude, ..
            } => Vector3::new(0.0, 0.0, heading_amplitude * w * (w * t).cos()),
        }
    }

    /// Latitude and longitude \[rad\] at `t`: `L = L₀ + β sin Ωt` (β = X/(R_m(L₀) + h)).
    pub fn position(&self, t: f64) -> (f64, f64) {
        (
            self.lat0 + self.lat_amplitude() * (self.omega() * t).sin(),
            self.lon0,
        )
    }

    /// NED velocity [m/s] and its time derivative [m/s²] at `t`: `V_N = L̇ (R_m(L) + h)`.
    fn velocity_and_accel(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (w, b) = (self.omega(), self.lat_amplitude());
        let (lat, _) = self.position(t);
        let (s, c) = (w * t).sin_cos();
        let (lat_dot, lat_ddot) = (b * w * c, -b * w * w * s);
        let rm = earth::meridian_radius(lat) + self.h;
        let v_n = lat_dot * rm;
        let a_n = lat_ddot * rm + lat_dot * earth::meridian_radius_derivative(lat) * lat_dot;
        (Vector3::new(v_n, 0.0, 0.0), Vector3::new(a_n, 0.0, 0.0))
    }

    /// NED velocity [m/s] at `t`.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        self.velocity_and_accel(t).0
    }

    /// True ω_ib^b [rad/s] and f^b [m/s²] at `t`.
    pub fn imu(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (lat, _) = self.position(t);
        let (v, a) = self.velocity_and_accel(t);
        let c_nb = dcm(&self.attitude(t)).transpose();
        let omega_ie_n = earth::omega_ie_n(lat);
        let omega_en_n = earth::omega_en_n(lat, self.h, &v);
        let f_n = a - earth::gravity_n(lat, self.h) + (2.0 * omega_ie_n + omega_en_n).cross(&v);
        (
            self.omega_nb_b(t) + c_nb * (omega_ie_n + omega_en_n),
            c_nb * f_n,
        )
    }

    /// The exact increments `(Δθ, Δv)` = (∫ω_ib^b dt \[rad\], ∫f^b dt [m/s]) over `[t0, t1]`.
    pub fn increments(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (m, r) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
        let mut d_theta = Vector3::zeros();
        let mut d_v = Vector3::zeros();
        for (x, wt) in gauss_legendre::<8>() {
            let (w, f) = self.imu(m + r * x);
            d_theta += w * (wt * r);
            d_v += f * (wt * r);
        }
        (d_theta, d_v)
    }

    /// `cfg` with the initial solution (`init.*`) of this truth at t = 0, exactly.
    pub fn initial_config(&self, cfg: &Config) -> Config {
        let euler = euler_from_quat(&self.attitude(0.0));
        let (lat, lon) = self.position(0.0);
        let v = self.velocity(0.0);
        Config {
            init_latitude: lat,
            init_longitude: lon,
            init_height: self.h,
            init_v_north: v[0],
            init_v_east: v[1],
            init_roll: euler[0],
            init_pitch: euler[1],
            init_heading: euler[2],
            ..*cfg
        }
    }

    /// Ideal-IMU samples at `rate` \[Hz\]: sample k holds the mean rates over
    /// `[k/rate, (k+1)/rate]`, `Δθ/h` and `Δv/h` (what the filter takes with `imu.input = 1`,
    /// and, held over the step, with `imu.input = 0`); no log reading (`log_valid` and
    /// `log_lateral_valid` false).
    pub fn samples(&self, rate: f64) -> impl Iterator<Item = Sample> + '_ {
        (0u64..).map(move |k| {
            let (t0, t1) = (k as f64 / rate, (k + 1) as f64 / rate);
            let (d_theta, d_v) = self.increments(t0, t1);
            let dt = t1 - t0;
            Sample {
                t: t0,
                dt,
                gyro: (d_theta / dt).into(),
                accel: (d_v / dt).into(),
                log_speed: 0.0,
                log_valid: false,
                log_speed_lateral: 0.0,
                log_lateral_valid: false,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::DEG;

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_15_exactly() {
        let nodes = gauss_legendre::<8>();
        for p in 0..16 {
            let q: f64 = nodes.iter().map(|(x, w)| w * x.powi(p)).sum();
            let exact = if p % 2 == 1 {
                0.0
            } else {
                2.0 / (p + 1) as f64
            };
            assert!((q - exact).abs() < 1e-14, "x^{p}: {q} {exact}");
        }
    }

    /// The closed-form rates and velocities are the derivatives of the closed-form attitude
    /// and position (central differences).
    #[test]
    fn rates_are_the_derivatives_of_the_motion() {
        for motion in [
            Oscillation::Coning {
                half_angle: 0.5 * DEG,
                frequency: 2.0,
            },
            Oscillation::Sculling {
                heading_amplitude: 0.5 * DEG,
                displacement: 0.01,
                frequency: 2.0,
            },
        ] {
            let tr = OscillatingTruth {
                lat0: 37.0 * DEG,
                lon0: 127.0 * DEG,
                h: -100.0,
                motion,
            };
            for t in [0.0, 0.13, 0.61, 7.3] {
                let d = 1e-6;
                // dQ/dt = ½ Q ⊗ [0, ω_nb^b].
                let q_dot = (tr.attitude(t + d) - tr.attitude(t - d)) / (2.0 * d);
                let w = tr.omega_nb_b(t);
                let expect = 0.5
                    * crate::attitude::quat_mul(&tr.attitude(t), &Quat::new(0.0, w[0], w[1], w[2]));
                assert!((q_dot - expect).norm() < 1e-8, "{motion:?} {t}");
                // The north displacement is X sin Ωt (to the radius' change over it).
                let (lat, _) = tr.position(t);
                let north = (lat - tr.lat0) * (earth::meridian_radius(tr.lat0) + tr.h);
                let x = match motion {
                    Oscillation::Sculling { displacement, .. } => displacement,
                    Oscillation::Coning { .. } => 0.0,
                };
                assert!((north - x * (tr.omega() * t).sin()).abs() < 1e-9);
                let (_, a) = tr.velocity_and_accel(t);
                let a_fd = (tr.velocity(t + d)[0] - tr.velocity(t - d)[0]) / (2.0 * d);
                assert!((a_fd - a[0]).abs() < 1e-7, "{motion:?} {t}");
            }
        }
    }

    /// Over whole periods the coning increments' third component is the closed form
    /// −Ω(1 − cos α)h plus the earth rate's share.
    #[test]
    fn coning_increments_match_the_closed_form() {
        let (alpha, f) = (0.5 * DEG, 2.0);
        let tr = OscillatingTruth {
            lat0: 37.0 * DEG,
            lon0: 0.0,
            h: 0.0,
            motion: Oscillation::Coning {
                half_angle: alpha,
                frequency: f,
            },
        };
        let w = 2.0 * PI * f;
        let (t0, t1) = (0.3, 0.31);
        let (d_theta, _) = tr.increments(t0, t1);
        let closed = Vector3::new(
            alpha.sin() * ((w * t1).cos() - (w * t0).cos()),
            alpha.sin() * ((w * t1).sin() - (w * t0).sin()),
            -w * (1.0 - alpha.cos()) * (t1 - t0),
        );
        // The difference is the earth rate resolved in the body over the interval (composite
        // Simpson, 200 panels).
        let n = 400;
        let hs = (t1 - t0) / n as f64;
        let earth_part = (0..=n)
            .map(|i| {
                let wt = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                dcm(&tr.attitude(t0 + i as f64 * hs)).transpose() * earth::omega_ie_n(tr.lat0) * wt
            })
            .sum::<Vector3<f64>>()
            * (hs / 3.0);
        assert!((d_theta - closed - earth_part).norm() < 1e-12);
    }
}
