//! Strapdown mechanization, eqs. (1)–(6), over one step of held IMU samples.
//!
//! Inputs are the compensated body rate ω_ib^b [rad/s] and specific force f^b [m/s²], held
//! constant over the step `dt` (as an integrating IMU reports Δθ/dt and Δv/dt). The scheme:
//!
//! * Attitude (eqs. 3–5): the rotation vector of the step is that of
//!   `q(−C_n^b ω_in^n dt) ⊗ q(ω_ib^b dt)`, i.e. `Q(n) = q(−ω_in^n dt) ⊗ Q(n−1) ⊗ q(ω_ib^b dt)`,
//!   which to first order is `Δφ = ω_nb^b dt` of eq. (3) and is exact for held rates.
//! * Velocity (eq. 1): `C_b^n` at mid-step rotates `f^b`; Coriolis and transport terms use a
//!   predicted mid-step velocity and position (second order).
//! * Position (eq. 2): trapezoidal with radii at mid-step.
//! * Vertical channel: the filter is horizontal-only, as in the paper, and the free-inertial
//!   vertical channel is unstable. The vehicle is taken to hold its depth (depth control and a
//!   depth sensor), so the mechanization keeps `h` at its initial value and `V_D = 0`;
//!   nothing vertical can diverge.

use crate::attitude::{dcm, quat_from_rotation_vector, quat_mul, Quat};
use crate::earth::{self, EarthPoint};
use nalgebra::Vector3;

/// The navigation solution of the INS.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    /// Geodetic latitude [rad].
    pub lat: f64,
    /// Longitude [rad], in (−π, π].
    pub lon: f64,
    /// Height above the ellipsoid [m] (held).
    pub h: f64,
    /// NED velocity V^n [m/s] (V_D held at 0).
    pub v_n: Vector3<f64>,
    /// Body-to-NED attitude quaternion (unit).
    pub q_bn: Quat,
}

/// Advances `nav` by `dt` [s] with held body rate `omega_ib_b` [rad/s] and specific force
/// `f_b` [m/s²] (both already compensated for the estimated sensor biases).
///
/// The same scheme as [`step_reference`], computed without repeating work: the earth
/// quantities come from one `sin_cos` of the latitude (mid-step values by a Taylor offset)
/// instead of a dozen transcendental calls. `tests/optimised.rs` checks that both agree to
/// 1e-12 over the paper's scenario. (Composing the full-step rotations from the half-step
/// ones would save two more series evaluations, but its round-off, amplified by the weakly
/// observable accelerometer bias, exceeds that bound.)
#[inline]
pub fn step(nav: &mut NavState, dt: f64, omega_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) {
    let h = nav.h;
    let v0 = nav.v_n;
    let e0 = EarthPoint::at(nav.lat, h);
    let omega_ie_n = e0.omega_ie_n();
    let omega_en_n = e0.omega_en_n(&v0);
    let omega_in_n = omega_ie_n + omega_en_n;

    let q_b_half = quat_from_rotation_vector(&(0.5 * dt * omega_ib_b));
    let q_n_half = quat_from_rotation_vector(&(-0.5 * dt * omega_in_n));
    let q_mid = quat_mul(&quat_mul(&q_n_half, &nav.q_bn), &q_b_half);
    let q_new = quat_mul(
        &quat_mul(&quat_from_rotation_vector(&(-dt * omega_in_n)), &nav.q_bn),
        &quat_from_rotation_vector(&(dt * omega_ib_b)),
    );
    nav.q_bn = q_new / q_new.norm();

    let dv_f = dcm(&q_mid) * f_b * dt;
    let g_n = Vector3::new(0.0, 0.0, e0.g);
    let coriolis0 = (2.0 * omega_ie_n + omega_en_n).cross(&v0);
    let mut v_mid = v0 + 0.5 * (dv_f + (g_n - coriolis0) * dt);
    v_mid[2] = 0.0;
    let d_lat = 0.5 * dt * v_mid[0] * e0.inv_rm_h;
    let e1 = e0.offset(d_lat, h);
    let coriolis_mid = (2.0 * e1.omega_ie_n() + e1.omega_en_n(&v_mid)).cross(&v_mid);
    let mut v1 = v0 + dv_f + (Vector3::new(0.0, 0.0, e1.g) - coriolis_mid) * dt;
    v1[2] = 0.0;
    nav.v_n = v1;

    nav.lat += 0.5 * (v0[0] + v1[0]) * dt * e1.inv_rm_h;
    nav.lon = earth::wrap_pi(nav.lon + 0.5 * (v0[1] + v1[1]) * dt * e1.inv_rt_h / e1.cos_lat);
}

/// The straightforward mechanization (every earth quantity from its free function, every
/// rotation from its own rotation vector): the reference [`step`] is checked against.
pub fn step_reference(nav: &mut NavState, dt: f64, omega_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) {
    let lat0 = nav.lat;
    let h = nav.h;
    let v0 = nav.v_n;
    let omega_ie_n = earth::omega_ie_n(lat0);
    let omega_in_n = omega_ie_n + earth::omega_en_n(lat0, h, &v0);

    // Attitude, and the mid-step attitude for the specific-force rotation.
    let q_mid = quat_mul(
        &quat_mul(
            &quat_from_rotation_vector(&(-0.5 * dt * omega_in_n)),
            &nav.q_bn,
        ),
        &quat_from_rotation_vector(&(0.5 * dt * omega_ib_b)),
    );
    let q_new = quat_mul(
        &quat_mul(&quat_from_rotation_vector(&(-dt * omega_in_n)), &nav.q_bn),
        &quat_from_rotation_vector(&(dt * omega_ib_b)),
    );
    nav.q_bn = q_new / q_new.norm();

    // Velocity: predictor with start-of-step rates, corrector with mid-step rates.
    let dv_f = dcm(&q_mid) * f_b * dt;
    let g_n = earth::gravity_n(lat0, h);
    let coriolis0 = (2.0 * omega_ie_n + earth::omega_en_n(lat0, h, &v0)).cross(&v0);
    let mut v_mid = v0 + 0.5 * (dv_f + (g_n - coriolis0) * dt);
    v_mid[2] = 0.0;
    let lat_mid = lat0 + 0.5 * dt * v_mid[0] / (earth::meridian_radius(lat0) + h);
    let coriolis_mid =
        (2.0 * earth::omega_ie_n(lat_mid) + earth::omega_en_n(lat_mid, h, &v_mid)).cross(&v_mid);
    let mut v1 = v0 + dv_f + (earth::gravity_n(lat_mid, h) - coriolis_mid) * dt;
    v1[2] = 0.0;
    nav.v_n = v1;

    // Position: trapezoidal, radii at mid-step.
    let rm = earth::meridian_radius(lat_mid) + h;
    let rt = earth::transverse_radius(lat_mid) + h;
    nav.lat = lat0 + 0.5 * (v0[0] + v1[0]) * dt / rm;
    nav.lon = earth::wrap_pi(nav.lon + 0.5 * (v0[1] + v1[1]) * dt / (rt * lat_mid.cos()));
}

/// Continuous-time derivatives of the mechanization, eqs. (1) and (4):
/// `(dV^n/dt, dQ/dt)` for velocity `v_n`, attitude `q`, compensated `f_b` and `omega_ib_b`,
/// at latitude `lat` and height `h`. The error model is the Jacobian of this function.
pub fn derivatives(
    v_n: &Vector3<f64>,
    q: &Quat,
    f_b: &Vector3<f64>,
    omega_ib_b: &Vector3<f64>,
    lat: f64,
    h: f64,
) -> (Vector3<f64>, Quat) {
    let omega_ie_n = earth::omega_ie_n(lat);
    let omega_en_n = earth::omega_en_n(lat, h, v_n);
    let v_dot =
        dcm(q) * f_b - (2.0 * omega_ie_n + omega_en_n).cross(v_n) + earth::gravity_n(lat, h);
    let pure = |w: &Vector3<f64>| Quat::new(0.0, w[0], w[1], w[2]);
    let q_dot =
        0.5 * quat_mul(q, &pure(omega_ib_b)) - 0.5 * quat_mul(&pure(&(omega_ie_n + omega_en_n)), q);
    (v_dot, q_dot)
}
