use emlog_ins::analysis::*;
use emlog_ins::config::*;
fn main() {
    let mut cfg = Config::default();
    if std::env::args().nth(1).as_deref() == Some("printed") {
        cfg.quaternion_block = QuaternionBlock::AsPrinted;
    }
    let t = std::time::Instant::now();
    let rec = covariance_analysis(&cfg, 1500.0, 1.0).unwrap();
    eprintln!("elapsed {:?}", t.elapsed());
    let s0 = rec[0].sigma;
    for t in [500.0, 1200.0] {
        let r = record_at(&rec, t);
        print!("t={t}: ");
        for k in SUMMARY_KEYS {
            print!(
                "{k}={:.1} ",
                estimation_percent(
                    sigma_by_key(&s0, k).unwrap(),
                    sigma_by_key(&r.sigma, k).unwrap()
                )
            );
        }
        println!();
    }
}
