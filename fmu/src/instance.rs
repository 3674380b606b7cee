//! One FMU instance: its copied callbacks and logging flags, and its simulation state
//! ([`Sim`]: FMI state, time, parameters, held inputs and the filter).
//!
//! Everything FMI-generic (null checks, allowed-state masks, logging of refusals, panics)
//! lives in [`call`]; the model-specific behaviour is in the methods of [`Sim`].

use crate::fmi2::*;
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::filter::{check_inputs, INPUT_NAMES};
use emlog_ins_core::outputs::OUTPUTS;
use emlog_ins_core::{Filter, Solution};
use emlog_ins_model_description::{
    self as md, lookup, Causality, Role, VarType, Variable, LOG_ALL, LOG_CATEGORIES, LOG_EVENTS,
    LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_WARNING,
};
use std::cell::OnceCell;
use std::ffi::{c_int, CStr, CString};
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Number of Real inputs (`imu.gyro_*`, `imu.accel_*`, `log.speed`).
pub(crate) const N_INPUTS: usize = INPUT_NAMES.len();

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

/// The start value of `log.valid` (from the variable table).
fn log_valid_start() -> bool {
    md::variables()
        .iter()
        .find_map(|v| match (v.role, v.start) {
            (Role::LogValid, Some(md::Start::Boolean(b))) => Some(b),
            _ => None,
        })
        .unwrap_or(true)
}

/// The FMI 2.0 Co-Simulation states this FMU can be in (each a bit, for the masks).
///
/// `stepInProgress`, `stepFailed` and `stepCanceled` do not occur: `fmi2DoStep` is
/// synchronous and a refused step changes nothing (the instance stays in `StepComplete`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub(crate) enum FmiState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 1,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 2,
    /// Ready for `fmi2DoStep`.
    StepComplete = 4,
    /// After `fmi2Terminate`.
    Terminated = 8,
    /// After an internal failure (a caught panic): only getters, state restore, reset and
    /// free are allowed.
    Error = 16,
}

impl FmiState {
    /// The code used in serialized states.
    pub(crate) fn code(self) -> u32 {
        self as u32
    }
    /// The state of a code (inverse of [`FmiState::code`]).
    pub(crate) fn from_code(c: u32) -> Option<Self> {
        [
            FmiState::Instantiated,
            FmiState::InitializationMode,
            FmiState::StepComplete,
            FmiState::Terminated,
            FmiState::Error,
        ]
        .into_iter()
        .find(|s| s.code() == c)
    }
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "Initialization Mode",
            FmiState::StepComplete => "Step Complete",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
        })
    }
}

/// Allowed-state masks (after the FMI 2.0 CS state machine, as in the Reference FMUs).
pub(crate) mod mask {
    use super::FmiState::*;
    /// Every state of a living instance.
    pub const ANY: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | Terminated as u32
        | Error as u32;
    /// `fmi2SetupExperiment`, `fmi2EnterInitializationMode`.
    pub const INSTANTIATED: u32 = Instantiated as u32;
    /// `fmi2ExitInitializationMode`.
    pub const INITIALIZATION: u32 = InitializationMode as u32;
    /// `fmi2DoStep`, `fmi2Terminate`.
    pub const STEP_COMPLETE: u32 = StepComplete as u32;
    /// `fmi2Get{Real,Integer,Boolean,String}`, `fmi2GetDirectionalDerivative`.
    pub const GET: u32 =
        InitializationMode as u32 | StepComplete as u32 | Terminated as u32 | Error as u32;
    /// `fmi2Set{Real,Integer,Boolean,String}`, `fmi2SetRealInputDerivatives`.
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    /// `fmi2GetRealOutputDerivatives`.
    pub const OUTPUT_DERIVATIVES: u32 = StepComplete as u32 | Terminated as u32 | Error as u32;
    /// `fmi2Get*Status`.
    pub const STATUS: u32 = StepComplete as u32 | Terminated as u32;
}

/// A call refused: the status to return and the message to log (without the function name).
#[derive(Debug)]
pub(crate) struct Refusal {
    pub status: fmi2Status,
    pub message: String,
}

impl Refusal {
    /// An `fmi2Error` with a message.
    pub(crate) fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Error,
            message: message.into(),
        }
    }
    /// An `fmi2Discard` with a message.
    pub(crate) fn discard(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Discard,
            message: message.into(),
        }
    }
}

/// Result of a model-specific operation.
pub(crate) type Outcome<T = ()> = Result<T, Refusal>;

/// The value of every output ([`OUTPUTS`] order).
pub(crate) type OutputValues = [f64; OUTPUTS.len()];

/// The values of every output of a solution.
fn output_values(s: &Solution) -> OutputValues {
    std::array::from_fn(|i| (OUTPUTS[i].get)(s))
}

/// Output values: the cached ones of the filter, or (before there is a filter) computed for
/// one call (boxed: the common, cached case stays a pointer).
pub(crate) enum Values<'a> {
    Cached(&'a OutputValues),
    Fresh(Box<OutputValues>),
}

impl std::ops::Deref for Values<'_> {
    type Target = OutputValues;
    fn deref(&self) -> &OutputValues {
        match self {
            Values::Cached(v) => v,
            Values::Fresh(v) => v,
        }
    }
}

/// The filter of an instance and its output values, computed at most once per filter state
/// (a host reads Reals and Integers after each step). Any mutable access to the filter clears
/// the cache.
#[derive(Clone, Debug, Default)]
pub(crate) struct FilterSlot {
    filter: Option<Filter>,
    outputs: OnceCell<OutputValues>,
}

impl FilterSlot {
    /// A slot holding `filter`, nothing cached.
    pub(crate) fn new(filter: Option<Filter>) -> Self {
        FilterSlot {
            filter,
            outputs: OnceCell::new(),
        }
    }

    /// The filter.
    pub(crate) fn get(&self) -> Option<&Filter> {
        self.filter.as_ref()
    }

    /// The filter, for a change: the cached solution is dropped.
    pub(crate) fn get_mut(&mut self) -> Option<&mut Filter> {
        self.outputs.take();
        self.filter.as_mut()
    }

    /// The filter's output values (cached), or `None` without a filter.
    pub(crate) fn outputs(&self) -> Option<&OutputValues> {
        let f = self.filter.as_ref()?;
        Some(self.outputs.get_or_init(|| output_values(&f.solution())))
    }
}

/// The complete simulation state of an instance: what `fmi2GetFMUstate` saves and
/// `fmi2Reset` restores to its start.
#[derive(Clone, Debug)]
pub(crate) struct Sim {
    /// FMI state.
    pub state: FmiState,
    /// Parameters being edited (before `fmi2ExitInitializationMode`) or in use.
    pub config: Config,
    /// Held Real inputs, [`INPUT_NAMES`] order.
    pub inputs: [f64; N_INPUTS],
    /// Held `log.valid`.
    pub log_valid: bool,
    /// The filter, built at `fmi2ExitInitializationMode`, with its solution cached.
    pub filter: FilterSlot,
    /// Start time of the experiment (s).
    pub start_time: f64,
    /// Stop time, if the host defined one (s).
    pub stop_time: Option<f64>,
    /// Relative tolerance, if the host defined one (unused: the filter is not adaptive).
    pub tolerance: Option<f64>,
    /// Current communication point (s).
    pub time: f64,
}

impl Sim {
    /// The freshly instantiated state: default parameters and inputs, no filter, time 0.
    pub(crate) fn new() -> Self {
        Sim {
            state: FmiState::Instantiated,
            config: Config::default(),
            inputs: input_starts(),
            log_valid: log_valid_start(),
            filter: FilterSlot::default(),
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            time: 0.0,
        }
    }

    /// The current output values: the filter's, or (before `fmi2ExitInitializationMode`) that of
    /// a filter built from the current parameters.
    pub(crate) fn outputs(&self) -> Outcome<Values<'_>> {
        match self.filter.outputs() {
            Some(v) => Ok(Values::Cached(v)),
            None => Filter::new(&self.config)
                .map(|f| Values::Fresh(Box::new(output_values(&f.solution()))))
                .map_err(|e| {
                    Refusal::error(format!(
                        "outputs cannot be computed in state {}: {e}",
                        self.state
                    ))
                }),
        }
    }

    /// Reads Real variables into `out` (all or nothing: every reference is resolved before
    /// anything is written; no allocation, the solution computed at most once).
    pub(crate) fn get_real_into(&self, vrs: &[fmi2ValueReference], out: &mut [f64]) -> Outcome<()> {
        let roles = md::roles(VarType::Real);
        let mut needs_solution = false;
        for &vr in vrs {
            match role_in(roles, vr) {
                Some(Role::Output(_)) => needs_solution = true,
                Some(_) => {}
                None => return Err(why_not(VarType::Real, vr)),
            }
        }
        let outputs = if needs_solution {
            Some(self.outputs()?)
        } else {
            None
        };
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match (role_in(roles, vr), &outputs) {
                (Some(Role::Input(k)), _) => self.inputs[k],
                (Some(Role::Parameter(i)), _) => (PARAMETERS[i].get)(&self.config),
                (Some(Role::Output(i)), Some(values)) => values[i],
                // Not reached: every reference was resolved as Real above.
                _ => f64::NAN,
            };
        }
        Ok(())
    }

    /// Reads Integer variables (the integer outputs; exact in the f64 accessor) into `out`
    /// (all or nothing, no allocation).
    pub(crate) fn get_integer_into(
        &self,
        vrs: &[fmi2ValueReference],
        out: &mut [fmi2Integer],
    ) -> Outcome<()> {
        let roles = md::roles(VarType::Integer);
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Integer, vr));
            }
        }
        if vrs.is_empty() {
            return Ok(());
        }
        let values = self.outputs()?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match role_in(roles, vr) {
                // Saturating conversion (a counter past 2^31 would need 200 years of updates).
                Some(Role::Output(i)) => values[i] as fmi2Integer,
                // Not reached: the only Integer variables are outputs.
                _ => 0,
            };
        }
        Ok(())
    }

    /// Reads Boolean variables.
    pub(crate) fn get_boolean(&self, vrs: &[fmi2ValueReference]) -> Outcome<Vec<fmi2Boolean>> {
        let vars = resolve(VarType::Boolean, vrs)?;
        Ok(vars
            .iter()
            .map(|v| match v.role {
                Role::LogValid => {
                    if self.log_valid {
                        fmi2True
                    } else {
                        fmi2False
                    }
                }
                _ => unreachable!("the only Boolean variable is log.valid"),
            })
            .collect())
    }

    /// Writes Real variables: all or nothing. Inputs must be finite and (gyro, accelerometer)
    /// within `imu.max_gyro`/`imu.max_accel` of the current parameters; parameters must be
    /// finite and may be set only before `fmi2ExitInitializationMode` (their ranges are checked
    /// there); outputs cannot be set.
    pub(crate) fn set_real(&mut self, vrs: &[fmi2ValueReference], values: &[f64]) -> Outcome {
        let roles = md::roles(VarType::Real);
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Real, vr));
            }
        }
        let mut config = self.config;
        let mut inputs = self.inputs;
        let mut set_inputs = [false; N_INPUTS];
        for (&vr, &x) in vrs.iter().zip(values) {
            match role_in(roles, vr) {
                Some(Role::Input(k)) => {
                    inputs[k] = x;
                    set_inputs[k] = true;
                }
                Some(Role::Parameter(i)) => {
                    let v = var(VarType::Real, vr)?;
                    self.check_parameter_settable(v)?;
                    if !x.is_finite() {
                        return Err(Refusal::error(format!(
                            "parameter {} = {x} is not finite",
                            v.name
                        )));
                    }
                    (PARAMETERS[i].set)(&mut config, x);
                }
                _ => return Err(not_settable(var(VarType::Real, vr)?)),
            }
        }
        // Check the inputs set by this call against the parameters as they will be (the ones
        // not set are replaced by 0, which is always within range).
        if set_inputs.contains(&true) {
            self.check_set_inputs(&inputs, &set_inputs, &config)?;
        }
        self.config = config;
        self.inputs = inputs;
        Ok(())
    }

    fn check_set_inputs(
        &self,
        inputs: &[f64; N_INPUTS],
        set_inputs: &[bool; N_INPUTS],
        config: &Config,
    ) -> Outcome {
        let masked: [f64; N_INPUTS] =
            std::array::from_fn(|k| if set_inputs[k] { inputs[k] } else { 0.0 });
        check_inputs(
            1.0,
            &[masked[0], masked[1], masked[2]],
            &[masked[3], masked[4], masked[5]],
            masked[6],
            config,
        )
        .map_err(|e| Refusal::error(format!("{e}; the held value is unchanged")))
    }

    /// Writes Integer variables (there are none that can be set).
    pub(crate) fn set_integer(&mut self, vrs: &[fmi2ValueReference]) -> Outcome {
        match resolve(VarType::Integer, vrs)?.first() {
            Some(v) => Err(not_settable(v)),
            None => Ok(()),
        }
    }

    /// Writes Boolean variables (`log.valid`).
    pub(crate) fn set_boolean(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &[fmi2Boolean],
    ) -> Outcome {
        let roles = md::roles(VarType::Boolean);
        for &vr in vrs {
            if role_in(roles, vr).is_none() {
                return Err(why_not(VarType::Boolean, vr));
            }
        }
        let mut log_valid = self.log_valid;
        for (&vr, &b) in vrs.iter().zip(values) {
            match role_in(roles, vr) {
                Some(Role::LogValid) => log_valid = b != fmi2False,
                _ => return Err(not_settable(var(VarType::Boolean, vr)?)),
            }
        }
        self.log_valid = log_valid;
        Ok(())
    }

    fn check_parameter_settable(&self, v: &Variable) -> Outcome {
        match self.state {
            FmiState::Instantiated | FmiState::InitializationMode => Ok(()),
            s => Err(Refusal::error(format!(
                "parameter {} is fixed: it cannot be set after initialization (state {s}); the value is unchanged",
                v.name
            ))),
        }
    }

    /// `fmi2ExitInitializationMode`: validates the parameters and the held inputs and builds
    /// the filter; on failure nothing changes (the instance stays in Initialization Mode).
    pub(crate) fn exit_initialization(&mut self) -> Outcome {
        let filter = Filter::new(&self.config).map_err(|e| {
            Refusal::error(format!(
                "{e}; the FMU stays in Initialization Mode so that it can be corrected"
            ))
        })?;
        let i = &self.inputs;
        check_inputs(
            1.0,
            &[i[0], i[1], i[2]],
            &[i[3], i[4], i[5]],
            i[6],
            &self.config,
        )
        .map_err(|e| {
            Refusal::error(format!(
                "held {e}; the FMU stays in Initialization Mode so that it can be corrected"
            ))
        })?;
        self.filter = FilterSlot::new(Some(filter));
        self.time = self.start_time;
        self.state = FmiState::StepComplete;
        Ok(())
    }

    /// `fmi2DoStep`: advances the filter from `tc` by `h` with the held inputs.
    pub(crate) fn do_step(&mut self, tc: f64, h: f64) -> Outcome {
        if !(h.is_finite() && h > 0.0) {
            return Err(Refusal::error(format!(
                "communicationStepSize h = {h} s is not finite and positive; the step was not done"
            )));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !tc.is_finite() || (tc - self.time).abs() > tol {
            return Err(Refusal::error(format!(
                "currentCommunicationPoint = {tc} s is not the FMU's time {} s; the step was not done",
                self.time
            )));
        }
        let end = tc + h;
        if let Some(stop) = self.stop_time {
            if end > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(Refusal::error(format!(
                    "the step from {tc} s by h = {h} s ends at {end} s, past the stop time {stop} s; the step was not done"
                )));
            }
        }
        let i = self.inputs;
        let filter = self
            .filter
            .get_mut()
            .ok_or_else(|| Refusal::error("no filter (internal error)"))?;
        filter
            .step(
                h,
                &[i[0], i[1], i[2]],
                &[i[3], i[4], i[5]],
                i[6],
                self.log_valid,
            )
            .map_err(|e| Refusal::error(format!("{e}; the step was not done")))?;
        self.time = end;
        Ok(())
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
fn role_in(roles: &[Option<Role>], vr: fmi2ValueReference) -> Option<Role> {
    roles.get(vr as usize).copied().flatten()
}

/// The variable of type `t` with reference `vr`, or the refusal that says why there is none.
fn var(t: VarType, vr: fmi2ValueReference) -> Outcome<&'static Variable> {
    lookup(t, vr).map_err(|e| Refusal::error(e.to_string()))
}

/// Why `vr` has no role of type `t` (the role table and [`lookup`] agree, so this is
/// [`lookup`]'s reason).
#[cold]
fn why_not(t: VarType, vr: fmi2ValueReference) -> Refusal {
    match var(t, vr) {
        Err(r) => r,
        Ok(v) => Refusal::error(format!("{} has no role (internal error)", v.name)),
    }
}

/// The variables of `vrs`, all of type `t`; the first unknown or mistyped reference refuses
/// the whole call.
fn resolve(t: VarType, vrs: &[fmi2ValueReference]) -> Outcome<Vec<&'static Variable>> {
    vrs.iter().map(|&vr| var(t, vr)).collect()
}

/// Tag of a living [`Instance`] (cleared when it is freed): a best-effort check that a
/// component pointer is one of ours.
const INSTANCE_TAG: u64 = 0x454d_4c49_4e53_5431; // "EMLINST1"

/// An FMU instance.
pub(crate) struct Instance {
    tag: u64,
    /// Instance name as given to `fmi2Instantiate` (copied).
    name: CString,
    /// The host's callbacks (copied).
    callbacks: fmi2CallbackFunctions,
    /// Which log categories are enabled ([`LOG_CATEGORIES`] order).
    log_enabled: [bool; LOG_CATEGORIES.len()],
    /// The simulation state.
    pub sim: Sim,
}

impl Instance {
    /// A new instance in state Instantiated.
    pub(crate) fn new(name: CString, callbacks: fmi2CallbackFunctions, logging_on: bool) -> Self {
        Instance {
            tag: INSTANCE_TAG,
            name,
            callbacks,
            log_enabled: [logging_on; LOG_CATEGORIES.len()],
            sim: Sim::new(),
        }
    }

    /// Marks the instance as freed (so a dangling pointer to it is more likely detected).
    pub(crate) fn invalidate(&mut self) {
        self.tag = 0;
    }

    /// Whether `c` plausibly points at a living instance.
    ///
    /// # Safety
    /// `c` must be NULL or point at readable memory of an [`Instance`]'s size.
    pub(crate) unsafe fn is_valid(c: *const Instance) -> bool {
        !c.is_null() && (*c).tag == INSTANCE_TAG
    }

    /// Sets the log categories (`fmi2SetDebugLogging`): all of them when `categories` is
    /// empty, else the listed ones (`logAll` = all). Unknown names refuse the call.
    pub(crate) fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Outcome {
        let mut enabled = self.log_enabled;
        if categories.is_empty() {
            enabled = [on; LOG_CATEGORIES.len()];
        }
        for name in categories {
            match md::find_log_category(name) {
                Some(LOG_ALL) => enabled = [on; LOG_CATEGORIES.len()],
                Some(i) => enabled[i] = on,
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(Refusal::error(format!(
                        "unknown log category {name:?} (known: {}); logging unchanged",
                        known.join(", ")
                    )));
                }
            }
        }
        self.log_enabled = enabled;
        Ok(())
    }

    /// Logs `message` with `status`: errors always, everything else when its category is
    /// enabled.
    pub(crate) fn log(&self, status: fmi2Status, message: &str) {
        let category = match status {
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => LOG_EVENTS,
            fmi2Status::fmi2Warning => LOG_STATUS_WARNING,
            fmi2Status::fmi2Discard => LOG_STATUS_DISCARD,
            fmi2Status::fmi2Error | fmi2Status::fmi2Fatal => LOG_STATUS_ERROR,
        };
        let always = status >= fmi2Status::fmi2Error;
        if always || self.log_enabled[category] {
            log_to(&self.callbacks, &self.name, status, category, message);
        }
    }
}

/// Calls the host's logger with format `"%s"` and the message as its argument (never a NULL
/// category; NUL bytes in the message are escaped).
pub(crate) fn log_to(
    callbacks: &fmi2CallbackFunctions,
    instance_name: &CStr,
    status: fmi2Status,
    category: usize,
    message: &str,
) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let message = CString::new(message.replace('\0', "\\0")).expect("NUL bytes were escaped");
    let category = CString::new(LOG_CATEGORIES[category].name).expect("category names have no NUL");
    // SAFETY: the logger is the host's function of the FMI signature; every pointer passed
    // is a valid NUL-terminated string for the duration of the call, and the format "%s"
    // consumes exactly the one string argument given.
    unsafe {
        logger(
            callbacks.componentEnvironment,
            instance_name.as_ptr(),
            status as c_int,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

/// The generic layer of every function that takes a component: NULL and validity check,
/// allowed-state check, the call itself under `catch_unwind`, and logging of any refusal
/// (prefixed with the function's name). A panic puts the instance into the Error state.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` and not yet freed, used by
/// one thread at a time.
pub(crate) unsafe fn call(
    c: fmi2Component,
    function: &'static str,
    allowed: u32,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    let inst = c as *mut Instance;
    if !Instance::is_valid(inst) {
        // Nothing to log to: there is no (valid) instance, hence no logger.
        return fmi2Status::fmi2Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `inst` is a valid instance (checked above), used by this thread only.
        let instance = &mut *inst;
        let state = instance.sim.state;
        if state as u32 & allowed == 0 {
            return Err(Refusal::error(format!(
                "not allowed in state {state} (illegal call sequence)"
            )));
        }
        body(instance)
    }));
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as above; the body's borrow has ended.
        let instance = &mut *inst;
        match result {
            Ok(Ok(())) => fmi2Status::fmi2OK,
            Ok(Err(refusal)) => {
                instance.log(refusal.status, &format!("{function}: {}", refusal.message));
                refusal.status
            }
            Err(panic) => {
                instance.sim.state = FmiState::Error;
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                instance.log(
                    fmi2Status::fmi2Error,
                    &format!("{function}: internal error ({what}); the instance is now in state Error (reset or restore a saved state)"),
                );
                fmi2Status::fmi2Error
            }
        }
    }));
    outcome.unwrap_or(fmi2Status::fmi2Error)
}

/// Reads a C array of `n` elements (`n == 0` needs no pointer).
///
/// # Safety
/// `p` must be NULL or point at `n` readable elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Refusal::error(format!(
            "{what} is NULL but {n} elements were announced"
        )))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

/// A mutable C array of `n` elements (`n == 0` needs no pointer).
///
/// # Safety
/// `p` must be NULL or point at `n` writable elements.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Refusal::error(format!(
            "{what} is NULL but {n} elements were announced"
        )))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}
