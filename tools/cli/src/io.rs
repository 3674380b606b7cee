//! Files: output directories, JSON documents, CSV writers and the parameters JSON.
//!
//! Numbers in the CSV files are written with two formats of `f64`, so that files stay
//! byte-identical across versions: [`plain`] (`{}`, the shortest string that reads back to
//! the same number) and [`sci`] (`{:e}`).

use anyhow::{bail, Context, Result};
use emlog_ins_core::config::{Config, ParamType, PARAMETERS};
use emlog_ins_core::sim::manoeuvre::{Manoeuvre, TRAJECTORY_PARAMETERS};
use serde_json::{json, Map, Value};
use std::fs;
use std::path::{Path, PathBuf};

/// `{}` of a number.
pub fn plain(x: f64) -> String {
    format!("{x}")
}

/// `{:e}` of a number.
pub fn sci(x: f64) -> String {
    format!("{x:e}")
}

/// Creates the output directory `dir` (and its parents).
pub fn out_dir(dir: &Path) -> Result<PathBuf> {
    fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Ok(dir.to_owned())
}

/// Writes a text file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// Writes a JSON document, pretty-printed.
pub fn write_json(path: &Path, value: &Value) -> Result<()> {
    write_text(path, &serde_json::to_string_pretty(value)?)
}

/// A CSV file being written: a header, then records of formatted fields.
pub struct CsvOut {
    path: PathBuf,
    w: csv::Writer<fs::File>,
}

impl CsvOut {
    /// Creates `path` and writes the header.
    pub fn create<I>(path: &Path, header: I) -> Result<Self>
    where
        I: IntoIterator,
        I::Item: AsRef<[u8]>,
    {
        let file =
            fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut out = CsvOut {
            path: path.to_owned(),
            w: csv::Writer::from_writer(file),
        };
        out.record(header)?;
        Ok(out)
    }

    /// Writes one record.
    pub fn record<I>(&mut self, fields: I) -> Result<()>
    where
        I: IntoIterator,
        I::Item: AsRef<[u8]>,
    {
        self.w
            .write_record(fields)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("cannot write {}", self.path.display()))
    }
}

/// The parameters of a configuration as a JSON object, by name, SI.
pub fn params_json(cfg: &Config) -> Value {
    let mut m = Map::new();
    for p in PARAMETERS {
        let v = (p.get)(cfg);
        // An Integer parameter as a JSON integer (exact: it holds an i32), a Boolean one as
        // a JSON Boolean.
        let v = match p.ty {
            ParamType::Integer => json!(v as i64),
            ParamType::Boolean => json!(v != 0.0),
            ParamType::Real => json!(v),
        };
        m.insert(p.name.to_owned(), v);
    }
    Value::Object(m)
}

/// The trajectory parameters of a manoeuvre as a JSON object, by name, SI; `None` for the
/// paper's (so that the files of a default run stay as they were).
pub fn trajectory_json(m: &Manoeuvre) -> Option<Value> {
    (*m != Manoeuvre::default()).then(|| {
        Value::Object(
            TRAJECTORY_PARAMETERS
                .iter()
                .map(|p| (p.name.to_owned(), json!((p.get)(m))))
                .collect(),
        )
    })
}

/// Reads a configuration from a JSON file: an object of parameters, or a scenario.json with
/// a "parameters" object. Unknown names are an error.
pub fn read_params(path: &Path) -> Result<Config> {
    let text =
        fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let v: Value = serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
    let Some(obj) = v.get("parameters").unwrap_or(&v).as_object() else {
        bail!("{}: parameters must be a JSON object", path.display());
    };
    let mut cfg = Config::default();
    for (k, val) in obj {
        // A Boolean parameter as a JSON Boolean (as written) or a number 0 or 1.
        let Some(x) = val
            .as_f64()
            .or(val.as_bool().map(|b| f64::from(u8::from(b))))
        else {
            bail!("{}: parameter {k} is not a number", path.display());
        };
        cfg.set(k, x)?;
    }
    cfg.validate()
        .with_context(|| format!("{}", path.display()))?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_through_json() {
        let dir = std::env::temp_dir().join(format!("emlog-io-{}", std::process::id()));
        out_dir(&dir).unwrap();
        let mut cfg = Config::default();
        cfg.set("noise.log", 0.25).unwrap();
        cfg.set("init.heading_unknown", 1.0).unwrap();
        let path = dir.join("params.json");
        write_json(&path, &json!({ "parameters": params_json(&cfg) })).unwrap();
        assert_eq!(read_params(&path).unwrap(), cfg);
        write_text(&path, r#"{"nope": 1}"#).unwrap();
        let e = read_params(&path).unwrap_err().to_string();
        assert!(e.contains("nope"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn number_formats_are_the_files_formats() {
        assert_eq!(plain(0.1), "0.1");
        assert_eq!(plain(60.0), "60");
        assert_eq!(sci(0.0), "0e0");
        assert_eq!(sci(0.3048), "3.048e-1");
        assert_eq!(sci(f64::NAN), "NaN");
    }
}
