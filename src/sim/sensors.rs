//! The simulated sensors: the IMU's interval means with biases and white noise, and the
//! log's reading (scale factor, bias, noise; lever arm, a dual-axis log).

use super::rng::Rng;
use super::truth::Truth;
use crate::config::Config;
use nalgebra::{Matrix3, Vector3};

/// Sensor errors injected by the simulator (measured = true + error).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SensorErrors {
    /// Gyro bias, body x, y, z [rad/s].
    pub gyro_bias: Vector3<f64>,
    /// Accelerometer bias, body x, y, z [m/s²].
    pub accel_bias: Vector3<f64>,
    /// Gyro white-noise density [rad/s/√Hz].
    pub gyro_noise: f64,
    /// Accelerometer white-noise density [m/s²/√Hz].
    pub accel_noise: f64,
    /// Log scale-factor error [-].
    pub log_scale_factor: f64,
    /// Log bias [m/s].
    pub log_bias: f64,
    /// Log white noise, 1σ per sample [m/s].
    pub log_noise: f64,
}

impl SensorErrors {
    /// Draws biases and log errors from the configuration's initial sigmas and takes its noise
    /// figures (the accelerometer z bias is zero: the filter does not model it).
    pub fn draw(cfg: &Config, rng: &mut Rng) -> Self {
        let sa = cfg.sigma0_accel_bias;
        let sg = cfg.sigma0_gyro_bias;
        SensorErrors {
            gyro_bias: Vector3::new(sg * rng.normal(), sg * rng.normal(), sg * rng.normal()),
            accel_bias: Vector3::new(sa * rng.normal(), sa * rng.normal(), 0.0),
            gyro_noise: cfg.noise_gyro,
            accel_noise: cfg.noise_accel,
            log_scale_factor: cfg.sigma0_log_scale_factor * rng.normal(),
            log_bias: cfg.sigma0_log_bias * rng.normal(),
            log_noise: cfg.noise_log,
        }
    }
}

/// How the simulated log is installed: where its sensor is, and whether it also measures
/// the lateral speed (a dual-axis log).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LogInstallation {
    /// Position of the log's sensor relative to the IMU, body axes \[m\]: the log reads the
    /// water velocity at that point ([`Truth::water_velocity_b`]).
    pub lever_arm_b: Vector3<f64>,
    /// A dual-axis log: the 1σ white noise of its lateral reading per sample [m/s] (no
    /// scale factor or bias on the lateral axis); `None`: a single-axis log.
    pub lateral_noise: Option<f64>,
}

/// One simulated input sample, held over `[t, t + dt]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Start of the hold interval \[s\].
    pub t: f64,
    /// Hold interval \[s\].
    pub dt: f64,
    /// Measured ω_ib^b [rad/s].
    pub gyro: [f64; 3],
    /// Measured f^b [m/s²].
    pub accel: [f64; 3],
    /// Log reading [m/s].
    pub log_speed: f64,
    /// Whether the log reading is valid.
    pub log_valid: bool,
    /// Lateral (athwartships, body y) log reading [m/s]; 0 for a single-axis log.
    pub log_speed_lateral: f64,
    /// Whether the lateral reading is valid (a dual-axis log).
    pub log_lateral_valid: bool,
}

impl Sample {
    /// The filter's input for this sample with a single-axis log: the IMU sample and the log
    /// reading when valid (a dual-axis log's lateral reading is added with
    /// [`StepInput::with_lateral`](crate::inputs::StepInput::with_lateral)), no fix.
    pub fn step_input(&self) -> crate::inputs::StepInput {
        crate::inputs::StepInput::imu(self.dt, self.gyro, self.accel)
            .with_log(self.log_speed, self.log_valid)
    }

    /// The same sample as an IMU mounted rotated reports it: ω_ib and f in the IMU's case
    /// axes, `C_b^c = (C_c^b)ᵀ` times the body-axes ones, for the mounting `c_cb` = `C_c^b`
    /// ([`Config::imu_mounting`]); the log reading unchanged. The sensor errors go with the
    /// sample (they are in the body axes before, in the case axes after).
    pub fn in_case_axes(&self, c_cb: &Matrix3<f64>) -> Sample {
        let c_bc = c_cb.transpose();
        Sample {
            gyro: (c_bc * Vector3::from(self.gyro)).into(),
            accel: (c_bc * Vector3::from(self.accel)).into(),
            ..*self
        }
    }
}

/// Generates IMU and log samples from a truth and sensor errors.
#[derive(Clone, Debug)]
pub struct SensorSim<'a> {
    truth: &'a Truth,
    errors: SensorErrors,
    rng: Rng,
    dt: f64,
    k: u64,
    install: LogInstallation,
}

impl<'a> SensorSim<'a> {
    /// A simulator sampling at `rate` \[Hz\] with noise seeded by `seed`, its log a
    /// single-axis log at the IMU.
    pub fn new(truth: &'a Truth, errors: SensorErrors, rate: f64, seed: u64) -> Self {
        SensorSim {
            truth,
            errors,
            rng: Rng::new(seed),
            dt: 1.0 / rate,
            k: 0,
            install: LogInstallation::default(),
        }
    }

    /// The same simulator with its log installed as `install` (at the default, a
    /// single-axis log at the IMU, the samples are [`SensorSim::new`]'s, bit for bit).
    pub fn with_log_installation(mut self, install: LogInstallation) -> Self {
        self.install = install;
        self
    }
}

impl Iterator for SensorSim<'_> {
    type Item = Sample;
    fn next(&mut self) -> Option<Sample> {
        let t0 = self.k as f64 * self.dt;
        let t1 = (self.k + 1) as f64 * self.dt;
        self.k += 1;
        let (w, f) = self.truth.imu_mean(t0, t1);
        let e = &self.errors;
        let sg = e.gyro_noise / self.dt.sqrt();
        let sa = e.accel_noise / self.dt.sqrt();
        let mut gyro = [0.0; 3];
        let mut accel = [0.0; 3];
        for i in 0..3 {
            gyro[i] = w[i]
                + e.gyro_bias[i]
                + if sg > 0.0 {
                    sg * self.rng.normal()
                } else {
                    0.0
                };
            accel[i] = f[i]
                + e.accel_bias[i]
                + if sa > 0.0 {
                    sa * self.rng.normal()
                } else {
                    0.0
                };
        }
        // The water velocity at the log's sensor, mid-sample (a sample never straddles a
        // change of the turn rate: those are at whole seconds).
        let ins = self.install;
        let w_log = if ins.lever_arm_b == Vector3::zeros() && ins.lateral_noise.is_none() {
            Vector3::new(self.truth.spec().speed, 0.0, 0.0)
        } else {
            self.truth
                .water_velocity_b(0.5 * (t0 + t1), &ins.lever_arm_b)
        };
        let u = w_log[0];
        let noise = if e.log_noise > 0.0 {
            e.log_noise * self.rng.normal()
        } else {
            0.0
        };
        let log_speed = (1.0 + e.log_scale_factor) * u + e.log_bias + noise;
        let (log_speed_lateral, log_lateral_valid) = match ins.lateral_noise {
            Some(sigma) if sigma > 0.0 => (w_log[1] + sigma * self.rng.normal(), true),
            Some(_) => (w_log[1], true),
            None => (0.0, false),
        };
        Some(Sample {
            t: t0,
            dt: t1 - t0,
            gyro,
            accel,
            log_speed,
            log_valid: true,
            log_speed_lateral,
            log_lateral_valid,
        })
    }
}
