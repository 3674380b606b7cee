//! The truth trajectory: its specification (turns, current, sideslip) and the exact state,
//! body rate and specific force at any time (see the [module documentation](super)).

use super::manoeuvre::Manoeuvre;
use super::rng::Rng;
use crate::attitude::{dcm, quat_from_euler, Quat};
use crate::config::Config;
use crate::earth;
use nalgebra::{Vector2, Vector3};

/// A turn: from `start` \[s\] for `duration` \[s\] at `rate` [rad/s] (positive: to starboard).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turn {
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Heading rate [rad/s].
    pub rate: f64,
}

/// A scalar random series known at knots `k·spacing`, smoothly interpolated between them
/// (smoothstep, so value and rate are continuous and the values at the knots are exact).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct KnotSeries {
    /// Knot spacing \[s\].
    pub spacing: f64,
    /// Values at the knots.
    pub values: Vec<f64>,
}

impl KnotSeries {
    /// A series that is zero everywhere.
    pub fn zero() -> Self {
        KnotSeries {
            spacing: 1.0,
            values: vec![],
        }
    }

    fn locate(&self, t: f64) -> Option<(f64, f64, f64)> {
        if self.values.is_empty() {
            return None;
        }
        let x = (t / self.spacing).max(0.0);
        let k = (x.floor() as usize).min(self.values.len() - 1);
        let a = self.values[k];
        let b = *self.values.get(k + 1).unwrap_or(&a);
        Some((a, b, (x - k as f64).clamp(0.0, 1.0)))
    }

    /// Value at time `t` \[s\].
    pub fn value(&self, t: f64) -> f64 {
        self.locate(t)
            .map_or(0.0, |(a, b, x)| a + (b - a) * x * x * (3.0 - 2.0 * x))
    }

    /// Time derivative at `t` [1/s × unit].
    pub fn rate(&self, t: f64) -> f64 {
        self.locate(t).map_or(0.0, |(a, b, x)| {
            (b - a) * 6.0 * x * (1.0 - x) / self.spacing
        })
    }
}

/// Everything that defines a truth trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySpec {
    /// Start latitude \[rad\].
    pub lat0: f64,
    /// Start longitude \[rad\].
    pub lon0: f64,
    /// Height (held) \[m\].
    pub h: f64,
    /// Initial heading \[rad\].
    pub heading0: f64,
    /// Forward speed through the water [m/s].
    pub speed: f64,
    /// Turns, in time order, not overlapping.
    pub turns: Vec<Turn>,
    /// Sea current north [m/s].
    pub current_north: KnotSeries,
    /// Sea current east [m/s].
    pub current_east: KnotSeries,
    /// Lateral speed through the water (sideslip) [m/s].
    pub sideslip: KnotSeries,
    /// Duration the truth is built for \[s\].
    pub duration: f64,
}

impl TrajectorySpec {
    /// The paper's trajectory (section 5): 4.572 m/s; straight 180 s; +1 °/s for 80 s; straight
    /// 120 s; −1 °/s for 80 s; straight on — starting at the configuration's position and
    /// velocity direction, without current or sideslip ([`Manoeuvre::default`]).
    pub fn paper(cfg: &Config, duration: f64) -> Self {
        Self::with_manoeuvre(cfg, &Manoeuvre::default(), duration)
    }

    /// The trajectory of a manoeuvre ([`Manoeuvre`]: speed and turn pattern), starting at the
    /// configuration's position and velocity direction, without current or sideslip.
    pub fn with_manoeuvre(cfg: &Config, manoeuvre: &Manoeuvre, duration: f64) -> Self {
        TrajectorySpec {
            lat0: cfg.init_latitude,
            lon0: cfg.init_longitude,
            h: cfg.init_height,
            heading0: cfg.init_heading,
            speed: manoeuvre.speed,
            turns: manoeuvre.turns(),
            current_north: KnotSeries::zero(),
            current_east: KnotSeries::zero(),
            sideslip: KnotSeries::zero(),
            duration,
        }
    }

    /// Adds a sea current drawn as a first-order Markov process (stationary 1σ `sigma` [m/s],
    /// τ = d/u) sampled exactly at knots `spacing` apart, and a white sideslip of 1σ
    /// `sideslip_sigma` [m/s] at knots `sideslip_spacing` apart (the filter's update times).
    pub fn with_disturbances(
        mut self,
        rng: &mut Rng,
        sigma: f64,
        correlation_distance: f64,
        spacing: f64,
        sideslip_sigma: f64,
        sideslip_spacing: f64,
    ) -> Self {
        let tau = correlation_distance / self.speed.max(1e-3);
        let n = (self.duration / spacing).ceil() as usize + 2;
        let a = (-spacing / tau).exp();
        let b = sigma * (1.0 - a * a).sqrt();
        for series in [&mut self.current_north, &mut self.current_east] {
            let mut v = sigma * rng.normal();
            let mut values = Vec::with_capacity(n);
            for _ in 0..n {
                values.push(v);
                v = a * v + b * rng.normal();
            }
            *series = KnotSeries { spacing, values };
        }
        let m = (self.duration / sideslip_spacing).ceil() as usize + 2;
        self.sideslip = KnotSeries {
            spacing: sideslip_spacing,
            values: (0..m).map(|_| sideslip_sigma * rng.normal()).collect(),
        };
        self
    }
}

impl TrajectorySpec {
    /// Adds the sideslip of a turn about a pivot point `pivot_x` \[m\] ahead of the IMU
    /// (body x): in a turn at rate ψ̇ the lateral speed through the water at the IMU is
    /// `−pivot_x·ψ̇` (the stern slides out of the turn). Sampled with the existing sideslip on
    /// knots 1 s apart (the turn rate changes at whole seconds), so it builds up over the
    /// second before a turn and decays over the second before its end.
    pub fn with_turn_sideslip(mut self, pivot_x: f64) -> Self {
        if pivot_x == 0.0 {
            return self;
        }
        let probe = Truth::new(TrajectorySpec {
            duration: 0.0,
            ..self.clone()
        });
        let n = self.duration.ceil() as usize + 2;
        let values = (0..n)
            .map(|k| {
                let t = k as f64;
                self.sideslip.value(t) - pivot_x * probe.heading_and_rate(t).1
            })
            .collect();
        self.sideslip = KnotSeries {
            spacing: 1.0,
            values,
        };
        self
    }
}

/// The true state at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthState {
    /// Latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Height \[m\].
    pub h: f64,
    /// NED velocity [m/s].
    pub v_n: Vector3<f64>,
    /// Roll, pitch, heading \[rad\].
    pub euler: Vector3<f64>,
    /// Body-to-NED quaternion.
    pub q_bn: Quat,
    /// Sea current north, east [m/s].
    pub current: Vector2<f64>,
    /// Forward speed through the water [m/s].
    pub speed: f64,
}

/// An exact truth trajectory (see the [module documentation](super)).
#[derive(Clone, Debug)]
pub struct Truth {
    spec: TrajectorySpec,
    /// Heading at each turn boundary: (time, heading, rate after).
    breaks: Vec<(f64, f64, f64)>,
    /// (lat, lon) at whole seconds.
    knots: Vec<(f64, f64)>,
    /// Their time derivatives (`position_rate` at each knot), for the Hermite interpolation.
    knot_rates: Vec<(f64, f64)>,
}

impl Truth {
    /// Builds the truth for `spec` (position integrated on a 1 s grid).
    pub fn new(spec: TrajectorySpec) -> Self {
        let mut breaks = vec![(f64::NEG_INFINITY, spec.heading0, 0.0)];
        let mut psi = spec.heading0;
        let mut t_prev = 0.0;
        let mut rate_prev = 0.0;
        for turn in &spec.turns {
            psi += rate_prev * (turn.start - t_prev);
            breaks.push((turn.start, psi, turn.rate));
            psi += turn.rate * turn.duration;
            breaks.push((turn.start + turn.duration, psi, 0.0));
            t_prev = turn.start + turn.duration;
            rate_prev = 0.0;
        }
        let mut truth = Truth {
            spec,
            breaks,
            knots: vec![],
            knot_rates: vec![],
        };
        let n = truth.spec.duration.ceil() as usize + 2;
        let mut pos = (truth.spec.lat0, truth.spec.lon0);
        truth.knots.push(pos);
        for k in 0..n {
            let sub = 10;
            let h = 1.0 / sub as f64;
            for s in 0..sub {
                let t = k as f64 + s as f64 * h;
                let d1 = truth.position_rate(t, pos);
                if s == 0 {
                    // The rate at knot k (t = k, pos = knots[k]).
                    truth.knot_rates.push(d1);
                }
                let d2 = truth.position_rate(
                    t + 0.5 * h,
                    (pos.0 + 0.5 * h * d1.0, pos.1 + 0.5 * h * d1.1),
                );
                let d3 = truth.position_rate(
                    t + 0.5 * h,
                    (pos.0 + 0.5 * h * d2.0, pos.1 + 0.5 * h * d2.1),
                );
                let d4 = truth.position_rate(t + h, (pos.0 + h * d3.0, pos.1 + h * d3.1));
                pos.0 += h / 6.0 * (d1.0 + 2.0 * d2.0 + 2.0 * d3.0 + d4.0);
                pos.1 += h / 6.0 * (d1.1 + 2.0 * d2.1 + 2.0 * d3.1 + d4.1);
            }
            truth.knots.push(pos);
        }
        let last = truth.knots.len() - 1;
        let d = truth.position_rate(last as f64, truth.knots[last]);
        truth.knot_rates.push(d);
        truth
    }

    /// The specification this truth was built from.
    pub fn spec(&self) -> &TrajectorySpec {
        &self.spec
    }

    fn heading_and_rate(&self, t: f64) -> (f64, f64) {
        let &(t0, psi0, rate) = self
            .breaks
            .iter()
            .rev()
            .find(|b| b.0 <= t)
            .expect("first break is -inf");
        let t0 = if t0.is_finite() { t0 } else { 0.0 };
        (psi0 + rate * (t - t0), rate)
    }

    /// Ground velocity V^n [m/s] and its derivative [m/s²] at `t`.
    fn velocity_and_accel(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (psi, rate) = self.heading_and_rate(t);
        let (s, c) = psi.sin_cos();
        let u = self.spec.speed;
        let vs = self.spec.sideslip.value(t);
        let vs_dot = self.spec.sideslip.rate(t);
        let v = Vector3::new(
            u * c - vs * s + self.spec.current_north.value(t),
            u * s + vs * c + self.spec.current_east.value(t),
            0.0,
        );
        let a = Vector3::new(
            -rate * (u * s + vs * c) - vs_dot * s + self.spec.current_north.rate(t),
            rate * (u * c - vs * s) + vs_dot * c + self.spec.current_east.rate(t),
            0.0,
        );
        (v, a)
    }

    fn position_rate(&self, t: f64, (lat, _lon): (f64, f64)) -> (f64, f64) {
        let (v, _) = self.velocity_and_accel(t);
        let h = self.spec.h;
        (
            v[0] / (earth::meridian_radius(lat) + h),
            v[1] / ((earth::transverse_radius(lat) + h) * lat.cos()),
        )
    }

    /// Latitude and longitude \[rad\] at `t` \[s\] (cubic Hermite between the 1 s knots).
    pub fn position(&self, t: f64) -> (f64, f64) {
        let k = (t.max(0.0).floor() as usize).min(self.knots.len() - 2);
        let x = t - k as f64;
        let (p0, p1) = (self.knots[k], self.knots[k + 1]);
        let (d0, d1) = (self.knot_rates[k], self.knot_rates[k + 1]);
        let h00 = 2.0 * x.powi(3) - 3.0 * x * x + 1.0;
        let h10 = x.powi(3) - 2.0 * x * x + x;
        let h01 = -2.0 * x.powi(3) + 3.0 * x * x;
        let h11 = x.powi(3) - x * x;
        (
            h00 * p0.0 + h10 * d0.0 + h01 * p1.0 + h11 * d1.0,
            earth::wrap_pi(h00 * p0.1 + h10 * d0.1 + h01 * p1.1 + h11 * d1.1),
        )
    }

    /// The full true state at `t` \[s\].
    pub fn state(&self, t: f64) -> TruthState {
        let (lat, lon) = self.position(t);
        let (v_n, _) = self.velocity_and_accel(t);
        let (psi, _) = self.heading_and_rate(t);
        let euler = Vector3::new(0.0, 0.0, earth::wrap_pi(psi));
        TruthState {
            lat,
            lon,
            h: self.spec.h,
            v_n,
            euler,
            q_bn: quat_from_euler(&euler),
            current: Vector2::new(
                self.spec.current_north.value(t),
                self.spec.current_east.value(t),
            ),
            speed: self.spec.speed,
        }
    }

    /// The body's true rate relative to the Earth ω_eb^b [rad/s] at `t`: the turn rate
    /// plus the transport rate (the truth is level, so `ω_nb^b = [0, 0, ψ̇]`).
    pub fn omega_eb_b(&self, t: f64) -> Vector3<f64> {
        let (lat, _) = self.position(t);
        let (v, _) = self.velocity_and_accel(t);
        let (psi, rate) = self.heading_and_rate(t);
        let c_nb = dcm(&quat_from_euler(&Vector3::new(0.0, 0.0, psi))).transpose();
        c_nb * earth::omega_en_n(lat, self.spec.h, &v) + Vector3::new(0.0, 0.0, rate)
    }

    /// The true velocity through the water, body axes [m/s], at `t` of the body point
    /// `r_b` \[m\] (relative to the IMU): `[u, v_s(t), 0]ᵀ + ω_eb^b × r_b`.
    pub fn water_velocity_b(&self, t: f64, r_b: &Vector3<f64>) -> Vector3<f64> {
        let w = Vector3::new(self.spec.speed, self.spec.sideslip.value(t), 0.0);
        if *r_b == Vector3::zeros() {
            w
        } else {
            w + self.omega_eb_b(t).cross(r_b)
        }
    }

    /// True body rate ω_ib^b [rad/s] and specific force f^b [m/s²] at `t`.
    pub fn imu(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (lat, _) = self.position(t);
        let h = self.spec.h;
        let (v, a) = self.velocity_and_accel(t);
        let (psi, rate) = self.heading_and_rate(t);
        let q = quat_from_euler(&Vector3::new(0.0, 0.0, psi));
        let c_nb = dcm(&q).transpose();
        let omega_ie_n = earth::omega_ie_n(lat);
        let omega_en_n = earth::omega_en_n(lat, h, &v);
        let omega_ib_b = c_nb * (omega_ie_n + omega_en_n) + Vector3::new(0.0, 0.0, rate);
        let f_n = a - earth::gravity_n(lat, h) + (2.0 * omega_ie_n + omega_en_n).cross(&v);
        (omega_ib_b, c_nb * f_n)
    }

    /// Means of ω_ib^b and f^b over `[t0, t1]`, split at whole seconds (where the motion may
    /// change its rate), 3-point Gauss–Legendre on each piece.
    pub fn imu_mean(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
        let mut w = Vector3::zeros();
        let mut f = Vector3::zeros();
        let nodes = [
            (-(0.6f64).sqrt(), 5.0 / 9.0),
            (0.0, 8.0 / 9.0),
            ((0.6f64).sqrt(), 5.0 / 9.0),
        ];
        let mut a = t0;
        while a < t1 {
            let next_whole = (a + 1e-9).floor() + 1.0;
            let b = if next_whole < t1 - 1e-9 {
                next_whole
            } else {
                t1
            };
            let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
            for (x, wt) in nodes {
                let (wi, fi) = self.imu(m + r * x);
                w += wi * (wt * r);
                f += fi * (wt * r);
            }
            a = b;
        }
        (w / (t1 - t0), f / (t1 - t0))
    }
}
