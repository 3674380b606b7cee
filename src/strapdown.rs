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
use crate::earth;
use nalgebra::Vector3;

/// The navigation solution of the INS.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    /// Geodetic latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\], in (−π, π].
    pub lon: f64,
    /// Height above the ellipsoid \[m\] (held).
    pub h: f64,
    /// NED velocity V^n [m/s] (V_D held at 0).
    pub v_n: Vector3<f64>,
    /// Body-to-NED attitude quaternion (unit).
    pub q_bn: Quat,
}

/// A memo of the earth quantities around an anchor latitude, so that the mechanization
/// needs no transcendental call, square root or division to get them at the start of a step.
///
/// The anchor is a pure function of the latitude (`L` truncated to a multiple of 2⁻¹⁶ rad,
/// about 100 m). At `L = anchor + δ` (|δ| < 2⁻¹⁶): `sin L`, `cos L` follow from the anchor's
/// by a Taylor offset (truncation error δ⁴/24 < 3e-21), and `1/(R_m + h)`, `1/(R_t + h)`
/// (and, within ±74.5°, `1/cos L` and `tan L`) from cubics in `u = δ·2¹⁶ ∈ (−1, 1)` that
/// interpolate them at the four Chebyshev nodes of that interval. The interpolation error is
/// f⁗·(2⁻¹⁶)⁴/(24·8): below 1e-21 of the radii (their fourth derivatives are of order e²)
/// and below 1e-17 of `1/cos L`, `tan L` within ±74.5°; with the rounding of the node
/// values, the memo is within 2e-15 of a direct computation. What the memo gives does not
/// depend on what it held before (a refill is a pure function of the anchor and `h`), so a
/// restored or fresh memo gives the same bits. It takes part in no comparison (`==` is
/// always true).
#[derive(Clone, Copy, Debug)]
pub struct LatitudeMemo {
    /// The anchor's key `⌊L·2¹⁶⌋` (towards zero), `None` when empty.
    key: Option<i64>,
    /// The height the radii were filled for (its bits).
    h_bits: u64,
    /// The anchor latitude \[rad\].
    lat: f64,
    /// sin and cos of the anchor.
    sin: f64,
    cos: f64,
    /// Monomial coefficients in `u` of the interpolating cubics of 1/(R_m + h) and
    /// 1/(R_t + h) \[1/m\].
    inv_rm_h: [f64; 4],
    inv_rt_h: [f64; 4],
    /// The same for 1/cos L and tan L, when the cell is within ±[`LatitudeMemo::CUBIC_COS`]
    /// (`cos_cubic`); nearer the poles they are computed directly.
    inv_cos: [f64; 4],
    tan: [f64; 4],
    cos_cubic: bool,
}

impl Default for LatitudeMemo {
    fn default() -> Self {
        LatitudeMemo {
            key: None,
            h_bits: 0,
            lat: 0.0,
            sin: 0.0,
            cos: 1.0,
            inv_rm_h: [0.0; 4],
            inv_rt_h: [0.0; 4],
            inv_cos: [0.0; 4],
            tan: [0.0; 4],
            cos_cubic: false,
        }
    }
}

impl PartialEq for LatitudeMemo {
    /// A cache: never a difference between two filters.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl LatitudeMemo {
    /// Anchor spacing: 2¹⁶ anchors per radian.
    const SCALE: f64 = 65_536.0;
    /// Largest |anchor| \[rad\] (74.5°) for which 1/cos L and tan L are interpolated too: there
    /// their fourth derivatives keep the cubics' error below 1e-21 relative.
    const CUBIC_COS: f64 = 1.3;

    /// Refills the memo if `lat` is outside its anchor cell or `h` changed; returns the
    /// offset `δ = L − anchor` \[rad\].
    #[inline]
    fn anchor(&mut self, lat: f64, h: f64) -> f64 {
        // Saturating conversion; a NaN latitude gives key 0 and NaN results.
        let key = (lat * Self::SCALE) as i64;
        if Some(key) != self.key || h.to_bits() != self.h_bits {
            self.refill(key, h);
        }
        lat - self.lat
    }

    /// The earth quantities at latitude `lat` \[rad\] and height `h` \[m\].
    #[inline]
    fn earth(&mut self, lat: f64, h: f64) -> HotEarth {
        let d = self.anchor(lat, h);
        let (sin_lat, cos_lat) = offset_sin_cos(self.sin, self.cos, d);
        let u = d * Self::SCALE;
        let cubic = |c: &[f64; 4]| c[0] + u * (c[1] + u * (c[2] + u * c[3]));
        let (tan_lat, inv_cos_lat) = if self.cos_cubic {
            (cubic(&self.tan), cubic(&self.inv_cos))
        } else {
            let inv_cos_lat = 1.0 / cos_lat;
            (sin_lat * inv_cos_lat, inv_cos_lat)
        };
        HotEarth {
            sin_lat,
            cos_lat,
            tan_lat,
            inv_cos_lat,
            inv_rm_h: cubic(&self.inv_rm_h),
            inv_rt_h: cubic(&self.inv_rt_h),
        }
    }

    #[cold]
    fn refill(&mut self, key: i64, h: f64) {
        let lat = key as f64 / Self::SCALE;
        let (sin, cos) = lat.sin_cos();
        // Chebyshev interpolation at u_i = cos θ_i, θ_i = (2i + 1)π/8: with f_i the values,
        // a_k = (2/4) Σ f_i cos(kθ_i) (a_0 with 1/4), p = Σ a_k T_k(u); then in monomials
        // (T_2 = 2u² − 1, T_3 = 4u³ − 3u).
        let mut a = [[0.0; 4]; 4]; // 1/(R_m+h), 1/(R_t+h), 1/cos L, tan L
        for i in 0..4 {
            let theta = (2 * i + 1) as f64 * std::f64::consts::PI / 8.0;
            let (s_i, c_i) = (lat + theta.cos() / Self::SCALE).sin_cos();
            let e = HotEarth::new(s_i, c_i, h);
            let f = [e.inv_rm_h, e.inv_rt_h, 1.0 / c_i, s_i / c_i];
            for k in 0..4 {
                let w = if k == 0 { 0.25 } else { 0.5 } * (k as f64 * theta).cos();
                for (a_j, f_j) in a.iter_mut().zip(f) {
                    a_j[k] += w * f_j;
                }
            }
        }
        let monomial = |a: [f64; 4]| [a[0] - a[2], a[1] - 3.0 * a[3], 2.0 * a[2], 4.0 * a[3]];
        *self = LatitudeMemo {
            key: Some(key),
            h_bits: h.to_bits(),
            lat,
            sin,
            cos,
            inv_rm_h: monomial(a[0]),
            inv_rt_h: monomial(a[1]),
            inv_cos: monomial(a[2]),
            tan: monomial(a[3]),
            cos_cubic: lat.abs() <= Self::CUBIC_COS,
        };
    }
}

/// `(sin(a + d), cos(a + d))` from `sin a`, `cos a` for a small `d` \[rad\], with sin and cos
/// of `d` by their series to third order (relative error ≲ d⁴/24).
#[inline]
fn offset_sin_cos(sin_a: f64, cos_a: f64, d: f64) -> (f64, f64) {
    let d2 = 0.5 * d * d;
    let sd = d * (1.0 - d * d * (1.0 / 6.0));
    (
        sin_a * (1.0 - d2) + cos_a * sd,
        cos_a * (1.0 - d2) - sin_a * sd,
    )
}

/// The earth quantities the mechanization uses at one point (no gravity: with `V_D` held,
/// it does not enter the horizontal channels).
#[derive(Clone, Copy)]
struct HotEarth {
    sin_lat: f64,
    cos_lat: f64,
    tan_lat: f64,
    inv_cos_lat: f64,
    inv_rm_h: f64,
    inv_rt_h: f64,
}

impl HotEarth {
    /// From `sin L`, `cos L` and `h`: one square root and three independent divisions.
    /// With `D = 1 − e² sin²L`, `R_t = a/√D` and `R_m = a(1 − e²)/D^{3/2}`, so
    /// `1/(R_t + h) = √D/(a + h√D)` and `1/(R_m + h) = D^{3/2}/(a(1 − e²) + h D^{3/2})`.
    #[inline]
    fn new(sin_lat: f64, cos_lat: f64, h: f64) -> Self {
        let d = 1.0 - earth::E2 * (sin_lat * sin_lat);
        let sqrt_d = d.sqrt();
        let d_3_2 = d * sqrt_d;
        let inv_cos_lat = 1.0 / cos_lat;
        HotEarth {
            sin_lat,
            cos_lat,
            tan_lat: sin_lat * inv_cos_lat,
            inv_cos_lat,
            inv_rm_h: d_3_2 / (earth::A * (1.0 - earth::E2) + h * d_3_2),
            inv_rt_h: sqrt_d / (earth::A + h * sqrt_d),
        }
    }

    /// The first-order sensitivities `(∂ ln(1/(R_m+h))/∂L, ∂ ln(1/(R_t+h))/∂L)` [1/rad]:
    /// with `k = e² sin L cos L / D`, `R_m' = 3k R_m` and `R_t' = k R_t`, so
    /// `∂ ln(1/(R+h))/∂L = −R'/(R+h) = −(R'/R)(1 − h/(R+h))`. One division, independent of
    /// the offset (it runs beside the step's other work).
    #[inline]
    fn radius_sensitivities(&self, h: f64) -> (f64, f64) {
        let s2 = self.sin_lat * self.sin_lat;
        let k = earth::E2 * self.sin_lat * self.cos_lat / (1.0 - earth::E2 * s2);
        (
            -3.0 * k * (1.0 - h * self.inv_rm_h),
            -k * (1.0 - h * self.inv_rt_h),
        )
    }

    /// The quantities at `L + δ` for the small latitude offset `δ` \[rad\] of one half step.
    /// `sin`, `cos` by [`offset_sin_cos`]; for |δ| < 3e-8 rad and |δ tan L| < 1e-6 (a half
    /// step at up to 38 m/s at 50 Hz, away from the poles) the reciprocals follow without a
    /// square root or division: `1/cos(L+δ) = (1/cos L)/(1 − x)`, `x = (1 − cos δ) + tan L
    /// sin δ`, as `1 + x + x²` (error x³ < 1e-18), and `1/(R+h)` to first order with the
    /// sensitivities `sens` of [`HotEarth::radius_sensitivities`] (error ≈ e²δ² < 1e-17).
    /// Otherwise they are computed afresh ([`HotEarth::new`]).
    #[inline]
    fn offset(&self, delta: f64, h: f64, sens: (f64, f64)) -> Self {
        let (s1, c1) = offset_sin_cos(self.sin_lat, self.cos_lat, delta);
        if !(delta.abs() < 3e-8 && (self.tan_lat * delta).abs() < 1e-6) {
            return HotEarth::new(s1, c1, h);
        }
        let half_d2 = 0.5 * delta * delta;
        let sin_d = delta * (1.0 - delta * delta * (1.0 / 6.0));
        let x = half_d2 + self.tan_lat * sin_d;
        let inv_cos_lat = self.inv_cos_lat + self.inv_cos_lat * (x * (1.0 + x));
        HotEarth {
            sin_lat: s1,
            cos_lat: c1,
            tan_lat: s1 * inv_cos_lat,
            inv_cos_lat,
            inv_rm_h: self.inv_rm_h + (self.inv_rm_h * sens.0) * delta,
            inv_rt_h: self.inv_rt_h + (self.inv_rt_h * sens.1) * delta,
        }
    }

    /// 2ω_ie^n + ω_en^n and ω_in^n = ω_ie^n + ω_en^n for the velocity `(v_n, v_e)`.
    #[inline]
    fn rates(&self, v_n: f64, v_e: f64) -> ([f64; 3], [f64; 3]) {
        let ie = [
            earth::OMEGA_IE * self.cos_lat,
            -earth::OMEGA_IE * self.sin_lat,
        ];
        let e = v_e * self.inv_rt_h;
        let en = [e, -v_n * self.inv_rm_h, -e * self.tan_lat];
        (
            [2.0 * ie[0] + en[0], en[1], 2.0 * ie[1] + en[2]],
            [ie[0] + en[0], en[1], ie[1] + en[2]],
        )
    }
}

/// The quaternion of the rotation vector `phi` with `|phi|² = a2` (as
/// [`quat_from_rotation_vector`], to which it defers away from zero).
#[inline]
fn rotation_quat(phi: [f64; 3], a2: f64) -> Quat {
    if a2 < 1e-8 {
        // The navigation frame's rotation (|φ| ~ 1e-6): the series of
        // `quat_from_rotation_vector` to its second term; the dropped ones, below
        // a2³/46080 < 3e-29, are far under half an ulp of the result.
        use crate::attitude::series::*;
        let c = 1.0 - a2 * (C1 - a2 * C2);
        let s = 0.5 - a2 * (S1 - a2 * S2);
        Quat::new(c, phi[0] * s, phi[1] * s, phi[2] * s)
    } else if a2 < 1e-4 {
        let (c, s) = crate::attitude::half_angle_series(a2);
        Quat::new(c, phi[0] * s, phi[1] * s, phi[2] * s)
    } else {
        quat_from_rotation_vector(&Vector3::from(phi))
    }
}

/// `|x|²` summed in the order nalgebra's `norm_squared` uses.
#[inline]
fn norm2(x: [f64; 3]) -> f64 {
    x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
}

/// Advances `nav` by `dt` \[s\] with held body rate `omega_ib_b` [rad/s] and specific force
/// `f_b` [m/s²] (both already compensated for the estimated sensor biases).
///
/// The scheme of [`step_reference`], computed without repeating work (see [`step_cached`]);
/// this entry point uses a fresh [`LatitudeMemo`] (one `sin_cos`). A caller stepping one
/// state repeatedly should keep a memo and call [`step_cached`].
#[inline]
pub fn step(nav: &mut NavState, dt: f64, omega_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) {
    step_cached(nav, &mut LatitudeMemo::default(), dt, omega_ib_b, f_b);
}

/// [`step`] with a latitude memo kept by the caller: the same scheme as [`step_reference`],
/// without its repeated work. `sin L`, `cos L`, `tan L` and the reciprocals come from the
/// memo (no transcendental call, square root or division);
/// the mid-step earth quantities from a Taylor offset of the start's (no square root or
/// division on the step's critical path); the half-step rotation vectors
/// are the full-step ones scaled by ½ (exactly, so their squared norms are too); reciprocals
/// replace repeated divisions; the vertical components that the held `V_D = 0` discards (and
/// with them gravity) are not computed. `tests/optimised.rs` checks that this and
/// [`step_reference`] agree to 1e-12 over the paper's scenario. (Composing the full-step
/// rotations from the half-step ones would save two series evaluations, but its round-off,
/// amplified by the weakly observable accelerometer bias, exceeds that bound.)
#[inline(always)]
pub fn step_cached(
    nav: &mut NavState,
    memo: &mut LatitudeMemo,
    dt: f64,
    omega_ib_b: &Vector3<f64>,
    f_b: &Vector3<f64>,
) {
    let h = nav.h;
    let (vn, ve, vd) = (nav.v_n[0], nav.v_n[1], nav.v_n[2]);
    let e0 = memo.earth(nav.lat, h);
    let sens = e0.radius_sensitivities(h);
    let (a0, omega_in) = e0.rates(vn, ve);

    // Attitude: Q(n) = q(−ω_in^n dt) ⊗ Q(n−1) ⊗ q(ω_ib^b dt), and the same with dt/2 for the
    // mid-step attitude.
    let phi_b = [dt * omega_ib_b[0], dt * omega_ib_b[1], dt * omega_ib_b[2]];
    let phi_n = [-dt * omega_in[0], -dt * omega_in[1], -dt * omega_in[2]];
    let (a2_b, a2_n) = (norm2(phi_b), norm2(phi_n));
    let half = |x: [f64; 3]| [0.5 * x[0], 0.5 * x[1], 0.5 * x[2]];
    let q_b_half = rotation_quat(half(phi_b), 0.25 * a2_b);
    let q_n_half = rotation_quat(half(phi_n), 0.25 * a2_n);
    // The mid-step attitude only rotates f^b: associated as q_n ⊗ (Q ⊗ q_b), its body part
    // runs beside the earth-rate chain (a rounding difference within tests/optimised.rs's
    // bound). The full step keeps the reference's association: the filter's estimates are
    // sensitive to the attitude's own round-off (re-associating it costs 1.9e-12).
    let q_mid = quat_mul(&q_n_half, &quat_mul(&nav.q_bn, &q_b_half));
    let q_new = quat_mul(
        &quat_mul(&rotation_quat(phi_n, a2_n), &nav.q_bn),
        &rotation_quat(phi_b, a2_b),
    );
    // Divided by the norm, as the reference does: multiplying by its reciprocal instead
    // rounds differently, and the attitude's round-off, fed back through the filter, moves
    // the accelerometer-bias estimate by 2e-12 of its scale over the paper's run.
    nav.q_bn = q_new / q_new.norm();

    // Velocity: the horizontal rows of C_b^n(mid) f^b dt; predictor with start-of-step rates,
    // corrector with mid-step rates.
    let (q0, q1, q2, q3) = (q_mid[0], q_mid[1], q_mid[2], q_mid[3]);
    let inv_n = 1.0 / q_mid.norm_squared();
    let (f0, f1, f2) = (f_b[0], f_b[1], f_b[2]);
    // M(q) f first, scaled by dt/|q|² after: the division runs beside the products.
    let m00 = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3;
    let m01 = 2.0 * (q1 * q2 - q0 * q3);
    let m02 = 2.0 * (q1 * q3 + q0 * q2);
    let m10 = 2.0 * (q1 * q2 + q0 * q3);
    let m11 = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3;
    let m12 = 2.0 * (q2 * q3 - q0 * q1);
    let scale = inv_n * dt;
    let dv_n = (m00 * f0 + m01 * f1 + m02 * f2) * scale;
    let dv_e = (m10 * f0 + m11 * f1 + m12 * f2) * scale;
    // (2ω_ie + ω_en) × V, horizontal components.
    let cor0_n = a0[1] * vd - a0[2] * ve;
    let cor0_e = a0[2] * vn - a0[0] * vd;
    let vm_n = vn + 0.5 * (dv_n + (-cor0_n) * dt);
    let vm_e = ve + 0.5 * (dv_e + (-cor0_e) * dt);
    let d_lat = 0.5 * dt * vm_n * e0.inv_rm_h;
    let e1 = e0.offset(d_lat, h, sens);
    let (a1, _) = e1.rates(vm_n, vm_e);
    let cor1_n = -(a1[2] * vm_e);
    let cor1_e = a1[2] * vm_n;
    let v1_n = (vn + dv_n) + (-cor1_n) * dt;
    let v1_e = (ve + dv_e) + (-cor1_e) * dt;
    nav.v_n = Vector3::new(v1_n, v1_e, 0.0);

    // Position: trapezoidal, radii at mid-step.
    nav.lat += 0.5 * (vn + v1_n) * dt * e1.inv_rm_h;
    nav.lon = earth::wrap_pi(nav.lon + 0.5 * (ve + v1_e) * dt * e1.inv_rt_h * e1.inv_cos_lat);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_latitude_memo_is_accurate_and_independent_of_what_it_held() {
        let mut warm = LatitudeMemo::default();
        let mut lat = -1.4;
        while lat < 1.4 {
            let (s, c) = {
                let e = warm.earth(lat, 0.0);
                (e.sin_lat, e.cos_lat)
            };
            let fresh = {
                let e = LatitudeMemo::default().earth(lat, 0.0);
                (e.sin_lat, e.cos_lat)
            };
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (fresh.0.to_bits(), fresh.1.to_bits())
            );
            let (rs, rc) = lat.sin_cos();
            assert!((s - rs).abs() <= 4e-16 && (c - rc).abs() <= 4e-16, "{lat}");
            lat += 3.3e-6;
        }
        assert!(LatitudeMemo::default()
            .earth(f64::NAN, 0.0)
            .sin_lat
            .is_nan());
        // Latitudes whose key saturates (never valid states) give no finite nonsense from an
        // empty memo, and the memo recovers.
        for lat in [f64::NEG_INFINITY, -1e300, 1e300, f64::INFINITY, f64::NAN] {
            let mut m = LatitudeMemo::default();
            let e = m.earth(lat, 0.0);
            assert!(!(e.sin_lat.is_finite() && e.cos_lat.is_finite()), "{lat}");
            let (s, c) = {
                let e = m.earth(0.5, 0.0);
                (e.sin_lat, e.cos_lat)
            };
            let e = LatitudeMemo::default().earth(0.5, 0.0);
            assert_eq!((s, c), (e.sin_lat, e.cos_lat));
        }
    }

    #[test]
    fn the_half_step_offset_matches_a_fresh_computation() {
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        for lat in [0.0, 0.3, 0.6458, -1.2, 1.5] {
            for h in [0.0, -300.0, 2000.0] {
                let (s, c) = f64::sin_cos(lat);
                let e0 = HotEarth::new(s, c, h);
                let sens = e0.radius_sensitivities(h);
                for delta in [1e-12, -4e-9, 8e-9, 2.9e-8, -2.9e-8, 5e-8, 1e-5] {
                    // The offset that `lat + delta` really is (so that both sides describe
                    // the same point).
                    let delta = (lat + delta) - lat;
                    let a = e0.offset(delta, h, sens);
                    let (s1, c1) = f64::sin_cos(lat + delta);
                    let b = HotEarth::new(s1, c1, h);
                    for (x, y) in [
                        (a.inv_rm_h, b.inv_rm_h),
                        (a.inv_rt_h, b.inv_rt_h),
                        (a.inv_cos_lat, b.inv_cos_lat),
                    ] {
                        assert!(rel(x, y) < 1e-15, "{lat} {h} {delta}: {x} {y}");
                    }
                    assert!((a.tan_lat - b.tan_lat).abs() <= 1e-15 * b.tan_lat.abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn the_memo_radii_match_a_fresh_computation() {
        let mut memo = LatitudeMemo::default();
        let mut worst = 0.0f64;
        for h in [0.0, -150.0, 3000.0] {
            let mut lat = -1.55;
            while lat < 1.55 {
                let a = memo.earth(lat, h);
                let fresh = LatitudeMemo::default().earth(lat, h);
                assert_eq!(a.inv_rm_h.to_bits(), fresh.inv_rm_h.to_bits());
                let (s, c) = lat.sin_cos();
                let b = HotEarth::new(s, c, h);
                for (x, y) in [
                    (a.inv_rm_h, b.inv_rm_h),
                    (a.inv_rt_h, b.inv_rt_h),
                    (a.inv_cos_lat, b.inv_cos_lat),
                ] {
                    worst = worst.max((x - y).abs() / y);
                }
                worst = worst.max((a.tan_lat - b.tan_lat).abs() / b.tan_lat.abs().max(1.0));
                lat += 1.7e-6;
            }
        }
        // A few ulps: the rounding of the four node values, carried by the interpolant
        // (1e-15 of the radius is 6 nm).
        assert!(worst < 2e-15, "{worst:e}");
    }

    #[test]
    fn hot_earth_matches_the_free_functions() {
        for (lat, h) in [(0.0, 0.0), (0.6458, -150.0), (-1.2, 3000.0), (1.56, -20.0)] {
            let (s, c) = f64::sin_cos(lat);
            let e = HotEarth::new(s, c, h);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
            assert!(rel(e.inv_rm_h, 1.0 / (earth::meridian_radius(lat) + h)) < 1e-15);
            assert!(rel(e.inv_rt_h, 1.0 / (earth::transverse_radius(lat) + h)) < 1e-15);
            assert!(rel(e.tan_lat, lat.tan()) < 1e-14 || lat == 0.0);
        }
    }
}
