//! The model's variables by value reference, through the role tables of the
//! model-description crate (the table that also writes `modelDescription.xml`). Every call is
//! all or nothing: each reference is resolved (and each value checked) before anything is
//! written.

use super::outputs::{output, Wanted};
use super::EmLogIns;
use crate::fmi::{FmiBool, FmiState, Outcome, Phase, Refusal, ValueReference};
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::filter::INPUT_POLICY_STRICT;
use emlog_ins_core::inputs::{InputLimit, IMU_INPUTS, INPUTS, N_INPUTS};
use emlog_ins_model_description::{
    self as md, lookup, Causality, FmiVersion, Role, VarType, Variable,
};

impl EmLogIns {
    /// Reads Real variables into `out` (no allocation; the outputs' groups computed at most
    /// once per filter state).
    pub(super) fn get_real_into(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        out: &mut [f64],
    ) -> Outcome {
        let roles = md::roles(VarType::Real);
        let mut wanted = Wanted::default();
        for &vr in vrs {
            match role_in(roles, vr) {
                Some(Role::Output(i)) => wanted.add(i),
                Some(_) => {}
                None => return Err(why_not(VarType::Real, vr, at.version)),
            }
        }
        let values = if wanted.any() {
            Some(self.filter.values(&self.config, at, wanted)?)
        } else {
            None
        };
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match (role_in(roles, vr), &values) {
                (Some(Role::Input(k)), _) => self.inputs.0[k],
                (Some(Role::Parameter(i)), _) => (PARAMETERS[i].get)(&self.config),
                (Some(Role::Output(i)), Some(values)) => output(values, i),
                // Not reached: every reference was resolved as Real above.
                _ => f64::NAN,
            };
        }
        Ok(())
    }

    /// Reads Integer variables (the Integer parameters and outputs; exact in their f64
    /// accessors) into `out`.
    pub(super) fn get_integer_into(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        out: &mut [i32],
    ) -> Outcome {
        let roles = md::roles(VarType::Integer);
        let mut wanted = Wanted::default();
        for &vr in vrs {
            match role_in(roles, vr) {
                Some(Role::Output(i)) => wanted.add(i),
                Some(_) => {}
                None => return Err(why_not(VarType::Integer, vr, at.version)),
            }
        }
        let values = if wanted.any() {
            Some(self.filter.values(&self.config, at, wanted)?)
        } else {
            None
        };
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match (role_in(roles, vr), &values) {
                // Exact: an Integer parameter's accessor carries an i32.
                (Some(Role::Parameter(i)), _) => (PARAMETERS[i].get)(&self.config) as i32,
                // Saturating conversion (a counter past 2^31 would need 200 years of updates).
                (Some(Role::Output(i)), Some(values)) => output(values, i) as i32,
                _ => 0,
            };
        }
        Ok(())
    }

    /// Reads Boolean variables (the Boolean inputs, parameters and outputs) into `out`.
    pub(super) fn get_boolean_into<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        out: &mut [B],
    ) -> Outcome {
        let roles = md::roles(VarType::Boolean);
        let mut wanted = Wanted::default();
        for &vr in vrs {
            match role_in(roles, vr) {
                Some(Role::Output(i)) => wanted.add(i),
                Some(_) => {}
                None => return Err(why_not(VarType::Boolean, vr, at.version)),
            }
        }
        let values = if wanted.any() {
            Some(self.filter.values(&self.config, at, wanted)?)
        } else {
            None
        };
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = B::from_bool(match (role_in(roles, vr), &values) {
                (Some(Role::Input(k)), _) => self.inputs.0[k] != 0.0,
                // A Boolean parameter's or output's accessor gives 0.0 or 1.0.
                (Some(Role::Parameter(i)), _) => (PARAMETERS[i].get)(&self.config) != 0.0,
                (Some(Role::Output(i)), Some(values)) => output(values, i) != 0.0,
                _ => false,
            });
        }
        Ok(())
    }

    /// Writes Real variables. Inputs must be finite and (gyro, accelerometer) within
    /// `imu.max_gyro`/`imu.max_accel` of the parameters as they will be, a position fix's
    /// values within the ranges of the core's `check_fix`; parameters must be
    /// finite and may be set before `fmi2ExitInitializationMode` (their ranges are
    /// checked there), the tunable ones also between steps (checked at once, and given to the
    /// running filter, [`emlog_ins_core::Navigator::retune`]); outputs cannot be set.
    pub(super) fn set_reals(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        values: &[f64],
    ) -> Outcome {
        let roles = md::roles(VarType::Real);
        let v = at.version;
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Real, vr, v));
            }
        }
        // The common call, every step: inputs only, none of them checked when set (not a fix's
        // value, input.policy = 0): written in place.
        let unchecked = |vr: ValueReference| matches!(role_in(roles, vr), Some(Role::Input(k)) if INPUTS[k].limit != InputLimit::Fix);
        if self.config.input_policy != INPUT_POLICY_STRICT && vrs.iter().all(|&vr| unchecked(vr)) {
            let mut imu_changed = false;
            for (&vr, &x) in vrs.iter().zip(values) {
                if let Some(Role::Input(k)) = role_in(roles, vr) {
                    imu_changed |=
                        k < IMU_INPUTS.len() && x.to_bits() != self.inputs.0[k].to_bits();
                    self.inputs.0[k] = x;
                }
            }
            self.imu_changed |= imu_changed;
            return Ok(());
        }
        // The configuration is copied only when a parameter is set (the common call sets
        // inputs only, every step).
        let mut config: Option<Config> = None;
        let mut inputs = self.inputs;
        let mut set_inputs = [false; N_INPUTS];
        let mut imu_changed = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            match role_in(roles, vr) {
                Some(Role::Input(k)) => {
                    imu_changed |= k < IMU_INPUTS.len() && x.to_bits() != inputs.0[k].to_bits();
                    inputs.0[k] = x;
                    set_inputs[k] = true;
                }
                Some(Role::Parameter(i)) => {
                    let p = var(VarType::Real, vr, v)?;
                    check_parameter_settable(at, p, i)?;
                    if !x.is_finite() {
                        return Err(Refusal::error(format!(
                            "parameter {} = {x} is not finite",
                            p.name
                        )));
                    }
                    (PARAMETERS[i].set)(config.get_or_insert(self.config), x);
                }
                _ => return Err(not_settable(var(VarType::Real, vr, v)?)),
            }
        }
        // Check the inputs set by this call against the parameters as they will be (a fix's
        // values not set by this call are held ones, which are valid: an error names a value
        // of this call).
        let checked = config.as_ref().unwrap_or(&self.config);
        if set_inputs.contains(&true) {
            inputs
                .check_set(&set_inputs, checked)
                .map_err(|e| Refusal::error(format!("{e}; the held value is unchanged")))?;
        }
        if let Some(config) = config {
            self.retune(at, &config)?;
            self.config = config;
        }
        self.imu_changed |= imu_changed;
        self.inputs = inputs;
        Ok(())
    }

    /// Writes Integer variables: the Integer parameters (as the Real ones: before
    /// `fmi2ExitInitializationMode`, their ranges checked there; the tunable ones also
    /// between steps); outputs cannot be set.
    pub(super) fn set_integers(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        values: &[i32],
    ) -> Outcome {
        let roles = md::roles(VarType::Integer);
        let v = at.version;
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Integer, vr, v));
            }
        }
        let mut config = self.config;
        for (&vr, &x) in vrs.iter().zip(values) {
            match role_in(roles, vr) {
                Some(Role::Parameter(i)) => {
                    check_parameter_settable(at, var(VarType::Integer, vr, v)?, i)?;
                    (PARAMETERS[i].set)(&mut config, f64::from(x));
                }
                _ => return Err(not_settable(var(VarType::Integer, vr, v)?)),
            }
        }
        self.retune(at, &config)?;
        self.config = config;
        Ok(())
    }

    /// Between steps, gives the (tunable) parameters of `config` to the running filter (all
    /// or nothing: a refused value changes nothing); before the filter exists, nothing to do.
    fn retune(&mut self, at: Phase, config: &Config) -> Outcome {
        if at.state != FmiState::StepComplete || *config == self.config {
            return Ok(());
        }
        self.filter
            .modify(|f| f.retune(config))
            .ok_or_else(|| Refusal::error("no filter (internal error)"))?
            .map_err(|e| Refusal::error(format!("{e}; the value is unchanged")))
    }

    /// Writes Boolean variables: the Boolean inputs, and the Boolean parameters (as the Real
    /// ones: before `fmi2ExitInitializationMode`, the tunable ones also between steps); outputs
    /// cannot be set. All or nothing.
    pub(super) fn set_booleans<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        values: &[B],
    ) -> Outcome {
        let roles = md::roles(VarType::Boolean);
        let v = at.version;
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Boolean, vr, v));
            }
        }
        // The configuration is copied only when a parameter is set (the common call sets
        // the inputs' flags only).
        let mut config: Option<Config> = None;
        for (&vr, &b) in vrs.iter().zip(values) {
            match role_in(roles, vr) {
                Some(Role::Input(k)) if INPUTS[k].is_boolean() => {}
                Some(Role::Parameter(i)) => {
                    check_parameter_settable(at, var(VarType::Boolean, vr, v)?, i)?;
                    (PARAMETERS[i].set)(
                        config.get_or_insert(self.config),
                        f64::from(u8::from(b.is_true())),
                    );
                }
                _ => return Err(not_settable(var(VarType::Boolean, vr, v)?)),
            }
        }
        if let Some(config) = config {
            self.retune(at, &config)?;
            self.config = config;
        }
        for (&vr, &b) in vrs.iter().zip(values) {
            if let Some(Role::Input(k)) = role_in(roles, vr) {
                self.inputs.set_flag(INPUTS[k].id, b.is_true());
            }
        }
        Ok(())
    }
}

/// Whether parameter `i` (the variable `v`) may be set in the state of `at`: any parameter
/// before the end of initialization, a tunable one also between steps.
fn check_parameter_settable(at: Phase, v: &Variable, i: usize) -> Outcome {
    match at.state {
        FmiState::Instantiated | FmiState::InitializationMode => Ok(()),
        FmiState::StepComplete if PARAMETERS[i].is_tunable() => Ok(()),
        _ if PARAMETERS[i].is_tunable() => Err(Refusal::error(format!(
            "parameter {} is tunable between steps only: it cannot be set in state {at}; the value is unchanged",
            v.name
        ))),
        _ => Err(Refusal::error(format!(
            "parameter {} is fixed: it cannot be set after initialization (state {at}); the value is unchanged",
            v.name
        ))),
    }
}

fn not_settable(v: &Variable) -> Refusal {
    let what = match v.causality {
        Causality::Output => "an output",
        Causality::Parameter => "a parameter",
        Causality::Input => "an input",
    };
    Refusal::error(format!(
        "{} (value reference {}) is {what} and cannot be set",
        v.name, v.value_reference
    ))
}

/// The role of `vr` in the role table `roles` of its type.
#[inline]
fn role_in(roles: &[Option<Role>], vr: ValueReference) -> Option<Role> {
    roles.get(vr as usize).copied().flatten()
}

/// The variable of type `t` with reference `vr`, or the refusal that says why there is none
/// (with the type names of `version`).
fn var(t: VarType, vr: ValueReference, version: FmiVersion) -> Outcome<&'static Variable> {
    lookup(t, vr).map_err(|e| Refusal::error(e.message(version)))
}

/// Why `vr` has no role of type `t` (the role table and [`lookup`] agree, so this is
/// [`lookup`]'s reason).
#[cold]
fn why_not(t: VarType, vr: ValueReference, version: FmiVersion) -> Refusal {
    match var(t, vr, version) {
        Err(r) => r,
        Ok(v) => Refusal::error(format!("{} has no role (internal error)", v.name)),
    }
}
