//! The 17-state error model (the paper's 15 states and the horizontal position errors):
//! continuous `F`, `G Q Gᵀ`, and their discretisation.
//!
//! # Derivation (checked by `tests/jacobians.rs` against finite differences)
//!
//! The INS integrates `dV/dt = C(Q) f̂ − (2ω_ie + ω_en(V)) × V + g` and
//! `dQ/dt = ½ Q ⊗ ω̂_ib − ½ ω_in(V) ⊗ Q` ([`crate::strapdown::derivatives`]), with the
//! compensated sensors `f̂ = f + B_a` and `ω̂ = ω + B_g` (B the bias residuals, see
//! [`crate::state`]). With `δV = V̂ − V`, `δq = Q̂ − Q`, linearising about the nominal gives:
//!
//! * `δV̇ = A_vv δV + A_vq δq + C₂ₓ₂ B_a + C₂ₓ₃ w_a`, where
//!   `A_vv = ∂[−(2ω_ie + ω_en(V)) × V]/∂(V_N, V_E)` (rows N, E) — which is the paper's
//!   `[[V_D/R_m, 2(Ω_D+ρ_D)], [−(2Ω_D+ρ_D), (V_N tan L + V_D)/R_t]]` — and
//!   `A_vq = ∂(C(Q) f̂)/∂Q` with the *normalised* DCM `C = M(Q)/|Q|²`; its columns are the
//!   paper's `2[M N]` (the normalisation constraint is what makes them agree).
//! * `δq̇ = ½(R(ω̂_ib) − L(ω_in)) δq − ½ Ξ(Q) Dρ δV + ½ Ψ(Q) B_g + ½ Ψ(Q) w_g`, where
//!   `R(ω)Q = Q ⊗ ω`, `L(ω)Q = ω ⊗ Q`, `Ξ(Q)ω = ω ⊗ Q`, `Ψ(Q)ω = Q ⊗ ω` and
//!   `Dρ = ∂ω_en/∂(V_N, V_E)`. Eq. (12)'s printed 4×4 block lacks the ½ and has two wrong
//!   entries; the δV block needs the minus sign.
//! * Log states are random constants; the current is first-order Markov,
//!   `dc/dt = −c/τ + w_c`, `τ = d/v`, with `E[w_c²] = 2σ_c²/τ` so that σ_c is stationary.
//!
//! * Position (in metres, `δp_N = δL (R_m + h)`, `δp_E = δλ (R_t + h) cos L`, height held):
//!   `δṗ_N = δV_N` (the R_m'(L) terms of the rate and of the definition cancel) and
//!   `δṗ_E = δV_E − V_E D′/(D (R_m+h)) δp_N + V_N D′/(D (R_m+h)) δp_E` with
//!   `D = (R_t + h) cos L`, `D′ = dD/dL`. The position enters the velocity and attitude rates
//!   through the latitude: `∂δV̇/∂δp_N = −(2 ∂ω_ie/∂L + ∂ω_en/∂L) × V / (R_m + h)` and
//!   `∂δq̇/∂δp_N = −½ Ξ(Q) (∂ω_ie/∂L + ∂ω_en/∂L) / (R_m + h)`; the normal gravity is vertical,
//!   so its latitude dependence does not reach the horizontal channels, and the longitude
//!   enters no rate.
//!
//! # The quaternion norm direction
//!
//! `C` does not depend on `|Q|`, so the direction `δq ∥ Q` is invisible to the velocity and to
//! the measurement, and `G` injects nothing along it (`Ψ(Q)w ⊥ Q`, `Ξ(Q)w ⊥ Q`). P0 is built
//! with zero variance there, and the filter projects the quaternion rows and columns of P onto
//! the tangent space `(I − Q Qᵀ)` after each propagation and feedback, so P stays exactly
//! rank-deficient in that one direction and never gains spurious variance.

use crate::attitude::{
    dcm, dcm_times_vector_jacobian, left_pure_matrix, pure_times_quat_matrix,
    quat_times_pure_matrix, right_pure_matrix, Quat,
};
use crate::config::QuaternionBlock;
use crate::earth;
use crate::state::{
    BAX, BGX, CE, CN, N, N_ACCEL_BIAS, N_ATTITUDE, N_DRIVING, N_DYNAMIC, N_GYRO_BIAS, N_VELOCITY,
    PE, PN, Q0, VE, VN,
};
use nalgebra::{Matrix4, SMatrix, Vector3};

/// An N×N matrix of the error state (N = 17).
pub type MatN = SMatrix<f64, N, N>;

/// The nominal point the error model is linearised about.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nominal {
    /// NED velocity [m/s].
    pub v_n: Vector3<f64>,
    /// Body-to-NED quaternion.
    pub q_bn: Quat,
    /// Compensated specific force f^b [m/s²] (mean over the propagation interval).
    pub f_b: Vector3<f64>,
    /// Compensated body rate ω_ib^b [rad/s] (mean over the propagation interval).
    pub omega_ib_b: Vector3<f64>,
    /// Latitude \[rad\].
    pub lat: f64,
    /// Height \[m\].
    pub h: f64,
    /// Sea-current correlation time τ \[s\].
    pub tau: f64,
}

/// Continuous-time system matrix F of eq. (9).
pub fn system_matrix(nom: &Nominal, block: QuaternionBlock) -> MatN {
    let mut f = MatN::zeros();
    let c = dcm(&nom.q_bn);
    let omega_ie_n = earth::omega_ie_n(nom.lat);
    let omega_en_n = earth::omega_en_n(nom.lat, nom.h, &nom.v_n);
    let omega_in_n = omega_ie_n + omega_en_n;
    let d_rho = earth::omega_en_n_jacobian(nom.lat, nom.h);
    let w = 2.0 * omega_ie_n + omega_en_n;

    // δV rows.
    for j in 0..N_VELOCITY {
        let dw = d_rho.column(j).into_owned();
        let e_j = Vector3::ith(j, 1.0);
        let da = -dw.cross(&nom.v_n) - w.cross(&e_j);
        f[(VN, VN + j)] = da[0];
        f[(VE, VN + j)] = da[1];
    }
    let a_vq = dcm_times_vector_jacobian(&nom.q_bn, &nom.f_b);
    for i in 0..N_VELOCITY {
        for k in 0..N_ATTITUDE {
            f[(VN + i, Q0 + k)] = a_vq[(i, k)];
        }
        for k in 0..N_ACCEL_BIAS {
            f[(VN + i, BAX + k)] = c[(i, k)];
        }
    }

    // δq rows.
    let a_qq = match block {
        QuaternionBlock::Derived => {
            0.5 * (right_pure_matrix(&nom.omega_ib_b) - left_pure_matrix(&omega_in_n))
        }
        QuaternionBlock::AsPrinted => printed_quaternion_block(&nom.omega_ib_b, &omega_in_n),
    };
    let a_qv = -0.5 * pure_times_quat_matrix(&nom.q_bn) * d_rho;
    let a_qg = 0.5 * quat_times_pure_matrix(&nom.q_bn);
    for i in 0..N_ATTITUDE {
        for k in 0..N_ATTITUDE {
            f[(Q0 + i, Q0 + k)] = a_qq[(i, k)];
        }
        for k in 0..N_VELOCITY {
            f[(Q0 + i, VN + k)] = a_qv[(i, k)];
        }
        for k in 0..N_GYRO_BIAS {
            f[(Q0 + i, BGX + k)] = a_qg[(i, k)];
        }
    }

    // Position rows, and the position columns of the velocity and attitude rows.
    let rm = earth::meridian_radius(nom.lat) + nom.h;
    let rt = earth::transverse_radius(nom.lat) + nom.h;
    let (sl, cl) = nom.lat.sin_cos();
    let d = rt * cl;
    let d_prime = earth::transverse_radius_derivative(nom.lat) * cl - rt * sl;
    f[(PN, VN)] = 1.0;
    f[(PE, VE)] = 1.0;
    f[(PE, PN)] = -nom.v_n[1] * d_prime / (d * rm);
    f[(PE, PE)] = nom.v_n[0] * d_prime / (d * rm);
    let dwie = earth::omega_ie_n_lat_derivative(nom.lat);
    let dwen = earth::omega_en_n_lat_derivative(nom.lat, nom.h, &nom.v_n);
    let dv = -(2.0 * dwie + dwen).cross(&nom.v_n) / rm;
    f[(VN, PN)] = dv[0];
    f[(VE, PN)] = dv[1];
    let dq = -0.5 * pure_times_quat_matrix(&nom.q_bn) * ((dwie + dwen) / rm);
    for i in 0..N_ATTITUDE {
        f[(Q0 + i, PN)] = dq[i];
    }

    // Sea current: first-order Markov.
    f[(CN, CN)] = -1.0 / nom.tau;
    f[(CE, CE)] = -1.0 / nom.tau;
    f
}

/// Eq. (12)'s quaternion block exactly as printed in the paper (see [`QuaternionBlock`]).
pub fn printed_quaternion_block(w_b: &Vector3<f64>, w_n: &Vector3<f64>) -> Matrix4<f64> {
    let (wx, wy, wz) = (w_b[0], w_b[1], w_b[2]);
    let (wn, we, wd) = (w_n[0], w_n[1], w_n[2]);
    Matrix4::new(
        0.0,
        -wx + wn,
        -wy + we,
        -wz + wd, //
        wx - wn,
        0.0,
        -wz + wd,
        -(wy + we), //
        wy - we,
        -(wx + wn),
        0.0,
        wx + wn, //
        wz - wd,
        wy + we,
        -(wx + wn),
        0.0,
    )
}

/// Continuous process-noise spectral density `G Q Gᵀ` for white accelerometer noise
/// `noise_accel` [m/s²/√Hz] and gyro noise `noise_gyro` [rad/s/√Hz] on each body axis, and the
/// current's driving noise `2σ_c²/τ`.
pub fn process_noise_density(
    nom: &Nominal,
    noise_accel: f64,
    noise_gyro: f64,
    sigma_current: f64,
) -> MatN {
    let mut q = MatN::zeros();
    let c = dcm(&nom.q_bn);
    let c2 = c.fixed_rows::<N_VELOCITY>(0); // the north and east rows
    let qv = c2 * c2.transpose() * noise_accel.powi(2);
    let psi = quat_times_pure_matrix(&nom.q_bn);
    let qq = psi * psi.transpose() * (0.25 * noise_gyro.powi(2));
    q.fixed_view_mut::<N_VELOCITY, N_VELOCITY>(VN, VN)
        .copy_from(&qv);
    q.fixed_view_mut::<N_ATTITUDE, N_ATTITUDE>(Q0, Q0)
        .copy_from(&qq);
    let qc = 2.0 * sigma_current.powi(2) / nom.tau;
    q[(CN, CN)] = qc;
    q[(CE, CE)] = qc;
    q
}

/// Discretises `(F, GQGᵀ)` over `dt` \[s\] to second order (Φ = I + F dt + F²dt²/2,
/// Q_d = Q dt + (FQ + QFᵀ)dt²/2 + FQFᵀ dt³/3), with the decoupled current block replaced by
/// its exact discretisation (`e^{−dt/τ}`, `σ_c²(1 − e^{−2dt/τ})`).
pub fn discretize(f: &MatN, q: &MatN, dt: f64, tau: f64, sigma_current: f64) -> (MatN, MatN) {
    let fdt = f * dt;
    let phi = MatN::identity() + fdt + fdt * fdt * 0.5;
    let fq = f * q;
    let mut qd = q * dt
        + (fq + fq.transpose()) * (0.5 * dt * dt)
        + fq * f.transpose() * (dt * dt * dt / 3.0);
    let mut phi = phi;
    let decay = (-dt / tau).exp();
    let qc = sigma_current.powi(2) * (1.0 - decay * decay);
    for k in [CN, CE] {
        for j in 0..N {
            phi[(k, j)] = 0.0;
            phi[(j, k)] = 0.0;
            qd[(k, j)] = 0.0;
            qd[(j, k)] = 0.0;
        }
        phi[(k, k)] = decay;
        qd[(k, k)] = qc;
    }
    (phi, qd)
}

/// `P ← Φ P Φᵀ + Q_d` for the same second-order Φ and Q_d as [`discretize`] (current block
/// exact), computed by blocks: only the 8 rows of δV, δq and δp have dynamics (A = F_dd, driven by
/// the sensor states through B = F_db), the sensor and log states are constant and the current
/// only decays. About a tenth of the dense products; `tests/optimised.rs` checks it against
/// [`discretize`] + [`crate::kalman::propagate`].
pub fn propagate_blocked(p: &mut MatN, f: &MatN, q: &MatN, dt: f64, tau: f64, sigma_current: f64) {
    // The block layout of the state table (checked at compile time in `crate::state`): the
    // D dynamic states first, from index 0, then the B bias states that drive them.
    const D: usize = N_DYNAMIC; // δV_N, δV_E, δq0..δq3, δp_N, δp_E
    const B: usize = N_DRIVING; // the accelerometer and gyro bias residuals
    const K: usize = D + B;
    let a = f.fixed_view::<D, D>(0, 0).into_owned();
    let b = f.fixed_view::<D, B>(0, D).into_owned();
    let q_dd = q.fixed_view::<D, D>(0, 0).into_owned();
    let adt = a * dt;
    let mut m = SMatrix::<f64, D, K>::zeros();
    m.fixed_view_mut::<D, D>(0, 0)
        .copy_from(&(SMatrix::<f64, D, D>::identity() + adt + adt * adt * 0.5));
    let bdt = b * dt;
    m.fixed_view_mut::<D, B>(0, D)
        .copy_from(&(bdt + adt * bdt * 0.5));
    let aq = a * q_dd;
    let qd_dd = q_dd * dt
        + (aq + aq.transpose()) * (0.5 * dt * dt)
        + aq * a.transpose() * (dt * dt * dt / 3.0);
    let decay = (-dt / tau).exp();
    let qc = sigma_current.powi(2) * (1.0 - decay * decay);

    let t = m * p.fixed_view::<K, N>(0, 0); // rows δV, δq of Φ P
    let p_dd = t.fixed_view::<D, K>(0, 0) * m.transpose() + qd_dd;
    for i in 0..D {
        for j in 0..D {
            p[(i, j)] = 0.5 * (p_dd[(i, j)] + p_dd[(j, i)]);
        }
        for j in D..N {
            let v = if j >= CN {
                t[(i, j)] * decay
            } else {
                t[(i, j)]
            };
            p[(i, j)] = v;
            p[(j, i)] = v;
        }
    }
    for i in D..CN {
        for j in [CN, CE] {
            p[(i, j)] *= decay;
            p[(j, i)] = p[(i, j)];
        }
    }
    for i in [CN, CE] {
        for j in [CN, CE] {
            p[(i, j)] = p[(i, j)] * decay * decay;
        }
        p[(i, i)] += qc;
    }
}
