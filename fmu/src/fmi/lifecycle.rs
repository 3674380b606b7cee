//! The life cycle both versions share: instantiation's checks and its refusal, the creation
//! and the freeing of an instance, debug logging, the experiment's times, entering and
//! exiting Initialization Mode, termination and reset. The `fmi2*` and `fmi3*` exports
//! convert their arguments and call these with their own function names.

use super::call::{opt_str, slice};
use super::instance::{log_to, Instance, Sim};
use super::machine::FmiState;
use super::refusal::{Outcome, Refusal, Status};
use super::{Api, Model, StringPtr};
use emlog_ins_model_description::LOG_STATUS_ERROR;
use std::ffi::{c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// The instance name as given (NULL: `None`) and as a C string (NUL bytes removed; NULL as
/// empty).
///
/// # Safety
/// `instance_name` is NULL or a NUL-terminated string.
pub(crate) unsafe fn instance_name(instance_name: StringPtr) -> (Option<String>, CString) {
    let name = opt_str(instance_name);
    let c = CString::new(name.clone().unwrap_or_default().replace('\0', ""))
        .expect("NUL bytes removed");
    (name, c)
}

/// Logs why the instantiation function `function` returns NULL (when there is a logger);
/// returns NULL.
pub(crate) fn refuse<A: Api>(
    callbacks: &A::Callbacks,
    name: &CStr,
    function: &str,
    why: &str,
) -> *mut c_void {
    log_to::<A>(
        callbacks,
        name,
        Status::Error,
        LOG_STATUS_ERROR,
        &format!("{function}: {why}; no instance was created"),
    );
    ptr::null_mut()
}

/// Why an instance name is refused: NULL or empty.
pub(crate) fn check_name(name: Option<&str>) -> Result<(), String> {
    match name {
        None => Err("instanceName is NULL".into()),
        Some("") => Err("instanceName is empty".into()),
        Some(_) => Ok(()),
    }
}

/// Why the GUID or token `given` (the argument `argument`, called the FMU's `what`) is
/// refused: NULL, or not the model's [`Model::GUID`].
pub(crate) fn check_token<M: Model>(
    given: Option<String>,
    argument: &str,
    what: &str,
) -> Result<(), String> {
    let expected = M::GUID;
    match given {
        None => Err(format!("{argument} is NULL (expected {expected})")),
        Some(g) if g != expected => Err(format!(
            "{argument} {g:?} does not match this FMU's {what} {expected} (modelDescription.xml and binary differ)"
        )),
        Some(_) => Ok(()),
    }
}

/// A new instance in state Instantiated, its creation logged by `function`.
pub(crate) fn create<M: Model, A: Api>(
    name: CString,
    callbacks: A::Callbacks,
    logging_on: bool,
    function: &str,
) -> *mut c_void {
    let inst = Box::new(Instance::<M, A>::new(name, callbacks, logging_on));
    inst.event(&format!("{function}: instance created (Co-Simulation)"));
    Box::into_raw(inst) as *mut c_void
}

/// Frees the instance `c` (NULL, or not a living instance of this version: ignored), its
/// freeing logged by `function`.
///
/// # Safety
/// `c` is NULL or a living instance, not used afterwards.
pub(crate) unsafe fn free<M, A: Api>(c: *mut c_void, function: &str) {
    let inst = c as *mut Instance<M, A>;
    if !Instance::is_valid(inst) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut b = Box::from_raw(inst);
        b.event(&format!("{function}: instance freed"));
        b.invalidate();
        drop(b);
    }));
}

/// `fmi*SetDebugLogging`: the `n` category names at `categories` (none: all of them) on or
/// off.
///
/// # Safety
/// `categories` points at `n` strings, each NULL or NUL-terminated.
pub(crate) unsafe fn set_debug_logging<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    on: bool,
    categories: *const StringPtr,
    n: usize,
) -> Outcome {
    let cats = slice(categories, n, "categories[]")?;
    let mut names = Vec::with_capacity(cats.len());
    for (i, &s) in cats.iter().enumerate() {
        names.push(opt_str(s).ok_or_else(|| Refusal::error(format!("categories[{i}] is NULL")))?);
    }
    inst.set_debug_logging(on, &names)
}

/// Enters Initialization Mode at the start time, logged by `function`.
pub(crate) fn enter_initialization<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    function: &str,
) -> Outcome {
    inst.sim.state = FmiState::InitializationMode;
    inst.sim.time = inst.sim.start_time;
    inst.event(&format!("{function}: in Initialization Mode"));
    Ok(())
}

/// Exits Initialization Mode ([`Sim::exit_initialization`]), logged by `function` with what
/// the model did, the time and `then` (what the new state is called, if the log says it).
pub(crate) fn exit_initialization<M: Model, A: Api>(
    inst: &mut Instance<M, A>,
    function: &str,
    then: &str,
) -> Outcome {
    let done = inst.sim.exit_initialization()?;
    inst.event(&format!(
        "{function}: {done}, time {} s{then}",
        inst.sim.time
    ));
    Ok(())
}

/// Terminates, logged by `function`.
pub(crate) fn terminate<M: Model, A: Api>(inst: &mut Instance<M, A>, function: &str) -> Outcome {
    inst.sim.state = FmiState::Terminated;
    inst.event(&format!("{function}: terminated at {} s", inst.sim.time));
    Ok(())
}

/// Back to the freshly instantiated state (the model's start values, no experiment set up;
/// the logging settings kept), logged by `function`.
pub(crate) fn reset<M: Model, A: Api>(inst: &mut Instance<M, A>, function: &str) -> Outcome {
    inst.sim = Sim::new();
    inst.event(&format!("{function}: back to the instantiated state"));
    Ok(())
}
