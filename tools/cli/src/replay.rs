//! `replay`: the core filter on an inputs CSV.

use crate::cli::ReplayArgs;
use crate::inputs;
use crate::io::{plain, read_params, sci, CsvOut};
use anyhow::{Context, Result};
use emlog_ins_core::fix_input::HeldFix;
use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
use emlog_ins_core::Navigator;

/// Runs `replay`: after every sample, the time at its end and every output of
/// [`OUTPUTS`]. A held fix (the fix columns) is applied at the end of a row's step by the
/// FMU's rule ([`HeldFix`]: once, when valid with values different from the last fix given).
/// Every input column of the file is used (a dual-axis log's lateral reading too).
pub fn run(args: &ReplayArgs) -> Result<()> {
    let rows = inputs::read(&args.inputs)?;
    let cfg = read_params(&args.params)?;
    let mut filter = Navigator::new(&cfg)?;
    let header = ["time"].into_iter().chain(OUTPUTS.iter().map(|o| o.name));
    let mut out = CsvOut::create(&args.out, header)?;
    let mut held = HeldFix::new();
    for row in &rows {
        let fix = held.step_fix(&row.values);
        let x = row.values.step_input(row.dt, fix);
        // Strict: a recorded sample the filter refuses stops the replay, naming it.
        filter.step_strict(&x).with_context(|| {
            if fix.is_some() {
                format!(
                    "at t = {} (or its position fix at t = {})",
                    row.t,
                    row.t + row.dt
                )
            } else {
                format!("at t = {}", row.t)
            }
        })?;
        held.given(fix);
        let sol = filter.solution();
        // A Boolean output as 0 or 1, the others as the numbers of the files.
        let values = OUTPUTS.iter().map(|spec| match spec.kind {
            QuantityKind::Boolean => plain((spec.get)(&sol)),
            _ => sci((spec.get)(&sol)),
        });
        out.record([plain(row.t + row.dt)].into_iter().chain(values))?;
    }
    out.finish()?;
    outln!(
        "replayed {} samples into {}",
        rows.len(),
        args.out.display()
    )?;
    Ok(())
}
