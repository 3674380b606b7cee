//! An instance driven like an importer would, and the value references of the variables.

use crate::c::{self, Comp, State, Vr};
use crate::log::{callbacks, Log};
use crate::{typed, FmiState, GUID, OK};
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::sim::Sample;
use emlog_ins_fmu::fmi::blob;
use emlog_ins_fmu::fmi2::{fmi2CoSimulation, fmi2LastSuccessfulTime, fmi2Status};
use emlog_ins_model_description::{self as md, VarType};
use std::ffi::{c_char, c_int, CString};
use std::ptr;

/// Value reference of a variable by name.
pub fn vr(name: &str) -> Vr {
    md::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// Every variable's value reference.
pub fn value_references() -> Vec<Vr> {
    md::variables().iter().map(|v| v.value_reference).collect()
}

/// The value references of every Real output, in `OUTPUTS` order.
pub fn real_outputs() -> Vec<Vr> {
    md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Output && v.var_type == VarType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// The value references of every Integer output.
pub fn integer_outputs() -> Vec<Vr> {
    md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Output && v.var_type == VarType::Integer)
        .map(|v| v.value_reference)
        .collect()
}

/// The value references of every Boolean output.
pub fn boolean_outputs() -> Vec<Vr> {
    md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Output && v.var_type == VarType::Boolean)
        .map(|v| v.value_reference)
        .collect()
}

/// The log category names as C strings, then `extra` (names a host may pass wrongly).
pub fn log_category_names(extra: &[&str]) -> Vec<CString> {
    md::LOG_CATEGORIES
        .iter()
        .map(|c| c.name)
        .chain(extra.iter().copied())
        .map(|n| CString::new(n).expect("no NUL"))
        .collect()
}

/// The FMI state and time of one of this FMU's serialized states (its header; see
/// [`emlog_ins_fmu::fmi::blob`]).
pub fn header(bytes: &[u8]) -> (FmiState, f64) {
    blob::peek(bytes, GUID).expect("a serialized state of this FMU")
}

/// `bytes` with its last 8 bytes replaced by the checksum of the others (so that mutations
/// reach the field decoders behind the checksum).
pub fn with_checksum(bytes: &[u8]) -> Option<Vec<u8>> {
    let body = bytes.len().checked_sub(8)?;
    let mut v = bytes.to_vec();
    let sum = blob::checksum(&v[..body]);
    v[body..].copy_from_slice(&sum.to_le_bytes());
    Some(v)
}

/// The serialization of a saved state (asserting success).
///
/// # Safety
/// `c` is a live instance and `st` a live state.
pub unsafe fn snapshot_bytes(c: Comp, st: State) -> Vec<u8> {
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

/// An instance with its log, freed on drop (which asserts a clean log).
pub struct Fmu {
    /// The component.
    pub c: Comp,
    /// What its logger saw (boxed: its address is the logger's environment).
    pub log: Box<Log>,
}

// SAFETY: an instance may be moved to another thread and used there (one thread at a time);
// the log is behind mutexes.
unsafe impl Send for Fmu {}

impl Fmu {
    /// Instantiates with logging on or off (asserting success).
    pub fn with_logging(name: &str, logging_on: bool) -> Fmu {
        let log = Box::new(Log::default());
        let cb = callbacks(&log);
        let name = CString::new(name).expect("no NUL");
        let guid = CString::new(GUID).expect("no NUL");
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
        assert!(!c.is_null(), "instantiation failed: {:?}", log.all());
        Fmu { c, log }
    }

    /// Instantiates with logging off.
    pub fn new(name: &str) -> Fmu {
        Fmu::with_logging(name, false)
    }

    /// Setup (start 0, no stop), initialization with the default parameters, and `steps`
    /// steps of 0.02 s with a level, stationary IMU and a log reading of 2 m/s.
    pub fn initialized(name: &str, logging_on: bool, steps: usize) -> Fmu {
        let f = Fmu::with_logging(name, logging_on);
        assert_eq!(f.setup(0.0, None), fmi2Status::fmi2OK);
        assert_eq!(f.enter(), fmi2Status::fmi2OK);
        assert_eq!(f.exit(), fmi2Status::fmi2OK);
        let vrs: Vec<Vr> = md::INPUT_NAMES.iter().map(|n| vr(n)).collect();
        let v = [0.0, 0.0, 0.0, 0.0, 0.0, -9.8, 2.0];
        assert_eq!(f.set_real(&vrs, &v), fmi2Status::fmi2OK);
        for k in 0..steps {
            assert_eq!(f.do_step(k as f64 * 0.02, 0.02), fmi2Status::fmi2OK);
        }
        f.log.assert_clean("initialization");
        f
    }

    /// `fmi2SetupExperiment` (no tolerance; start, optional stop).
    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: a live instance.
        let s = unsafe {
            c::fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        typed("fmi2SetupExperiment", s)
    }
    /// `fmi2EnterInitializationMode`.
    pub fn enter(&self) -> fmi2Status {
        // SAFETY: a live instance.
        typed("fmi2EnterInitializationMode", unsafe {
            c::fmi2EnterInitializationMode(self.c)
        })
    }
    /// `fmi2ExitInitializationMode`.
    pub fn exit(&self) -> fmi2Status {
        // SAFETY: a live instance.
        typed("fmi2ExitInitializationMode", unsafe {
            c::fmi2ExitInitializationMode(self.c)
        })
    }
    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live instance.
        typed("fmi2Terminate", unsafe { c::fmi2Terminate(self.c) })
    }
    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live instance.
        typed("fmi2Reset", unsafe { c::fmi2Reset(self.c) })
    }

    /// Setup (start 0, optional stop), enter initialization, set the parameters and exit,
    /// asserting OK.
    pub fn initialize(&self, stop: Option<f64>, params: &[(&str, f64)]) {
        assert_eq!(self.setup(0.0, stop), fmi2Status::fmi2OK);
        assert_eq!(self.enter(), fmi2Status::fmi2OK);
        for (n, v) in params {
            assert_eq!(self.set_parameter(n, *v), fmi2Status::fmi2OK, "{n}");
        }
        assert_eq!(self.exit(), fmi2Status::fmi2OK, "{:?}", self.log.all());
    }

    /// `fmi2SetReal`.
    pub fn set_real(&self, vrs: &[Vr], v: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), v.len());
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        typed("fmi2SetReal", unsafe {
            c::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        })
    }
    /// `fmi2SetInteger`.
    pub fn set_integer(&self, vrs: &[Vr], v: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), v.len());
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        typed("fmi2SetInteger", unsafe {
            c::fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        })
    }
    /// Sets the parameter `name` to `value` with the setter of its type (`fmi2SetInteger`
    /// for an Integer parameter, the value taken as an integer; `fmi2SetBoolean` for a
    /// Boolean one, 0 or 1; `fmi2SetReal` otherwise).
    pub fn set_parameter(&self, name: &str, value: f64) -> fmi2Status {
        let v = md::variables()
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"));
        match v.var_type {
            VarType::Integer => {
                assert_eq!(value.fract(), 0.0, "{name} = {value} is not an integer");
                self.set_integer(&[v.value_reference], &[value as i32])
            }
            VarType::Boolean => {
                assert!(
                    value == 0.0 || value == 1.0,
                    "{name} = {value} is not 0 or 1"
                );
                self.set_bool(&[v.value_reference], &[value != 0.0])
            }
            _ => self.set_real(&[v.value_reference], &[value]),
        }
    }
    /// `fmi2SetBoolean`.
    pub fn set_bool(&self, vrs: &[Vr], v: &[bool]) -> fmi2Status {
        let v: Vec<c_int> = v.iter().map(|&b| c_int::from(b)).collect();
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        typed("fmi2SetBoolean", unsafe {
            c::fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        })
    }
    /// `fmi2GetReal`: the values, or the status when it is not `fmi2OK`.
    pub fn get_real(&self, vrs: &[Vr]) -> Result<Vec<f64>, fmi2Status> {
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        match typed("fmi2GetReal", unsafe {
            c::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        }) {
            fmi2Status::fmi2OK => Ok(v),
            s => Err(s),
        }
    }
    /// `fmi2GetInteger`: the values, or the status when it is not `fmi2OK`.
    pub fn get_integer(&self, vrs: &[Vr]) -> Result<Vec<i32>, fmi2Status> {
        let mut v = vec![-99; vrs.len()];
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        match typed("fmi2GetInteger", unsafe {
            c::fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        }) {
            fmi2Status::fmi2OK => Ok(v),
            s => Err(s),
        }
    }
    /// `fmi2GetBoolean`: the values, or the status when it is not `fmi2OK`.
    pub fn get_bool(&self, vrs: &[Vr]) -> Result<Vec<bool>, fmi2Status> {
        let mut v = vec![-1; vrs.len()];
        // SAFETY: a live instance; arrays of `vrs.len()` elements.
        match typed("fmi2GetBoolean", unsafe {
            c::fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        }) {
            fmi2Status::fmi2OK => Ok(v.iter().map(|&b| b != 0).collect()),
            s => Err(s),
        }
    }
    /// One Real variable by name (asserting success).
    pub fn real(&self, name: &str) -> f64 {
        self.get_real(&[vr(name)]).expect(name)[0]
    }

    /// Every output, (reals, integers and Booleans as 0/1 in output order).
    pub fn outputs(&self) -> (Vec<f64>, Vec<i32>) {
        let reals = self.get_real(&real_outputs()).expect("real outputs");
        let ints = self
            .get_integer(&integer_outputs())
            .expect("integer outputs");
        let bools = self.get_bool(&boolean_outputs()).expect("Boolean outputs");
        // Merged by value reference (the outputs' order).
        let mut discrete: Vec<(Vr, i32)> = integer_outputs()
            .into_iter()
            .zip(ints)
            .chain(
                boolean_outputs()
                    .into_iter()
                    .zip(bools.into_iter().map(i32::from)),
            )
            .collect();
        discrete.sort_by_key(|&(vr, _)| vr);
        (reals, discrete.into_iter().map(|(_, v)| v).collect())
    }

    /// Sets the inputs of a sample (asserting success).
    pub fn set_sample(&self, s: &Sample) {
        let vrs: Vec<_> = md::INPUT_NAMES.iter().map(|n| vr(n)).collect();
        let v = [
            s.gyro[0],
            s.gyro[1],
            s.gyro[2],
            s.accel[0],
            s.accel[1],
            s.accel[2],
            s.log_speed,
        ];
        assert_eq!(
            self.set_real(&vrs, &v),
            fmi2Status::fmi2OK,
            "{:?}",
            self.log.all()
        );
        assert_eq!(
            self.set_bool(&[vr("log.valid")], &[s.log_valid]),
            fmi2Status::fmi2OK
        );
    }

    /// Sets a dual-axis log's lateral reading of a sample, `log.speed_lateral` and
    /// `log.lateral_valid` (asserting success).
    pub fn set_lateral(&self, s: &Sample) {
        assert_eq!(
            self.set_real(&[vr(md::LATERAL_SPEED_NAME)], &[s.log_speed_lateral]),
            fmi2Status::fmi2OK,
            "{:?}",
            self.log.all()
        );
        assert_eq!(
            self.set_bool(&[vr(md::LATERAL_VALID_NAME)], &[s.log_lateral_valid]),
            fmi2Status::fmi2OK
        );
    }

    /// Sets the held position fix (`fix.latitude`, `fix.longitude`, `fix.sigma`) and
    /// `fix.valid` (asserting success).
    pub fn set_fix(&self, fix: &PositionFix, valid: bool) {
        let vrs: Vec<_> = md::FIX_INPUT_NAMES.iter().map(|n| vr(n)).collect();
        let v = [fix.latitude, fix.longitude, fix.sigma];
        assert_eq!(self.set_real(&vrs, &v), fmi2Status::fmi2OK, "{fix:?}");
        assert_eq!(
            self.set_bool(&[vr(md::FIX_VALID_NAME)], &[valid]),
            fmi2Status::fmi2OK
        );
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live instance.
        typed("fmi2DoStep", unsafe { c::fmi2DoStep(self.c, t, h, 1) })
    }

    /// Sets the sample and steps over its hold interval from the FMU's time.
    pub fn feed(&self, s: &Sample) {
        self.set_sample(s);
        let t = self.time();
        assert_eq!(
            self.do_step(t, s.dt),
            fmi2Status::fmi2OK,
            "{:?}",
            self.log.all()
        );
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn time(&self) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: a live instance; `t` is writable.
        let s = unsafe { c::fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) };
        assert_eq!(s, OK);
        t
    }

    /// The instance's complete state, serialized (through a state of its own).
    pub fn state_bytes(&self) -> Vec<u8> {
        let mut st: State = ptr::null_mut();
        // SAFETY: a live instance and the state it returns.
        unsafe {
            assert_eq!(c::fmi2GetFMUstate(self.c, &mut st), OK);
            let b = snapshot_bytes(self.c, st);
            assert_eq!(c::fmi2FreeFMUstate(self.c, &mut st), OK);
            assert!(st.is_null());
            b
        }
    }

    /// Deserializes and restores a state.
    pub fn restore_bytes(&self, b: &[u8]) -> fmi2Status {
        let mut st: State = ptr::null_mut();
        // SAFETY: a live instance; `b` has `b.len()` bytes; the state is freed once.
        unsafe {
            let s = c::fmi2DeSerializeFMUstate(self.c, b.as_ptr().cast(), b.len(), &mut st);
            if s != OK {
                assert!(st.is_null());
                return typed("fmi2DeSerializeFMUstate", s);
            }
            let r = c::fmi2SetFMUstate(self.c, st);
            assert_eq!(c::fmi2FreeFMUstate(self.c, &mut st), OK);
            typed("fmi2SetFMUstate", r)
        }
    }

    /// The error messages logged since the last call (each of category `logStatusError`).
    pub fn errors(&self) -> Vec<String> {
        self.log
            .take()
            .into_iter()
            .filter(|r| r.status == fmi2Status::fmi2Error as c_int)
            .map(|r| {
                assert_eq!(r.category, "logStatusError");
                r.message
            })
            .collect()
    }

    /// Asserts that exactly one error was logged and that it contains every `needle`.
    pub fn assert_error(&self, needles: &[&str]) {
        let e = self.errors();
        assert_eq!(e.len(), 1, "expected one error, got {e:?}");
        for n in needles {
            assert!(e[0].contains(n), "{:?} does not mention {n:?}", e[0]);
        }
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
