//! Simulated inputs and the core's view of the outputs, for comparisons with the FMU.

use emlog_ins_core::config::Config;
use emlog_ins_core::sim::rng::Rng;
use emlog_ins_core::sim::{Sample, SensorErrors, SensorSim, TrajectorySpec, Truth};
use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
use emlog_ins_core::units::DEG;
use emlog_ins_core::Solution;

/// The values of every output of a core solution, in the FMU's order (reals, then integers
/// and Booleans, 0 or 1).
pub fn solution_values(s: &Solution) -> (Vec<f64>, Vec<i32>) {
    let mut reals = Vec::new();
    let mut ints = Vec::new();
    for o in &OUTPUTS {
        match o.kind {
            QuantityKind::Real(_) => reals.push((o.get)(s)),
            QuantityKind::Integer | QuantityKind::Boolean => ints.push((o.get)(s) as i32),
        }
    }
    (reals, ints)
}

/// Bit patterns, so that NaN == NaN and -0 != +0.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A misaligned INS on the paper's trajectory: (the filter's parameters as name/value pairs,
/// the samples at `rate` Hz for `duration` s).
pub fn scenario(duration: f64, rate: f64, seed: u64) -> (Vec<(&'static str, f64)>, Vec<Sample>) {
    let cfg = Config::default();
    let truth = Truth::new(TrajectorySpec::paper(&cfg, duration));
    let mut rng = Rng::new(seed);
    let errors = SensorErrors::draw(&cfg, &mut rng);
    let n = (duration * rate).round() as usize;
    let samples: Vec<Sample> = SensorSim::new(&truth, errors, rate, seed + 1)
        .take(n)
        .collect();
    let params = vec![
        ("init.roll", 0.5 * DEG),
        ("init.pitch", -0.4 * DEG),
        ("init.heading", 3.0 * DEG),
        ("kf.period", 1.0),
    ];
    (params, samples)
}

/// The configuration of `params` on top of the defaults.
pub fn config_of(params: &[(&str, f64)]) -> Config {
    let mut c = Config::default();
    for (n, v) in params {
        c.set(n, *v).unwrap();
    }
    c
}
