//! The apply-once rule of a *held* position fix, shared by the interfaces that hold a fix
//! over several steps: the FMU's inputs `fix.latitude`, `fix.longitude`, `fix.sigma`,
//! `fix.valid` ([`FIX_INPUT_NAMES`], [`FIX_VALID_NAME`]) and the fix columns of the command
//! line's inputs CSV.
//!
//! A held fix is given to the filter **once**: at the end of the first step in which it is
//! valid with values different from those of the last fix given to the filter. A host that
//! holds a 10 s USBL fix over 500 steps of 0.02 s therefore applies it once, at the end of the
//! step in which it first appears; a host that sets a new 1 Hz GNSS fix applies each. The fix's
//! time of validity is taken as the end of that step ([`Filter::fix`] applies a fix at the
//! filter's current time). A fix refused by the gate counts as given (it is counted once in
//! `kf.fix_rejected`, not again at every step it is held); a fix refused for its values or
//! because its correction would leave the valid domain does not (nothing changes).
//!
//! Two fixes with the same three values in a row are one fix under this rule (a real source
//! never repeats a noisy position to the last bit).

use crate::aiding::PositionFix;
use crate::filter::{FixOutcome, InputError, FIX_INPUT_NAMES, FIX_SIGMA_START, FIX_VALID_NAME};
use crate::Filter;

/// The held fix values at start: latitude 0, longitude 0, σ [`FIX_SIGMA_START`] (invalid
/// until the host says otherwise).
pub const FIX_START: PositionFix = PositionFix {
    latitude: 0.0,
    longitude: 0.0,
    sigma: FIX_SIGMA_START,
};

/// A fix from its values in [`FIX_INPUT_NAMES`] order (latitude, longitude \[rad\], σ \[m\]).
pub fn fix_from_values(v: [f64; 3]) -> PositionFix {
    PositionFix {
        latitude: v[0],
        longitude: v[1],
        sigma: v[2],
    }
}

/// A fix's values in [`FIX_INPUT_NAMES`] order.
pub fn fix_values(fix: &PositionFix) -> [f64; 3] {
    [fix.latitude, fix.longitude, fix.sigma]
}

/// The names of the held fix's values and its Boolean, in the order of the interfaces
/// ([`FIX_INPUT_NAMES`], then [`FIX_VALID_NAME`]).
pub const HELD_FIX_NAMES: [&str; 4] = [
    FIX_INPUT_NAMES[0],
    FIX_INPUT_NAMES[1],
    FIX_INPUT_NAMES[2],
    FIX_VALID_NAME,
];

/// The memory of the apply-once rule: the last fix given to the filter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldFix {
    last: Option<PositionFix>,
}

impl HeldFix {
    /// No fix given yet.
    pub fn new() -> Self {
        HeldFix { last: None }
    }

    /// The rule's memory restored from a saved state: `last` is the last fix given.
    pub fn with_last(last: Option<PositionFix>) -> Self {
        HeldFix { last }
    }

    /// The last fix given to the filter (applied or refused by the gate).
    pub fn last(&self) -> Option<PositionFix> {
        self.last
    }

    /// Whether the fix held as `fix` with `valid` is due at the end of this step: valid and
    /// different from the last fix given.
    pub fn due(&self, valid: bool, fix: &PositionFix) -> bool {
        valid && self.last.as_ref() != Some(fix)
    }

    /// At the end of a step: gives the held fix to `filter` when it is [due](Self::due) and
    /// remembers it (`Ok(Some(outcome))`); `Ok(None)` when it is not due. An [`InputError`]
    /// (bad values, a correction that would leave the valid domain) changes neither the
    /// filter nor the memory.
    pub fn apply<const REFERENCE: bool>(
        &mut self,
        filter: &mut Filter<REFERENCE>,
        valid: bool,
        fix: &PositionFix,
    ) -> Result<Option<FixOutcome>, InputError> {
        if !self.due(valid, fix) {
            return Ok(None);
        }
        let outcome = filter.fix(fix)?;
        self.last = Some(*fix);
        Ok(Some(outcome))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn a_held_fix_is_given_once_and_a_changed_one_again() {
        let cfg = Config::default();
        let mut f = Filter::new(&cfg).unwrap();
        let gyro = [0.0; 3];
        let accel = [0.0, 0.0, -9.80665];
        let fix = PositionFix {
            latitude: cfg.init_latitude,
            longitude: cfg.init_longitude,
            sigma: 5.0,
        };
        let mut held = HeldFix::new();
        assert!(!held.due(false, &fix) && held.due(true, &fix));
        for k in 0..5 {
            f.step(0.02, &gyro, &accel, 0.0, true).unwrap();
            let r = held.apply(&mut f, true, &fix).unwrap();
            assert_eq!(r.is_some(), k == 0);
        }
        assert_eq!(f.solution().kf.fix_updates, 1);
        let moved = PositionFix {
            latitude: fix.latitude + 1e-7,
            ..fix
        };
        assert!(held.apply(&mut f, false, &moved).unwrap().is_none());
        assert!(held.apply(&mut f, true, &moved).unwrap().is_some());
        assert_eq!(held.last(), Some(moved));
        let bad = PositionFix { sigma: 0.0, ..fix };
        let before = f.to_bytes();
        assert!(held.apply(&mut f, true, &bad).is_err());
        assert_eq!((f.to_bytes(), held.last()), (before, Some(moved)));
        assert_eq!(fix_from_values(fix_values(&fix)), fix);
        assert_eq!(HELD_FIX_NAMES[3], "fix.valid");
    }
}
