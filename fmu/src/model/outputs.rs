//! The filter of an instance and its outputs, computed lazily by group
//! ([`Group`]: navigation, estimates, sigmas, Kalman status) and at most once per filter
//! state: a host that reads a few outputs after each step pays only for their groups. Any
//! mutable access to the filter invalidates every group.

use crate::fmi::{FmiState, Outcome, Refusal};
use crate::model::variables::Wanted;
use emlog_ins_core::config::Config;
use emlog_ins_core::solution::{Group, OUTPUTS};
use emlog_ins_core::{Filter, Solution};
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
pub(super) fn group_bit(i: usize) -> u8 {
    GROUP_BITS[i]
}

/// Computes the groups in `groups` of `filter`'s solution into `s`.
fn compute(filter: &Filter, groups: u8, s: &mut Solution) {
    for g in Group::ALL {
        if groups & (1 << g.index()) != 0 {
            filter.solution_group(g, s);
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
/// the filter's current state).
#[derive(Clone, Debug)]
pub(super) struct FilterSlot {
    filter: Option<Filter>,
    solution: Solution,
    valid: u8,
}

impl Default for FilterSlot {
    fn default() -> Self {
        FilterSlot::new(None)
    }
}

impl FilterSlot {
    /// A slot holding `filter`, nothing cached.
    pub(super) fn new(filter: Option<Filter>) -> Self {
        FilterSlot {
            filter,
            solution: Solution::default(),
            valid: 0,
        }
    }

    /// The filter.
    pub(super) fn get(&self) -> Option<&Filter> {
        self.filter.as_ref()
    }

    /// The filter, for a change: every cached group is dropped.
    pub(super) fn get_mut(&mut self) -> Option<&mut Filter> {
        self.valid = 0;
        self.filter.as_mut()
    }

    /// The solution, with the `wanted` groups current: the filter's (cached), or without a
    /// filter (before `fmi2ExitInitializationMode`) that of a filter built from `config`.
    pub(super) fn values(
        &mut self,
        config: &Config,
        state: FmiState,
        wanted: Wanted,
    ) -> Outcome<Cow<'_, Solution>> {
        match &self.filter {
            Some(f) => {
                compute(f, wanted.groups & !self.valid, &mut self.solution);
                self.valid |= wanted.groups;
                Ok(Cow::Borrowed(&self.solution))
            }
            None => {
                let f = Filter::new(config).map_err(|e| {
                    Refusal::error(format!("outputs cannot be computed in state {state}: {e}"))
                })?;
                let mut s = Solution::default();
                compute(&f, wanted.groups, &mut s);
                Ok(Cow::Owned(s))
            }
        }
    }
}
