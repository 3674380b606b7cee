//! Calling the FMU's exports the way a C host does: through C declarations of the FMI 2.0
//! functions whose status is a plain `int` (so a value outside `fmi2Status` 0…5 would be
//! seen, not assumed away by the Rust enum), with a logger that checks every message.
//!
//! Shared by the fuzz targets and `fmu/tests/properties.rs` (included by path; the includer
//! provides `crate::deps::{fmu, md}`: the FMU crate and the model-description crate).

#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

use crate::deps::fmu::fmi2::{fmi2CallbackFunctions, fmi2CoSimulation};
use crate::deps::md;
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::ptr;

/// The FMI 2.0 functions as a C host declares them (`fmi2Status` as `int`). They resolve to
/// the FMU crate's `#[no_mangle]` exports, linked in with it.
pub mod c {
    use super::*;
    pub type Comp = *mut c_void;
    pub type State = *mut c_void;
    pub type Vr = c_uint;
    extern "C" {
        pub fn fmi2Instantiate(
            name: *const c_char,
            ty: c_int,
            guid: *const c_char,
            resources: *const c_char,
            functions: *const fmi2CallbackFunctions,
            visible: c_int,
            logging_on: c_int,
        ) -> Comp;
        pub fn fmi2FreeInstance(c: Comp);
        pub fn fmi2SetDebugLogging(
            c: Comp,
            on: c_int,
            n: usize,
            categories: *const *const c_char,
        ) -> c_int;
        pub fn fmi2SetupExperiment(
            c: Comp,
            tol_defined: c_int,
            tol: f64,
            start: f64,
            stop_defined: c_int,
            stop: f64,
        ) -> c_int;
        pub fn fmi2EnterInitializationMode(c: Comp) -> c_int;
        pub fn fmi2ExitInitializationMode(c: Comp) -> c_int;
        pub fn fmi2Terminate(c: Comp) -> c_int;
        pub fn fmi2Reset(c: Comp) -> c_int;
        pub fn fmi2GetReal(c: Comp, vr: *const Vr, n: usize, v: *mut f64) -> c_int;
        pub fn fmi2GetInteger(c: Comp, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
        pub fn fmi2GetBoolean(c: Comp, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
        pub fn fmi2GetString(c: Comp, vr: *const Vr, n: usize, v: *mut *const c_char) -> c_int;
        pub fn fmi2SetReal(c: Comp, vr: *const Vr, n: usize, v: *const f64) -> c_int;
        pub fn fmi2SetInteger(c: Comp, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
        pub fn fmi2SetBoolean(c: Comp, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
        pub fn fmi2SetString(c: Comp, vr: *const Vr, n: usize, v: *const *const c_char) -> c_int;
        pub fn fmi2GetFMUstate(c: Comp, s: *mut State) -> c_int;
        pub fn fmi2SetFMUstate(c: Comp, s: State) -> c_int;
        pub fn fmi2FreeFMUstate(c: Comp, s: *mut State) -> c_int;
        pub fn fmi2SerializedFMUstateSize(c: Comp, s: State, size: *mut usize) -> c_int;
        pub fn fmi2SerializeFMUstate(c: Comp, s: State, buf: *mut c_char, size: usize) -> c_int;
        pub fn fmi2DeSerializeFMUstate(
            c: Comp,
            buf: *const c_char,
            size: usize,
            s: *mut State,
        ) -> c_int;
        pub fn fmi2GetDirectionalDerivative(
            c: Comp,
            unknown: *const Vr,
            n_unknown: usize,
            known: *const Vr,
            n_known: usize,
            dv_known: *const f64,
            dv_unknown: *mut f64,
        ) -> c_int;
        pub fn fmi2SetRealInputDerivatives(
            c: Comp,
            vr: *const Vr,
            n: usize,
            order: *const c_int,
            v: *const f64,
        ) -> c_int;
        pub fn fmi2GetRealOutputDerivatives(
            c: Comp,
            vr: *const Vr,
            n: usize,
            order: *const c_int,
            v: *mut f64,
        ) -> c_int;
        pub fn fmi2DoStep(c: Comp, t: f64, h: f64, no_prior: c_int) -> c_int;
        pub fn fmi2CancelStep(c: Comp) -> c_int;
        pub fn fmi2GetStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
        pub fn fmi2GetRealStatus(c: Comp, kind: c_int, v: *mut f64) -> c_int;
        pub fn fmi2GetIntegerStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
        pub fn fmi2GetBooleanStatus(c: Comp, kind: c_int, v: *mut c_int) -> c_int;
        pub fn fmi2GetStringStatus(c: Comp, kind: c_int, v: *mut *const c_char) -> c_int;
    }
}

/// `fmi2OK`.
pub const OK: c_int = 0;
/// `fmi2Discard`.
pub const DISCARD: c_int = 2;
/// `fmi2Error`.
pub const ERROR: c_int = 3;

/// Checks that a returned status is an `fmi2Status` (0…5) and returns it.
pub fn status(function: &str, s: c_int) -> c_int {
    assert!(
        (0..=5).contains(&s),
        "{function} returned {s}, not an fmi2Status"
    );
    s
}

/// What the logger saw.
#[derive(Default, Debug)]
pub struct Log {
    /// Messages received.
    pub messages: Cell<usize>,
    /// Messages with status `fmi2Error` (or worse).
    pub errors: Cell<usize>,
    /// Contract violations seen by the logger (must stay empty).
    pub problems: RefCell<Vec<String>>,
}

impl Log {
    fn problem(&self, p: String) {
        self.problems.borrow_mut().push(p);
    }

    /// Asserts that no message broke the contract.
    pub fn assert_clean(&self, context: &str) {
        let p = self.problems.borrow();
        assert!(p.is_empty(), "{context}: logger saw {p:?}");
    }
}

/// The FMI logger is variadic (`..., message, ...`), which stable Rust cannot define. The FMU
/// always calls it with the format `"%s"` and exactly one string argument, so on x86-64 (and
/// every other C ABI that passes variadic arguments like fixed ones) this six-argument
/// function receives them correctly; it checks that the format is `"%s"`. It never panics
/// (that would abort across the C boundary): problems are recorded and asserted by the
/// caller.
unsafe extern "C" fn count(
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
    log.messages.set(log.messages.get() + 1);
    if status >= ERROR {
        log.errors.set(log.errors.get() + 1);
    }
    if !(0..=5).contains(&status) {
        log.problem(format!("status {status} is not an fmi2Status"));
    }
    // SAFETY: NULL or NUL-terminated strings, by the FMI contract checked here.
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    if instance.is_null() {
        log.problem("NULL instance name".into());
    }
    if category.is_null() {
        log.problem("NULL category".into());
    } else if md::find_log_category(&text(category)).is_none() {
        log.problem(format!("undeclared category {:?}", text(category)));
    }
    if format.is_null() {
        log.problem("NULL format".into());
        return;
    }
    let f = text(format);
    if f != "%s" {
        log.problem(format!("format {f:?} is not \"%s\""));
        return;
    }
    if message.is_null() {
        log.problem("NULL message".into());
        return;
    }
    let m = text(message);
    if m.is_empty() {
        log.problem("empty message".into());
    }
    if m.contains("internal error") {
        log.problem(format!("internal error (a panic was caught): {m}"));
    }
}

/// Callbacks whose logger counts into `log`.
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
    // SAFETY: see `count`: the FMU calls it with exactly these six arguments.
    let logger = unsafe { std::mem::transmute::<Fixed, Variadic>(count as Fixed) };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// Every variable's value reference.
pub fn value_references() -> Vec<c_uint> {
    md::variables().iter().map(|v| v.value_reference).collect()
}

/// Value reference of a variable by name.
pub fn vr(name: &str) -> c_uint {
    md::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// Value references of every Real output.
pub fn real_outputs() -> Vec<c_uint> {
    md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Output && v.var_type == md::VarType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// An instance with its log, freed on drop.
pub struct Fmu {
    /// The component.
    pub c: c::Comp,
    /// What its logger saw (boxed: its address is the logger's environment).
    pub log: Box<Log>,
}

/// The FMI state codes of the serialized state (`fmu/src/state.rs`).
pub mod state_code {
    /// Instantiated.
    pub const INSTANTIATED: u32 = 1;
    /// Initialization Mode.
    pub const INITIALIZATION: u32 = 2;
    /// Step Complete.
    pub const STEP_COMPLETE: u32 = 4;
    /// Terminated.
    pub const TERMINATED: u32 = 8;
    /// Error.
    pub const ERROR: u32 = 16;
}

/// The FMI state code and time of a serialized state (layout in `fmu/src/state.rs`: magic,
/// version, GUID length and GUID, state code, time).
pub fn header(bytes: &[u8]) -> (u32, f64) {
    let n = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    let at = 16 + n;
    let code = u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let time = f64::from_le_bytes(bytes[at + 4..at + 12].try_into().expect("8 bytes"));
    (code, time)
}

/// FNV-1a 64-bit, the checksum of serialized states.
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `bytes` with its last 8 bytes replaced by the checksum of the others (so that mutations
/// reach the field decoders behind the checksum).
pub fn with_checksum(bytes: &[u8]) -> Option<Vec<u8>> {
    let body = bytes.len().checked_sub(8)?;
    let mut v = bytes.to_vec();
    let sum = fnv1a_64(&v[..body]);
    v[body..].copy_from_slice(&sum.to_le_bytes());
    Some(v)
}

impl Fmu {
    /// Instantiates (asserting success).
    pub fn new(name: &str, logging_on: bool) -> Fmu {
        let log = Box::new(Log::default());
        let cb = callbacks(&log);
        let name = CString::new(name).expect("no NUL");
        let guid = CString::new(md::guid()).expect("no NUL");
        // SAFETY: valid strings and callbacks; the log outlives the instance.
        let c = unsafe {
            c::fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                0,
                c_int::from(logging_on),
            )
        };
        assert!(!c.is_null(), "instantiation failed");
        Fmu { c, log }
    }

    /// Setup (start 0, no stop), initialization with the default parameters, and `steps`
    /// steps of 0.02 s with a level, stationary IMU and a log reading of 2 m/s.
    pub fn initialized(name: &str, logging_on: bool, steps: usize) -> Fmu {
        let f = Fmu::new(name, logging_on);
        // SAFETY: a live instance; arrays of the announced lengths.
        unsafe {
            assert_eq!(c::fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(c::fmi2EnterInitializationMode(f.c), OK);
            assert_eq!(c::fmi2ExitInitializationMode(f.c), OK);
            let vrs: Vec<c_uint> = md::INPUT_NAMES.iter().map(|n| vr(n)).collect();
            let v = [0.0, 0.0, 0.0, 0.0, 0.0, -9.8, 2.0];
            assert_eq!(c::fmi2SetReal(f.c, vrs.as_ptr(), vrs.len(), v.as_ptr()), OK);
            for k in 0..steps {
                assert_eq!(c::fmi2DoStep(f.c, k as f64 * 0.02, 0.02, 1), OK);
            }
        }
        f.log.assert_clean("initialization");
        f
    }

    /// The instance's complete state, serialized (through a state of its own).
    pub fn state_bytes(&self) -> Vec<u8> {
        let mut st: c::State = ptr::null_mut();
        // SAFETY: a live instance; the buffer has the size asked for.
        unsafe {
            assert_eq!(c::fmi2GetFMUstate(self.c, &mut st), OK);
            let b = snapshot_bytes(self.c, st);
            assert_eq!(c::fmi2FreeFMUstate(self.c, &mut st), OK);
            assert!(st.is_null());
            b
        }
    }
}

/// The serialization of a saved state (asserting success).
///
/// # Safety
/// `c` is a live instance and `st` a live state.
pub unsafe fn snapshot_bytes(c: c::Comp, st: c::State) -> Vec<u8> {
    let mut n = 0usize;
    // SAFETY: as the function's contract; the buffer has the size asked for.
    unsafe {
        assert_eq!(c::fmi2SerializedFMUstateSize(c, st, &mut n), OK);
        let mut b = vec![0u8; n];
        assert_eq!(
            c::fmi2SerializeFMUstate(c, st, b.as_mut_ptr().cast::<c_char>(), n),
            OK
        );
        b
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { c::fmi2FreeInstance(self.c) };
        if !std::thread::panicking() {
            self.log.assert_clean("fmi2FreeInstance");
        }
    }
}
