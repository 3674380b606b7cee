//! The strapdown mechanization against exact trajectories.

use emlog_ins_core::analysis::paper_truth;
use emlog_ins_core::attitude::euler_from_quat;
use emlog_ins_core::config::Config;
use emlog_ins_core::earth::{self, wrap_pi};
use emlog_ins_core::sim::rng::Rng;
use emlog_ins_core::sim::{KnotSeries, SensorErrors, SensorSim, TrajectorySpec, Truth};
use emlog_ins_core::strapdown::{self, NavState};
use emlog_ins_core::units::{ARCSEC, DEG, G0};
use nalgebra::Vector3;

/// Runs the bare mechanization on the truth's samples; returns (max horizontal position
/// error [m], max attitude error [rad], north velocity error per sample).
fn run(
    truth: &Truth,
    errors: SensorErrors,
    rate: f64,
    duration: f64,
) -> (f64, f64, Vec<(f64, f64)>) {
    let t0 = truth.state(0.0);
    let mut nav = NavState {
        lat: t0.lat,
        lon: t0.lon,
        h: t0.h,
        v_n: t0.v_n,
        q_bn: t0.q_bn,
    };
    let n = (duration * rate).round() as usize;
    let (mut max_pos, mut max_att) = (0.0f64, 0.0f64);
    let mut vn_err = Vec::with_capacity(n);
    for (k, s) in SensorSim::new(truth, errors, rate, 0).take(n).enumerate() {
        strapdown::step(
            &mut nav,
            s.dt,
            &Vector3::from(s.gyro),
            &Vector3::from(s.accel),
        );
        let t = (k + 1) as f64 / rate;
        let tr = truth.state(t);
        let dn = (nav.lat - tr.lat) * earth::meridian_radius(tr.lat);
        let de = wrap_pi(nav.lon - tr.lon) * earth::transverse_radius(tr.lat) * tr.lat.cos();
        max_pos = max_pos.max(dn.hypot(de));
        let e = euler_from_quat(&nav.q_bn) - tr.euler;
        let e = Vector3::new(wrap_pi(e[0]), wrap_pi(e[1]), wrap_pi(e[2]));
        max_att = max_att.max(e.amax());
        vn_err.push((t, nav.v_n[0] - tr.v_n[0]));
    }
    (max_pos, max_att, vn_err)
}

#[test]
fn ideal_sensors_on_the_paper_trajectory_stay_within_a_metre_and_an_arcsecond() {
    let (truth, _) = paper_truth(&Config::default(), 1500.0);
    let (pos, att, _) = run(&truth, SensorErrors::default(), 50.0, 1500.0);
    assert!(pos < 1.0, "position error {pos} m");
    assert!(att < ARCSEC, "attitude error {} arcsec", att / ARCSEC);
}

#[test]
fn ideal_sensors_with_current_and_sideslip_stay_within_a_metre_and_an_arcsecond() {
    let spec = TrajectorySpec::paper(&Config::default(), 1500.0).with_disturbances(
        &mut Rng::new(4),
        0.6,
        20_000.0,
        30.0,
        0.3,
        3.0,
    );
    let (pos, att, _) = run(&Truth::new(spec), SensorErrors::default(), 50.0, 1500.0);
    assert!(pos < 1.0, "position error {pos} m");
    assert!(att < ARCSEC, "attitude error {} arcsec", att / ARCSEC);
}

fn stationary(duration: f64) -> Truth {
    Truth::new(TrajectorySpec {
        lat0: 37.0 * DEG,
        lon0: 127.0 * DEG,
        h: 0.0,
        heading0: 0.0,
        speed: 0.0,
        turns: vec![],
        current_north: KnotSeries::zero(),
        current_east: KnotSeries::zero(),
        sideslip: KnotSeries::zero(),
        duration,
    })
}

#[test]
fn ideal_sensors_at_rest_drift_less_than_a_metre_in_an_hour() {
    let (pos, _, _) = run(&stationary(3600.0), SensorErrors::default(), 50.0, 3600.0);
    assert!(pos < 1.0, "drift {pos} m");
}

#[test]
fn north_accelerometer_bias_oscillates_with_the_schuler_period() {
    let duration = 3.0 * 3600.0;
    let errors = SensorErrors {
        accel_bias: Vector3::new(1e-4 * G0, 0.0, 0.0),
        ..SensorErrors::default()
    };
    let (_, _, vn) = run(&stationary(duration), errors, 10.0, duration);
    // Zero crossings of the north velocity error are half a Schuler period apart.
    let mut crossings = vec![];
    for w in vn.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        if a != 0.0 && a.signum() != b.signum() {
            crossings.push(t0 + (t1 - t0) * a / (a - b));
        }
    }
    assert!(crossings.len() >= 3, "{crossings:?}");
    let half_periods: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    let period_min = 2.0 * half_periods.iter().sum::<f64>() / half_periods.len() as f64 / 60.0;
    assert!(
        (period_min - 84.4).abs() <= 0.01 * 84.4,
        "Schuler period {period_min} min"
    );
    // And the amplitude is the one of a Schuler loop: max |δV_N| = b/ω_s.
    let omega_s = (earth::gravity(37.0 * DEG, 0.0)
        / (earth::meridian_radius(37.0 * DEG) * earth::transverse_radius(37.0 * DEG)).sqrt())
    .sqrt();
    let peak = vn.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    assert!(
        (peak / (1e-4 * G0 / omega_s) - 1.0).abs() < 0.02,
        "peak {peak}"
    );
}
