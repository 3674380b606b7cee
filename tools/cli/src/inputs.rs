//! The inputs CSV: one simulated or recorded sample per row, `time` (the start of the row's
//! step), `dt`, then columns named after the filter's inputs (the core's table of inputs,
//! [`INPUTS`], the FMU's input variables of the same names; a Boolean as 0 or 1). The IMU's
//! six inputs are required; any other input may be left out and keeps its start value (no
//! log: `log.valid` 0; no fix: `fix.valid` 0; a single-axis log). [`columns`] (every input
//! but the fix's) and [`fix_columns`] (every input) are what `simulate` writes. A held fix is
//! applied once, at the end of the first row's step in which it is valid with values
//! different from the last fix applied ([`emlog_ins_core::fix_input`]).

use crate::io::plain;
use emlog_ins_core::aiding::PositionFix;
use emlog_ins_core::filter::{check_fix, InputError};
use emlog_ins_core::fix_input::fix_values;
use emlog_ins_core::inputs::{
    Input, InputSource, InputSpec, InputValues, FIX_INPUTS, IMU_INPUTS, INPUTS,
};
use emlog_ins_core::sim::Sample;
use std::path::{Path, PathBuf};

/// The sources a file without a position fix carries: every one but the fix.
const SOURCES: [InputSource; 3] = [InputSource::Imu, InputSource::Log, InputSource::LogLateral];

/// The inputs a file carries, in table order: those of [`SOURCES`], and the fix's with one.
fn carried(with_fix: bool) -> impl Iterator<Item = &'static InputSpec> {
    INPUTS
        .iter()
        .filter(move |i| SOURCES.contains(&i.source) || (with_fix && i.source == InputSource::Fix))
}

/// The column names without a position fix: `time`, `dt`, then every input but the fix's,
/// in table order.
pub fn columns() -> Vec<&'static str> {
    ["time", "dt"]
        .into_iter()
        .chain(carried(false).map(|i| i.name))
        .collect()
}

/// The column names with a held position fix: `time`, `dt`, every input in table order.
pub fn fix_columns() -> Vec<&'static str> {
    ["time", "dt"]
        .into_iter()
        .chain(carried(true).map(|i| i.name))
        .collect()
}

/// One row: the start and length of its step, and every input held over it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Start of the step \[s\].
    pub t: f64,
    /// Step length \[s\].
    pub dt: f64,
    /// The inputs (those without a column at their start values).
    pub values: InputValues,
}

/// A simulated sample's inputs, with the held position fix (`None`: the fix inputs at their
/// start values).
pub fn sample_values(s: &Sample, fix: Option<(&PositionFix, bool)>) -> InputValues {
    let mut v = InputValues::default();
    for (i, x) in IMU_INPUTS.iter().zip(s.gyro.iter().chain(&s.accel)) {
        v.set(*i, *x);
    }
    v.set(Input::LogSpeed, s.log_speed);
    v.set_flag(Input::LogValid, s.log_valid);
    v.set(Input::LogSpeedLateral, s.log_speed_lateral);
    v.set_flag(Input::LogLateralValid, s.log_lateral_valid);
    if let Some((fix, valid)) = fix {
        for (i, x) in FIX_INPUTS.iter().zip(fix_values(fix)) {
            v.set(*i, x);
        }
        v.set_flag(Input::FixValid, valid);
    }
    v
}

/// The fields of a row, in [`columns`] order (with `with_fix`, [`fix_columns`] order): a
/// Boolean as 0 or 1.
pub fn record(t: f64, dt: f64, values: &InputValues, with_fix: bool) -> Vec<String> {
    [plain(t), plain(dt)]
        .into_iter()
        .chain(carried(with_fix).map(|i| {
            if i.is_boolean() {
                (values.flag(i.id) as u8).to_string()
            } else {
                plain(values.get(i.id))
            }
        }))
        .collect()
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
    /// The header is not `time,dt` and input names.
    #[error(
        "{}: header must be time,dt followed by input names, each once, the IMU's required: {why} (inputs: {})",
        path.display(),
        INPUTS.map(|i| i.name).join(",")
    )]
    Header { path: PathBuf, why: String },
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
        column: String,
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

/// The inputs of a header after `time,dt`, or why it is not one.
fn header_inputs(header: &csv::StringRecord) -> Result<Vec<Input>, String> {
    let names: Vec<&str> = header.iter().collect();
    if names.len() < 2 || names[..2] != ["time", "dt"] {
        return Err("it does not start with time,dt".to_owned());
    }
    let mut inputs: Vec<Input> = vec![];
    for name in &names[2..] {
        let input = Input::from_name(name).ok_or_else(|| format!("{name} is not an input"))?;
        if inputs.contains(&input) {
            return Err(format!("{name} twice"));
        }
        inputs.push(input);
    }
    if let Some(missing) = IMU_INPUTS.iter().find(|i| !inputs.contains(i)) {
        return Err(format!("no column {}", missing.name()));
    }
    Ok(inputs)
}

/// Reads an inputs CSV (fields may be padded with blanks; a Boolean is any non-zero number).
/// Every held fix must pass the core's `check_fix`, valid or not (the FMU refuses to hold a
/// bad fix).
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
    let header = r.headers().map_err(csv_err)?.clone();
    let inputs = header_inputs(&header).map_err(|why| InputsError::Header {
        path: path.to_owned(),
        why,
    })?;
    let with_fix = inputs.iter().any(|i| i.spec().source == InputSource::Fix);
    let mut rows = vec![];
    for rec in r.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        if rec.len() != header.len() {
            return Err(InputsError::Columns {
                path: path.to_owned(),
                line,
                expected: header.len(),
                found: rec.len(),
            });
        }
        let number = |k: usize| -> Result<f64, InputsError> {
            rec[k].parse().map_err(|_| InputsError::Number {
                path: path.to_owned(),
                line,
                column: header[k].to_owned(),
                value: rec[k].to_owned(),
            })
        };
        let (t, dt) = (number(0)?, number(1)?);
        let mut values = InputValues::default();
        for (k, input) in inputs.iter().enumerate() {
            let v = number(k + 2)?;
            if input.spec().is_boolean() {
                values.set_flag(*input, v != 0.0);
            } else {
                values.set(*input, v);
            }
        }
        if with_fix {
            check_fix(&values.fix()).map_err(|source| InputsError::Fix {
                path: path.to_owned(),
                line,
                source,
            })?;
        }
        rows.push(Row { t, dt, values });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::CsvOut;
    use emlog_ins_core::inputs::{FIX_INPUTS, FIX_START};

    /// The row a sample without a fix reads back as.
    fn row_of(s: &Sample) -> Row {
        Row {
            t: s.t,
            dt: s.dt,
            values: sample_values(s, None),
        }
    }

    fn file(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("emlog-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    const HEADER: &str =
        "time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,log.speed,log.valid";

    /// What `simulate` writes without a fix: [`HEADER`] and the lateral log's inputs.
    const WRITTEN: &str = concat!(
        "time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,",
        "log.speed,log.valid,log.speed_lateral,log.lateral_valid"
    );

    #[test]
    fn the_columns_are_the_filters_inputs_framed_by_time_and_validity() {
        assert_eq!(columns().join(","), WRITTEN);
        assert!(WRITTEN.starts_with(HEADER));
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
            out.record(record(s.t, s.dt, &sample_values(&s, None), false))
                .unwrap();
        }
        out.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!("{WRITTEN}\n0.1,0.02,0.00001,")),
            "{text}"
        );
        assert!(text.ends_with(",4.572,0,0,0\n"), "{text}");
        let rows = read(&path).unwrap();
        assert_eq!(
            rows,
            [
                row_of(&s),
                row_of(&Sample {
                    log_valid: false,
                    ..s
                })
            ]
        );
        assert!(rows
            .iter()
            .all(|r| !r.values.flag(Input::FixValid) && r.values.fix() == FIX_START));
    }

    #[test]
    fn bad_files_say_where_and_why() {
        let row = "0,0.02,0,0,0,0,0,9.8,1,1";
        let cases = [
            (
                "header.csv",
                "time,dt\n1,2\n".to_owned(),
                "header must be time,dt followed by input names, each once, the IMU's required: no column imu.gyro_x",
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
        for held in [(&FIX_START, false), (&fix, true)] {
            let values = sample_values(&s, Some(held));
            out.record(record(s.t, s.dt, &values, true)).unwrap();
        }
        out.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!(
                "{HEADER},fix.latitude,fix.longitude,fix.sigma,fix.valid,log.speed_lateral,log.lateral_valid\n"
            )),
            "{text}"
        );
        assert!(
            text.ends_with(",0.6457718232379019,-2.2165681500327987,5,1,0,0\n"),
            "{text}"
        );
        let rows = read(&path).unwrap();
        let mut with_fix = row_of(&s);
        for (i, x) in FIX_INPUTS.iter().zip(fix_values(&fix)) {
            with_fix.values.set(*i, x);
        }
        with_fix.values.set_flag(Input::FixValid, true);
        assert_eq!(rows, [row_of(&s), with_fix]);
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
                format!("{HEADER},fix.latitude,fix.latitude\n{row},0.6,0.6\n"),
                "fix.latitude twice",
            ),
        ];
        for (name, text, want) in cases {
            let e = read(&file(name, &text)).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains(name), "{name}: {e}");
        }
    }
}
