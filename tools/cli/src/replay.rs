//! `replay`: the core filter on an inputs CSV.

use crate::cli::ReplayArgs;
use crate::inputs;
use crate::io::{plain, read_params, sci, CsvOut};
use anyhow::{Context, Result};
use emlog_ins_core::solution::OUTPUTS;
use emlog_ins_core::Filter;

/// Runs `replay`: after every sample, the time at its end and every output of
/// [`OUTPUTS`].
pub fn run(args: &ReplayArgs) -> Result<()> {
    let samples = inputs::read(&args.inputs)?;
    let cfg = read_params(&args.params)?;
    let mut filter = Filter::new(&cfg)?;
    let header = ["time"].into_iter().chain(OUTPUTS.iter().map(|o| o.name));
    let mut out = CsvOut::create(&args.out, header)?;
    for s in &samples {
        filter
            .step(s.dt, &s.gyro, &s.accel, s.log_speed, s.log_valid)
            .with_context(|| format!("at t = {}", s.t))?;
        let sol = filter.solution();
        let values = OUTPUTS.iter().map(|spec| sci((spec.get)(&sol)));
        out.record([plain(s.t + s.dt)].into_iter().chain(values))?;
    }
    out.finish()?;
    println!(
        "replayed {} samples into {}",
        samples.len(),
        args.out.display()
    );
    Ok(())
}
