//! `emlog-ins-tools`: the command-line front end of emlog-ins.
//!
//! ```text
//! emlog-ins-tools paper --out DIR [--set NAME=VALUE]... [--printed-eq12] [--duration S]
//! emlog-ins-tools montecarlo --runs N --seed S --out DIR [--duration S] [--threads K] [--sideslip SIGMA] [--fix START:END:PERIOD]... [--fix-sigma S] [--set NAME=VALUE]...
//! emlog-ins-tools simulate --out DIR [--seed S] [--duration S] [--rate HZ] [--ideal] [--fix START:END:PERIOD]... [--fix-sigma S] [--set NAME=VALUE]...
//! emlog-ins-tools replay --inputs FILE --params FILE --out FILE
//! emlog-ins-tools summarize --timeseries FILE --sigma0 FILE --out FILE [--assumptions FILE] [--title TEXT]
//! emlog-ins-tools chunk --seed S --first I --count N [--duration S] [--record-every S] [--sideslip SIGMA] [--fix START:END:PERIOD]... [--fix-sigma S] [--set NAME=VALUE]...
//! emlog-ins-tools consistency [--duration S] < records
//! emlog-ins-tools covariance --target-heading-sigma RAD [--duration S] [--set NAME=VALUE]...
//! ```
//!
//! `emlog-ins-tools COMMAND --help` describes each option. A usage error exits with status 2
//! (clap's), and so does an error while running. Output to a closed pipe (`… | head`) ends the
//! command quietly with status 141, as a shell reports a process ended by `SIGPIPE`.

/// `println!` to stdout that returns the `std::io::Result` instead of panicking (a closed pipe).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
    }};
}

/// `print!` to stdout that returns the `std::io::Result` instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)
    }};
}

mod chunk;
mod cli;
mod covariance;
mod inputs;
mod io;
mod montecarlo;
mod paper;
mod replay;
mod simulate;
mod summarize;
mod summary;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Paper(a) => paper::run(&a),
        Command::Montecarlo(a) => montecarlo::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Replay(a) => replay::run(&a),
        Command::Summarize(a) => summarize::run(&a),
        Command::Chunk(a) => chunk::run(&a),
        Command::Consistency(a) => chunk::consistency_run(&a),
        Command::Covariance(a) => covariance::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_pipe(&e) => ExitCode::from(141),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Whether `e` is a write to a closed pipe: the reader has gone (`emlog-ins-tools paper | head`),
/// which is no error of the command's.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
