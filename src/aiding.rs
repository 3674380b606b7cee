//! The measurements, each as `(z, H, R)`: the E.M. log of eq. (13) and the position fix.
//!
//! # The log
//!
//! The log reads `V_log = (1 + s)·u + b + η_x`, with `u` the forward speed through the water;
//! the lateral speed through the water is taken as zero with its own white noise `η_y`. The
//! filter corrects the reading with its estimates, `u_c = (V_log − b̂)/(1 + ŝ)`, predicts the
//! ground velocity `C_b^n [u_c, 0, 0]ᵀ + ĉ`, and measures
//!
//! `z = V_INS^{N,E} − (C_b^n [u_c, 0, 0]ᵀ)^{N,E} − ĉ`.
//!
//! Linearised in the error states (see [`crate::state`] for signs):
//! `H = [I₂ | −∂(C e₁)/∂Q·u | 0 | 0 | −C_{:,1}·u/(1+ŝ) | −C_{:,1}/(1+ŝ) | I₂]` (rows N, E),
//! i.e. the paper's columns; its current column is `+I` because the current state here is the
//! water's velocity over ground (the paper's −1 is the opposite sign convention).
//! `R = C₂ₓ₂ diag(σ²/(1+ŝ)², σ²) C₂ₓ₂ᵀ`, the log noise along body x and y rotated to N, E.
//!
//! The speed `u` in H is given by the caller (the filter passes its low-pass-filtered log
//! reading, corrected with ŝ and b̂). It must not be the raw reading — whose noise would
//! correlate with the innovation — nor the INS's predicted speed through water
//! `(C_n^b (V_INS − ĉ))_x`, whose fluctuations are the error states themselves: both make the
//! filter see speed variations that are not there, a false observability that separates
//! scale factor from bias at constant speed (`docs/model.md` §9, "The speed in H"; the Monte
//! Carlo with a 0.03 m/s log shows rms(error/σ) of the scale factor ≈ 2.8 at 1500 s with the
//! predicted speed, 1.0 with a constant one: `docs/results.md`).

use crate::attitude::{dcm, dcm_partials, dcm_times_vector_jacobian, Quat};
use crate::earth;
use crate::state::{BGX, CN, LB, M, N, PE, PN, Q0, SF, VN};
use nalgebra::{Matrix3, SMatrix, Vector2, Vector3};

/// A 2×15 measurement matrix.
pub type MatH = SMatrix<f64, M, N>;

/// A 2-D measurement ready for the Kalman update (north and east components).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Innovation z, north and east (m/s for the log, m for a fix).
    pub z: Vector2<f64>,
    /// Measurement matrix.
    pub h: MatH,
    /// Measurement-noise covariance (m²/s² for the log, m² for a fix).
    pub r: SMatrix<f64, 2, 2>,
}

/// The estimates of the log errors and the current that the measurement uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogEstimates {
    /// Estimated scale factor ŝ [-].
    pub scale_factor: f64,
    /// Estimated bias b̂ [m/s].
    pub bias: f64,
    /// Estimated current ĉ (water over ground) north, east [m/s].
    pub current: Vector2<f64>,
}

/// Forms `(z, H, R)` from the INS velocity `v_n` [m/s], attitude `q_bn`, the log reading
/// `log_speed` [m/s], the speed through water `u_h` [m/s] to linearise with, the estimates,
/// and the log noise `sigma_log` [m/s per axis].
pub fn log_measurement(
    v_n: &Vector3<f64>,
    q_bn: &Quat,
    log_speed: f64,
    u_h: f64,
    est: &LogEstimates,
    sigma_log: f64,
) -> Measurement {
    let c = dcm(q_bn);
    let one_s = 1.0 + est.scale_factor;
    let u_c = (log_speed - est.bias) / one_s;
    let c1 = c.column(0);
    let z = Vector2::new(
        v_n[0] - c1[0] * u_c - est.current[0],
        v_n[1] - c1[1] * u_c - est.current[1],
    );

    let mut h = MatH::zeros();
    h[(0, VN)] = 1.0;
    h[(1, VN + 1)] = 1.0;
    let att = dcm_times_vector_jacobian(q_bn, &Vector3::new(u_h, 0.0, 0.0));
    for i in 0..2 {
        for k in 0..4 {
            h[(i, Q0 + k)] = -att[(i, k)];
        }
        h[(i, SF)] = -c1[i] * u_h / one_s;
        h[(i, LB)] = -c1[i] / one_s;
        h[(i, CN + i)] = 1.0;
    }
    let c2 = c.fixed_view::<2, 2>(0, 0);
    let d = SMatrix::<f64, 2, 2>::new((sigma_log / one_s).powi(2), 0.0, 0.0, sigma_log.powi(2));
    let r = c2 * d * c2.transpose();
    Measurement {
        z,
        h,
        r: 0.5 * (r + r.transpose()),
    }
}

/// Where the log's sensor sits and how the body turns: what the lever-arm term of
/// [`installed_log_measurement`] needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeverArm {
    /// Position of the log's sensor relative to the IMU, body axes `r^b` \[m\].
    pub r_b: Vector3<f64>,
    /// Compensated body rate `ω̂_ib^b` [rad/s] (gyro minus its estimated bias).
    pub omega_ib_b: Vector3<f64>,
    /// Earth rate `ω_ie^n` [rad/s] at the INS latitude.
    pub omega_ie_n: Vector3<f64>,
}

/// The lateral (athwartships) reading of a dual-axis log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralReading {
    /// Lateral speed through the water at the log's position, body y (starboard) [m/s].
    pub speed: f64,
    /// Its white noise, 1σ per update [m/s].
    pub sigma: f64,
}

/// The log measurement of an installed log: [`log_measurement`] with the lever arm `lever`
/// (the log measures the water velocity at its own position `r`) and, for a dual-axis log,
/// the lateral reading `lateral` in place of the zero-lateral-speed constraint.
///
/// # Model
///
/// The point `P` of the log's sensor is at `R + C_b^e r`; its velocity over ground is
/// `V + C_b^n (ω_eb^b × r)` with `ω_eb^b = ω_ib^b − C_n^b ω_ie^n`, the body's rate relative
/// to the Earth (the transport rate does not enter: `V` and the current are velocities
/// relative to the Earth, not to the navigation frame). The water moves with the current `c`,
/// so the log, along body x (and y), measures `w_P = C_n^b (V − c) + ω_eb^b × r`.
///
/// The filter predicts the body-axes water velocity at the IMU
/// `w = [u_c, v_y, 0]ᵀ − M (ω̂_eb^b × r)`, with `u_c` the corrected forward reading,
/// `v_y` the lateral reading (0 without one: the paper's constraint, which holds at the IMU,
/// the vehicle's reference point) and `M = diag(1, m_y, 0)` the axes the log measures
/// (`m_y = 1` with a lateral reading, else 0), and measures
/// `z = V_INS^{N,E} − (C_b^n w)^{N,E} − ĉ`.
///
/// # Jacobian
///
/// With `d = w − [u_c, 0, 0]ᵀ` the part this function adds to [`log_measurement`]'s `z`, and
/// the error states of [`crate::state`] (`δq` computed − true, the gyro residual
/// `B_g = b_g − b̂_g`, so `ω̂_ib^b = ω_ib^b + B_g`):
///
/// - gyro bias: `∂z/∂B_g = −C M [r×]` (from `∂(ω × r)/∂ω = −[r×]`);
/// - attitude: `∂z/∂δq_i = −(∂C/∂q_i) d − C M (((∂C/∂q_i)ᵀ ω_ie^n) × r)`, the rotation of `d`
///   and the attitude dependence of the Earth-rate part of `ω_eb^b`;
/// - the other columns are [`log_measurement`]'s (the lateral reading has no scale-factor or
///   bias state: it is taken as calibrated).
///
/// Neglected: the gyro noise in `ω̂` (1σ ≈ 1e-5 rad/s per 50 Hz sample at the default noise,
/// 3e-5 m/s at 3 m), and the latitude dependence of `ω_ie^n` (≈ 1e-11 m/s per metre of
/// position error). With the lateral reading, `R`'s body-y variance is `σ_y²` instead of
/// `σ_log²`. With `r = 0` and no lateral reading the result is [`log_measurement`]'s, bit for
/// bit.
#[allow(clippy::too_many_arguments)]
pub fn installed_log_measurement(
    v_n: &Vector3<f64>,
    q_bn: &Quat,
    log_speed: f64,
    u_h: f64,
    est: &LogEstimates,
    sigma_log: f64,
    lever: &LeverArm,
    lateral: Option<&LateralReading>,
) -> Measurement {
    let mut m = log_measurement(v_n, q_bn, log_speed, u_h, est, sigma_log);
    let has_lever = lever.r_b != Vector3::zeros();
    if !has_lever && lateral.is_none() {
        return m;
    }
    let c = dcm(q_bn);
    let r = &lever.r_b;
    let m_y = if lateral.is_some() { 1.0 } else { 0.0 };
    let mask = Vector3::new(1.0, m_y, 0.0);
    let omega_eb_b = lever.omega_ib_b - c.transpose() * lever.omega_ie_n;
    let d = Vector3::new(0.0, lateral.map_or(0.0, |l| l.speed), 0.0)
        - mask.component_mul(&omega_eb_b.cross(r));
    let cd = c * d;
    m.z[0] -= cd[0];
    m.z[1] -= cd[1];
    // Attitude: −(∂C/∂q_i) d − C M (((∂C/∂q_i)ᵀ ω_ie) × r).
    let partials = dcm_partials(q_bn);
    for (k, dc) in partials.iter().enumerate() {
        let dw = mask.component_mul(&(dc.transpose() * lever.omega_ie_n).cross(r));
        let col = dc * d + c * dw;
        m.h[(0, Q0 + k)] -= col[0];
        m.h[(1, Q0 + k)] -= col[1];
    }
    if has_lever {
        // Gyro bias: −C M [r×].
        let r_cross = r.cross_matrix();
        let g = c * Matrix3::from_diagonal(&mask) * r_cross;
        for i in 0..2 {
            for k in 0..3 {
                m.h[(i, BGX + k)] = -g[(i, k)];
            }
        }
    }
    if let Some(l) = lateral {
        let one_s = 1.0 + est.scale_factor;
        let c2 = c.fixed_view::<2, 2>(0, 0);
        let dm = SMatrix::<f64, 2, 2>::new((sigma_log / one_s).powi(2), 0.0, 0.0, l.sigma.powi(2));
        let rr = c2 * dm * c2.transpose();
        m.r = 0.5 * (rr + rr.transpose());
    }
    m
}

/// A position fix (surface GNSS, USBL): geodetic latitude and longitude \[rad\] with a 1σ
/// \[m\] per horizontal axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionFix {
    /// Latitude \[rad\].
    pub latitude: f64,
    /// Longitude \[rad\].
    pub longitude: f64,
    /// 1σ per horizontal axis (north, east) \[m\].
    pub sigma: f64,
}

/// Forms `(z, H, R)` of a position fix against the INS position `lat`, `lon` \[rad\] at
/// height `h` \[m\]: `z = [(L − L_fix)(R_m + h), wrap(λ − λ_fix)(R_t + h) cos L]` \[m\], the
/// position error in metres (see [`crate::state::PN`]), so `H` selects the position states
/// and `R = σ² I`.
pub fn position_fix_measurement(lat: f64, lon: f64, h: f64, fix: &PositionFix) -> Measurement {
    let rm = earth::meridian_radius(lat) + h;
    let rt = earth::transverse_radius(lat) + h;
    let z = Vector2::new(
        (lat - fix.latitude) * rm,
        earth::wrap_pi(lon - fix.longitude) * rt * lat.cos(),
    );
    let mut hm = MatH::zeros();
    hm[(0, PN)] = 1.0;
    hm[(1, PE)] = 1.0;
    let var = fix.sigma * fix.sigma;
    Measurement {
        z,
        h: hm,
        r: SMatrix::<f64, 2, 2>::new(var, 0.0, 0.0, var),
    }
}
