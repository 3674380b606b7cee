//! The filter of an instance and its outputs, computed lazily by group
//! ([`Group`]: navigation, estimates, sigmas, Kalman status) and at most once per filter
//! state: a host that reads a few outputs after each step pays only for their groups. A step
//! that stays inside a grid interval (the core's [`Navigator::grid_epoch`] unchanged) keeps the
//! estimates and the sigmas other than the attitude's, which change only at grid points (not
//! the Kalman status: its `kf.aligned` follows the heading sigma, which moves with the
//! attitude); any other mutable access to the filter invalidates every group.

use crate::fmi::{Outcome, Phase, Refusal};
use emlog_ins_core::config::Config;
use emlog_ins_core::solution::{Group, OUTPUTS};
use emlog_ins_core::{Navigator, Solution};
use std::borrow::Cow;

/// The accessor of each output ([`OUTPUTS`] order), in a static: indexing the `const` table
/// at run time may copy it.
static GETTERS: [fn(&Solution) -> f64; OUTPUTS.len()] = {
    let mut g: [fn(&Solution) -> f64; OUTPUTS.len()] = [OUTPUTS[0].get; OUTPUTS.len()];
    let mut i = 0;
    while i < OUTPUTS.len() {
        g[i] = OUTPUTS[i].get;
        i += 1;
    }
    g
};

/// The cache bit of each output's group ([`OUTPUTS`] order).
static GROUP_BITS: [u8; OUTPUTS.len()] = {
    let mut b = [0u8; OUTPUTS.len()];
    let mut i = 0;
    while i < OUTPUTS.len() {
        b[i] = 1 << OUTPUTS[i].group.index();
        i += 1;
    }
    b
};

/// The cache bit of output `i`'s group.
#[inline]
fn group_bit(i: usize) -> u8 {
    GROUP_BITS[i]
}

/// Which outputs a call reads (their groups are what must be computed).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Wanted {
    /// Bit `g` set: an output of group `g` is read.
    pub groups: u8,
}

impl Wanted {
    /// Adds output `output` ([`OUTPUTS`] order): its group is wanted.
    pub(super) fn add(&mut self, output: usize) {
        self.groups |= group_bit(output);
    }
    /// Whether any output is wanted.
    pub(super) fn any(self) -> bool {
        self.groups != 0
    }
}

const SIGMA: u8 = 1 << Group::Sigma.index();

/// Computes the groups in `groups` of `filter`'s solution into `s`; with `sigma_kept`, the
/// sigmas in `s` are those of the filter's grid epoch and only the attitude's are refreshed.
fn compute(filter: &Navigator, groups: u8, sigma_kept: bool, s: &mut Solution) {
    if filter.single().is_none() && groups != 0 {
        // A bank of heading hypotheses: its mixture is formed once for every group asked.
        let all = filter.solution();
        for g in Group::ALL {
            if groups & (1 << g.index()) != 0 {
                s.copy_group(&all, g);
            }
        }
        return;
    }
    for g in Group::ALL {
        if groups & (1 << g.index()) != 0 {
            if g == Group::Sigma && sigma_kept {
                filter.refresh_attitude_sigmas(&mut s.sigma);
            } else {
                filter.solution_group(g, s);
            }
        }
    }
}

/// Output `i` of a solution in which its group is computed ([`OUTPUTS`] order; integers
/// exact).
#[inline]
pub(super) fn output(s: &Solution, i: usize) -> f64 {
    GETTERS[i](s)
}

/// The filter and its cached solution (`valid`: a bit per group whose values are those of
/// the filter's current state; `sigma_kept`: the sigmas in `solution` are those of the
/// current grid epoch but for the attitude's).
#[derive(Clone, Debug)]
pub(super) struct FilterSlot {
    filter: Option<Navigator>,
    solution: Solution,
    valid: u8,
    sigma_kept: bool,
}

impl Default for FilterSlot {
    fn default() -> Self {
        FilterSlot::new(None)
    }
}

impl FilterSlot {
    /// A slot holding `filter`, nothing cached.
    pub(super) fn new(filter: Option<Navigator>) -> Self {
        FilterSlot {
            filter,
            solution: Solution::default(),
            valid: 0,
            sigma_kept: false,
        }
    }

    /// The filter.
    pub(super) fn get(&self) -> Option<&Navigator> {
        self.filter.as_ref()
    }

    /// Runs `step` on the filter, keeping what a step inside a grid interval does not change
    /// (see the module's documentation); `None` without a filter.
    pub(super) fn step<R>(&mut self, step: impl FnOnce(&mut Navigator) -> R) -> Option<R> {
        let filter = self.filter.as_mut()?;
        let epoch = filter.grid_epoch();
        let r = step(filter);
        // (A bank of heading hypotheses keeps nothing: its mixture's sigmas follow the members'
        // spread at every step, and it may drop members at any step.)
        if filter.grid_epoch() == epoch && filter.single().is_some() {
            self.sigma_kept |= self.valid & SIGMA != 0;
            self.valid &= 1 << Group::Estimates.index();
        } else {
            self.valid = 0;
            self.sigma_kept = false;
        }
        Some(r)
    }

    /// Forgets the cached Kalman-filter group (a step that substituted an input changed
    /// `kf.bad_inputs` and `kf.status` inside a grid interval).
    pub(super) fn forget_kf(&mut self) {
        self.valid &= !(1 << Group::Kf.index());
    }

    /// Runs `modify` on the filter and forgets every cached group (a position fix changes
    /// the estimates and the covariance without moving the grid epoch); `None` without a
    /// filter.
    pub(super) fn modify<R>(&mut self, modify: impl FnOnce(&mut Navigator) -> R) -> Option<R> {
        let filter = self.filter.as_mut()?;
        let r = modify(filter);
        self.valid = 0;
        self.sigma_kept = false;
        Some(r)
    }

    /// The solution, with the `wanted` groups current: the filter's (cached), or without a
    /// filter (before `fmi2ExitInitializationMode`) that of a filter built from `config`.
    pub(super) fn values(
        &mut self,
        config: &Config,
        at: Phase,
        wanted: Wanted,
    ) -> Outcome<Cow<'_, Solution>> {
        match &self.filter {
            Some(f) => {
                let missing = wanted.groups & !self.valid;
                compute(f, missing, self.sigma_kept, &mut self.solution);
                self.valid |= wanted.groups;
                self.sigma_kept &= missing & SIGMA == 0;
                Ok(Cow::Borrowed(&self.solution))
            }
            None => {
                let f = Navigator::new(config).map_err(|e| {
                    Refusal::error(format!("outputs cannot be computed in state {at}: {e}"))
                })?;
                let mut s = Solution::default();
                compute(&f, wanted.groups, false, &mut s);
                Ok(Cow::Owned(s))
            }
        }
    }
}
