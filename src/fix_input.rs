//! The apply-once rule of a *held* position fix, shared by the interfaces that hold a fix
//! over several steps: the FMU's inputs `fix.latitude`, `fix.longitude`, `fix.sigma`,
//! `fix.valid` ([`crate::inputs::FIX_INPUTS`], [`Input::FixValid`]) and the fix columns of the command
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
use crate::filter::{FixOutcome, InputError};
#[cfg(doc)]
use crate::inputs::Input;
use crate::inputs::InputValues;
use crate::Filter;

/// A fix from its values in [`crate::inputs::FIX_INPUTS`] order (latitude, longitude \[rad\],
/// σ \[m\]).
pub fn fix_from_values(v: [f64; 3]) -> PositionFix {
    PositionFix {
        latitude: v[0],
        longitude: v[1],
        sigma: v[2],
    }
}

/// A fix's values in [`crate::inputs::FIX_INPUTS`] order.
pub fn fix_values(fix: &PositionFix) -> [f64; 3] {
    [fix.latitude, fix.longitude, fix.sigma]
}

/// The apply-once rule's memory: the last fix given to the filter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldFix {
    last: Option<PositionFix>,
}

impl HeldFix {
    /// No fix given yet.
    pub fn new() -> Self {
        HeldFix { last: None }
    }

    /// The memory of a filter that was last given `last` (a restored state).
    pub fn with_last(last: Option<PositionFix>) -> Self {
        HeldFix { last }
    }

    /// The last fix given to the filter.
    pub fn last(&self) -> Option<PositionFix> {
        self.last
    }

    /// Whether the held fix (`valid`, `fix`) is due: valid, and not the last one given.
    pub fn due(&self, valid: bool, fix: &PositionFix) -> bool {
        valid && self.last.as_ref() != Some(fix)
    }

    /// The fix the next step is to apply at its end: the held one of `inputs` when it is due.
    pub fn step_fix(&self, inputs: &InputValues) -> Option<PositionFix> {
        let fix = inputs.fix();
        self.due(inputs.flag(crate::inputs::Input::FixValid), &fix)
            .then_some(fix)
    }

    /// Records that a step given `fix` ([`HeldFix::step_fix`]) was done.
    pub fn given(&mut self, fix: Option<PositionFix>) {
        if fix.is_some() {
            self.last = fix;
        }
    }

    /// Gives the held fix (`valid`, `fix`) to `filter` now if it is due; returns what became
    /// of it (`None`: not due). An error (a bad fix, a correction out of the valid domain)
    /// changes neither the filter nor the memory.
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
            f.step(&crate::StepInput::imu(0.02, gyro, accel).with_log(0.0, true))
                .unwrap();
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
    }
}
