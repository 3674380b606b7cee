//! The model: the core's [`Navigator`] (its filter, or a bank of filters over heading
//! hypotheses) with its parameters and held inputs, its variables
//! reached by value reference through the model-description table, and its part of a
//! serialized state. Driven by the generic layer through [`Model`].

mod outputs;
mod variables;

use crate::fmi::{
    FmiBool, FmiState, Model, Outcome, Phase, Reader, Refusal, ValueReference, Writer,
};
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::filter::{check_fix, KF_STATUS_BAD_INPUT};
use emlog_ins_core::fix_input::{fix_from_values, HeldFix};
use emlog_ins_core::inputs::{Input, InputValues, Substituted, FIX_INPUTS, INPUTS, N_INPUTS};
use emlog_ins_core::Navigator;
use outputs::FilterSlot;

/// The EmLogIns model.
#[derive(Clone, Debug)]
pub(crate) struct EmLogIns {
    /// Parameters being edited (before `fmi2ExitInitializationMode`) or in use.
    config: Config,
    /// Every held input (the core's table of inputs; the position fix always a valid one,
    /// checked when set).
    inputs: InputValues,
    /// The apply-once rule's memory: the last fix given to the filter.
    held_fix: HeldFix,
    /// The filter, built at `fmi2ExitInitializationMode`, with its outputs cached.
    filter: FilterSlot,
    /// Whether an IMU input was set to another value since the last step (transient: not in
    /// saved states).
    imu_changed: bool,
    /// Whether the long-step warning was given (once per instance; transient).
    long_step_warned: bool,
    /// The warning of the last call, for the generic layer ([`Model::take_warning`]).
    warning: Option<String>,
}

/// The longest communication step (s) over which changing IMU inputs are held without a
/// warning: the FMU holds each sample over the whole step (zero-order hold), so a longer
/// step samples the IMU coarsely (fmpy's default `output_interval` for a 1200 s run is
/// 1.28 s).
pub(crate) const LONG_STEP: f64 = 0.1;

/// Checks the held inputs against `config` as [`InputValues::check_set`] does for the ones
/// a host sets (under `input.policy` = 1 every IMU and speed value; a fix always).
fn check_held(inputs: &InputValues, config: &Config) -> Result<(), String> {
    inputs
        .check_set(&[true; N_INPUTS], config)
        .map_err(|e| e.to_string())
}

impl EmLogIns {
    /// The step of [`Model::do_step`] with the held inputs and the held fix when it is due.
    fn step_with_fix(&mut self, h: f64) -> Outcome {
        let fix = self.held_fix.step_fix(&self.inputs);
        let x = self.inputs.step_input(h, fix);
        let step = |f: &mut Navigator| {
            f.step(&x).map_err(|e| {
                let at = if x.fix.is_some() {
                    "the step or the position fix at its end"
                } else {
                    "the step"
                };
                Refusal::error(format!("{e} ({at}); the step was not done"))
            })
        };
        let report = if fix.is_none() {
            self.filter.step(step)
        } else {
            self.filter.modify(step)
        }
        .ok_or_else(|| Refusal::error("no filter (internal error)"))??;
        self.held_fix.given(fix);
        self.note_substitution(&report.substituted);
        Ok(())
    }

    /// The warning of a step that substituted the inputs of `substituted`.
    fn note_substitution(&mut self, substituted: &Substituted) {
        if !substituted.any() {
            return;
        }
        self.filter.forget_kf();
        let what: Vec<String> = substituted
            .inputs()
            .map(|input| {
                let (name, x) = (input.name(), self.inputs.get(input));
                match input {
                    Input::LogSpeed => format!("{name} = {x} is not a plausible reading (|value| <= log.max_speed): the step treated the log as invalid"),
                    Input::LogSpeedLateral => format!("{name} = {x} is not a plausible reading (|value| <= log.max_speed): the step used no lateral reading"),
                    _ => format!("{name} = {x} is not a plausible sample (finite, within imu.max_gyro / imu.max_accel): the step used the last accepted sample's value"),
                }
            })
            .collect();
        self.push_warning(format!(
            "{} (input.policy = 0, substitute; counted in kf.bad_inputs, kf.status = {KF_STATUS_BAD_INPUT})",
            what.join("; ")
        ));
    }

    /// Adds a warning for the generic layer (joined to one already there).
    fn push_warning(&mut self, w: String) {
        self.warning = Some(match self.warning.take() {
            Some(first) => format!("{first}; {w}"),
            None => w,
        });
    }
}

impl Model for EmLogIns {
    const GUID: &'static str = crate::GUID;

    fn new() -> Self {
        EmLogIns {
            config: Config::default(),
            inputs: InputValues::default(),
            held_fix: HeldFix::new(),
            filter: FilterSlot::default(),
            imu_changed: false,
            long_step_warned: false,
            warning: None,
        }
    }

    fn take_warning(&mut self) -> Option<String> {
        self.warning.take()
    }

    fn get_real(&mut self, at: Phase, vrs: &[ValueReference], out: &mut [f64]) -> Outcome {
        self.get_real_into(at, vrs, out)
    }

    fn get_integer(&mut self, at: Phase, vrs: &[ValueReference], out: &mut [i32]) -> Outcome {
        self.get_integer_into(at, vrs, out)
    }

    fn get_boolean<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        out: &mut [B],
    ) -> Outcome {
        self.get_boolean_into(at, vrs, out)
    }

    fn set_real(&mut self, at: Phase, vrs: &[ValueReference], values: &[f64]) -> Outcome {
        self.set_reals(at, vrs, values)
    }

    fn set_integer(&mut self, at: Phase, vrs: &[ValueReference], values: &[i32]) -> Outcome {
        self.set_integers(at, vrs, values)
    }

    fn set_boolean<B: FmiBool>(
        &mut self,
        at: Phase,
        vrs: &[ValueReference],
        values: &[B],
    ) -> Outcome {
        self.set_booleans(at, vrs, values)
    }

    /// Validates the parameters and the held inputs and builds the filter.
    fn exit_initialization(&mut self) -> Outcome<&'static str> {
        let stays = "the FMU stays in Initialization Mode so that it can be corrected";
        let filter =
            Navigator::new(&self.config).map_err(|e| Refusal::error(format!("{e}; {stays}")))?;
        check_held(&self.inputs, &self.config)
            .map_err(|e| Refusal::error(format!("held {e}; {stays}")))?;
        self.filter = FilterSlot::new(Some(filter));
        Ok("filter built")
    }

    /// Advances the filter by `h` with the held inputs; then, when the held fix is due
    /// (the apply-once rule of [`HeldFix`]), gives it to the filter at the step's end. The
    /// step and its fix are one transaction: a fix the filter refuses as input (a correction
    /// that would leave the valid domain) refuses the step. A fix refused by the gate is not
    /// an error (it is counted in `kf.fix_rejected`). A step longer than [`LONG_STEP`] while
    /// the IMU inputs change gives a warning, once per instance — unless the inputs are the
    /// IMU's means over each step (`imu.input = 1`), which a step of any length takes whole.
    fn do_step(&mut self, h: f64) -> Outcome {
        self.step_with_fix(h)?;
        // (A step of 0.1 s plus rounding, a 10 Hz IMU's, is not long.)
        if h > LONG_STEP * (1.0 + 1e-9)
            && self.imu_changed
            && !self.long_step_warned
            && !self.config.imu_increments()
        {
            self.long_step_warned = true;
            self.push_warning(format!(
                "communication step h = {h} s is longer than {LONG_STEP} s while the IMU inputs change: each sample is held over the whole step, so the IMU is sampled every {h} s, not at its own rate; step with the IMU's period (fmpy: output_interval = the IMU period). Given once per instance"
            ));
        }
        self.imu_changed = false;
        Ok(())
    }

    /// u32 input count + per input ([`INPUTS`] order) an f64 (a Real) or a u8 (a Boolean) ·
    /// u8 a fix given [+ 3 × f64 the last fix given to the filter, [`FIX_INPUTS`] order] ·
    /// u32 parameter count + f64 per parameter ([`PARAMETERS`] order; an Integer exact, a
    /// Boolean 0 or 1, anything else refused on reading) · u8 filter present
    /// [+ u64 length + the core's `Navigator::to_bytes()`].
    fn write_state(&self, w: &mut Writer) {
        w.u32(N_INPUTS as u32);
        for spec in &INPUTS {
            if spec.is_boolean() {
                w.flag(self.inputs.flag(spec.id));
            } else {
                w.f64(self.inputs.get(spec.id));
            }
        }
        match self.held_fix.last() {
            None => w.u8(0),
            Some(last) => {
                w.u8(1);
                for x in emlog_ins_core::fix_input::fix_values(&last) {
                    w.f64(x);
                }
            }
        }
        w.u32(PARAMETERS.len() as u32);
        for p in PARAMETERS {
            w.f64((p.get)(&self.config));
        }
        match self.filter.get() {
            None => w.u8(0),
            Some(filter) => {
                w.u8(1);
                let b = filter.to_bytes();
                w.u64(b.len() as u64);
                w.bytes(&b);
            }
        }
    }

    fn read_state(r: &mut Reader<'_>) -> Result<Self, String> {
        let n = r.u32("input count")? as usize;
        if n != N_INPUTS {
            return Err(format!("the state has {n} inputs, this FMU has {N_INPUTS}"));
        }
        let mut inputs = InputValues::default();
        for spec in &INPUTS {
            if spec.is_boolean() {
                inputs.set_flag(spec.id, r.flag(spec.name)?);
            } else {
                inputs.set(spec.id, r.f64(&format!("held input {}", spec.name))?);
            }
        }
        check_fix(&inputs.fix()).map_err(|e| format!("held {e}"))?;
        let last = if r.flag("last fix present")? {
            let mut v = [0.0; FIX_INPUTS.len()];
            for (k, x) in v.iter_mut().enumerate() {
                *x = r.f64(&format!("last fix's {}", FIX_INPUTS[k].name()))?;
            }
            let last: PositionFix = fix_from_values(v);
            check_fix(&last).map_err(|e| format!("last fix given: {e}"))?;
            Some(last)
        } else {
            None
        };
        let m = r.u32("parameter count")? as usize;
        if m != PARAMETERS.len() {
            return Err(format!(
                "the state has {m} parameters, this FMU has {}",
                PARAMETERS.len()
            ));
        }
        let mut config = Config::default();
        for p in PARAMETERS {
            p.assign(&mut config, r.f64(&format!("parameter {}", p.name))?)
                .map_err(|e| e.to_string())?;
        }
        let filter = if r.flag("filter present")? {
            let len = r.u64("filter length")?;
            let len =
                usize::try_from(len).map_err(|_| format!("filter length {len} is implausible"))?;
            let b = r.take(len, "filter")?;
            Some(Navigator::from_bytes(b).map_err(|e| e.to_string())?)
        } else {
            None
        };
        Ok(EmLogIns {
            config,
            inputs,
            held_fix: HeldFix::with_last(last),
            filter: FilterSlot::new(filter),
            imu_changed: false,
            long_step_warned: false,
            warning: None,
        })
    }

    /// A filter exactly in Step Complete and Terminated (either in Error), built from the
    /// instance's parameters.
    fn check_state(&self, at: Phase) -> Result<(), String> {
        let (state, filter) = (at.state, self.filter.get());
        let needs_filter = matches!(state, FmiState::StepComplete | FmiState::Terminated);
        let forbids_filter = matches!(state, FmiState::Instantiated | FmiState::InitializationMode);
        if (needs_filter && filter.is_none()) || (forbids_filter && filter.is_some()) {
            return Err(format!(
                "state {at} {} a filter",
                if needs_filter { "needs" } else { "cannot have" }
            ));
        }
        if let Some(f) = filter {
            for p in PARAMETERS {
                if (p.get)(f.config()).to_bits() != (p.get)(&self.config).to_bits() {
                    return Err(format!(
                        "the filter's parameter {} differs from the instance's",
                        p.name
                    ));
                }
            }
        }
        Ok(())
    }
}
