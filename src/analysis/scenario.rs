//! One Monte Carlo draw of the paper's scenario: the truth (with Markov current and
//! sideslip), the injected sensor errors, the INS's initial errors, and what the options add
//! (position fixes, a log's installation, outages and faults).

use crate::aiding::PositionFix;
use crate::config::Config;
use crate::earth;
use crate::earth::wrap_pi;
use crate::sim::manoeuvre::Manoeuvre;
use crate::sim::rng::Rng;
use crate::sim::{
    draw_fixes, FixSchedule, LogInstallation, Sample, SensorErrors, SensorSim, TrajectorySpec,
    Truth, Turn,
};
use nalgebra::Vector3;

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
    // With init.heading_unknown, the heading error is uniform in (-pi, pi] instead, drawn in
    // the normal deviate's place (the other draws stay those of the same seed).
    let heading_draw = if cfg.init_heading_unknown {
        wrap_pi(std::f64::consts::PI * (2.0 * rng.uniform_for_normal() - 1.0))
    } else {
        cfg.sigma0_heading * rng.normal()
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_heading_is_drawn_uniformly_in_the_normal_draws_place() {
        let known = Config::default();
        let unknown = Config {
            init_heading_unknown: true,
            ..known
        };
        let (n, mut sum, mut sum2, mut beyond_90) = (200, 0.0, 0.0, 0);
        for seed in 0..n {
            let a = draw_scenario(&known, seed, 60.0);
            let b = draw_scenario(&unknown, seed, 60.0);
            // Every other draw is the same: the sensor errors, the other initial errors, the
            // noise stream.
            assert_eq!(a.noise_seed, b.noise_seed);
            assert_eq!(format!("{:?}", a.errors), format!("{:?}", b.errors));
            let same = Config {
                init_heading: a.filter_cfg.init_heading,
                init_heading_unknown: false,
                ..b.filter_cfg
            };
            assert_eq!(same, a.filter_cfg);
            let e = wrap_pi(b.filter_cfg.init_heading - b.truth.state(0.0).euler[2]);
            sum += e;
            sum2 += e * e;
            beyond_90 += usize::from(e.abs() > std::f64::consts::FRAC_PI_2);
        }
        // Uniform in (-pi, pi]: mean 0, variance pi^2/3, half of them beyond 90 degrees.
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        let pi2_3 = std::f64::consts::PI.powi(2) / 3.0;
        assert!(mean.abs() < 0.5, "{mean}");
        assert!((var / pi2_3 - 1.0).abs() < 0.25, "{var}");
        assert!((60..140).contains(&beyond_90), "{beyond_90}");
    }
}

/// A named trajectory of the project's campaigns: the filter's configuration (latitude,
/// initial heading) and the scenario's turns and speed.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// What it is, for tables.
    pub name: &'static str,
    /// The filter's configuration (the defaults but for the latitude and initial heading).
    pub cfg: Config,
    /// The scenario's options (turns, speed).
    pub options: ScenarioOptions,
}

/// The paper's trajectory and three others of other latitudes, headings, speeds and turn
/// patterns: the trajectories of the campaigns on large and unknown initial headings
/// (`tests/reacquisition.rs`, `tests/heading.rs`, docs/results.md).
pub fn campaign_trajectories() -> Vec<Trajectory> {
    use crate::units::DEG;
    let turns = |list: &[(f64, f64, f64)]| {
        Some(
            list.iter()
                .map(|&(start, duration, rate)| Turn {
                    start,
                    duration,
                    rate: rate * DEG,
                })
                .collect(),
        )
    };
    let other = |name, lat: f64, heading: f64, speed, list: &[(f64, f64, f64)]| Trajectory {
        name,
        cfg: Config {
            init_latitude: lat * DEG,
            init_heading: heading * DEG,
            ..Config::default()
        },
        options: ScenarioOptions {
            turns: turns(list),
            speed: Some(speed),
            ..Default::default()
        },
    };
    vec![
        Trajectory {
            name: "the paper's (37.5° N, north, 4.57 m/s, S-turn from 180 s)",
            cfg: Config::default(),
            options: ScenarioOptions::default(),
        },
        other(
            "10° N, heading 45°, 3 m/s, 90° turns from 150 s",
            10.0,
            45.0,
            3.0,
            &[
                (150.0, 90.0, 1.0),
                (320.0, 90.0, -1.0),
                (510.0, 90.0, 2.0),
                (1000.0, 90.0, -1.0),
            ],
        ),
        other(
            "60° N, heading 90°, 2 m/s, 90° turns from 100 s",
            60.0,
            90.0,
            2.0,
            &[(100.0, 45.0, 2.0), (250.0, 45.0, -2.0), (700.0, 45.0, 2.0)],
        ),
        other(
            "35° S, heading −160°, 6 m/s, 90° turns from 60 s",
            -35.0,
            -160.0,
            6.0,
            &[
                (60.0, 30.0, 3.0),
                (200.0, 30.0, -3.0),
                (400.0, 30.0, 3.0),
                (600.0, 30.0, -3.0),
            ],
        ),
    ]
}
