//! Saved FMU states (`fmi2GetFMUstate`) and their byte strings (`fmi2SerializeFMUstate`).
//!
//! # Serialized layout (format version 1, little-endian)
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `EMLIFMU\0` |
//! | 4 | format version, u32 (1) |
//! | 4 + n | GUID: length n (u32), then its n ASCII bytes (must equal this FMU's GUID) |
//! | 4 | FMI state, u32 (1 Instantiated, 2 Initialization Mode, 4 Step Complete, 8 Terminated, 16 Error) |
//! | 8 | time (s), f64 |
//! | 8 | start time (s), f64 |
//! | 1 + 8 | stop time defined (u8 0/1), stop time (s) (f64, 0 if undefined) |
//! | 1 + 8 | tolerance defined (u8 0/1), tolerance (f64, 0 if undefined) |
//! | 7 × 8 | held Real inputs, f64, `INPUT_NAMES` order |
//! | 1 | held `log.valid`, u8 0/1 |
//! | 4 + 8m | number of parameters m (u32, must equal `PARAMETERS.len()`), then their values, f64, `PARAMETERS` order |
//! | 1 | filter present, u8 0/1 (1 exactly in Step Complete and Terminated; either in Error) |
//! | 8 + L | if present: length L (u64), then the core's `Filter::to_bytes()` |
//! | 8 | FNV-1a 64-bit checksum of all preceding bytes, u64 |
//!
//! Decoding checks the length, magic, version, GUID, checksum and every field (finite
//! numbers, valid codes, a consistent filter whose configuration equals the parameters);
//! any mismatch is an error that names it.

use crate::instance::{FmiState, Sim, N_INPUTS};
use emlog_ins_core::config::{Config, PARAMETERS};
use emlog_ins_core::Filter;

/// Magic of a serialized state.
pub(crate) const MAGIC: &[u8; 8] = b"EMLIFMU\0";
/// Format version of a serialized state.
pub(crate) const FORMAT_VERSION: u32 = 1;

/// Tag of a living [`Snapshot`] (cleared when it is freed).
const SNAPSHOT_TAG: u64 = 0x454d_4c49_5354_4154; // "EMLISTAT"

/// What an `fmi2FMUstate` points at: a copy of an instance's whole simulation state.
#[derive(Debug)]
pub(crate) struct Snapshot {
    tag: u64,
    /// The saved state.
    pub sim: Sim,
}

impl Snapshot {
    /// A snapshot of `sim`.
    pub(crate) fn new(sim: Sim) -> Self {
        Snapshot {
            tag: SNAPSHOT_TAG,
            sim,
        }
    }

    /// Marks the snapshot as freed.
    pub(crate) fn invalidate(&mut self) {
        self.tag = 0;
    }

    /// Whether `p` plausibly points at a living snapshot.
    ///
    /// # Safety
    /// `p` must be NULL or point at readable memory of a [`Snapshot`]'s size.
    pub(crate) unsafe fn is_valid(p: *const Snapshot) -> bool {
        !p.is_null() && (*p).tag == SNAPSHOT_TAG
    }
}

fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Serializes a simulation state (see the module docs for the layout).
pub(crate) fn serialize(sim: &Sim, guid: &str) -> Vec<u8> {
    let mut w = Vec::with_capacity(4096);
    w.extend_from_slice(MAGIC);
    w.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    w.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    w.extend_from_slice(guid.as_bytes());
    w.extend_from_slice(&sim.state.code().to_le_bytes());
    let f = |w: &mut Vec<u8>, v: f64| w.extend_from_slice(&v.to_le_bytes());
    f(&mut w, sim.time);
    f(&mut w, sim.start_time);
    w.push(u8::from(sim.stop_time.is_some()));
    f(&mut w, sim.stop_time.unwrap_or(0.0));
    w.push(u8::from(sim.tolerance.is_some()));
    f(&mut w, sim.tolerance.unwrap_or(0.0));
    for &x in &sim.inputs {
        f(&mut w, x);
    }
    w.push(u8::from(sim.log_valid));
    w.extend_from_slice(&(PARAMETERS.len() as u32).to_le_bytes());
    for p in PARAMETERS {
        f(&mut w, (p.get)(&sim.config));
    }
    match sim.filter.get() {
        None => w.push(0),
        Some(filter) => {
            w.push(1);
            let b = filter.to_bytes();
            w.extend_from_slice(&(b.len() as u64).to_le_bytes());
            w.extend_from_slice(&b);
        }
    }
    let sum = fnv1a_64(&w);
    w.extend_from_slice(&sum.to_le_bytes());
    w
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.bytes.len() - self.pos < n {
            return Err(format!(
                "truncated: {} bytes end inside the {what} (at byte {})",
                self.bytes.len(),
                self.pos
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        let v = f64::from_bits(self.u64(what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("the {what} is not finite ({v})"))
        }
    }
    fn flag(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("the {what} flag is {b}, not 0 or 1")),
        }
    }
}

/// Decodes a serialized state, checking everything (see the module docs); the error says
/// what is wrong.
pub(crate) fn deserialize(bytes: &[u8], guid: &str) -> Result<Sim, String> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(MAGIC.len(), "magic").ok() != Some(MAGIC.as_slice()) {
        return Err("not an EmLogIns FMU state (bad magic)".into());
    }
    let version = r.u32("format version")?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version} is not supported (this FMU reads version {FORMAT_VERSION})"
        ));
    }
    let n = r.u32("GUID length")? as usize;
    if n > 256 {
        return Err(format!("GUID length {n} is implausible"));
    }
    let g = r.take(n, "GUID")?;
    if g != guid.as_bytes() {
        return Err(format!(
            "the state belongs to another FMU (GUID {:?}, this FMU's is {guid})",
            String::from_utf8_lossy(g)
        ));
    }
    let code = r.u32("FMI state")?;
    let state =
        FmiState::from_code(code).ok_or_else(|| format!("FMI state code {code} is invalid"))?;
    let time = r.f64("time")?;
    let start_time = r.f64("start time")?;
    let stop_defined = r.flag("stop time defined")?;
    let stop = r.f64("stop time")?;
    let tol_defined = r.flag("tolerance defined")?;
    let tol = r.f64("tolerance")?;
    let mut inputs = [0.0; N_INPUTS];
    for (k, x) in inputs.iter_mut().enumerate() {
        *x = r.f64(&format!("held input {}", emlog_ins_core::filter::INPUT_NAMES[k]))?;
    }
    let log_valid = r.flag("log.valid")?;
    let m = r.u32("parameter count")? as usize;
    if m != PARAMETERS.len() {
        return Err(format!(
            "the state has {m} parameters, this FMU has {}",
            PARAMETERS.len()
        ));
    }
    let mut config = Config::default();
    for p in PARAMETERS {
        (p.set)(&mut config, r.f64(&format!("parameter {}", p.name))?);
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
    let body_end = r.pos;
    let sum = r.u64("checksum")?;
    if sum != fnv1a_64(&bytes[..body_end]) {
        return Err("checksum mismatch: the state is corrupted".into());
    }
    if r.pos != bytes.len() {
        return Err(format!(
            "{} unexpected bytes after the checksum",
            bytes.len() - r.pos
        ));
    }
    // Consistency.
    let needs_filter = matches!(state, FmiState::StepComplete | FmiState::Terminated);
    let forbids_filter = matches!(state, FmiState::Instantiated | FmiState::InitializationMode);
    if (needs_filter && filter.is_none()) || (forbids_filter && filter.is_some()) {
        return Err(format!(
            "state {state} {} a filter",
            if needs_filter { "needs" } else { "cannot have" }
        ));
    }
    if let Some(f) = &filter {
        for p in PARAMETERS {
            if (p.get)(f.config()).to_bits() != (p.get)(&config).to_bits() {
                return Err(format!(
                    "the filter's parameter {} differs from the instance's",
                    p.name
                ));
            }
        }
    }
    if stop_defined && stop < start_time {
        return Err(format!(
            "the stop time {stop} s is before the start time {start_time} s"
        ));
    }
    Ok(Sim {
        state,
        config,
        inputs,
        log_valid,
        filter: crate::instance::FilterSlot::new(filter),
        start_time,
        stop_time: stop_defined.then_some(stop),
        tolerance: tol_defined.then_some(tol),
        time,
    })
}
