//! `summarize`: the paper's summary of a run from its time series.
//!
//! summary.json is `{"estimation_percent", "paper", "assumptions"}` in that order, the times in
//! table order and the keys in summary order, pretty-printed with two spaces and ending in a
//! newline (as Python's `json.dumps(..., indent=2)` writes it, so that a summary.json written
//! by Python before stays byte-identical). The assumptions are the given file's text,
//! re-indented: their numbers keep the writer's spelling.

use crate::cli::SummarizeArgs;
use crate::io::write_text;
use crate::summary::{self, AtTimes, Percentages, TABLE_TIMES};
use anyhow::{bail, ensure, Context, Result};
use emlog_ins_core::analysis::summary_keys;
use serde_json::Value;
use std::path::Path;

/// Runs `summarize`.
pub fn run(args: &SummarizeArgs) -> Result<()> {
    let ts = Sigmas::read(&args.timeseries)?;
    let s0 = Sigmas::read(&args.sigma0)?;
    ensure!(
        s0.rows.len() == 1,
        "{}: expected one row (the sigmas at time 0), found {}",
        args.sigma0.display(),
        s0.rows.len()
    );
    let mut ours = AtTimes::new();
    for t in TABLE_TIMES {
        let row = ts
            .nearest(t as f64)
            .with_context(|| args.timeseries.display().to_string())?;
        ours.push((
            t,
            summary::percentages(|k| s0.get(0, k), |k| ts.get(row, k)),
        ));
    }
    let assumptions = match &args.assumptions {
        Some(path) => Some(object_text(path)?),
        None => None,
    };
    let mut entries = vec![
        ("estimation_percent", at_times(&ours)),
        ("paper", at_times(&summary::paper_figures())),
    ];
    if let Some(text) = &assumptions {
        entries.push(("assumptions", indent(text, 1)));
    }
    write_text(&args.out, &(object(entries, 0) + "\n"))?;
    out!("{}", summary::table(&args.title, &ours))?;
    Ok(())
}

/// The `time` column and the `sigma.KEY` columns of every summary key of a CSV.
struct Sigmas {
    keys: Vec<&'static str>,
    /// `time`, then the sigmas in `keys` order.
    rows: Vec<Vec<f64>>,
}

impl Sigmas {
    fn read(path: &Path) -> Result<Self> {
        let file =
            std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(file);
        let header = r
            .headers()
            .with_context(|| format!("cannot read {}", path.display()))?
            .clone();
        ensure!(
            header.get(0) == Some("time"),
            "{}: the first column must be time",
            path.display()
        );
        let keys = summary_keys();
        let mut columns = vec![0];
        for k in &keys {
            let name = format!("sigma.{k}");
            let Some(i) = header.iter().position(|h| h == name) else {
                bail!("{}: no column {name}", path.display());
            };
            columns.push(i);
        }
        let mut rows = Vec::new();
        for record in r.records() {
            let record = record.with_context(|| format!("cannot read {}", path.display()))?;
            let line = record.position().map_or(0, |p| p.line());
            let row = columns
                .iter()
                .map(|&i| {
                    let field = record.get(i).unwrap_or("");
                    field.parse::<f64>().with_context(|| {
                        format!(
                            "{}:{line}: bad number {field:?} in column {}",
                            path.display(),
                            &header[i]
                        )
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            rows.push(row);
        }
        Ok(Sigmas { keys, rows })
    }

    /// The sigma of a summary key in a row.
    fn get(&self, row: usize, key: &str) -> f64 {
        let i = self
            .keys
            .iter()
            .position(|k| *k == key)
            .expect("summary key");
        self.rows[row][1 + i]
    }

    /// The row whose time is nearest `t` (the first of equals); an error if `t` is beyond the
    /// rows' times by more than their largest sampling interval.
    fn nearest(&self, t: f64) -> Result<usize> {
        let times: Vec<f64> = self.rows.iter().map(|r| r[0]).collect();
        let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
            bail!("no rows");
        };
        let interval = times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        ensure!(
            first - interval <= t && t <= last + interval,
            "the time series covers {first}..{last} s, not t = {t} s (the table needs {TABLE_TIMES:?} s)"
        );
        let row = (0..times.len())
            .min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()))
            .expect("rows");
        Ok(row)
    }
}

/// A JSON object's text from a file, trimmed; an error if it is not a JSON object.
fn object_text(path: &Path) -> Result<String> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let value: Value =
        serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
    ensure!(value.is_object(), "{}: not a JSON object", path.display());
    Ok(text.trim().to_owned())
}

/// JSON text moved `depth` levels (two spaces each) to the right, the first line excepted.
/// A JSON string holds no raw line break, so only whitespace between tokens changes.
fn indent(text: &str, depth: usize) -> String {
    text.replace('\n', &format!("\n{}", "  ".repeat(depth)))
}

/// Percentages at times, as the JSON text of an object of objects at `depth`.
fn at_times(at: &AtTimes) -> String {
    let inner = |m: &Percentages| {
        object(
            m.iter()
                .map(|&(k, p)| (k, serde_json::to_string(&p).expect("a number"))),
            2,
        )
    };
    object(at.iter().map(|(t, m)| (t.to_string(), inner(m))), 1)
}

/// An object of JSON texts, in order, pretty-printed at `depth`.
fn object<K: AsRef<str>>(entries: impl IntoIterator<Item = (K, String)>, depth: usize) -> String {
    let pad = "  ".repeat(depth);
    let members: Vec<String> = entries
        .into_iter()
        .map(|(k, v)| {
            let key = serde_json::to_string(k.as_ref()).expect("a string");
            format!("{pad}  {key}: {v}")
        })
        .collect();
    if members.is_empty() {
        "{}".to_owned()
    } else {
        format!("{{\n{}\n{pad}}}", members.join(",\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_keep_their_order_and_nest() {
        let inner = object([("b", "1.5".to_owned()), ("a", "[]".to_owned())], 1);
        let text = object([("z", inner), ("e", object(Vec::<(&str, _)>::new(), 1))], 0);
        assert_eq!(
            text,
            "{\n  \"z\": {\n    \"b\": 1.5,\n    \"a\": []\n  },\n  \"e\": {}\n}"
        );
        assert_eq!(indent("{\n  \"x\": 1\n}", 1), "{\n    \"x\": 1\n  }");
    }
}
