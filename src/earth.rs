//! WGS-84 earth model: radii of curvature, earth rate, normal gravity and transport rate.
//!
//! Positions are geodetic latitude `lat` \[rad\], longitude `lon` \[rad\] and height `h` \[m\] above
//! the ellipsoid (negative under the sea surface). Vectors are in the local-level NED
//! navigation frame `n`.

use nalgebra::{Matrix3x2, Vector3};

/// WGS-84 semi-major axis \[m\].
pub const A: f64 = 6_378_137.0;
/// WGS-84 flattening [-].
pub const F: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared [-].
pub const E2: f64 = F * (2.0 - F);
/// WGS-84 earth rotation rate Ω [rad/s].
pub const OMEGA_IE: f64 = 7.292_115e-5;
/// Normal gravity at the equator [m/s²] (WGS-84).
pub const GAMMA_E: f64 = 9.780_325_335_9;
/// Somigliana's constant k = (b·γ_p)/(a·γ_e) − 1 (WGS-84).
pub const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// m = Ω²a²b/GM (WGS-84), used by the height term of normal gravity.
pub const GRAVITY_M: f64 = 0.003_449_786_506_84;

/// Meridian radius of curvature R_m \[m\] at latitude `lat` \[rad\].
#[inline]
pub fn meridian_radius(lat: f64) -> f64 {
    let s = lat.sin();
    let d = 1.0 - E2 * s * s;
    A * (1.0 - E2) / (d * d.sqrt())
}

/// Transverse (prime-vertical) radius of curvature R_t \[m\] at latitude `lat` \[rad\].
#[inline]
pub fn transverse_radius(lat: f64) -> f64 {
    let s = lat.sin();
    A / (1.0 - E2 * s * s).sqrt()
}

/// Normal gravity magnitude g [m/s²] at latitude `lat` \[rad\] and height `h` \[m\]
/// (Somigliana's formula with the WGS-84 second-order height term).
#[inline]
pub fn gravity(lat: f64, h: f64) -> f64 {
    let s2 = lat.sin().powi(2);
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    g0 * (1.0 - 2.0 / A * (1.0 + F + GRAVITY_M - 2.0 * F * s2) * h + 3.0 * h * h / (A * A))
}

/// dR_m/dL \[m/rad\]: the derivative of [`meridian_radius`] with latitude.
#[inline]
pub fn meridian_radius_derivative(lat: f64) -> f64 {
    let (s, c) = lat.sin_cos();
    let d = 1.0 - E2 * s * s;
    3.0 * A * (1.0 - E2) * E2 * s * c / (d * d * d.sqrt())
}

/// dR_t/dL \[m/rad\]: the derivative of [`transverse_radius`] with latitude.
#[inline]
pub fn transverse_radius_derivative(lat: f64) -> f64 {
    let (s, c) = lat.sin_cos();
    let d = 1.0 - E2 * s * s;
    A * E2 * s * c / (d * d.sqrt())
}

/// Gravity vector g^n = [0, 0, g] [m/s²] in NED.
#[inline]
pub fn gravity_n(lat: f64, h: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, gravity(lat, h))
}

/// Earth rate in the navigation frame ω_ie^n = [Ω cos L, 0, −Ω sin L] [rad/s].
#[inline]
pub fn omega_ie_n(lat: f64) -> Vector3<f64> {
    Vector3::new(OMEGA_IE * lat.cos(), 0.0, -OMEGA_IE * lat.sin())
}

/// Transport rate ω_en^n = [V_E/(R_t+h), −V_N/(R_m+h), −V_E tan L/(R_t+h)] [rad/s] for the NED
/// velocity `v_n` [m/s].
#[inline]
pub fn omega_en_n(lat: f64, h: f64, v_n: &Vector3<f64>) -> Vector3<f64> {
    let rm = meridian_radius(lat) + h;
    let rt = transverse_radius(lat) + h;
    Vector3::new(v_n[1] / rt, -v_n[0] / rm, -v_n[1] * lat.tan() / rt)
}

/// ∂ω_en^n/∂(V_N, V_E) [1/m]: the 3×2 matrix Dρ of eq. (12).
pub fn omega_en_n_jacobian(lat: f64, h: f64) -> Matrix3x2<f64> {
    let rm = meridian_radius(lat) + h;
    let rt = transverse_radius(lat) + h;
    Matrix3x2::new(0.0, 1.0 / rt, -1.0 / rm, 0.0, 0.0, -lat.tan() / rt)
}

/// ∂ω_ie^n/∂L = Ω [−sin L, 0, −cos L] [rad/s per rad].
#[inline]
pub fn omega_ie_n_lat_derivative(lat: f64) -> Vector3<f64> {
    let (s, c) = lat.sin_cos();
    Vector3::new(-OMEGA_IE * s, 0.0, -OMEGA_IE * c)
}

/// ∂ω_en^n/∂L at fixed velocity `v_n` and height `h` [rad/s per rad] (through the radii of
/// curvature and tan L).
pub fn omega_en_n_lat_derivative(lat: f64, h: f64, v_n: &Vector3<f64>) -> Vector3<f64> {
    let rm = meridian_radius(lat) + h;
    let rt = transverse_radius(lat) + h;
    let (drm, drt) = (
        meridian_radius_derivative(lat),
        transverse_radius_derivative(lat),
    );
    let c = lat.cos();
    Vector3::new(
        -v_n[1] * drt / (rt * rt),
        v_n[0] * drm / (rm * rm),
        -v_n[1] * (1.0 / (c * c * rt) - lat.tan() * drt / (rt * rt)),
    )
}

/// Wraps an angle \[rad\] into (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radii_at_equator_and_pole_match_wgs84() {
        assert!((transverse_radius(0.0) - A).abs() < 1e-6);
        assert!((meridian_radius(0.0) - A * (1.0 - E2)).abs() < 1e-6);
        let b = A * (1.0 - F);
        let polar = A * A / b;
        assert!((meridian_radius(std::f64::consts::FRAC_PI_2) - polar).abs() < 1e-4);
        assert!((transverse_radius(std::f64::consts::FRAC_PI_2) - polar).abs() < 1e-4);
    }

    #[test]
    fn normal_gravity_matches_published_values() {
        assert!((gravity(0.0, 0.0) - 9.780_325_335_9).abs() < 1e-9);
        assert!((gravity(std::f64::consts::FRAC_PI_2, 0.0) - 9.832_184_937_8).abs() < 1e-8);
        // Free-air gradient ≈ −3.086e-6 s⁻² near the surface.
        let grad = (gravity(0.6, 100.0) - gravity(0.6, 0.0)) / 100.0;
        assert!((grad + 3.086e-6).abs() < 0.01e-6, "{grad}");
    }

    #[test]
    fn wrap_pi_maps_into_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_pi(PI), PI);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_pi(0.3) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn latitude_derivatives_match_finite_differences() {
        let h = 1e-6;
        for lat in [-1.2, -0.3, 0.0, 0.6458, 1.3] {
            let fd = |f: &dyn Fn(f64) -> f64| (f(lat + h) - f(lat - h)) / (2.0 * h);
            let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-30);
            assert!(
                rel(meridian_radius_derivative(lat), fd(&meridian_radius)) < 1e-6 || lat == 0.0
            );
            assert!(
                rel(transverse_radius_derivative(lat), fd(&transverse_radius)) < 1e-6 || lat == 0.0
            );
            let v = Vector3::new(3.0, -2.0, 0.0);
            let a = omega_en_n_lat_derivative(lat, -100.0, &v);
            let b = (omega_en_n(lat + h, -100.0, &v) - omega_en_n(lat - h, -100.0, &v)) / (2.0 * h);
            assert!(
                (a - b).norm() < 1e-6 * b.norm().max(1e-12),
                "{lat}: {a} {b}"
            );
            let a = omega_ie_n_lat_derivative(lat);
            let b = (omega_ie_n(lat + h) - omega_ie_n(lat - h)) / (2.0 * h);
            assert!((a - b).norm() < 1e-9 * OMEGA_IE, "{lat}");
        }
    }
}
