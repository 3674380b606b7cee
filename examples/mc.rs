use emlog_ins::analysis::*;
use emlog_ins::config::*;
fn main() {
    let runs: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(20);
    let mut cfg = Config::default(); for a in std::env::args().skip(2) { let (k,v)=a.split_once("=").unwrap(); cfg.set(k, v.parse().unwrap()).unwrap(); }
    let t = std::time::Instant::now();
    let res = monte_carlo(&cfg, &McSettings { runs, seed: std::env::var("SEED").ok().map_or(1, |v| v.parse().unwrap()), duration: 1500.0, record_every: 10.0, threads: 2 }).unwrap();
    eprintln!("elapsed {:?}", t.elapsed());
    let c = consistency(&res, 600.0, &[600.0, 900.0, 1200.0, 1500.0]);
    println!("{:?}", c.rms_normalized);
    println!("{:?}", c.rms_normalized_component);
    println!("nees {:?} band {:?}", c.nees, c.nees_band_3dof);
}
