//! The model: the core's [`Filter`] with its parameters and held inputs, its variables
//! reached by value reference through the model-description table, and its part of a
//! serialized state. Driven by the generic layer through [`Model`].

mod outputs;
mod variables;

use crate::fmi::{
    FmiBool, FmiState, Model, Outcome, Phase, Reader, Refusal, ValueReference, Writer,
};
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::filter::{
    check_fix, check_inputs, check_lateral, LateralLog, FIX_INPUT_NAMES, INPUT_NAMES,
    INPUT_POLICY_STRICT, KF_STATUS_BAD_INPUT,
};
use emlog_ins_core::fix_input::{fix_from_values, HeldFix};
use emlog_ins_core::Filter;
use emlog_ins_model_description::{self as md, Role};
use outputs::FilterSlot;

/// Number of Real inputs (`imu.gyro_*`, `imu.accel_*`, `log.speed`).
const N_INPUTS: usize = INPUT_NAMES.len();
/// Number of Real inputs of a position fix (`fix.latitude`, `fix.longitude`, `fix.sigma`).
const N_FIX: usize = FIX_INPUT_NAMES.len();

/// The start values of the Real inputs (from the variable table).
fn input_starts() -> [f64; N_INPUTS] {
    let mut s = [0.0; N_INPUTS];
    for v in md::variables() {
        if let (Role::Input(k), Some(md::Start::Real(x))) = (v.role, v.start) {
            s[k] = x;
        }
    }
    s
}

/// The start values of the fix's Real inputs (from the variable table).
fn fix_starts() -> [f64; N_FIX] {
    let mut s = [0.0; N_FIX];
    for v in md::variables() {
        if let (Role::Fix(k), Some(md::Start::Real(x))) = (v.role, v.start) {
            s[k] = x;
        }
    }
    s
}

/// The start value of `log.speed_lateral` (from the variable table).
fn lateral_start() -> f64 {
    md::variables()
        .iter()
        .find_map(|v| match (v.role, v.start) {
            (Role::LateralSpeed, Some(md::Start::Real(x))) => Some(x),
            _ => None,
        })
        .unwrap_or(0.0)
}

/// The start value of the Boolean input with `role` (from the variable table).
fn boolean_start(role: Role) -> bool {
    md::variables()
        .iter()
        .find_map(|v| match (v.start, v.role == role) {
            (Some(md::Start::Boolean(b)), true) => Some(b),
            _ => None,
        })
        .unwrap_or(false)
}

/// The EmLogIns model.
#[derive(Clone, Debug)]
pub(crate) struct EmLogIns {
    /// Parameters being edited (before `fmi2ExitInitializationMode`) or in use.
    config: Config,
    /// Held Real inputs, [`INPUT_NAMES`] order.
    inputs: [f64; N_INPUTS],
    /// Held `log.valid`.
    log_valid: bool,
    /// Held position fix: `fix.latitude`, `fix.longitude`, `fix.sigma` ([`FIX_INPUT_NAMES`]
    /// order; always a valid fix: checked when set).
    fix: [f64; N_FIX],
    /// Held `fix.valid`.
    fix_valid: bool,
    /// Held `log.speed_lateral` and `log.lateral_valid` (a dual-axis log's lateral reading;
    /// the speed always checked when set).
    lateral: LateralLog,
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

/// Checks held inputs against `config` (at a nominal step of 1 s, which is always valid),
/// under `input.policy` = 1 (strict; the log reading too, as before the policy existed):
/// under the default 0 (substitute) every value is taken and a step substitutes what is
/// implausible.
fn check_held(i: &[f64; N_INPUTS], config: &Config) -> Result<(), String> {
    if config.input_policy != INPUT_POLICY_STRICT {
        return Ok(());
    }
    check_inputs(
        1.0,
        &[i[0], i[1], i[2]],
        &[i[3], i[4], i[5]],
        i[6],
        true,
        config,
    )
    .map_err(|e| e.to_string())
}

/// Checks a held lateral reading as the step will use it: under `input.policy` = 1 (strict)
/// as `check_lateral` does; under 0 (substitute) every value is accepted, and the step treats
/// an implausible or non-finite one as no reading (counted in `kf.bad_inputs` when it was
/// flagged valid), as it does the IMU inputs and `log.speed`.
fn check_held_lateral(lateral: &LateralLog, config: &Config) -> Result<(), String> {
    if config.input_policy != INPUT_POLICY_STRICT {
        return Ok(());
    }
    check_lateral(lateral, config).map_err(|e| e.to_string())
}

impl EmLogIns {
    /// The step of [`Model::do_step`] with the held inputs and the held fix when it is due.
    fn step_with_fix(&mut self, h: f64) -> Outcome {
        let (i, log_valid, lateral) = (self.inputs, self.log_valid, self.lateral);
        let step = |f: &mut Filter| {
            f.step_with_policy_lateral(
                h,
                &[i[0], i[1], i[2]],
                &[i[3], i[4], i[5]],
                i[6],
                log_valid,
                &lateral,
            )
            .map_err(|e| Refusal::error(format!("{e}; the step was not done")))
        };
        let fix = fix_from_values(self.fix);
        if !self.held_fix.due(self.fix_valid, &fix) {
            let replaced = self
                .filter
                .step(step)
                .ok_or_else(|| Refusal::error("no filter (internal error)"))??;
            self.note_substitution(replaced);
            return Ok(());
        }
        let mut held = self.held_fix;
        let replaced = self
            .filter
            .modify(|f| {
                let mut next = f.clone();
                let replaced = step(&mut next)?;
                held.apply(&mut next, true, &fix).map_err(|e| {
                    Refusal::error(format!(
                        "the position fix at the end of the step: {e}; the step was not done"
                    ))
                })?;
                *f = next;
                Ok(replaced)
            })
            .ok_or_else(|| Refusal::error("no filter (internal error)"))??;
        self.held_fix = held;
        self.note_substitution(replaced);
        Ok(())
    }

    /// The warning of a step that substituted the inputs of `replaced` (bit k: input k).
    fn note_substitution(&mut self, replaced: u8) {
        if replaced == 0 {
            return;
        }
        self.filter.forget_kf();
        let mut what: Vec<String> = (0..N_INPUTS)
            .filter(|k| replaced & (1 << k) != 0)
            .map(|k| {
                let (name, x) = (INPUT_NAMES[k], self.inputs[k]);
                if k == 6 {
                    format!("{name} = {x} is not a plausible reading (|value| <= log.max_speed): the step treated the log as invalid")
                } else {
                    format!("{name} = {x} is not a plausible sample (finite, within imu.max_gyro / imu.max_accel): the step used the last accepted sample's value")
                }
            })
            .collect();
        // Bit 7 (after the seven inputs): the lateral reading of a dual-axis log.
        if replaced & (1 << N_INPUTS) != 0 {
            what.push(format!(
                "log.speed_lateral = {} is not a plausible reading (|value| <= log.max_speed): the step used no lateral reading",
                self.lateral.speed
            ));
        }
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
            inputs: input_starts(),
            log_valid: boolean_start(Role::LogValid),
            fix: fix_starts(),
            fix_valid: boolean_start(Role::FixValid),
            lateral: LateralLog {
                speed: lateral_start(),
                valid: boolean_start(Role::LateralValid),
            },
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
            Filter::new(&self.config).map_err(|e| Refusal::error(format!("{e}; {stays}")))?;
        check_held(&self.inputs, &self.config)
            .map_err(|e| Refusal::error(format!("held {e}; {stays}")))?;
        check_held_lateral(&self.lateral, &self.config)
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

    /// 7 × f64 held inputs ([`INPUT_NAMES`] order) · u8 `log.valid` · 3 × f64 held fix
    /// ([`FIX_INPUT_NAMES`] order) · u8 `fix.valid` · u8 a fix given [+ 3 × f64 the last fix
    /// given to the filter, [`FIX_INPUT_NAMES`] order] · f64 `log.speed_lateral` · u8
    /// `log.lateral_valid` · u32 parameter count +
    /// f64 per parameter ([`PARAMETERS`] order) · u8 filter present [+ u64 length + the
    /// core's `Filter::to_bytes()`].
    fn write_state(&self, w: &mut Writer) {
        for &x in &self.inputs {
            w.f64(x);
        }
        w.flag(self.log_valid);
        for &x in &self.fix {
            w.f64(x);
        }
        w.flag(self.fix_valid);
        match self.held_fix.last() {
            None => w.u8(0),
            Some(last) => {
                w.u8(1);
                for x in emlog_ins_core::fix_input::fix_values(&last) {
                    w.f64(x);
                }
            }
        }
        w.f64(self.lateral.speed);
        w.flag(self.lateral.valid);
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
        let mut inputs = [0.0; N_INPUTS];
        for (k, x) in inputs.iter_mut().enumerate() {
            *x = r.f64(&format!("held input {}", INPUT_NAMES[k]))?;
        }
        let log_valid = r.flag("log.valid")?;
        let mut fix = [0.0; N_FIX];
        for (k, x) in fix.iter_mut().enumerate() {
            *x = r.f64(&format!("held input {}", FIX_INPUT_NAMES[k]))?;
        }
        check_fix(&fix_from_values(fix)).map_err(|e| format!("held {e}"))?;
        let fix_valid = r.flag("fix.valid")?;
        let last = if r.flag("last fix present")? {
            let mut v = [0.0; N_FIX];
            for (k, x) in v.iter_mut().enumerate() {
                *x = r.f64(&format!("last fix's {}", FIX_INPUT_NAMES[k]))?;
            }
            let last: PositionFix = fix_from_values(v);
            check_fix(&last).map_err(|e| format!("last fix given: {e}"))?;
            Some(last)
        } else {
            None
        };
        let lateral = LateralLog {
            speed: r.f64("held input log.speed_lateral")?,
            valid: r.flag("log.lateral_valid")?,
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
            Some(Filter::from_bytes(b).map_err(|e| e.to_string())?)
        } else {
            None
        };
        Ok(EmLogIns {
            config,
            inputs,
            log_valid,
            fix,
            fix_valid,
            lateral,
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
