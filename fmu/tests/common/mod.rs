//! Test harness: calls the exported FMI functions in-process (through the rlib) with a
//! logger that records every message, and drives instances like an importer would.

#![allow(dead_code)]

use emlog_ins_core::config::Config;
use emlog_ins_core::rng::Rng;
use emlog_ins_core::sim::{Sample, SensorErrors, SensorSim, TrajectorySpec, Truth};
use emlog_ins_core::units::DEG;
use emlog_ins_model_description::{self as md, guid, VarType};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;
use emlog_ins_fmu::fmi2::*;
use emlog_ins_fmu::*;

pub use fmi2Status::*;

/// One logged message.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// The logger's environment: the messages of one instance.
#[derive(Default, Debug)]
pub struct Log(pub Mutex<Vec<Record>>);

impl Log {
    pub fn take(&self) -> Vec<Record> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
    pub fn all(&self) -> Vec<Record> {
        self.0.lock().unwrap().clone()
    }
}

/// The FMI logger is variadic (`..., fmt, ...`), which stable Rust cannot define. The FMU
/// always calls it with the format `"%s"` and exactly one string argument, so on x86-64 (and
/// every other C ABI where variadic arguments are passed like fixed ones) this six-argument
/// function receives them correctly; the test also checks that the format is `"%s"`.
unsafe extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    assert!(!env.is_null() && !instance.is_null());
    assert!(!category.is_null(), "NULL category");
    assert!(!format.is_null());
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    let format = s(format);
    assert_eq!(format, "%s", "the message must be passed as data");
    let log = &*(env as *const Log);
    log.0.lock().unwrap().push(Record {
        instance: s(instance),
        status,
        category: s(category),
        format,
        message: s(arg),
    });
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

/// Value reference of a variable by name.
pub fn vr(name: &str) -> fmi2ValueReference {
    md::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// The value references of every Real output, in `OUTPUTS` order.
pub fn real_outputs() -> Vec<fmi2ValueReference> {
    md::variables()
        .iter()
        .filter(|v| v.causality == md::Causality::Output && v.var_type == VarType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// The value references of every Integer output.
pub fn integer_outputs() -> Vec<fmi2ValueReference> {
    md::variables()
        .iter()
        .filter(|v| v.var_type == VarType::Integer)
        .map(|v| v.value_reference)
        .collect()
}

/// The values of every output of a core solution, in the FMU's order (reals, then integers).
pub fn solution_values(s: &emlog_ins_core::Solution) -> (Vec<f64>, Vec<i32>) {
    let mut reals = Vec::new();
    let mut ints = Vec::new();
    for o in emlog_ins_core::outputs::OUTPUTS {
        match o.kind {
            emlog_ins_core::outputs::OutputKind::Real(_) => reals.push((o.get)(s)),
            emlog_ins_core::outputs::OutputKind::Integer => ints.push((o.get)(s) as i32),
        }
    }
    (reals, ints)
}

/// Bit patterns, so that NaN == NaN and -0 != +0.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// An instance with its log.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
}

// SAFETY: an instance may be moved to another thread and used there (one thread at a time);
// the log is a Mutex.
unsafe impl Send for Fmu {}

impl Fmu {
    /// Instantiates with logging on or off.
    pub fn with_logging(name: &str, logging_on: bool) -> Fmu {
        let log = Box::new(Log::default());
        let cb = callbacks(&log);
        let name = CString::new(name).unwrap();
        let g = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                g.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        assert!(!c.is_null(), "instantiation failed: {:?}", log.all());
        Fmu { c, log }
    }

    /// Instantiates with logging off.
    pub fn new(name: &str) -> Fmu {
        Fmu::with_logging(name, false)
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            fmi2SetupExperiment(
                self.c,
                fmi2False,
                0.0,
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    pub fn terminate(&self) -> fmi2Status {
        unsafe { fmi2Terminate(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        unsafe { fmi2Reset(self.c) }
    }

    /// Setup (start 0, optional stop), enter and exit initialization, asserting OK.
    pub fn initialize(&self, stop: Option<f64>, params: &[(&str, f64)]) {
        assert_eq!(self.setup(0.0, stop), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        for (n, v) in params {
            assert_eq!(self.set_real(&[vr(n)], &[*v]), fmi2OK, "{n}");
        }
        assert_eq!(self.exit(), fmi2OK, "{:?}", self.log.all());
    }

    pub fn set_real(&self, vrs: &[fmi2ValueReference], v: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), v.len());
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }
    pub fn set_bool(&self, vrs: &[fmi2ValueReference], v: &[bool]) -> fmi2Status {
        let v: Vec<fmi2Boolean> = v.iter().map(|&b| b as fmi2Boolean).collect();
        unsafe { fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vrs: &[fmi2ValueReference]) -> Result<Vec<f64>, fmi2Status> {
        let mut v = vec![f64::NAN; vrs.len()];
        match unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) } {
            fmi2OK => Ok(v),
            s => Err(s),
        }
    }
    pub fn get_integer(&self, vrs: &[fmi2ValueReference]) -> Result<Vec<i32>, fmi2Status> {
        let mut v = vec![-99; vrs.len()];
        match unsafe { fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) } {
            fmi2OK => Ok(v),
            s => Err(s),
        }
    }
    pub fn get_bool(&self, vrs: &[fmi2ValueReference]) -> Result<Vec<bool>, fmi2Status> {
        let mut v = vec![-1; vrs.len()];
        match unsafe { fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) } {
            fmi2OK => Ok(v.iter().map(|&b| b != 0).collect()),
            s => Err(s),
        }
    }
    pub fn real(&self, name: &str) -> f64 {
        self.get_real(&[vr(name)]).expect(name)[0]
    }

    /// Every output, (reals, integers).
    pub fn outputs(&self) -> (Vec<f64>, Vec<i32>) {
        (
            self.get_real(&real_outputs()).expect("real outputs"),
            self.get_integer(&integer_outputs())
                .expect("integer outputs"),
        )
    }

    /// Sets the inputs of a sample.
    pub fn set_sample(&self, s: &Sample) {
        let names = emlog_ins_core::filter::INPUT_NAMES;
        let vrs: Vec<_> = names.iter().map(|n| vr(n)).collect();
        let v = [
            s.gyro[0],
            s.gyro[1],
            s.gyro[2],
            s.accel[0],
            s.accel[1],
            s.accel[2],
            s.log_speed,
        ];
        assert_eq!(self.set_real(&vrs, &v), fmi2OK, "{:?}", self.log.all());
        assert_eq!(self.set_bool(&[vr("log.valid")], &[s.log_valid]), fmi2OK);
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }

    /// Sets the sample and steps over its hold interval from the FMU's time.
    pub fn feed(&self, s: &Sample) {
        self.set_sample(s);
        let t = self.time();
        assert_eq!(self.do_step(t, s.dt), fmi2OK, "{:?}", self.log.all());
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn time(&self) -> f64 {
        let mut t = f64::NAN;
        let s = unsafe { fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) };
        assert_eq!(s, fmi2OK);
        t
    }

    /// Saves the state and serializes it.
    pub fn state_bytes(&self) -> Vec<u8> {
        unsafe {
            let mut st: fmi2FMUstate = ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(self.c, &mut st), fmi2OK);
            let mut n = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(self.c, st, &mut n), fmi2OK);
            let mut b = vec![0u8; n];
            assert_eq!(
                fmi2SerializeFMUstate(self.c, st, b.as_mut_ptr() as *mut fmi2Byte, n),
                fmi2OK
            );
            assert_eq!(fmi2FreeFMUstate(self.c, &mut st), fmi2OK);
            assert!(st.is_null());
            b
        }
    }

    /// Deserializes and restores a state.
    pub fn restore_bytes(&self, b: &[u8]) -> fmi2Status {
        unsafe {
            let mut st: fmi2FMUstate = ptr::null_mut();
            let s =
                fmi2DeSerializeFMUstate(self.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut st);
            if s != fmi2OK {
                assert!(st.is_null());
                return s;
            }
            let r = fmi2SetFMUstate(self.c, st);
            assert_eq!(fmi2FreeFMUstate(self.c, &mut st), fmi2OK);
            r
        }
    }

    /// The error messages logged since the last call.
    pub fn errors(&self) -> Vec<String> {
        self.log
            .take()
            .into_iter()
            .filter(|r| r.status == fmi2Error as c_int)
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
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// A misaligned INS on the paper's trajectory: (the filter's parameters as name/value pairs,
/// the samples at `rate` Hz for `duration` s).
pub fn scenario(duration: f64, rate: f64, seed: u64) -> (Vec<(&'static str, f64)>, Vec<Sample>) {
    let cfg = Config::default();
    let truth = Truth::new(TrajectorySpec::paper(&cfg, duration));
    let mut rng = Rng::new(seed);
    let errors = SensorErrors::draw(&cfg, &mut rng);
    let n = (duration * rate).round() as usize;
    let samples: Vec<Sample> = SensorSim::new(&truth, errors, rate, seed + 1)
        .take(n)
        .collect();
    let params = vec![
        ("init.roll", 0.5 * DEG),
        ("init.pitch", -0.4 * DEG),
        ("init.heading", 3.0 * DEG),
        ("kf.period", 1.0),
    ];
    (params, samples)
}

/// The configuration of `params` on top of the defaults.
pub fn config_of(params: &[(&str, f64)]) -> Config {
    let mut c = Config::default();
    for (n, v) in params {
        c.set(n, *v).unwrap();
    }
    c
}
