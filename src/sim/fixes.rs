//! Position fixes: the true position at scheduled times plus white noise of a stated σ per
//! horizontal axis, from a random stream of their own.

use super::rng::Rng;
use super::truth::Truth;
use crate::aiding::PositionFix;
use crate::earth;

/// A schedule of position fixes: one every `period` seconds from `start` to `end` (both
/// included, when on the grid), each with a 1σ of `sigma` metres per horizontal axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixSchedule {
    /// Time of the first fix \[s\].
    pub start: f64,
    /// Time after which there are no more fixes \[s\].
    pub end: f64,
    /// Interval between fixes \[s\].
    pub period: f64,
    /// 1σ of each fix per horizontal axis \[m\].
    pub sigma: f64,
}

impl FixSchedule {
    /// The scheduled times.
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        let n = if self.period > 0.0 && self.end >= self.start {
            ((self.end - self.start) / self.period + 1e-9).floor() as u64 + 1
        } else {
            0
        };
        (0..n).map(move |k| self.start + k as f64 * self.period)
    }
}

/// Position fixes drawn from `truth` on the `schedules`, sorted by time: at each scheduled
/// time `t` the true latitude and longitude plus white noise of the schedule's σ (in metres,
/// north and east, converted at the true position), from a random stream seeded with `seed`.
pub fn draw_fixes(truth: &Truth, schedules: &[FixSchedule], seed: u64) -> Vec<(f64, PositionFix)> {
    let mut rng = Rng::new(seed);
    let mut times: Vec<(f64, f64)> = schedules
        .iter()
        .flat_map(|s| s.times().map(move |t| (t, s.sigma)))
        .collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    times
        .into_iter()
        .map(|(t, sigma)| {
            let x = truth.state(t);
            let rm = earth::meridian_radius(x.lat) + x.h;
            let rt_cos = (earth::transverse_radius(x.lat) + x.h) * x.lat.cos();
            let fix = PositionFix {
                latitude: x.lat + sigma * rng.normal() / rm,
                longitude: earth::wrap_pi(x.lon + sigma * rng.normal() / rt_cos),
                sigma,
            };
            (t, fix)
        })
        .collect()
}
