//! The inputs CSV: one simulated or recorded sample per row, `time`, `dt`, the filter's real
//! inputs ([`INPUT_NAMES`]) and `log.valid` (0 or 1); optionally followed by a held position
//! fix, `fix.latitude`, `fix.longitude`, `fix.sigma` and `fix.valid` (0 or 1)
//! ([`HELD_FIX_NAMES`]), as the FMU's inputs of the same names: the fix is applied once, at
//! the end of the first row's step in which it is valid with values different from the last
//! fix applied ([`emlog_ins_core::fix_input`]).

use crate::io::plain;
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::filter::{check_fix, InputError, INPUT_NAMES};
use emlog_ins_core::fix_input::{fix_values, FIX_START, HELD_FIX_NAMES};
use emlog_ins_core::sim::Sample;
use std::path::{Path, PathBuf};

/// Number of columns without a fix.
pub const N_COLUMNS: usize = INPUT_NAMES.len() + 3;
/// Number of columns with a fix.
pub const N_FIX_COLUMNS: usize = N_COLUMNS + HELD_FIX_NAMES.len();

/// The column names without a fix: `time`, `dt`, [`INPUT_NAMES`], `log.valid`.
pub fn columns() -> Vec<&'static str> {
    let mut c = vec!["time", "dt"];
    c.extend(INPUT_NAMES);
    c.push("log.valid");
    c
}

/// The column names with a fix: [`columns`], then [`HELD_FIX_NAMES`].
pub fn fix_columns() -> Vec<&'static str> {
    let mut c = columns();
    c.extend(HELD_FIX_NAMES);
    c
}

/// One row: the sample and the position fix held over its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The sample.
    pub sample: Sample,
    /// The held fix (the FMU's start values in a file without fix columns).
    pub fix: PositionFix,
    /// Whether the held fix is valid (false in a file without fix columns).
    pub fix_valid: bool,
}

/// The fields of a row with its fix, in [`fix_columns`] order.
pub fn record_with_fix(s: &Sample, fix: &PositionFix, valid: bool) -> [String; N_FIX_COLUMNS] {
    record(s)
        .into_iter()
        .chain(fix_values(fix).map(plain))
        .chain([(valid as u8).to_string()])
        .collect::<Vec<_>>()
        .try_into()
        .expect("one field per column")
}

/// The fields of a sample, in [`columns`] order.
pub fn record(s: &Sample) -> [String; N_COLUMNS] {
    let [gx, gy, gz] = s.gyro;
    let [ax, ay, az] = s.accel;
    [s.t, s.dt, gx, gy, gz, ax, ay, az, s.log_speed]
        .map(plain)
        .into_iter()
        .chain([(s.log_valid as u8).to_string()])
        .collect::<Vec<_>>()
        .try_into()
        .expect("one field per column")
}

/// Why an inputs CSV cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum InputsError {
    /// The file cannot be opened.
    #[error("cannot open {}", path.display())]
    Open {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Malformed CSV or an I/O error while reading.
    #[error("cannot read {}", path.display())]
    Csv { path: PathBuf, source: csv::Error },
    /// The header is neither [`columns`] nor [`fix_columns`].
    #[error(
        "{}: header must be {} (optionally followed by {})",
        path.display(),
        columns().join(","),
        HELD_FIX_NAMES.join(",")
    )]
    Header { path: PathBuf },
    /// A row has the wrong number of fields.
    #[error("{}:{line}: expected {expected} columns, found {found}", path.display())]
    Columns {
        path: PathBuf,
        line: u64,
        expected: usize,
        found: usize,
    },
    /// A field is not a number.
    #[error("{}:{line}: bad number {value:?} in column {column}", path.display())]
    Number {
        path: PathBuf,
        line: u64,
        column: &'static str,
        value: String,
    },
    /// A held position fix is out of its range (as the FMU refuses to hold it).
    #[error("{}:{line}: {source}", path.display())]
    Fix {
        path: PathBuf,
        line: u64,
        source: InputError,
    },
}

/// Reads an inputs CSV ([`columns`] or [`fix_columns`]; fields may be padded with blanks);
/// a sample's `log.valid` and `fix.valid` are any non-zero number. Every held fix must pass
/// the core's `check_fix`, valid or not (the FMU refuses to hold a bad fix).
pub fn read(path: &Path) -> Result<Vec<Row>, InputsError> {
    let csv_err = |source| InputsError::Csv {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(|source| InputsError::Open {
        path: path.to_owned(),
        source,
    })?;
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(file);
    let header = r.headers().map_err(csv_err)?;
    let names = if header == fix_columns().as_slice() {
        fix_columns()
    } else if header == columns().as_slice() {
        columns()
    } else {
        return Err(InputsError::Header {
            path: path.to_owned(),
        });
    };
    let with_fix = names.len() == N_FIX_COLUMNS;
    let mut rows = vec![];
    for rec in r.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        if rec.len() != names.len() {
            return Err(InputsError::Columns {
                path: path.to_owned(),
                line,
                expected: names.len(),
                found: rec.len(),
            });
        }
        let mut v = [0.0; N_FIX_COLUMNS];
        for (k, (field, column)) in rec.iter().zip(&names).enumerate() {
            v[k] = field.parse().map_err(|_| InputsError::Number {
                path: path.to_owned(),
                line,
                column,
                value: field.to_owned(),
            })?;
        }
        let sample = Sample {
            t: v[0],
            dt: v[1],
            gyro: [v[2], v[3], v[4]],
            accel: [v[5], v[6], v[7]],
            log_speed: v[8],
            log_valid: v[9] != 0.0,
            log_speed_lateral: 0.0,
            log_lateral_valid: false,
        };
        let (fix, fix_valid) = if with_fix {
            let fix = PositionFix {
                latitude: v[10],
                longitude: v[11],
                sigma: v[12],
            };
            check_fix(&fix).map_err(|source| InputsError::Fix {
                path: path.to_owned(),
                line,
                source,
            })?;
            (fix, v[13] != 0.0)
        } else {
            (FIX_START, false)
        };
        rows.push(Row {
            sample,
            fix,
            fix_valid,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::CsvOut;

    fn file(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("emlog-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    const HEADER: &str =
        "time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,log.speed,log.valid";

    #[test]
    fn the_columns_are_the_filters_inputs_framed_by_time_and_validity() {
        assert_eq!(columns().join(","), HEADER);
    }

    #[test]
    fn samples_round_trip() {
        let s = Sample {
            t: 0.1,
            dt: 0.02,
            gyro: [1e-5, -2e-5, 3.5e-7],
            accel: [0.01, -0.02, -9.80665],
            log_speed: 4.572,
            log_valid: true,
            log_speed_lateral: 0.0,
            log_lateral_valid: false,
        };
        let path = file("round_trip.csv", "");
        let mut out = CsvOut::create(&path, columns()).unwrap();
        for s in [
            s,
            Sample {
                log_valid: false,
                ..s
            },
        ] {
            out.record(record(&s)).unwrap();
        }
        out.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!("{HEADER}\n0.1,0.02,0.00001,")),
            "{text}"
        );
        assert!(text.ends_with(",4.572,0\n"), "{text}");
        let samples: Vec<Sample> = read(&path).unwrap().iter().map(|r| r.sample).collect();
        assert_eq!(
            samples,
            [
                s,
                Sample {
                    log_valid: false,
                    ..s
                }
            ]
        );
        assert!(read(&path)
            .unwrap()
            .iter()
            .all(|r| !r.fix_valid && r.fix == FIX_START));
    }

    #[test]
    fn bad_files_say_where_and_why() {
        let row = "0,0.02,0,0,0,0,0,9.8,1,1";
        let cases = [
            (
                "header.csv",
                "time,dt\n1,2\n".to_owned(),
                "header must be time,dt,imu.gyro_x",
            ),
            (
                "number.csv",
                format!("{HEADER}\n{row}\n0,0.02,0,0,0,0,0,9.8,x,1\n"),
                ":3: bad number \"x\" in column log.speed",
            ),
            (
                "short.csv",
                format!("{HEADER}\n0,0.02,0,0,0,0,0,9.8,1\n"),
                ":2: expected 10 columns, found 9",
            ),
            (
                "long.csv",
                format!("{HEADER}\n{row},3\n"),
                ":2: expected 10 columns, found 11",
            ),
        ];
        for (name, text, want) in cases {
            let e = read(&file(name, &text)).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains(name), "{name}: {e}");
        }
        let padded = format!("{HEADER} \r\n 0 , 0.02,0,0,0,0,0,9.8,1,0\r\n");
        assert_eq!(read(&file("padded.csv", &padded)).unwrap().len(), 1);
        let e = read(Path::new("/nonexistent/inputs.csv")).unwrap_err();
        let e = format!("{:#}", anyhow::Error::from(e));
        assert!(
            e.starts_with("cannot open /nonexistent/inputs.csv: "),
            "{e}"
        );
    }

    #[test]
    fn rows_with_a_fix_round_trip_and_a_bad_fix_is_refused_naming_it() {
        let s = Sample {
            t: 0.0,
            dt: 0.02,
            gyro: [0.0; 3],
            accel: [0.0, 0.0, -9.80665],
            log_speed: 4.5,
            log_valid: true,
            log_speed_lateral: 0.0,
            log_lateral_valid: false,
        };
        let fix = PositionFix {
            latitude: 0.6457718232379019,
            longitude: -2.2165681500327987,
            sigma: 5.0,
        };
        let path = file("fix.csv", "");
        let mut out = CsvOut::create(&path, fix_columns()).unwrap();
        out.record(record_with_fix(&s, &FIX_START, false)).unwrap();
        out.record(record_with_fix(&s, &fix, true)).unwrap();
        out.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!(
                "{HEADER},fix.latitude,fix.longitude,fix.sigma,fix.valid\n"
            )),
            "{text}"
        );
        assert!(
            text.ends_with(",0.6457718232379019,-2.2165681500327987,5,1\n"),
            "{text}"
        );
        let rows = read(&path).unwrap();
        assert_eq!(
            rows,
            [
                Row {
                    sample: s,
                    fix: FIX_START,
                    fix_valid: false
                },
                Row {
                    sample: s,
                    fix,
                    fix_valid: true
                }
            ]
        );
        let head = format!("{HEADER},fix.latitude,fix.longitude,fix.sigma,fix.valid");
        let row = "0,0.02,0,0,0,0,0,9.8,1,1";
        let cases = [
            (
                "fix-short.csv",
                format!("{head}\n{row}\n"),
                ":2: expected 14 columns, found 10",
            ),
            (
                "fix-sigma.csv",
                format!("{head}\n{row},0.6,2.2,0,0\n"),
                ":2: input fix.sigma = 0 must be positive",
            ),
            (
                "fix-lat.csv",
                format!("{head}\n{row},0.6,2.2,5,1\n{row},1.6,2.2,5,1\n"),
                ":3: input fix.latitude = 1.6 is beyond",
            ),
            (
                "fix-header.csv",
                format!("{HEADER},fix.latitude\n{row},0.6\n"),
                "(optionally followed by fix.latitude,fix.longitude,fix.sigma,fix.valid)",
            ),
        ];
        for (name, text, want) in cases {
            let e = read(&file(name, &text)).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains(name), "{name}: {e}");
        }
    }
}
