//! Every block of F and H against central finite differences of the nonlinear model, at
//! points of the paper's trajectory (straight, inside each turn, after the turns) and at a
//! point with lateral specific force, sideslip and non-zero log-error estimates.

use emlog_ins_core::aiding::{log_measurement, LogEstimates};
use emlog_ins_core::analysis::paper_truth;
use emlog_ins_core::attitude::{dcm, Quat};
use emlog_ins_core::config::{Config, QuaternionBlock};
use emlog_ins_core::earth::{meridian_radius, transverse_radius};
use emlog_ins_core::error_model::{system_matrix, Nominal};
use emlog_ins_core::state::*;
use emlog_ins_core::strapdown::derivatives;
use nalgebra::{SVector, Vector2, Vector3};

type X = SVector<f64, N>;

/// The rows of F with dynamics, in the order [`ins_rates`] returns them.
const DYNAMIC: [usize; 8] = [VN, VE, Q0, Q1, Q2, Q3, PN, PE];

/// The nonlinear INS derivative, as a function of the error state `x` added to the nominal
/// (velocity, quaternion and position: computed = true + error, the position error in metres
/// as defined in `state::PN`; sensor residuals B: the compensated sensor is true + B).
/// Returns the derivatives of the errors δV_N, δV_E, δq0..3, δp_N, δp_E ([`DYNAMIC`] order).
fn ins_rates(nom: &Nominal, x: &X) -> [f64; 8] {
    let h = nom.h;
    let (lat0, v0) = (nom.lat, nom.v_n);
    // The radii and their latitude derivatives by central differences (independent of the
    // analytic ones the filter uses).
    let rm = |l: f64| meridian_radius(l) + h;
    let d = |l: f64| (transverse_radius(l) + h) * l.cos();
    let dl = 1e-6;
    let rm_p = (rm(lat0 + dl) - rm(lat0 - dl)) / (2.0 * dl);
    let d_p = (d(lat0 + dl) - d(lat0 - dl)) / (2.0 * dl);
    let lat = lat0 + x[PN] / rm(lat0);
    let dlon = x[PE] / d(lat0);
    let v = v0 + Vector3::new(x[VN], x[VE], 0.0);
    let q = nom.q_bn + Quat::new(x[Q0], x[Q1], x[Q2], x[Q3]);
    let f = nom.f_b + Vector3::new(x[BAX], x[BAY], 0.0);
    let w = nom.omega_ib_b + Vector3::new(x[BGX], x[BGY], x[BGZ]);
    let (vd, qd) = derivatives(&v, &q, &f, &w, lat, h);
    // L̇ = V_N/(R_m + h), λ̇ = V_E/((R_t + h) cos L); the errors' rates are the derivatives of
    // δp_N = (L̂ − L)(R_m(L) + h) and δp_E = (λ̂ − λ)(R_t(L) + h) cos L along the true motion.
    let lat_rate = |l: f64, v: &Vector3<f64>| v[0] / rm(l);
    let lon_rate = |l: f64, v: &Vector3<f64>| v[1] / d(l);
    let rate_n = (lat_rate(lat, &v) - lat_rate(lat0, &v0)) * rm(lat0)
        + (lat - lat0) * rm_p * lat_rate(lat0, &v0);
    let rate_e =
        (lon_rate(lat, &v) - lon_rate(lat0, &v0)) * d(lat0) + dlon * d_p * lat_rate(lat0, &v0);
    [vd[0], vd[1], qd[0], qd[1], qd[2], qd[3], rate_n, rate_e]
}

/// `floor`: the absolute tolerance, the rounding error of the central difference.
fn check_close(name: &str, analytic: f64, fd: f64, floor: f64) {
    let err = (analytic - fd).abs();
    let tol = 1e-6 * analytic.abs().max(fd.abs()) + floor;
    assert!(
        err <= tol,
        "{name}: analytic {analytic:e}, finite difference {fd:e}"
    );
}

fn nominal_points() -> Vec<(String, Nominal)> {
    let cfg = Config::default();
    let (truth, _) = paper_truth(&cfg, 1500.0);
    let mut out = vec![];
    for t in [100.0, 220.0, 300.0, 420.0, 1000.0] {
        let s = truth.state(t);
        let (w, f) = truth.imu(t);
        let nom = Nominal {
            v_n: s.v_n,
            q_bn: s.q_bn,
            f_b: f,
            omega_ib_b: w,
            lat: s.lat,
            h: s.h,
            tau: 4374.0,
        };
        out.push((format!("t={t}"), nom));
    }
    // An off-trajectory point: tilted, with lateral specific force, a vertical velocity and a
    // non-zero height, to exercise every entry.
    let q = emlog_ins_core::attitude::quat_from_euler(&Vector3::new(0.05, -0.03, 2.0));
    out.push((
        "tilted".into(),
        Nominal {
            v_n: Vector3::new(3.0, -2.0, 0.4),
            q_bn: q,
            f_b: Vector3::new(0.3, -0.4, -9.7),
            omega_ib_b: Vector3::new(1e-3, -2e-3, 0.02),
            lat: 0.9,
            h: -150.0,
            tau: 500.0,
        },
    ));
    out
}

#[test]
fn jacobian_f_matches_finite_differences_on_paper_trajectory_and_in_turns() {
    for (name, nom) in nominal_points() {
        let f = system_matrix(&nom, QuaternionBlock::Derived);
        let steps = {
            let mut h = X::repeat(1e-6);
            for k in [BAX, BAY] {
                h[k] = 1e-5;
            }
            for k in [BGX, BGY, BGZ] {
                h[k] = 1e-7;
            }
            // 100 m of position: a latitude change of 1.6e-5 rad, well above rounding.
            for k in [PN, PE] {
                h[k] = 100.0;
            }
            h
        };
        for j in 0..N {
            let mut xp = X::zeros();
            let mut xm = X::zeros();
            xp[j] = steps[j];
            xm[j] = -steps[j];
            let (rp, rm) = (ins_rates(&nom, &xp), ins_rates(&nom, &xm));
            for (r, &i) in DYNAMIC.iter().enumerate() {
                let fd = (rp[r] - rm[r]) / (2.0 * steps[j]);
                // Scale of the row's rate for the rounding floor: gravity for δV rows, rates
                // for δq, speeds for δp; the floor is ~ε·scale/step.
                let scale = match STATES[i].group {
                    StateGroup::Velocity => 10.0,
                    StateGroup::Attitude => 1e-2,
                    _ => 10.0,
                };
                check_close(
                    &format!("{name} F[{},{}]", STATES[i].name, STATES[j].name),
                    f[(i, j)],
                    fd,
                    1e-15 * scale / steps[j],
                );
            }
        }
        // The log and current states have no dynamics but their own (Markov current).
        for i in [SF, LB] {
            assert!(f.row(i).iter().all(|v| *v == 0.0));
        }
        assert_eq!(f[(CN, CN)], -1.0 / nom.tau);
        assert_eq!(f[(CE, CE)], -1.0 / nom.tau);
    }
}

#[test]
fn printed_quaternion_block_differs_from_the_linearisation() {
    let (_, nom) = nominal_points().remove(1);
    let a = system_matrix(&nom, QuaternionBlock::Derived);
    let b = system_matrix(&nom, QuaternionBlock::AsPrinted);
    assert!((a.fixed_view::<4, 4>(Q0, Q0) - b.fixed_view::<4, 4>(Q0, Q0)).norm() > 1e-3);
}

/// The measurement as a function of the error state, about a truth where the log reads
/// `(1+s)u + b` and the estimates are the truth perturbed by the residual states.
fn measurement(
    nom: &Nominal,
    s: f64,
    b: f64,
    c: Vector2<f64>,
    sideslip: f64,
    x: &X,
) -> Vector2<f64> {
    let u = 4.572;
    let c_true = dcm(&nom.q_bn);
    let v_true = c_true * Vector3::new(u, sideslip, 0.0) + Vector3::new(c[0], c[1], 0.0);
    let v_ins = v_true + Vector3::new(x[VN], x[VE], 0.0);
    let q_ins = nom.q_bn + Quat::new(x[Q0], x[Q0 + 1], x[Q0 + 2], x[Q0 + 3]);
    let est = LogEstimates {
        scale_factor: s - x[SF],
        bias: b - x[LB],
        current: c - Vector2::new(x[CN], x[CE]),
    };
    let log = (1.0 + s) * u + b;
    log_measurement(&v_ins, &q_ins, log, u, &est, 0.3).z
}

#[test]
fn jacobian_h_matches_finite_differences_of_the_log_measurement() {
    for (name, nom) in nominal_points() {
        for (s, b, c) in [
            (0.0, 0.0, Vector2::zeros()),
            (0.04, -0.2, Vector2::new(0.3, -0.5)),
        ] {
            let x0 = X::zeros();
            let c_true = dcm(&nom.q_bn);
            let v_true = c_true * Vector3::new(4.572, 0.0, 0.0) + Vector3::new(c[0], c[1], 0.0);
            let q_ins = nom.q_bn;
            let est = LogEstimates {
                scale_factor: s,
                bias: b,
                current: c,
            };
            let m = log_measurement(&v_true, &q_ins, (1.0 + s) * 4.572 + b, 4.572, &est, 0.3);
            assert!(
                measurement(&nom, s, b, c, 0.0, &x0).norm() < 1e-12,
                "z = 0 at the truth"
            );
            for j in 0..N {
                let h = 1e-6;
                let mut xp = X::zeros();
                let mut xm = X::zeros();
                xp[j] = h;
                xm[j] = -h;
                let fd = (measurement(&nom, s, b, c, 0.0, &xp)
                    - measurement(&nom, s, b, c, 0.0, &xm))
                    / (2.0 * h);
                for i in 0..2 {
                    check_close(
                        &format!("{name} H[{i},{}]", STATES[j].name),
                        m.h[(i, j)],
                        fd[i],
                        1e-15 * 10.0 / 1e-6,
                    );
                }
            }
        }
    }
}

#[test]
fn measurement_noise_is_log_noise_rotated_to_ned() {
    let (_, nom) = nominal_points().remove(2);
    let est = LogEstimates {
        scale_factor: 0.0,
        bias: 0.0,
        current: Vector2::zeros(),
    };
    let m = log_measurement(&nom.v_n, &nom.q_bn, 4.572, 4.572, &est, 0.3);
    let c = dcm(&nom.q_bn);
    // For a level vehicle the body x-y plane is the horizontal: R = σ² I.
    assert!((m.r - nalgebra::Matrix2::identity() * 0.09).norm() < 1e-12 * (1.0 + c.norm()));
}

#[test]
fn jacobian_h_of_a_position_fix_matches_finite_differences() {
    use emlog_ins_core::aiding::{position_fix_measurement, PositionFix};
    for (lat0, lon0, h) in [(0.6458, 2.2166, 0.0), (-1.1, -3.1, -200.0), (0.1, 3.1, 5.0)] {
        // Linearised at zero error: the fix is the true position, which is the INS position
        // plus the error state.
        let fix = PositionFix {
            latitude: lat0,
            longitude: lon0,
            sigma: 5.0,
        };
        let rm = meridian_radius(lat0) + h;
        let d = (transverse_radius(lat0) + h) * lat0.cos();
        let z_of = |x: &X| {
            let lat = lat0 + x[PN] / rm;
            let lon = lon0 + x[PE] / d;
            position_fix_measurement(lat, lon, h, &fix).z
        };
        let m = position_fix_measurement(lat0, lon0, h, &fix);
        for j in 0..N {
            let step = 0.01;
            let mut xp = X::zeros();
            let mut xm = X::zeros();
            xp[j] = step;
            xm[j] = -step;
            let fd = (z_of(&xp) - z_of(&xm)) / (2.0 * step);
            for i in 0..2 {
                check_close(
                    &format!("fix H[{i},{}]", STATES[j].name),
                    m.h[(i, j)],
                    fd[i],
                    1e-7,
                );
            }
        }
        assert_eq!(m.r, nalgebra::Matrix2::identity() * 25.0);
    }
}

/// The installed log (lever arm `r`, optionally a lateral reading of noise `lateral`) as a
/// function of the error state, about a truth written here independently of the filter: the
/// log's sensor at `r` moves through the water with `[u, sideslip, 0] + ω_eb^b × r` (body
/// axes, `ω_eb^b = ω_ib^b − C_n^b ω_ie^n`), the forward reading is `(1+s)` times its x
/// component plus `b`, the lateral reading its y component; the compensated gyro is the true
/// rate plus the residual `B_g`.
#[allow(clippy::too_many_arguments)]
fn installed_measurement(
    nom: &Nominal,
    s: f64,
    b: f64,
    c: Vector2<f64>,
    sideslip: f64,
    r: &Vector3<f64>,
    lateral: Option<f64>,
    x: &X,
) -> emlog_ins_core::aiding::Measurement {
    use emlog_ins_core::aiding::{installed_log_measurement, LateralReading, LeverArm};
    let u = 4.572;
    let c_true = dcm(&nom.q_bn);
    let omega_ie_n = emlog_ins_core::earth::omega_ie_n(nom.lat);
    let omega_eb_b = nom.omega_ib_b - c_true.transpose() * omega_ie_n;
    let w_p = Vector3::new(u, sideslip, 0.0) + omega_eb_b.cross(r);
    let v_true = c_true * Vector3::new(u, sideslip, 0.0) + Vector3::new(c[0], c[1], 0.0);
    let v_ins = v_true + Vector3::new(x[VN], x[VE], 0.0);
    let q_ins = nom.q_bn + Quat::new(x[Q0], x[Q0 + 1], x[Q0 + 2], x[Q0 + 3]);
    let est = LogEstimates {
        scale_factor: s - x[SF],
        bias: b - x[LB],
        current: c - Vector2::new(x[CN], x[CE]),
    };
    let lever = LeverArm {
        r_b: *r,
        omega_ib_b: nom.omega_ib_b + Vector3::new(x[BGX], x[BGY], x[BGZ]),
        omega_ie_n,
    };
    let reading = lateral.map(|sigma| LateralReading {
        speed: w_p[1],
        sigma,
    });
    let log = (1.0 + s) * w_p[0] + b;
    installed_log_measurement(
        &v_ins,
        &q_ins,
        log,
        w_p[0],
        &est,
        0.3,
        &lever,
        reading.as_ref(),
    )
}

#[test]
fn jacobian_h_of_the_installed_log_matches_finite_differences() {
    let mut points = nominal_points();
    // A fast manoeuvre, where ω × r is large.
    let mut fast = points[5].1;
    fast.omega_ib_b = Vector3::new(0.03, -0.02, 0.05);
    points.push(("fast".into(), fast));
    let r = Vector3::new(-3.0, 1.5, 1.0);
    let mut checked = 0;
    for (name, nom) in points {
        for (s, b, c, sideslip) in [
            (0.0, 0.0, Vector2::zeros(), 0.0),
            (0.04, -0.2, Vector2::new(0.3, -0.5), 0.25),
        ] {
            for lateral in [None, Some(0.1)] {
                let z_of = |x: &X| installed_measurement(&nom, s, b, c, sideslip, &r, lateral, x);
                let x0 = X::zeros();
                let m = z_of(&x0);
                // The filter's prediction is the truth: z = 0 at zero error (with a sideslip
                // only when the log measures it).
                if lateral.is_some() || sideslip == 0.0 {
                    assert!(m.z.norm() < 1e-12, "{name}: z = {} at the truth", m.z);
                }
                for j in 0..N {
                    let h = 1e-6;
                    let mut xp = X::zeros();
                    let mut xm = X::zeros();
                    xp[j] = h;
                    xm[j] = -h;
                    let fd = (z_of(&xp).z - z_of(&xm).z) / (2.0 * h);
                    for i in 0..2 {
                        check_close(
                            &format!("{name} lateral {lateral:?} H[{i},{}]", STATES[j].name),
                            m.h[(i, j)],
                            fd[i],
                            1e-15 * 10.0 / h,
                        );
                        if m.h[(i, j)] != 0.0 {
                            checked += 1;
                        }
                    }
                }
                // The gyro-bias columns are the lever arm's: non-zero.
                assert!(m.h.fixed_view::<2, 3>(0, BGX).norm() > 1.0, "{name}");
            }
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn the_installed_log_without_lever_arm_or_lateral_reading_is_the_paper_measurement() {
    use emlog_ins_core::aiding::{installed_log_measurement, LeverArm};
    for (name, nom) in nominal_points() {
        let est = LogEstimates {
            scale_factor: 0.03,
            bias: 0.1,
            current: Vector2::new(0.2, -0.1),
        };
        let lever = LeverArm {
            r_b: Vector3::zeros(),
            omega_ib_b: nom.omega_ib_b,
            omega_ie_n: emlog_ins_core::earth::omega_ie_n(nom.lat),
        };
        let a = log_measurement(&nom.v_n, &nom.q_bn, 4.6, 4.5, &est, 0.3);
        let b = installed_log_measurement(&nom.v_n, &nom.q_bn, 4.6, 4.5, &est, 0.3, &lever, None);
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn the_lateral_reading_has_its_own_noise_in_r() {
    use emlog_ins_core::aiding::{installed_log_measurement, LateralReading, LeverArm};
    let (_, nom) = nominal_points().remove(2);
    let est = LogEstimates {
        scale_factor: 0.0,
        bias: 0.0,
        current: Vector2::zeros(),
    };
    let lever = LeverArm {
        r_b: Vector3::zeros(),
        omega_ib_b: nom.omega_ib_b,
        omega_ie_n: emlog_ins_core::earth::omega_ie_n(nom.lat),
    };
    let lat = LateralReading {
        speed: 0.0,
        sigma: 0.05,
    };
    let m = installed_log_measurement(
        &nom.v_n,
        &nom.q_bn,
        4.572,
        4.572,
        &est,
        0.3,
        &lever,
        Some(&lat),
    );
    let c = dcm(&nom.q_bn).fixed_view::<2, 2>(0, 0).into_owned();
    let want = c * nalgebra::Matrix2::new(0.09, 0.0, 0.0, 0.0025) * c.transpose();
    assert!((m.r - want).norm() < 1e-15, "{} vs {want}", m.r);
}
