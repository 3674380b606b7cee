//! One FMU instance: its copied callbacks and logging flags, and its simulation state
//! ([`Sim`]: the FMI state, the experiment's times and the model).

use super::machine::FmiState;
use super::refusal::{Outcome, Refusal};
use super::Model;
use crate::fmi2::{fmi2CallbackFunctions, fmi2Status};
use emlog_ins_model_description::{
    find_log_category, LOG_ALL, LOG_CATEGORIES, LOG_EVENTS, LOG_STATUS_DISCARD, LOG_STATUS_ERROR,
    LOG_STATUS_WARNING,
};
use std::ffi::{c_int, CStr, CString};

/// The complete simulation state of an instance: what `fmi2GetFMUstate` saves and
/// `fmi2Reset` restores to its start.
#[derive(Clone, Debug)]
pub(crate) struct Sim<M> {
    /// FMI state.
    pub state: FmiState,
    /// Start time of the experiment (s).
    pub start_time: f64,
    /// Stop time, if the host defined one (s).
    pub stop_time: Option<f64>,
    /// Relative tolerance, if the host defined one (passed to no one: the model's step is
    /// not adaptive).
    pub tolerance: Option<f64>,
    /// Current communication point (s).
    pub time: f64,
    /// The model: its variables and whatever it integrates.
    pub model: M,
}

impl<M: Model> Sim<M> {
    /// The freshly instantiated state: the model's start values, time 0, no experiment.
    pub(crate) fn new() -> Self {
        Sim {
            state: FmiState::Instantiated,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            time: 0.0,
            model: M::new(),
        }
    }

    /// `fmi2ExitInitializationMode`: the model's initialization, then Step Complete at the
    /// start time; on failure nothing changes. Returns the model's description of what it did.
    pub(crate) fn exit_initialization(&mut self) -> Outcome<&'static str> {
        let done = self.model.exit_initialization()?;
        self.time = self.start_time;
        self.state = FmiState::StepComplete;
        Ok(done)
    }

    /// `fmi2DoStep`: checks the communication point and step size against the FMU's time and
    /// stop time, then lets the model advance by `h`.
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
        self.model.do_step(h)?;
        self.time = end;
        Ok(())
    }
}

/// Tag of a living [`Instance`] (cleared when it is freed): a best-effort check that a
/// component pointer is one of ours.
const INSTANCE_TAG: u64 = 0x454d_4c49_4e53_5431; // "EMLINST1"

/// An FMU instance.
pub(crate) struct Instance<M> {
    tag: u64,
    /// Instance name as given to `fmi2Instantiate` (copied).
    name: CString,
    /// The host's callbacks (copied).
    callbacks: fmi2CallbackFunctions,
    /// Which log categories are enabled ([`LOG_CATEGORIES`] order).
    log_enabled: [bool; LOG_CATEGORIES.len()],
    /// The simulation state.
    pub sim: Sim<M>,
}

impl<M: Model> Instance<M> {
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
}

impl<M> Instance<M> {
    /// Marks the instance as freed (so a dangling pointer to it is more likely detected).
    pub(crate) fn invalidate(&mut self) {
        self.tag = 0;
    }

    /// Whether `c` plausibly points at a living instance.
    ///
    /// # Safety
    /// `c` must be NULL or point at readable memory of an [`Instance`]'s size.
    pub(crate) unsafe fn is_valid(c: *const Self) -> bool {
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
            match find_log_category(name) {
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

    /// Logs a life-cycle event (`fmi2OK`, category `logEvents`).
    pub(crate) fn event(&self, message: &str) {
        self.log(fmi2Status::fmi2OK, message);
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
