//! The command line: the subcommands and their options (clap).
//!
//! The doc comments of the options are their `--help` texts, which clap prints verbatim: the
//! units in brackets (`[m]`, `[s]`) stay unescaped there, so rustdoc's link check, which would
//! read them as links, is off in this module (it has no intra-doc links).
#![allow(rustdoc::broken_intra_doc_links)]

use crate::summary::DEFAULT_TITLE;
use anyhow::Result;
use clap::{Args, Parser, Subcommand, ValueEnum};
use emlog_ins_core::config::{find_parameter, Config, ParamType};
use emlog_ins_core::filter::{FIX_SIGMA_START, MAX_FIX_SIGMA};
use emlog_ins_core::sim::manoeuvre::{find_trajectory_parameter, Manoeuvre};
use emlog_ins_core::sim::FixSchedule;
use std::path::PathBuf;

/// The command-line front end of emlog-ins.
#[derive(Debug, Parser)]
#[command(
    name = "emlog-ins-tools",
    version,
    propagate_version = true,
    arg_required_else_help = true,
    // An option given twice takes its last value (as the hand-written parser did).
    args_override_self = true
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The paper's covariance analysis: summary.json, sigma.csv, paper_table.txt in --out and
    /// the table on stdout.
    Paper(PaperArgs),
    /// Monte Carlo of the running filter: runs.csv and consistency.json in --out (with --fix,
    /// position fixes applied at the end of the step that reaches their time).
    Montecarlo(MontecarloArgs),
    /// Simulated inputs (inputs.csv), truth (truth.csv) and the filter configuration with the
    /// drawn misalignment (scenario.json) in --out. With --fix, inputs.csv gains the columns
    /// fix.latitude, fix.longitude, fix.sigma, fix.valid (each row holds the latest fix due by
    /// the end of its step, valid from the first fix on); the sensor samples stay those
    /// without --fix.
    Simulate(SimulateArgs),
    /// The core filter on an inputs CSV: every output after every step, into --out.
    Replay(ReplayArgs),
    /// The paper's summary of a run from its time series: summary.json (--out) as `paper`
    /// writes it, from the run's sigma.* columns, and the table on stdout.
    Summarize(SummarizeArgs),
    /// Runs FIRST..FIRST+COUNT of a Monte Carlo campaign (the runs of `montecarlo` with the
    /// same seed and options): their records, as a binary stream on stdout (the campaign
    /// tools' unit of work; format in the command's module documentation).
    Chunk(ChunkArgs),
    /// The consistency statistics of `montecarlo` (consistency.json's) of a campaign's
    /// records, read from stdin as `chunk` writes them: a JSON document on stdout.
    Consistency(ConsistencyArgs),
    /// The covariance analysis of `paper` along a trajectory (turn.* parameters): when the
    /// heading sigma reaches a target, as a JSON document on stdout.
    Covariance(CovarianceArgs),
}

/// The configuration options shared by `paper`, `montecarlo`, `simulate`, `chunk` and
/// `covariance`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Sets a parameter by its dotted name, in SI units (repeatable; applied in order to the
    /// defaults): a filter parameter, or a trajectory parameter (`trajectory.speed`, `turn.*`:
    /// the simulated manoeuvre, default the paper's).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, f64)>,
}

impl ConfigArgs {
    /// The default configuration with every `--set` of a filter parameter applied, validated.
    pub fn config(&self) -> Result<Config> {
        let mut cfg = Config::default();
        for (name, value) in self.set.iter().filter(|(n, _)| find_parameter(n).is_some()) {
            cfg.set(name, *value)?;
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// The paper's manoeuvre with every `--set` of a trajectory parameter applied, validated.
    pub fn manoeuvre(&self) -> Result<Manoeuvre> {
        let mut m = Manoeuvre::default();
        for (name, value) in self
            .set
            .iter()
            .filter(|(n, _)| find_trajectory_parameter(n).is_some())
        {
            m.set(name, *value)?;
        }
        m.validate()?;
        Ok(m)
    }
}

/// Parses `NAME=VALUE` of a known parameter (a Boolean parameter's VALUE `0`, `1`, `false` or
/// `true`).
fn parse_set(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| "expected NAME=VALUE".to_owned())?;
    let param = find_parameter(name);
    if param.is_none() && find_trajectory_parameter(name).is_none() {
        return Err(format!("unknown parameter {name:?}"));
    }
    if param.is_some_and(|p| p.ty == ParamType::Boolean) {
        return match value {
            "0" | "false" => Ok((name.to_owned(), 0.0)),
            "1" | "true" => Ok((name.to_owned(), 1.0)),
            _ => Err(format!(
                "{name} is a Boolean: 0, 1, false or true, not {value:?}"
            )),
        };
    }
    let value = value
        .parse()
        .map_err(|_| format!("{name}: cannot parse {value:?}"))?;
    Ok((name.to_owned(), value))
}

/// How a Monte Carlo draws each run's initial heading error.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum HeadingDraw {
    /// Normal, of 1-sigma `sigma0.heading` (set it with `--set sigma0.heading=S`, rad).
    #[default]
    Sigma,
    /// Uniform in (-180, 180] deg: no knowledge of the initial heading (sets
    /// `init.heading_unknown`).
    Uniform,
}

/// The initial-heading option shared by `montecarlo` and `chunk`.
#[derive(Debug, Args)]
pub struct HeadingDrawArgs {
    /// How each run's initial heading error is drawn: `sigma`, normal of 1-sigma
    /// `sigma0.heading` (`--set sigma0.heading=S` [rad] for another), or `uniform`, uniformly
    /// in (-180, 180] deg (the same as `--set init.heading_unknown=true`).
    #[arg(long = "heading-draw", value_name = "HOW", value_enum, default_value_t = HeadingDraw::Sigma)]
    pub heading_draw: HeadingDraw,
}

impl HeadingDrawArgs {
    /// `cfg` with `init.heading_unknown` set for `--heading-draw uniform` (unchanged for
    /// `sigma`, so that `--set init.heading_unknown=true` also draws uniformly).
    pub fn apply(&self, mut cfg: Config) -> Config {
        if self.heading_draw == HeadingDraw::Uniform {
            cfg.init_heading_unknown = true;
        }
        cfg
    }
}

/// The position-fix options shared by `montecarlo` and `simulate`.
#[derive(Debug, Args)]
pub struct FixArgs {
    /// A schedule of position fixes (surface GNSS, USBL) drawn from the true position: one
    /// every PERIOD seconds from START to END (repeatable; none: log only).
    #[arg(long = "fix", value_name = "START:END:PERIOD", value_parser = parse_fix)]
    pub fix: Vec<(f64, f64, f64)>,
    /// 1-sigma of every fix per horizontal axis (north, east) [m].
    #[arg(long = "fix-sigma", value_name = "S", default_value_t = FIX_SIGMA_START)]
    pub fix_sigma: f64,
}

impl FixArgs {
    /// The schedules, with `--fix-sigma` (empty without `--fix`).
    pub fn schedules(&self) -> Result<Vec<FixSchedule>> {
        anyhow::ensure!(
            self.fix_sigma > 0.0 && self.fix_sigma <= MAX_FIX_SIGMA,
            "--fix-sigma must be in (0, {MAX_FIX_SIGMA}] m"
        );
        Ok(self
            .fix
            .iter()
            .map(|&(start, end, period)| FixSchedule {
                start,
                end,
                period,
                sigma: self.fix_sigma,
            })
            .collect())
    }
}

/// Parses `START:END:PERIOD` [s]: 0 <= START <= END, PERIOD > 0.
fn parse_fix(s: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [start, end, period] = parts.as_slice() else {
        return Err("expected START:END:PERIOD (seconds)".to_owned());
    };
    let num = |what: &str, v: &str| -> Result<f64, String> {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{what}: cannot parse {v:?}"))
    };
    let (start, end, period) = (
        num("START", start)?,
        num("END", end)?,
        num("PERIOD", period)?,
    );
    if !(start >= 0.0 && end >= start && period > 0.0) {
        return Err(format!(
            "{s}: must be 0 <= START <= END and PERIOD > 0 (seconds)"
        ));
    }
    Ok((start, end, period))
}

/// Options of `paper`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PaperArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Simulated duration [s], at least 1200 (the paper reports 500 s and 1200 s).
    #[arg(long, value_name = "S", default_value_t = 1500.0)]
    pub duration: f64,
    /// The eq. (12) quaternion block as printed instead of the derived linearisation.
    #[arg(long)]
    pub printed_eq12: bool,
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Options of `montecarlo`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct MontecarloArgs {
    /// Number of runs, at least 2.
    #[arg(long, value_name = "N")]
    pub runs: usize,
    /// Seed of the campaign (run i draws from a seed derived from it and i).
    #[arg(long, value_name = "S")]
    pub seed: u64,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Simulated duration of each run [s], more than 600 (statistics start at 600 s).
    #[arg(long, value_name = "S", default_value_t = 1500.0)]
    pub duration: f64,
    /// Worker threads (results do not depend on it) [default: the available parallelism].
    #[arg(long, value_name = "K")]
    pub threads: Option<usize>,
    /// 1-sigma of a white sideslip at the update times [m/s]; 0 for none.
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0)]
    pub sideslip: f64,
    #[command(flatten)]
    pub heading: HeadingDrawArgs,
    #[command(flatten)]
    pub fixes: FixArgs,
    #[command(flatten)]
    pub config: ConfigArgs,
}

impl MontecarloArgs {
    /// The number of worker threads.
    pub fn threads(&self) -> usize {
        self.threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1)
    }
}

/// Options of `simulate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seed of the drawn scenario (ignored with --ideal).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Simulated duration [s].
    #[arg(long, value_name = "S", default_value_t = 1500.0)]
    pub duration: f64,
    /// Sample rate [Hz] [default: 1 / imu.max_step].
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Ideal sensors on the paper's exact truth, the filter started on the truth.
    #[arg(long)]
    pub ideal: bool,
    #[command(flatten)]
    pub fixes: FixArgs,
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Options of `replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Inputs CSV, as `simulate` writes it (with or without the fix columns; a held fix is
    /// applied once, as the FMU applies it).
    #[arg(long, value_name = "FILE")]
    pub inputs: PathBuf,
    /// Parameters: a JSON object of parameters by name, or a scenario.json.
    #[arg(long, value_name = "FILE")]
    pub params: PathBuf,
    /// Output CSV.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

/// Options of `summarize`.
#[derive(Debug, Args)]
pub struct SummarizeArgs {
    /// Time series CSV: `time` [s], then outputs by name, among them `sigma.KEY` of every
    /// key of the summary (a run's timeseries.csv, or `replay`'s output).
    #[arg(long, value_name = "FILE")]
    pub timeseries: PathBuf,
    /// The sigmas at time 0: a CSV of the same columns and one row, the outputs right after
    /// initialisation.
    #[arg(long = "sigma0", value_name = "FILE")]
    pub sigma0: PathBuf,
    /// A JSON object to write as summary.json's "assumptions", as its text (re-indented), so
    /// that its numbers keep the writer's spelling.
    #[arg(long, value_name = "FILE")]
    pub assumptions: Option<PathBuf>,
    /// The table's title, after "Estimation 100*(1 - sigma(t)/sigma(0)) [%], ".
    #[arg(long, value_name = "TEXT", default_value = DEFAULT_TITLE)]
    pub title: String,
    /// Output summary.json.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

/// Options of `chunk`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ChunkArgs {
    /// Seed of the campaign (run i draws from a seed derived from it and i, as `montecarlo`).
    #[arg(long, value_name = "S")]
    pub seed: u64,
    /// Index of the first run.
    #[arg(long, value_name = "I")]
    pub first: usize,
    /// Number of runs, at least 1.
    #[arg(long, value_name = "N")]
    pub count: usize,
    /// Simulated duration of each run [s].
    #[arg(long, value_name = "S", default_value_t = 1500.0)]
    pub duration: f64,
    /// Record interval [s] (`montecarlo` records every 10 s).
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub record_every: f64,
    /// 1-sigma of a white sideslip at the update times [m/s]; 0 for none.
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0)]
    pub sideslip: f64,
    #[command(flatten)]
    pub heading: HeadingDrawArgs,
    #[command(flatten)]
    pub fixes: FixArgs,
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Options of `consistency`.
#[derive(Debug, Args)]
pub struct ConsistencyArgs {
    /// Simulated duration of the runs [s] (the NEES is checked at the times of `montecarlo`
    /// within it).
    #[arg(long, value_name = "S", default_value_t = 1500.0)]
    pub duration: f64,
}

/// Options of `covariance`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CovarianceArgs {
    /// Duration of the analysis [s].
    #[arg(long, value_name = "S", default_value_t = 1800.0)]
    pub duration: f64,
    /// The heading sigma to reach [rad].
    #[arg(long, value_name = "RAD")]
    pub target_heading_sigma: f64,
    #[command(flatten)]
    pub config: ConfigArgs,
}
