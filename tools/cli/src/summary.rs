//! The paper's summary, shared by `paper` (the covariance analysis) and `summarize` (a run's
//! time series): the estimation percentages at the times of the paper's table, the paper's own
//! figures, and the table of both.

use emlog_ins_core::analysis::{estimation_percent, summary_keys, PAPER_PERCENT};
use std::fmt::Write as _;

/// The times of the paper's table \[s\].
pub const TABLE_TIMES: [u32; 2] = [500, 1200];

/// The table's title after the rule, by default: `paper`'s scenario.
pub const DEFAULT_TITLE: &str = "the paper's scenario";

/// Percentages at one time, by summary key.
pub type Percentages = Vec<(&'static str, f64)>;

/// Percentages at each of [`TABLE_TIMES`], in its order.
pub type AtTimes = Vec<(u32, Percentages)>;

/// `100·(1 − σ(t)/σ(0))` rounded to 0.001 of every summary key, in [`summary_keys`] order,
/// from σ(0) and σ(t) by key.
pub fn percentages(sigma0: impl Fn(&str) -> f64, sigma_t: impl Fn(&str) -> f64) -> Percentages {
    summary_keys()
        .into_iter()
        .map(|k| (k, round3(estimation_percent(sigma0(k), sigma_t(k)))))
        .collect()
}

/// The paper's figures at each of [`TABLE_TIMES`], in [`PAPER_PERCENT`] order.
pub fn paper_figures() -> AtTimes {
    TABLE_TIMES
        .iter()
        .map(|&t| {
            let m = PAPER_PERCENT
                .iter()
                .filter(|&&(_, tt, _)| tt == t)
                .map(|&(k, _, p)| (k, p))
                .collect();
            (t, m)
        })
        .collect()
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The table of ours next to the paper's numbers: the rule and `title`, a header, one line per
/// summary key (`-` where there is no number).
pub fn table(title: &str, ours: &AtTimes) -> String {
    let paper = paper_figures();
    let cell = |src: &AtTimes, t: u32, k: &str| {
        src.iter()
            .filter(|(tt, _)| *tt == t)
            .flat_map(|(_, m)| m)
            .find(|(kk, _)| *kk == k)
            .map_or("-".to_owned(), |(_, v)| format!("{v:.1}"))
    };
    let mut s = String::new();
    let _ = writeln!(s, "Estimation 100*(1 - sigma(t)/sigma(0)) [%], {title}");
    let _ = write!(s, "{:<18}", "quantity");
    for t in TABLE_TIMES {
        let _ = write!(
            s,
            " {:>10} {:>10}",
            format!("paper {t}"),
            format!("ours {t}")
        );
    }
    s.push('\n');
    for k in summary_keys() {
        let _ = write!(s, "{k:<18}");
        for t in TABLE_TIMES {
            let _ = write!(s, " {:>10} {:>10}", cell(&paper, t, k), cell(ours, t, k));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figures_and_the_table_cover_every_key_and_time() {
        let figures = paper_figures();
        assert_eq!(figures.len(), TABLE_TIMES.len());
        assert_eq!(
            figures.iter().map(|(_, m)| m.len()).sum::<usize>(),
            PAPER_PERCENT.len()
        );
        let ours: AtTimes = TABLE_TIMES
            .iter()
            .map(|&t| (t, percentages(|_| 2.0, |_| 1.0 / 3.0)))
            .collect();
        assert_eq!(ours[0].1[0].1, 83.333);
        let text = table("a title", &ours);
        assert!(text.starts_with("Estimation 100*(1 - sigma(t)/sigma(0)) [%], a title\n"));
        assert_eq!(text.lines().count(), 2 + summary_keys().len());
        assert!(text.contains("\ngyro_bias_z              10.0       83.3       50.0       83.3\n"));
    }
}
