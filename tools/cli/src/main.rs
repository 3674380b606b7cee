//! `emlog-ins-tools`: the command-line front end of emlog-ins.
//!
//! ```text
//! emlog-ins-tools paper --out DIR [--set NAME=VALUE]... [--printed-eq12] [--duration S]
//! emlog-ins-tools montecarlo --runs N --seed S --out DIR [--duration S] [--threads K] [--set NAME=VALUE]...
//! emlog-ins-tools simulate --out DIR [--seed S] [--duration S] [--rate HZ] [--ideal] [--set NAME=VALUE]...
//! emlog-ins-tools replay --inputs FILE --params FILE --out FILE
//! ```

mod commands;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match commands::run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
