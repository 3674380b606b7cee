use emlog_ins::analysis::*;
use emlog_ins::config::*;
use emlog_ins::sim::*;
use emlog_ins::strapdown::*;
use emlog_ins::rng::Rng;
use nalgebra::Vector3;
fn main() {
    let cfg = Config::default();
    let dist = std::env::args().nth(1).is_some();
    let mut spec = TrajectorySpec::paper(&cfg, 1500.0);
    if dist { spec = spec.with_disturbances(&mut Rng::new(3), 0.6, 20000.0, 30.0, 0.3, 3.0); }
    let truth = Truth::new(spec);
    let t0 = truth.state(0.0);
    let mut nav = NavState { lat: t0.lat, lon: t0.lon, h: t0.h, v_n: t0.v_n, q_bn: t0.q_bn };
    let rate = 50.0;
    let mut maxv: f64 = 0.0;
    for (k, s) in SensorSim::new(&truth, SensorErrors::default(), rate, 0).take(75000).enumerate() {
        step(&mut nav, s.dt, &Vector3::from(s.gyro), &Vector3::from(s.accel));
        let tr = truth.state((k + 1) as f64 / rate);
        maxv = maxv.max((nav.v_n - tr.v_n).norm());
    }
    let tr = truth.state(1500.0);
    let rn = emlog_ins::earth::meridian_radius(tr.lat);
    let dn = (nav.lat - tr.lat) * rn;
    let de = (nav.lon - tr.lon) * emlog_ins::earth::transverse_radius(tr.lat) * tr.lat.cos();
    let qe = emlog_ins::attitude::euler_from_quat(&nav.q_bn) - tr.euler;
    println!("pos err N {dn:.4} E {de:.4} m; max vel err {maxv:.2e}; att err {:.3e} {:.3e} {:.3e} arcsec", qe[0]/emlog_ins::units::ARCSEC, qe[1]/emlog_ins::units::ARCSEC, qe[2]/emlog_ins::units::ARCSEC);
}
