//! `EmLogInsSolution`: the core [`Solution`] for C. Its groups are the core's `#[repr(C)]`
//! structs themselves, written from the core's one table of reported quantities
//! ([`emlog_ins_core::solution::QUANTITIES`]); the C header declares them (as `EmLogInsNav`,
//! `EmLogInsEstimates`, `EmLogInsSigma` and `EmLogInsKf`) from the same table (see
//! `tests/header.rs`).

use emlog_ins_core::solution::{
    AidSolution, EstimateSolution, KfSolution, NavSolution, SigmaSolution, Solution,
};
use std::mem::size_of;

/// Everything the filter reports (the FMU's outputs), filled by `emlog_ins_solution()`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EmLogInsSolution {
    /// Size of this struct in bytes: the caller sets it to `sizeof(EmLogInsSolution)` before
    /// calling `emlog_ins_solution()`, which refuses another value with
    /// `EMLOG_INS_ERROR_VERSION_MISMATCH`.
    pub struct_size: u32,
    /// Time since the filter started (the sum of the accepted steps' dt) [s].
    pub time: f64,
    /// Navigation solution (`nav.*`).
    pub nav: NavSolution,
    /// Sensor-error and current estimates (`est.*`).
    pub est: EstimateSolution,
    /// 1-sigma of the errors (`sigma.*`).
    pub sigma: SigmaSolution,
    /// Kalman-filter counters and status (`kf.*`; `heading_hypotheses` and `aligned`
    /// appended in C API version 9).
    pub kf: KfSolution,
    /// The aiding sources' status records (`aid.*`; appended in C API version 8: a caller
    /// built against the version-7 header passes its shorter `struct_size`
    /// ([`SOLUTION_SIZE_V7`]) and gets the members it knows; the version-8 layout, whose `aid`
    /// began 16 bytes earlier, is not filled).
    pub aid: AidSolution,
}

/// `sizeof(EmLogInsSolution)`.
pub(crate) const SOLUTION_SIZE: u32 = size_of::<EmLogInsSolution>() as u32;

/// `sizeof(EmLogInsSolution)` of C API versions 1 … 7 (up to and with `kf` as it was then,
/// ending with `bad_inputs`; `heading_hypotheses` and `aligned` were appended to `kf` in
/// version 9): what a program built against those headers passes.
pub const SOLUTION_SIZE_V7: u32 = (std::mem::offset_of!(EmLogInsSolution, kf)
    + std::mem::offset_of!(KfSolution, heading_hypotheses))
    as u32;

// The version-7 solution is a prefix of this one: kf's version-7 members end where
// heading_hypotheses begins (no padding between), and its size is what version 7 declared.
const _: () = assert!(
    std::mem::offset_of!(KfSolution, heading_hypotheses)
        == std::mem::offset_of!(KfSolution, bad_inputs) + size_of::<u64>()
        && SOLUTION_SIZE_V7 == 416
);

impl EmLogInsSolution {
    /// The C solution of a core solution.
    pub fn from_core(s: &Solution) -> Self {
        let Solution {
            time,
            nav,
            est,
            sigma,
            kf,
            aid,
        } = *s;
        EmLogInsSolution {
            struct_size: SOLUTION_SIZE,
            time,
            nav,
            est,
            sigma,
            kf,
            aid,
        }
    }

    /// The core solution of this C solution.
    pub fn to_core(&self) -> Solution {
        Solution {
            time: self.time,
            nav: self.nav,
            est: self.est,
            sigma: self.sigma,
            kf: self.kf,
            aid: self.aid,
        }
    }

    /// The value of a reported quantity by its dotted name (`time`, `nav.latitude`, ...,
    /// `kf.repairs`: the core's table of quantities), or `None` for an unknown name.
    /// Integers are exact.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.to_core().get(name)
    }
}
