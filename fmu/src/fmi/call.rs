//! The call discipline of every function that takes a component: NULL and validity check,
//! allowed-state check, the body under `catch_unwind`, logging of any refusal, and the
//! escalation of a panic to the Error state. Also the checked views of the host's arrays
//! and strings.

use super::instance::Instance;
use super::machine::FmiState;
use super::refusal::{Outcome, Refusal, Status};
use super::{Api, Model};
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `body` on the instance `c` if `c` is a living instance of version `A` whose state is
/// in `allowed`; logs a refusal (prefixed with the function's name) and returns its status,
/// or, when the call succeeded with a warning of the model ([`Model::take_warning`]), logs
/// that and returns `Warning`.
/// A panic puts the instance into the Error state and returns an error.
///
/// # Safety
/// `c` must be NULL or a pointer returned by an instantiation function and not yet freed,
/// used by one thread at a time.
pub(crate) unsafe fn call<M: Model, A: Api>(
    c: *mut c_void,
    function: &'static str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<M, A>) -> Outcome,
) -> Status {
    let inst = c as *mut Instance<M, A>;
    if !Instance::is_valid(inst) {
        // Nothing to log to: there is no (valid) instance, hence no logger.
        return Status::Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `inst` is a valid instance (checked above), used by this thread only.
        let instance = &mut *inst;
        let phase = instance.phase();
        if phase.state as u32 & allowed == 0 {
            return Err(Refusal::error(format!(
                "not allowed in state {phase} (illegal call sequence)"
            )));
        }
        body(instance)
    }));
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as above; the body's borrow has ended.
        let instance = &mut *inst;
        match result {
            Ok(Ok(())) => match instance.sim.model.take_warning() {
                None => Status::Ok,
                Some(w) => {
                    instance.log(Status::Warning, &format!("{function}: {w}"));
                    Status::Warning
                }
            },
            Ok(Err(refusal)) => {
                // A refused call leaves no warning behind.
                let _ = instance.sim.model.take_warning();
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
                    Status::Error,
                    &format!("{function}: internal error ({what}); the instance is now in state Error (reset or restore a saved state)"),
                );
                Status::Error
            }
        }
    }));
    outcome.unwrap_or(Status::Error)
}

/// Reads a C array of `n` elements (`n == 0` needs no pointer).
///
/// # Safety
/// `p` must be NULL or point at `n` readable elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(null_array(what, n))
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
        Err(null_array(what, n))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

#[cold]
fn null_array(what: &str, n: usize) -> Refusal {
    Refusal::error(format!("{what} is NULL but {n} elements were announced"))
}

/// Reads an optional C string (NULL → `None`; invalid UTF-8 is replaced).
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub(crate) unsafe fn opt_str(s: *const c_char) -> Option<String> {
    if s.is_null() {
        None
    } else {
        Some(CStr::from_ptr(s).to_string_lossy().into_owned())
    }
}
