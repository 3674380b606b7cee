//! `chunk` and `consistency`: a Monte Carlo campaign cut into chunks of runs, the unit of
//! work of the campaign tools (`tools/campaign`, Python package `emlog_ins_tools.campaign`),
//! and the consistency statistics of `montecarlo` over the records of all chunks.
//!
//! Run `i` of a campaign is [`monte_carlo_run`] with the campaign's seed, so its records
//! depend only on (seed, options, i): a chunk gives the same numbers, bit for bit, as the same
//! runs of `montecarlo` or of any other chunking.
//!
//! # The record stream (`chunk`'s stdout, `consistency`'s stdin)
//!
//! All integers and numbers little-endian:
//!
//! - the magic `EMLGCHK1` (8 bytes), a `u32` byte length and a JSON header of that length:
//!   `{"format": 1, "columns": [...], ...}`, the columns of a record being `t_s`, then
//!   `err_KEY` and `sigma_KEY` of every Monte Carlo component and `nees_GROUP` of every state
//!   group (the columns of `montecarlo`'s runs.csv after `run`);
//! - then one frame per run, in run order: `u64` run index, `u32` status, `u32` length `n`;
//!   status 0 (done): `n` records of `f64` in column order; status 1 (failed): `n` bytes of
//!   UTF-8, the error (a configuration error or the message of a panic).
//!
//! `chunk` writes and flushes each run's frame when the run is done, so a chunk whose reader
//! has gone (a worker that died) stops at the next run.

use crate::cli::{ChunkArgs, ConsistencyArgs};
use crate::montecarlo::{nees_times, statistics_json, Verdict, STATISTICS_FROM};
use anyhow::{bail, ensure, Context, Result};
use emlog_ins_core::analysis::{
    mc_components, mc_groups, monte_carlo_run, ConsistencyAccumulator, McRecord, McSettings,
    ScenarioOptions, MC_GROUPS_N, MC_N,
};
use serde_json::{json, Value};
use std::io::{BufReader, BufWriter, Read, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The stream's magic.
const MAGIC: &[u8; 8] = b"EMLGCHK1";
/// A run's frame status: done.
const DONE: u32 = 0;
/// A run's frame status: failed.
const FAILED: u32 = 1;
/// Numbers per record.
const NCOLS: usize = 1 + 2 * MC_N + MC_GROUPS_N;

/// The columns of a record: `t_s`, the errors, the sigmas, the NEES per group.
pub fn columns() -> Vec<String> {
    let components = mc_components();
    ["t_s".to_owned()]
        .into_iter()
        .chain(components.iter().map(|c| format!("err_{c}")))
        .chain(components.iter().map(|c| format!("sigma_{c}")))
        .chain(
            mc_groups()
                .into_iter()
                .map(|(g, _)| format!("nees_{}", g.name())),
        )
        .collect()
}

/// Runs `chunk`.
pub fn run(args: &ChunkArgs) -> Result<()> {
    let cfg = args.heading.apply(args.config.config()?);
    let settings = McSettings {
        runs: args.first + args.count,
        seed: args.seed,
        duration: args.duration,
        record_every: args.record_every,
        options: ScenarioOptions {
            sideslip_sigma: args.sideslip,
            fixes: args.fixes.schedules()?,
            manoeuvre: args.config.manoeuvre()?,
            ..ScenarioOptions::default()
        },
    };
    ensure!(
        args.duration > 0.0 && args.duration <= 1e6,
        "--duration must be in (0, 1e6] s"
    );
    ensure!(
        args.record_every > 0.0 && args.record_every <= args.duration,
        "--record-every must be in (0, --duration] s"
    );
    ensure!(
        args.sideslip >= 0.0 && args.sideslip.is_finite(),
        "--sideslip must be >= 0"
    );
    let header = json!({
        "format": 1,
        "columns": columns(),
        "seed": args.seed,
        "first": args.first,
        "count": args.count,
        "duration_s": args.duration,
        "record_every_s": args.record_every,
    });
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    write_header(&mut out, &header)?;
    out.flush().context("cannot write the records")?;
    // A panic in a run is that run's failure, reported in its frame, not on stderr.
    std::panic::set_hook(Box::new(|_| {}));
    for i in args.first..args.first + args.count {
        let result = catch_unwind(AssertUnwindSafe(|| monte_carlo_run(&cfg, &settings, i)));
        match result {
            Ok(Ok(records)) => write_records(&mut out, i, &records)?,
            Ok(Err(e)) => write_failure(&mut out, i, &e.to_string())?,
            Err(panic) => write_failure(&mut out, i, &panic_message(&*panic))?,
        }
        out.flush().context("cannot write the records")?;
    }
    let _ = std::panic::take_hook();
    Ok(())
}

/// The message of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_owned());
    format!("panicked: {text}")
}

fn write_header(out: &mut impl Write, header: &Value) -> Result<()> {
    let text = serde_json::to_vec(header)?;
    out.write_all(MAGIC)?;
    out.write_all(&u32::try_from(text.len())?.to_le_bytes())?;
    out.write_all(&text)?;
    Ok(())
}

fn write_frame_head(out: &mut impl Write, run: usize, status: u32, n: usize) -> Result<()> {
    out.write_all(&(run as u64).to_le_bytes())?;
    out.write_all(&status.to_le_bytes())?;
    out.write_all(&u32::try_from(n)?.to_le_bytes())?;
    Ok(())
}

fn write_records(out: &mut impl Write, run: usize, records: &[McRecord]) -> Result<()> {
    write_frame_head(out, run, DONE, records.len())?;
    let mut buf = Vec::with_capacity(records.len() * NCOLS * 8);
    for r in records {
        for v in [r.t].iter().chain(&r.error).chain(&r.sigma).chain(&r.nees) {
            buf.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.write_all(&buf).context("cannot write the records")?;
    Ok(())
}

fn write_failure(out: &mut impl Write, run: usize, message: &str) -> Result<()> {
    write_frame_head(out, run, FAILED, message.len())?;
    out.write_all(message.as_bytes())?;
    Ok(())
}

/// One run's frame as read back.
enum Frame {
    Done(usize, Vec<McRecord>),
    Failed(usize),
}

/// Reads exactly `n` bytes; `None` at a clean end of the stream (before the first byte).
fn read_exact_or_end(r: &mut impl Read, n: usize) -> Result<Option<Vec<u8>>> {
    let mut buf = vec![0u8; n];
    let mut got = 0;
    while got < n {
        let k = r.read(&mut buf[got..]).context("cannot read the records")?;
        if k == 0 {
            if got == 0 {
                return Ok(None);
            }
            bail!("the record stream ends inside a frame");
        }
        got += k;
    }
    Ok(Some(buf))
}

fn read_exact(r: &mut impl Read, n: usize) -> Result<Vec<u8>> {
    read_exact_or_end(r, n)?.context("the record stream ends inside a frame")
}

/// Reads the header and checks its columns against this build's.
fn read_header(r: &mut impl Read) -> Result<Value> {
    let magic = read_exact_or_end(r, 8)?.context("the record stream is empty")?;
    ensure!(magic == MAGIC, "not a record stream (no EMLGCHK1 magic)");
    let n = u32::from_le_bytes(read_exact(r, 4)?.try_into().expect("4 bytes")) as usize;
    let header: Value = serde_json::from_slice(&read_exact(r, n)?).context("bad header")?;
    let cols: Vec<String> = header
        .get("columns")
        .and_then(|c| serde_json::from_value(c.clone()).ok())
        .context("the header has no columns")?;
    ensure!(
        cols == columns(),
        "the records' columns are not this build's: {cols:?}"
    );
    Ok(header)
}

fn read_frame(r: &mut impl Read) -> Result<Option<Frame>> {
    let Some(head) = read_exact_or_end(r, 16)? else {
        return Ok(None);
    };
    let run = u64::from_le_bytes(head[0..8].try_into().expect("8 bytes")) as usize;
    let status = u32::from_le_bytes(head[8..12].try_into().expect("4 bytes"));
    let n = u32::from_le_bytes(head[12..16].try_into().expect("4 bytes")) as usize;
    match status {
        DONE => {
            ensure!(n > 0, "run {run}: no records");
            let bytes = read_exact(r, n * NCOLS * 8)?;
            let mut values = bytes
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
            let mut next = || values.next().expect("sized");
            let records = (0..n)
                .map(|_| {
                    let t = next();
                    let error = std::array::from_fn(|_| next());
                    let sigma = std::array::from_fn(|_| next());
                    let nees = std::array::from_fn(|_| next());
                    // (The chunk format carries the errors, sigmas and NEES; the Kalman
                    // counters of a record are not in it and read back as 0.)
                    McRecord {
                        t,
                        error,
                        sigma,
                        nees,
                        consecutive_rejections: 0,
                        status: 0,
                    }
                })
                .collect();
            Ok(Some(Frame::Done(run, records)))
        }
        FAILED => {
            read_exact(r, n)?;
            Ok(Some(Frame::Failed(run)))
        }
        s => bail!("run {run}: unknown frame status {s}"),
    }
}

/// Runs `consistency`: the statistics of the runs on stdin, in run order.
pub fn consistency_run(args: &ConsistencyArgs) -> Result<()> {
    let stdin = std::io::stdin();
    let mut r = BufReader::with_capacity(1 << 20, stdin.lock());
    read_header(&mut r)?;
    let times = nees_times(args.duration);
    let mut acc = ConsistencyAccumulator::new(STATISTICS_FROM, &times);
    let (mut failed, mut last) = (0usize, None);
    while let Some(frame) = read_frame(&mut r)? {
        let run = match &frame {
            Frame::Done(run, _) | Frame::Failed(run) => *run,
        };
        ensure!(
            last.map_or(true, |l| run > l),
            "run {run} after run {last:?}: the runs must be in increasing order"
        );
        last = Some(run);
        match frame {
            Frame::Done(_, records) => acc.add_run(&records),
            Frame::Failed(_) => failed += 1,
        }
    }
    ensure!(acc.runs() >= 2, "at least two runs are needed");
    let c = acc.finish();
    let mut doc = serde_json::Map::new();
    doc.insert("runs".into(), json!(c.runs));
    doc.insert("failed_runs".into(), json!(failed));
    doc.insert("duration_s".into(), json!(args.duration));
    doc.insert("statistics_from_s".into(), json!(STATISTICS_FROM));
    doc.extend(statistics_json(&c, Verdict::of(&c)));
    outln!("{}", serde_json::to_string_pretty(&Value::Object(doc))?)?;
    Ok(())
}
