//! One FMU instance: its copied callbacks and logging flags, and its simulation state
//! ([`Sim`]: the FMI state, the experiment's times and the model).

use super::machine::{FmiState, Phase};
use super::refusal::{Outcome, Refusal, Status};
use super::{Api, Model};
use emlog_ins_model_description::{
    find_log_category, LOG_ALL, LOG_CATEGORIES, LOG_EVENTS, LOG_STATUS_DISCARD, LOG_STATUS_ERROR,
    LOG_STATUS_WARNING,
};
use std::ffi::{CStr, CString};

/// The complete simulation state of an instance: what `fmi*GetFMUstate` saves and
/// `fmi*Reset` restores to its start (the same for both FMI versions).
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

    /// The experiment (`fmi2SetupExperiment`, the arguments of `fmi3EnterInitializationMode`):
    /// the start time (also the time), and the stop time and the tolerance when defined,
    /// checked first; a refusal changes nothing.
    pub(crate) fn set_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Outcome {
        if !start_time.is_finite() {
            return Err(Refusal::error(format!(
                "startTime = {start_time} s is not finite"
            )));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return Err(Refusal::error(format!(
                    "stopTime = {stop} s is not finite and at or after startTime = {start_time} s"
                )));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(Refusal::error(format!(
                    "tolerance = {tol} is not finite and positive"
                )));
            }
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        self.tolerance = tolerance;
        Ok(())
    }

    /// Exiting Initialization Mode: the model's initialization, then Step Complete (Step
    /// Mode) at the start time; on failure nothing changes. Returns the model's description of what it did.
    pub(crate) fn exit_initialization(&mut self) -> Outcome<&'static str> {
        let done = self.model.exit_initialization()?;
        self.time = self.start_time;
        self.state = FmiState::StepComplete;
        Ok(done)
    }

    /// A step (`fmi2DoStep`, `fmi3DoStep`): checks the communication point and step size against the FMU's time and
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

/// An FMU instance of the version `A` (`repr(C)`: the tag is the first field whatever the
/// version, so that [`Instance::is_valid`] reads the same bytes for both).
#[repr(C)]
pub(crate) struct Instance<M, A: Api> {
    tag: u64,
    /// Instance name as given at instantiation (copied).
    name: CString,
    /// The host's callbacks (copied).
    callbacks: A::Callbacks,
    /// Which log categories are enabled ([`LOG_CATEGORIES`] order).
    log_enabled: [bool; LOG_CATEGORIES.len()],
    /// The simulation state.
    pub sim: Sim<M>,
}

impl<M: Model, A: Api> Instance<M, A> {
    /// A new instance in state Instantiated.
    pub(crate) fn new(name: CString, callbacks: A::Callbacks, logging_on: bool) -> Self {
        Instance {
            tag: A::INSTANCE_TAG,
            name,
            callbacks,
            log_enabled: [logging_on; LOG_CATEGORIES.len()],
            sim: Sim::new(),
        }
    }
}

impl<M, A: Api> Instance<M, A> {
    /// Marks the instance as freed (so a dangling pointer to it is more likely detected).
    pub(crate) fn invalidate(&mut self) {
        self.tag = 0;
    }

    /// Whether `c` plausibly points at a living instance of this version.
    ///
    /// # Safety
    /// `c` must be NULL or point at readable memory of at least a `u64` (the tag is the first
    /// field of every version's instance).
    pub(crate) unsafe fn is_valid(c: *const Self) -> bool {
        !c.is_null() && (*c).tag == A::INSTANCE_TAG
    }

    /// The instance's state with its version, as the model is told it.
    pub(crate) fn phase(&self) -> Phase {
        Phase {
            state: self.sim.state,
            version: A::VERSION,
        }
    }

    /// Sets the log categories (`fmi*SetDebugLogging`): all of them when `categories` is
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
    pub(crate) fn log(&self, status: Status, message: &str) {
        let category = match status {
            Status::Ok => LOG_EVENTS,
            Status::Warning => LOG_STATUS_WARNING,
            Status::Discard => LOG_STATUS_DISCARD,
            Status::Error | Status::Fatal => LOG_STATUS_ERROR,
        };
        // Warnings and errors always (a host that did not enable logging still hears why a
        // call did not quite do what it asked); life-cycle events and discards when enabled.
        let always = matches!(status, Status::Warning | Status::Error | Status::Fatal);
        if always || self.log_enabled[category] {
            log_to::<A>(&self.callbacks, &self.name, status, category, message);
        }
    }

    /// Logs a life-cycle event (OK, category `logEvents`).
    pub(crate) fn event(&self, message: &str) {
        self.log(Status::Ok, message);
    }
}

/// Calls the host's logger (never with a NULL category; NUL bytes in the message are
/// escaped).
pub(crate) fn log_to<A: Api>(
    callbacks: &A::Callbacks,
    instance_name: &CStr,
    status: Status,
    category: usize,
    message: &str,
) {
    let message = CString::new(message.replace('\0', "\\0")).expect("NUL bytes were escaped");
    let category = CString::new(LOG_CATEGORIES[category].name).expect("category names have no NUL");
    A::log(callbacks, instance_name, status, &category, &message);
}
