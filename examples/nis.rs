use emlog_ins::analysis::*;
use emlog_ins::config::*;
use emlog_ins::sim::SensorSim;
use emlog_ins::Filter;
fn main() {
    let cfg = Config::default();
    let (mut s, mut n) = (0.0, 0);
    let (mut se, mut sn) = (0.0,0.0);
    for i in 0..30 {
        let sc = draw_scenario(&cfg, run_seed(5, i), 1500.0);
        let mut f = Filter::new(&sc.filter_cfg).unwrap();
        let mut last = 0;
        for smp in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed).take(75000) {
            f.step(smp.dt, &smp.gyro, &smp.accel, smp.log_speed, true).unwrap();
            let k = f.solution().kf;
            if k.updates != last { last = k.updates; if smp.t > 300.0 { s += k.nis; n += 1; 
              let h = f.solution().nav.heading; let (c, sn_) = (h.cos(), h.sin());
              // body-frame innovation components
              let zf = c*k.innovation_north + sn_*k.innovation_east; let zl = -sn_*k.innovation_north + c*k.innovation_east;
              se += zf*zf; sn += zl*zl; } }
        }
    }
    println!("mean NIS after 300 s: {:.3} over {n}; rms innov fwd {:.3} lat {:.3}", s / n as f64, (se/n as f64).sqrt(), (sn/n as f64).sqrt());
}
