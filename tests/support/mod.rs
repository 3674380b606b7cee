//! Helpers shared by the integration tests (`mod support;`).

use emlog_ins_core::solution::{Solution, OUTPUTS};

/// How far two runs' outputs ([`OUTPUTS`]) come apart: per output, the largest difference over
/// the instants observed, relative to the output's largest magnitude over them (so that values
/// crossing zero are judged on their scale).
pub struct OutputDifference {
    max_diff: Vec<f64>,
    max_abs: Vec<f64>,
}

impl OutputDifference {
    /// Nothing observed yet.
    pub fn new() -> Self {
        OutputDifference {
            max_diff: vec![0.0; OUTPUTS.len()],
            max_abs: vec![0.0; OUTPUTS.len()],
        }
    }

    /// Adds one instant of both runs.
    pub fn observe(&mut self, a: &Solution, b: &Solution) {
        for (k, o) in OUTPUTS.iter().enumerate() {
            let (x, y) = ((o.get)(a), (o.get)(b));
            self.max_diff[k] = self.max_diff[k].max((x - y).abs());
            self.max_abs[k] = self.max_abs[k].max(x.abs()).max(y.abs());
        }
    }

    /// Per output, in [`OUTPUTS`] order: (name, relative difference, largest difference).
    pub fn per_output(&self) -> Vec<(&'static str, f64, f64)> {
        OUTPUTS
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let rel = if self.max_abs[k] > 0.0 {
                    self.max_diff[k] / self.max_abs[k]
                } else {
                    0.0
                };
                (o.name, rel, self.max_diff[k])
            })
            .collect()
    }

    /// The largest relative difference and its output (0 and "" when the runs agree).
    pub fn worst(&self) -> (f64, &'static str) {
        self.per_output().into_iter().fold(
            (0.0, ""),
            |w, (name, rel, _)| if rel > w.0 { (rel, name) } else { w },
        )
    }
}
