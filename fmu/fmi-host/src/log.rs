//! The host's logger: records every message, and every breach of the FMI logging contract.

use crate::ERROR;
use emlog_ins_fmu::fmi2::fmi2CallbackFunctions;
use emlog_ins_model_description::find_log_category;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::{Mutex, MutexGuard};

/// One logged message.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The instance name passed.
    pub instance: String,
    /// The status, as the `int` received.
    pub status: c_int,
    /// The category.
    pub category: String,
    /// The format (always `"%s"`).
    pub format: String,
    /// The message (the format's one argument).
    pub message: String,
}

/// The logger's environment: what it saw from the instances given these callbacks.
#[derive(Default, Debug)]
pub struct Log {
    records: Mutex<Vec<Record>>,
    problems: Mutex<Vec<String>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Log {
    fn problem(&self, p: String) {
        lock(&self.problems).push(p);
    }

    /// Asserts that no message broke the contract.
    pub fn assert_clean(&self, context: &str) {
        let p = lock(&self.problems);
        assert!(p.is_empty(), "{context}: logger saw {p:?}");
    }

    /// The messages logged since the last `take` (asserting a clean log).
    pub fn take(&self) -> Vec<Record> {
        self.assert_clean("Log::take");
        std::mem::take(&mut *lock(&self.records))
    }

    /// The messages logged since the last `take`, kept (asserting a clean log).
    pub fn all(&self) -> Vec<Record> {
        self.assert_clean("Log::all");
        lock(&self.records).clone()
    }

    /// How many messages were logged in all.
    pub fn message_count(&self) -> usize {
        lock(&self.records).len()
    }

    /// How many messages had status `fmi2Error` or worse.
    pub fn error_count(&self) -> usize {
        lock(&self.records)
            .iter()
            .filter(|r| r.status >= ERROR)
            .count()
    }
}

/// The FMI logger is variadic (`..., message, ...`), which stable Rust cannot define. The FMU
/// always calls it with the format `"%s"` and exactly one string argument, so on x86-64 (and
/// every other C ABI that passes variadic arguments like fixed ones) this six-argument
/// function receives them correctly; it checks that the format is `"%s"`. It never panics
/// (that would abort across the C boundary): problems are recorded and asserted by
/// [`Log::assert_clean`].
unsafe extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the `Log` given at instantiation (outlives the instance).
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: NULL or NUL-terminated strings, by the FMI contract checked here.
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    if !(0..=5).contains(&status) {
        log.problem(format!("status {status} is not an fmi2Status"));
    }
    if instance.is_null() {
        log.problem("NULL instance name".into());
    }
    if category.is_null() {
        log.problem("NULL category".into());
    } else if find_log_category(&text(category)).is_none() {
        log.problem(format!("undeclared category {:?}", text(category)));
    }
    let f = text(format);
    if format.is_null() {
        log.problem("NULL format".into());
    } else if f != "%s" {
        log.problem(format!("format {f:?} is not \"%s\""));
    } else if message.is_null() {
        log.problem("NULL message".into());
    } else {
        let m = text(message);
        if m.is_empty() {
            log.problem("empty message".into());
        }
        if m.contains("internal error") {
            log.problem(format!("internal error (a panic was caught): {m}"));
        }
    }
    let message = if f == "%s" { text(message) } else { f.clone() };
    lock(&log.records).push(Record {
        instance: text(instance),
        status,
        category: text(category),
        format: f,
        message,
    });
}

/// The FMI 3.0 logger (`fmi3LogMessageCallback`, not variadic): records into the [`Log`]
/// given as the instance environment, with the same checks as the FMI 2.0 one (the format is
/// recorded as `"%s"`: FMI 3.0 passes the message itself).
pub unsafe extern "C" fn record3(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: as `record`; FMI 3.0 passes no instance name, the host's own is used.
    unsafe {
        record(
            env,
            c"fmi3".as_ptr(),
            status,
            category,
            c"%s".as_ptr(),
            message,
        )
    };
    if !(0..=4).contains(&status) && !env.is_null() {
        // SAFETY: `env` is the `Log` given at instantiation.
        unsafe { &*(env as *const Log) }.problem(format!("status {status} is not an fmi3Status"));
    }
}

/// Callbacks whose logger records into `log`.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    type Variadic =
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
    // SAFETY: see `record`: the FMU calls it with exactly these six arguments.
    let logger = unsafe { std::mem::transmute::<Fixed, Variadic>(record as Fixed) };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}
