//! The consistency statistics of a Monte Carlo campaign: rms(error/σ) per state group and
//! component, and the mean NEES of every group against its two-sided 95 % χ² band.

use super::runs::{mc_components, mc_groups, McRecord, MC_GROUPS_N, MC_N};

/// Consistency of a campaign from `t_from` on.
#[derive(Clone, Debug, PartialEq)]
pub struct Consistency {
    /// Number of runs.
    pub runs: usize,
    /// Time the statistics start \[s\].
    pub t_from: f64,
    /// rms(error/σ) per group ([`mc_groups`] order), over runs, times and components.
    pub rms_normalized: Vec<(String, f64)>,
    /// rms(error/σ) per component ([`mc_components`] order).
    pub rms_normalized_component: Vec<(String, f64)>,
    /// Mean NEES per group ([`mc_groups`] order) at the checked times.
    pub nees: Vec<GroupNees>,
}

/// The mean NEES of one state group over the runs, at the checked times.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupNees {
    /// Group name.
    pub group: String,
    /// Degrees of freedom (the group's size).
    pub dof: usize,
    /// Two-sided 95 % band of the mean NEES over the campaign's runs.
    pub band: (f64, f64),
    /// (time \[s\], mean NEES).
    pub mean: Vec<(f64, f64)>,
}

impl GroupNees {
    /// Whether the mean NEES is inside the band at every checked time.
    pub fn within_band(&self) -> bool {
        self.mean
            .iter()
            .all(|(_, m)| (self.band.0..=self.band.1).contains(m))
    }
}

/// Quantile of χ²(k) at the standard-normal quantile `z` (Wilson–Hilferty).
pub fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Consistency statistics of a campaign from `t_from` \[s\] on; the NEES is checked at
/// `nees_times`.
pub fn consistency(runs: &[Vec<McRecord>], t_from: f64, nees_times: &[f64]) -> Consistency {
    let mut acc = ConsistencyAccumulator::new(t_from, nees_times);
    for run in runs {
        acc.add_run(run);
    }
    acc.finish()
}

/// The sums behind [`consistency`], accumulated run by run in campaign order, so that a
/// campaign too large to hold in memory (its runs read from files one after the other) gets
/// the same statistics, bit for bit, as [`consistency`] of all its runs.
#[derive(Clone, Debug)]
pub struct ConsistencyAccumulator {
    t_from: f64,
    nees_times: Vec<f64>,
    /// Per component: Σ (error/σ)² and the count.
    comp: Vec<(f64, usize)>,
    /// Per group and checked time: Σ NEES over the runs.
    nees_sum: Vec<Vec<f64>>,
    runs: usize,
}

impl ConsistencyAccumulator {
    /// No run yet; statistics from `t_from` \[s\] on, the NEES checked at `nees_times`.
    pub fn new(t_from: f64, nees_times: &[f64]) -> Self {
        ConsistencyAccumulator {
            t_from,
            nees_times: nees_times.to_vec(),
            comp: vec![(0.0, 0); MC_N],
            nees_sum: vec![vec![0.0; nees_times.len()]; MC_GROUPS_N],
            runs: 0,
        }
    }

    /// Adds the records of the next run (in campaign order; at least one record).
    pub fn add_run(&mut self, run: &[McRecord]) {
        for r in run.iter().filter(|r| r.t >= self.t_from - 1e-9) {
            for (k, c) in self.comp.iter_mut().enumerate() {
                if r.sigma[k] > 0.0 {
                    c.0 += (r.error[k] / r.sigma[k]).powi(2);
                    c.1 += 1;
                }
            }
        }
        for (g, sums) in self.nees_sum.iter_mut().enumerate() {
            for (sum, &t) in sums.iter_mut().zip(&self.nees_times) {
                *sum += run
                    .iter()
                    .min_by(|x, y| (x.t - t).abs().total_cmp(&(y.t - t).abs()))
                    .expect("records")
                    .nees[g];
            }
        }
        self.runs += 1;
    }

    /// The number of runs added.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The statistics of the runs added.
    pub fn finish(&self) -> Consistency {
        let comp = &self.comp;
        let rms = |idx: &[usize]| {
            let (s, n) = idx.iter().fold((0.0, 0usize), |acc, &k| {
                (acc.0 + comp[k].0, acc.1 + comp[k].1)
            });
            (s / n.max(1) as f64).sqrt()
        };
        let n = self.runs;
        let groups = mc_groups();
        let nees = groups
            .iter()
            .enumerate()
            .map(|(g, (group, idx))| {
                let mean = self
                    .nees_times
                    .iter()
                    .zip(&self.nees_sum[g])
                    .map(|(&t, &sum)| (t, sum / n as f64))
                    .collect();
                let k = (idx.len() * n) as f64;
                GroupNees {
                    group: group.name().to_string(),
                    dof: idx.len(),
                    band: (
                        chi2_quantile(k, -1.959_964) / n as f64,
                        chi2_quantile(k, 1.959_964) / n as f64,
                    ),
                    mean,
                }
            })
            .collect();
        Consistency {
            runs: n,
            t_from: self.t_from,
            rms_normalized: groups
                .iter()
                .map(|(g, idx)| (g.name().to_string(), rms(idx)))
                .collect(),
            rms_normalized_component: mc_components()
                .iter()
                .enumerate()
                .map(|(k, c)| (c.to_string(), rms(&[k])))
                .collect(),
            nees,
        }
    }
}
