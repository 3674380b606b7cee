//! Attitude: unit quaternions (scalar first, body → NED), the DCM of eq. (6), Euler angles and
//! the rotation-vector update of eq. (5).
//!
//! A quaternion is a `Vector4` `[q0, q1, q2, q3]`. `C_b^n = dcm(q)` rotates body vectors into
//! NED. [`dcm`] is the *normalised* DCM `M(q)/|q|²`, so it is a rotation for any non-zero `q`
//! and its derivative along `q` itself is zero — the property the error model relies on.

use nalgebra::{Matrix3, Matrix3x4, Matrix4, Matrix4x3, Vector3, Vector4};

/// A quaternion `[q0, q1, q2, q3]` (scalar first).
pub type Quat = Vector4<f64>;

/// Hamilton product `a ⊗ b`:
///
/// ```text
/// r0 = a0 b0 − a1 b1 − a2 b2 − a3 b3      r1 = a0 b1 + a1 b0 + a2 b3 − a3 b2
/// r2 = a0 b2 − a1 b3 + a2 b0 + a3 b1      r3 = a0 b3 + a1 b2 − a2 b1 + a3 b0
/// ```
///
/// evaluated left to right, as `a0·b + a1·(…) + a2·(…) + a3·(…)` with the signs moved onto
/// the permuted `b` (`x − y·z` is `x + y·(−z)` exactly), so that each term is one
/// lane-parallel product (the same bits as the written form; `tests` check it).
#[inline]
pub fn quat_mul(a: &Quat, b: &Quat) -> Quat {
    let (b0, b1, b2, b3) = (b[0], b[1], b[2], b[3]);
    let t0 = [a[0] * b0, a[0] * b1, a[0] * b2, a[0] * b3];
    let t1 = [a[1] * -b1, a[1] * b0, a[1] * -b3, a[1] * b2];
    let t2 = [a[2] * -b2, a[2] * b3, a[2] * b0, a[2] * -b1];
    let t3 = [a[3] * -b3, a[3] * -b2, a[3] * b1, a[3] * b0];
    Vector4::new(
        t0[0] + t1[0] + t2[0] + t3[0],
        t0[1] + t1[1] + t2[1] + t3[1],
        t0[2] + t1[2] + t2[2] + t3[2],
        t0[3] + t1[3] + t2[3] + t3[3],
    )
}

/// Coefficients of the series of cos(a/2) and sin(a/2)/a in a² (reciprocal constants).
pub(crate) mod series {
    pub const C1: f64 = 1.0 / 8.0;
    pub const C2: f64 = 1.0 / 384.0;
    pub const C3: f64 = 1.0 / 46_080.0;
    pub const C4: f64 = 1.0 / 10_321_920.0;
    pub const S1: f64 = 1.0 / 48.0;
    pub const S2: f64 = 1.0 / 3840.0;
    pub const S3: f64 = 1.0 / 645_120.0;
    pub const S4: f64 = 1.0 / 185_794_560.0;
}

/// `(cos(a/2), sin(a/2)/a)` for `a² = a2 < 1e-4` (|a| < 1e-2), by their series to O(a¹⁰) in
/// Horner form; the first omitted terms are a¹⁰/3.7e9 and a¹⁰/4.0e10, below 3e-30.
#[inline]
pub(crate) fn half_angle_series(a2: f64) -> (f64, f64) {
    use series::*;
    (
        1.0 - a2 * (C1 - a2 * (C2 - a2 * (C3 - a2 * C4))),
        0.5 - a2 * (S1 - a2 * (S2 - a2 * (S3 - a2 * S4))),
    )
}

/// Quaternion of the rotation vector `phi` \[rad\]: `[cos(|φ|/2), φ/|φ|·sin(|φ|/2)]` (eq. 5),
/// evaluated with a series near zero.
#[inline]
pub fn quat_from_rotation_vector(phi: &Vector3<f64>) -> Quat {
    let a2 = phi.norm_squared();
    let (c, s_over_a) = if a2 < 1e-4 {
        half_angle_series(a2)
    } else {
        let a = a2.sqrt();
        ((0.5 * a).cos(), (0.5 * a).sin() / a)
    };
    Vector4::new(c, phi[0] * s_over_a, phi[1] * s_over_a, phi[2] * s_over_a)
}

/// The un-normalised quadratic form M(q) of eq. (6) (C22 with the corrected sign).
#[inline]
fn quadratic_dcm(q: &Quat) -> Matrix3<f64> {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    Matrix3::new(
        q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
        2.0 * (q1 * q2 - q0 * q3),
        2.0 * (q1 * q3 + q0 * q2),
        2.0 * (q1 * q2 + q0 * q3),
        q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
        2.0 * (q2 * q3 - q0 * q1),
        2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q2 * q3 + q0 * q1),
        q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
    )
}

/// Body-to-NED DCM `C_b^n` of eq. (6), normalised: `M(q)/|q|²`.
#[inline]
pub fn dcm(q: &Quat) -> Matrix3<f64> {
    quadratic_dcm(q) / q.norm_squared()
}

/// Partial derivatives `∂C_b^n/∂q_i`, i = 0..3, of the normalised DCM [`dcm`].
///
/// `∂(M/n)/∂q_i = (∂M/∂q_i − 2 q_i C)/n` with `n = |q|²`; `Σ q_i ∂C/∂q_i = 0`.
pub fn dcm_partials(q: &Quat) -> [Matrix3<f64>; 4] {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    let n = q.norm_squared();
    let c = quadratic_dcm(q) / n;
    let dm0 = Matrix3::new(q0, -q3, q2, q3, q0, -q1, -q2, q1, q0) * 2.0;
    let dm1 = Matrix3::new(q1, q2, q3, q2, -q1, -q0, q3, q0, -q1) * 2.0;
    let dm2 = Matrix3::new(-q2, q1, q0, q1, q2, q3, -q0, q3, -q2) * 2.0;
    let dm3 = Matrix3::new(-q3, -q0, q1, q0, -q3, q2, q1, q2, q3) * 2.0;
    [
        (dm0 - c * (2.0 * q0)) / n,
        (dm1 - c * (2.0 * q1)) / n,
        (dm2 - c * (2.0 * q2)) / n,
        (dm3 - c * (2.0 * q3)) / n,
    ]
}

/// The 3×4 Jacobian `∂(C_b^n(q)·x)/∂q` for a fixed body vector `x`.
pub fn dcm_times_vector_jacobian(q: &Quat, x: &Vector3<f64>) -> Matrix3x4<f64> {
    let d = dcm_partials(q);
    Matrix3x4::from_columns(&[d[0] * x, d[1] * x, d[2] * x, d[3] * x])
}

/// Matrix `R(ω)` of the map `Q ↦ Q ⊗ [0, ω]` (ω a pure quaternion).
pub fn right_pure_matrix(w: &Vector3<f64>) -> Matrix4<f64> {
    let (x, y, z) = (w[0], w[1], w[2]);
    Matrix4::new(
        0.0, -x, -y, -z, //
        x, 0.0, z, -y, //
        y, -z, 0.0, x, //
        z, y, -x, 0.0,
    )
}

/// Matrix `L(ω)` of the map `Q ↦ [0, ω] ⊗ Q` (ω a pure quaternion).
pub fn left_pure_matrix(w: &Vector3<f64>) -> Matrix4<f64> {
    let (x, y, z) = (w[0], w[1], w[2]);
    Matrix4::new(
        0.0, -x, -y, -z, //
        x, 0.0, -z, y, //
        y, z, 0.0, -x, //
        z, -y, x, 0.0,
    )
}

/// The 4×3 matrix of `ω ↦ Q ⊗ [0, ω]` (eq. 12's gyro-bias block without the ½).
pub fn quat_times_pure_matrix(q: &Quat) -> Matrix4x3<f64> {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    Matrix4x3::new(
        -q1, -q2, -q3, //
        q0, -q3, q2, //
        q3, q0, -q1, //
        -q2, q1, q0,
    )
}

/// The 4×3 matrix of `ω ↦ [0, ω] ⊗ Q` (eq. 12's transport-rate block without the ½).
pub fn pure_times_quat_matrix(q: &Quat) -> Matrix4x3<f64> {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    Matrix4x3::new(
        -q1, -q2, -q3, //
        q0, q3, -q2, //
        -q3, q0, q1, //
        q2, -q1, q0,
    )
}

/// Roll, pitch, heading \[rad\] (ZYX Euler angles) of a body-to-NED DCM; heading in (−π, π].
pub fn euler_from_dcm(c: &Matrix3<f64>) -> Vector3<f64> {
    let roll = c[(2, 1)].atan2(c[(2, 2)]);
    let pitch = (-c[(2, 0)]).clamp(-1.0, 1.0).asin();
    let heading = crate::earth::wrap_pi(c[(1, 0)].atan2(c[(0, 0)]));
    Vector3::new(roll, pitch, heading)
}

/// Roll, pitch, heading \[rad\] of the attitude quaternion `q`.
pub fn euler_from_quat(q: &Quat) -> Vector3<f64> {
    euler_from_dcm(&dcm(q))
}

/// Body-to-NED quaternion of roll `euler[0]`, pitch `euler[1]`, heading `euler[2]` \[rad\]:
/// `q_z(heading) ⊗ q_y(pitch) ⊗ q_x(roll)`, with `q0 ≥ 0`.
pub fn quat_from_euler(euler: &Vector3<f64>) -> Quat {
    let (sr, cr) = (0.5 * euler[0]).sin_cos();
    let (sp, cp) = (0.5 * euler[1]).sin_cos();
    let (sy, cy) = (0.5 * euler[2]).sin_cos();
    let q = Vector4::new(
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    );
    if q[0] < 0.0 {
        -q
    } else {
        q
    }
}

/// Jacobian `∂(roll, pitch, heading)/∂q` (3×4) of [`euler_from_quat`], through the DCM.
pub fn euler_jacobian(q: &Quat) -> Matrix3x4<f64> {
    euler_jacobian_of_dcm(q, &dcm(q))
}

/// Roll, pitch, heading \[rad\] of `q` ([`euler_from_quat`]) and their Jacobian
/// ([`euler_jacobian`]) from one DCM.
pub fn euler_and_jacobian(q: &Quat) -> (Vector3<f64>, Matrix3x4<f64>) {
    let c = dcm(q);
    (euler_from_dcm(&c), euler_jacobian_of_dcm(q, &c))
}

/// [`euler_jacobian`] given the DCM `c` of `q`, with only the five DCM entries the angles use
/// and their partials: `∂C_ab/∂q_i = (∂M_ab/∂q_i − 2 q_i C_ab)/|q|²` ([`dcm_partials`]).
fn euler_jacobian_of_dcm(q: &Quat, c: &Matrix3<f64>) -> Matrix3x4<f64> {
    let n = q.norm_squared();
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    // ∂M_ab/∂q for the entries (0,0), (1,0), (2,0), (2,1), (2,2) of the quadratic form.
    let dm = [
        [q0, q1, -q2, -q3],
        [q3, q2, q1, q0],
        [-q2, q3, -q0, q1],
        [q1, q0, q3, q2],
        [q0, -q1, -q2, q3],
    ];
    let ce = [c[(0, 0)], c[(1, 0)], c[(2, 0)], c[(2, 1)], c[(2, 2)]];
    let d = |e: usize, i: usize| (2.0 * dm[e][i] - 2.0 * q[i] * ce[e]) / n;
    let [c00, c10, c20, c21, c22] = ce;
    let rn = c21 * c21 + c22 * c22;
    let pn = (1.0 - c20 * c20).max(1e-300).sqrt();
    let hn = c00 * c00 + c10 * c10;
    let mut j = Matrix3x4::zeros();
    for i in 0..4 {
        j[(0, i)] = (c22 * d(3, i) - c21 * d(4, i)) / rn;
        j[(1, i)] = -d(2, i) / pn;
        j[(2, i)] = (c00 * d(1, i) - c10 * d(0, i)) / hn;
    }
    j
}

/// Jacobian `∂q/∂(roll, pitch, heading)` (4×3) of [`quat_from_euler`] (central differences of
/// the closed form are not needed: it is analytic in the half angles).
pub fn quat_from_euler_jacobian(euler: &Vector3<f64>) -> Matrix4x3<f64> {
    let (sr, cr) = (0.5 * euler[0]).sin_cos();
    let (sp, cp) = (0.5 * euler[1]).sin_cos();
    let (sy, cy) = (0.5 * euler[2]).sin_cos();
    let sign = if cy * cp * cr + sy * sp * sr < 0.0 {
        -0.5
    } else {
        0.5
    };
    // Columns: d/droll, d/dpitch, d/dheading of the four components (each ½ of a half-angle
    // derivative).
    Matrix4x3::new(
        -cy * cp * sr + sy * sp * cr,
        -cy * sp * cr + sy * cp * sr,
        -sy * cp * cr + cy * sp * sr,
        cy * cp * cr + sy * sp * sr,
        -cy * sp * sr - sy * cp * cr,
        -sy * cp * sr - cy * sp * cr,
        -cy * sp * sr + sy * cp * cr,
        cy * cp * cr - sy * sp * sr,
        -sy * sp * cr + cy * cp * sr,
        -sy * cp * sr - cy * sp * cr,
        -sy * sp * cr - cy * cp * sr,
        cy * cp * cr + sy * sp * sr,
    ) * sign
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_euler_jacobian_matches_the_dcm_partials_form() {
        for e in [
            Vector3::new(0.1, -0.2, 2.5),
            Vector3::new(-1.2, 0.7, -3.0),
            Vector3::new(0.0, 1.3, 0.4),
        ] {
            let q = quat_from_euler(&e) * 1.3;
            let c = dcm(&q);
            let d = dcm_partials(&q);
            let rn = c[(2, 1)].powi(2) + c[(2, 2)].powi(2);
            let pn = (1.0 - c[(2, 0)].powi(2)).sqrt();
            let hn = c[(0, 0)].powi(2) + c[(1, 0)].powi(2);
            let (angles, j) = euler_and_jacobian(&q);
            assert_eq!(angles, euler_from_quat(&q));
            for (i, di) in d.iter().enumerate() {
                let r = [
                    (c[(2, 2)] * di[(2, 1)] - c[(2, 1)] * di[(2, 2)]) / rn,
                    -di[(2, 0)] / pn,
                    (c[(0, 0)] * di[(1, 0)] - c[(1, 0)] * di[(0, 0)]) / hn,
                ];
                for k in 0..3 {
                    assert!((j[(k, i)] - r[k]).abs() < 1e-14, "{e:?} {k} {i}");
                }
            }
        }
    }

    #[test]
    fn quat_mul_has_the_bits_of_the_written_formula() {
        let mut rng = crate::sim::rng::Rng::new(11);
        let mut rnd = || 2.0 * rng.uniform() - 1.0;
        for _ in 0..100_000 {
            let a = Quat::new(rnd(), rnd(), rnd(), rnd());
            let b = Quat::new(rnd(), rnd(), rnd(), 1e-7 * rnd());
            let r = Vector4::new(
                a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
            );
            let q = quat_mul(&a, &b);
            for k in 0..4 {
                assert_eq!(q[k].to_bits(), r[k].to_bits(), "{a:?} {b:?}");
            }
        }
    }

    fn sample_quat() -> Quat {
        quat_from_euler(&Vector3::new(0.1, -0.2, 2.5))
    }

    #[test]
    fn dcm_is_orthonormal_and_matches_euler_round_trip() {
        let e = Vector3::new(0.1, -0.2, 2.5);
        let q = quat_from_euler(&e);
        let c = dcm(&q);
        assert!((c * c.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((euler_from_dcm(&c) - e).norm() < 1e-14);
        // Scaling q leaves the normalised DCM unchanged.
        assert!((dcm(&(q * 3.0)) - c).norm() < 1e-14);
    }

    #[test]
    fn quaternion_product_composes_rotations() {
        let a = quat_from_euler(&Vector3::new(0.3, 0.1, -1.0));
        let b = quat_from_euler(&Vector3::new(-0.2, 0.4, 0.7));
        let ab = quat_mul(&a, &b);
        assert!((dcm(&ab) - dcm(&a) * dcm(&b)).norm() < 1e-14);
    }

    #[test]
    fn rotation_vector_quaternion_is_continuous_at_small_angles() {
        for a in [1e-9, 1e-5, 0.99e-4, 1.01e-4, 1e-3, 0.99e-2, 1.01e-2, 0.5] {
            let phi = Vector3::new(0.6, -0.8, 0.0) * a;
            let q = quat_from_rotation_vector(&phi);
            let exact = Vector4::new(
                (0.5 * a).cos(),
                0.6 * (0.5 * a).sin(),
                -0.8 * (0.5 * a).sin(),
                0.0,
            );
            assert!((q - exact).norm() < 4e-16, "{a}");
        }
    }

    #[test]
    fn pure_matrices_implement_products() {
        let q = sample_quat();
        let w = Vector3::new(0.3, -0.7, 1.1);
        let pw = Vector4::new(0.0, w[0], w[1], w[2]);
        assert!((right_pure_matrix(&w) * q - quat_mul(&q, &pw)).norm() < 1e-15);
        assert!((left_pure_matrix(&w) * q - quat_mul(&pw, &q)).norm() < 1e-15);
        assert!((quat_times_pure_matrix(&q) * w - quat_mul(&q, &pw)).norm() < 1e-15);
        assert!((pure_times_quat_matrix(&q) * w - quat_mul(&pw, &q)).norm() < 1e-15);
    }

    #[test]
    fn dcm_partials_match_finite_differences_and_vanish_along_q() {
        let q = sample_quat() * 1.01;
        let d = dcm_partials(&q);
        let h = 1e-6;
        for (i, di) in d.iter().enumerate() {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let fd = (dcm(&qp) - dcm(&qm)) / (2.0 * h);
            assert!((fd - di).norm() < 1e-8, "partial {i}");
        }
        let along = d[0] * q[0] + d[1] * q[1] + d[2] * q[2] + d[3] * q[3];
        assert!(along.norm() < 1e-14);
    }

    #[test]
    fn euler_jacobians_match_finite_differences() {
        let e = Vector3::new(0.1, -0.2, 2.5);
        let q = quat_from_euler(&e);
        let j = euler_jacobian(&q);
        let jq = quat_from_euler_jacobian(&e);
        let h = 1e-6;
        for i in 0..4 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let fd = (euler_from_quat(&qp) - euler_from_quat(&qm)) / (2.0 * h);
            assert!((fd - j.column(i)).norm() < 1e-8, "column {i}");
        }
        for i in 0..3 {
            let mut ep = e;
            let mut em = e;
            ep[i] += h;
            em[i] -= h;
            let fd = (quat_from_euler(&ep) - quat_from_euler(&em)) / (2.0 * h);
            assert!((fd - jq.column(i)).norm() < 1e-8, "column {i}");
        }
        // Mapping Euler errors to quaternion errors and back is the identity.
        assert!((j * jq - Matrix3::identity()).norm() < 1e-12);
    }
}
