//! Saved FMU states (`fmi2GetFMUstate`, `fmi3GetFMUState`) and their self-checking byte
//! strings (`fmi2SerializeFMUstate`, `fmi3SerializeFMUState`): the generic envelope around
//! the model's own bytes, one format for both versions.
//!
//! # Serialized layout (format version 4, little-endian)
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `EMLIFMU\0` |
//! | 4 | format version, u32 (4; version 1, before the position-fix inputs, version 2, before the lateral log input, and version 3, before the table of inputs and the heading bank, are refused with a message saying so) |
//! | 4 + n | GUID: length n (u32), then its n ASCII bytes (must equal this FMU's GUID, which is also its FMI 3.0 instantiation token) |
//! | 4 | FMI state, u32 ([`FmiState::code`]: 1 Instantiated, 2 Initialization Mode, 4 Step Complete, 8 Terminated, 16 Error) |
//! | 8 | time (s), f64 |
//! | 8 | start time (s), f64 |
//! | 1 + 8 | stop time defined (u8 0/1), stop time (s) (f64, 0 if undefined) |
//! | 1 + 8 | tolerance defined (u8 0/1), tolerance (f64, 0 if undefined) |
//! | … | the model's part ([`Model::write_state`]) |
//! | 8 | FNV-1a 64-bit checksum ([`checksum`]) of all preceding bytes, u64 |
//!
//! Decoding checks the length, magic, version, GUID, checksum and every field (finite
//! numbers, valid codes, the model's consistency with the FMI state); any mismatch is an
//! error that names it.

use super::instance::Sim;
use super::machine::{FmiState, Phase};
use super::Model;
use emlog_ins_model_description::{FmiVersion, MODEL_IDENTIFIER};

/// Magic of a serialized state.
pub const MAGIC: &[u8; 8] = b"EMLIFMU\0";
/// Format version of a serialized state: 2 since the model's part holds the position-fix
/// inputs and the last fix given (version 1 had neither); 3 since it holds the dual-axis
/// log's lateral input and its Boolean; 4 since it holds every input of the core's table (a
/// count first) and the navigator's bytes (with a heading bank's live hypotheses).
pub const FORMAT_VERSION: u32 = 4;

/// Tag of a living [`Snapshot`] (cleared when it is freed).
const SNAPSHOT_TAG: u64 = 0x454d_4c49_5354_4154; // "EMLISTAT"

/// What an `fmi2FMUstate` / `fmi3FMUState` points at: a copy of an instance's whole simulation state.
#[derive(Debug)]
pub(crate) struct Snapshot<M> {
    tag: u64,
    /// The saved state.
    pub sim: Sim<M>,
}

impl<M> Snapshot<M> {
    /// A snapshot of `sim`.
    pub(crate) fn new(sim: Sim<M>) -> Self {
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
    pub(crate) unsafe fn is_valid(p: *const Self) -> bool {
        !p.is_null() && (*p).tag == SNAPSHOT_TAG
    }
}

/// The checksum of serialized states: FNV-1a, 64-bit.
pub fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Writes the little-endian fields of a serialized state.
#[derive(Debug, Default)]
pub struct Writer(Vec<u8>);

impl Writer {
    /// A `u8`.
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    /// A flag, as a `u8` 0 or 1.
    pub fn flag(&mut self, v: bool) {
        self.0.push(u8::from(v));
    }
    /// A `u32`.
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// A `u64`.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// An `f64`.
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// Raw bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
}

/// Reads the fields of a serialized state; every error names the field and where it ended.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }
    /// The next `n` bytes.
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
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
    /// A `u8`.
    pub fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    /// A `u32`.
    pub fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    /// A `u64`.
    pub fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    /// A finite `f64`.
    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        let v = f64::from_bits(self.u64(what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("the {what} is not finite ({v})"))
        }
    }
    /// A flag: a `u8` that must be 0 or 1.
    pub fn flag(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("the {what} flag is {b}, not 0 or 1")),
        }
    }
}

/// The header of a serialized state: magic, version and GUID checked against `guid`, then
/// the FMI state. Leaves `r` at the time.
fn read_header(r: &mut Reader<'_>, guid: &str) -> Result<FmiState, String> {
    if r.take(MAGIC.len(), "magic").ok() != Some(MAGIC.as_slice()) {
        return Err(format!("not an {MODEL_IDENTIFIER} FMU state (bad magic)"));
    }
    let version = r.u32("format version")?;
    if version == 1 {
        return Err(format!(
            "format version 1 is not supported: the state was saved by an {MODEL_IDENTIFIER} FMU \
             without position fixes (this FMU reads version {FORMAT_VERSION}, with the fix inputs \
             and the last fix applied; start the run again with this FMU)"
        ));
    }
    if version == 2 {
        return Err(format!(
            "format version 2 is not supported: the state was saved by an {MODEL_IDENTIFIER} FMU \
             without the lateral log input (this FMU reads version {FORMAT_VERSION}, with \
             log.speed_lateral and log.lateral_valid; start the run again with this FMU)"
        ));
    }
    if version == 3 {
        return Err(format!(
            "format version 3 is not supported: the state was saved by an {MODEL_IDENTIFIER} FMU \
             before the table of inputs and the heading bank (this FMU reads version \
             {FORMAT_VERSION}; start the run again with this FMU)"
        ));
    }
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
    FmiState::from_code(code).ok_or_else(|| format!("FMI state code {code} is invalid"))
}

/// The FMI state and the time of a serialized state of this FMU (its header only; nothing
/// else is checked). For hosts and tests that look into saved states.
pub fn peek(bytes: &[u8], guid: &str) -> Result<(FmiState, f64), String> {
    let mut r = Reader::new(bytes);
    let state = read_header(&mut r, guid)?;
    Ok((state, r.f64("time")?))
}

/// Serializes a simulation state (see the module docs for the layout).
pub(crate) fn serialize<M: Model>(sim: &Sim<M>) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(4096));
    w.bytes(MAGIC);
    w.u32(FORMAT_VERSION);
    w.u32(M::GUID.len() as u32);
    w.bytes(M::GUID.as_bytes());
    w.u32(sim.state.code());
    w.f64(sim.time);
    w.f64(sim.start_time);
    w.flag(sim.stop_time.is_some());
    w.f64(sim.stop_time.unwrap_or(0.0));
    w.flag(sim.tolerance.is_some());
    w.f64(sim.tolerance.unwrap_or(0.0));
    sim.model.write_state(&mut w);
    let sum = checksum(&w.0);
    w.u64(sum);
    w.0
}

/// Decodes a serialized state for an instance of `version`, checking everything (see the
/// module docs); the error says what is wrong. The format is the same for both versions (one
/// GUID, one set of state codes), so a state saved by either FMU decodes in the other.
pub(crate) fn deserialize<M: Model>(bytes: &[u8], version: FmiVersion) -> Result<Sim<M>, String> {
    let mut r = Reader::new(bytes);
    let state = read_header(&mut r, M::GUID)?;
    let time = r.f64("time")?;
    let start_time = r.f64("start time")?;
    let stop_defined = r.flag("stop time defined")?;
    let stop = r.f64("stop time")?;
    let tol_defined = r.flag("tolerance defined")?;
    let tol = r.f64("tolerance")?;
    let model = M::read_state(&mut r)?;
    let body_end = r.pos;
    let sum = r.u64("checksum")?;
    if sum != checksum(&bytes[..body_end]) {
        return Err("checksum mismatch: the state is corrupted".into());
    }
    if r.pos != bytes.len() {
        return Err(format!(
            "{} unexpected bytes after the checksum",
            bytes.len() - r.pos
        ));
    }
    model.check_state(Phase { state, version })?;
    if stop_defined && stop < start_time {
        return Err(format!(
            "the stop time {stop} s is before the start time {start_time} s"
        ));
    }
    Ok(Sim {
        state,
        start_time,
        stop_time: stop_defined.then_some(stop),
        tolerance: tol_defined.then_some(tol),
        time,
        model,
    })
}
