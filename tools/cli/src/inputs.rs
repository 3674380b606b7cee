//! The inputs CSV: one simulated or recorded sample per row, `time`, `dt`, the filter's real
//! inputs ([`INPUT_NAMES`]) and `log.valid` (0 or 1).

use crate::io::plain;
use emlog_ins_core::filter::INPUT_NAMES;
use emlog_ins_core::sim::Sample;
use std::path::{Path, PathBuf};

/// Number of columns.
pub const N_COLUMNS: usize = INPUT_NAMES.len() + 3;

/// The column names: `time`, `dt`, [`INPUT_NAMES`], `log.valid`.
pub fn columns() -> Vec<&'static str> {
    let mut c = vec!["time", "dt"];
    c.extend(INPUT_NAMES);
    c.push("log.valid");
    c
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
    /// The header is not [`columns`].
    #[error("{}: header must be {}", path.display(), columns().join(","))]
    Header { path: PathBuf },
    /// A row has the wrong number of fields.
    #[error("{}:{line}: expected {N_COLUMNS} columns, found {found}", path.display())]
    Columns {
        path: PathBuf,
        line: u64,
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
}

/// Reads an inputs CSV ([`columns`]; fields may be padded with blanks); a sample's
/// `log.valid` is any non-zero number.
pub fn read(path: &Path) -> Result<Vec<Sample>, InputsError> {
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
    let names = columns();
    if r.headers().map_err(csv_err)? != names.as_slice() {
        return Err(InputsError::Header {
            path: path.to_owned(),
        });
    }
    let mut samples = vec![];
    for rec in r.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        if rec.len() != N_COLUMNS {
            return Err(InputsError::Columns {
                path: path.to_owned(),
                line,
                found: rec.len(),
            });
        }
        let mut v = [0.0; N_COLUMNS];
        for (k, (field, column)) in rec.iter().zip(&names).enumerate() {
            v[k] = field.parse().map_err(|_| InputsError::Number {
                path: path.to_owned(),
                line,
                column,
                value: field.to_owned(),
            })?;
        }
        samples.push(Sample {
            t: v[0],
            dt: v[1],
            gyro: [v[2], v[3], v[4]],
            accel: [v[5], v[6], v[7]],
            log_speed: v[8],
            log_valid: v[9] != 0.0,
        });
    }
    Ok(samples)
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
        assert_eq!(
            read(&path).unwrap(),
            [
                s,
                Sample {
                    log_valid: false,
                    ..s
                }
            ]
        );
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
}
