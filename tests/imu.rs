//! The IMU's installation: its mounting (inputs in the IMU's case axes).

use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::sim::SensorSim;
use emlog_ins_core::solution::OUTPUTS;
use emlog_ins_core::units::DEG;
use emlog_ins_core::Filter;

/// The paper's scenario simulated in the axes of an IMU mounted at roll 1°, pitch −2°, yaw 90°
/// relative to the body, run by a filter told that mounting, gives the solution of the
/// unrotated scenario run without one: every output within 1e-12 relative (largest difference
/// over the run divided by the output's largest magnitude, as in `tests/optimised.rs`): the
/// rotation into the case axes and back rounds the samples by an ulp, no more.
#[test]
fn a_mounted_imu_gives_the_solution_of_the_unrotated_scenario() {
    let sc = draw_scenario(&Config::default(), 8, 1510.0);
    let mut mounted_cfg = sc.filter_cfg;
    mounted_cfg.imu_mount_roll = 1.0 * DEG;
    mounted_cfg.imu_mount_pitch = -2.0 * DEG;
    mounted_cfg.imu_mount_yaw = 90.0 * DEG;
    let c_cb = mounted_cfg.imu_mounting().unwrap();
    assert!(sc.filter_cfg.imu_mounting().is_none());
    let mut body = Filter::new(&sc.filter_cfg).unwrap();
    let mut case = Filter::new(&mounted_cfg).unwrap();
    let mut max_diff = vec![0.0f64; OUTPUTS.len()];
    let mut max_abs = vec![0.0f64; OUTPUTS.len()];
    for (n, s) in SensorSim::new(&sc.truth, sc.errors, 50.0, sc.noise_seed)
        .take(75_000)
        .enumerate()
    {
        let c = s.in_case_axes(&c_cb);
        // The case axes really are others: gravity (body z) leans by the mounting's tilt of
        // about √5° (within the turns' centripetal acceleration and the biases).
        let tilt = (c.accel[0].hypot(c.accel[1]) / c.accel[2].abs()).atan();
        assert!(
            (tilt - 5f64.sqrt() * DEG).abs() < 0.6 * DEG,
            "{}",
            tilt / DEG
        );
        body.step(s.dt, &s.gyro, &s.accel, s.log_speed, s.log_valid)
            .unwrap();
        case.step(c.dt, &c.gyro, &c.accel, c.log_speed, c.log_valid)
            .unwrap();
        if n % 10 == 9 {
            let (a, b) = (body.solution(), case.solution());
            for (k, o) in OUTPUTS.iter().enumerate() {
                let (x, y) = ((o.get)(&a), (o.get)(&b));
                max_diff[k] = max_diff[k].max((x - y).abs());
                max_abs[k] = max_abs[k].max(x.abs()).max(y.abs());
            }
        }
    }
    let mut worst = (0.0f64, "");
    for (k, o) in OUTPUTS.iter().enumerate() {
        let rel = if max_abs[k] > 0.0 {
            max_diff[k] / max_abs[k]
        } else {
            0.0
        };
        if rel > worst.0 {
            worst = (rel, o.name);
        }
        assert!(rel <= 1e-12, "{}: relative difference {rel:e}", o.name);
    }
    eprintln!(
        "mounted (1°, −2°, 90°) against unrotated: largest relative difference {:.2e} ({}), bound 1e-12",
        worst.0, worst.1
    );
    assert_eq!(body.solution().kf.updates, case.solution().kf.updates);
    assert_eq!(body.solution().kf.updates, 500);
}
