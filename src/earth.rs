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

/// The earth quantities at one latitude and height, computed from `sin L` and `cos L` once
/// (the mechanization's hot path; the free functions above are the reference).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarthPoint {
    /// sin L.
    pub sin_lat: f64,
    /// cos L.
    pub cos_lat: f64,
    /// tan L.
    pub tan_lat: f64,
    /// R_m + h \[m\].
    pub rm_h: f64,
    /// R_t + h \[m\].
    pub rt_h: f64,
    /// 1/(R_m + h) [1/m].
    pub inv_rm_h: f64,
    /// 1/(R_t + h) [1/m].
    pub inv_rt_h: f64,
    /// Normal gravity [m/s²].
    pub g: f64,
}

impl EarthPoint {
    /// The quantities at the latitude with sine `sin_lat` and cosine `cos_lat`, height `h`.
    #[inline]
    pub fn new(sin_lat: f64, cos_lat: f64, h: f64) -> Self {
        let s2 = sin_lat * sin_lat;
        let d = 1.0 - E2 * s2;
        let sqrt_d = d.sqrt();
        let rt = A / sqrt_d;
        let rm = A * (1.0 - E2) / (d * sqrt_d);
        let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / sqrt_d;
        let g =
            g0 * (1.0 - 2.0 / A * (1.0 + F + GRAVITY_M - 2.0 * F * s2) * h + 3.0 * h * h / (A * A));
        let (rm_h, rt_h) = (rm + h, rt + h);
        EarthPoint {
            sin_lat,
            cos_lat,
            tan_lat: sin_lat / cos_lat,
            rm_h,
            rt_h,
            inv_rm_h: 1.0 / rm_h,
            inv_rt_h: 1.0 / rt_h,
            g,
        }
    }

    /// The quantities at latitude `lat` \[rad\], height `h` \[m\].
    #[inline]
    pub fn at(lat: f64, h: f64) -> Self {
        let (s, c) = lat.sin_cos();
        Self::new(s, c, h)
    }

    /// The quantities at `lat + d` for a small `d` \[rad\] (|d| ≲ 1e-4: a step's latitude
    /// change), with sin and cos by Taylor series to third order (relative error ≲ d⁴/24).
    #[inline]
    pub fn offset(&self, d: f64, h: f64) -> Self {
        let d2 = 0.5 * d * d;
        let sd = d * (1.0 - d * d / 6.0);
        let s = self.sin_lat * (1.0 - d2) + self.cos_lat * sd;
        let c = self.cos_lat * (1.0 - d2) - self.sin_lat * sd;
        Self::new(s, c, h)
    }

    /// ω_ie^n [rad/s].
    #[inline]
    pub fn omega_ie_n(&self) -> Vector3<f64> {
        Vector3::new(OMEGA_IE * self.cos_lat, 0.0, -OMEGA_IE * self.sin_lat)
    }

    /// ω_en^n [rad/s] for the NED velocity `v_n`.
    #[inline]
    pub fn omega_en_n(&self, v_n: &Vector3<f64>) -> Vector3<f64> {
        let e = v_n[1] * self.inv_rt_h;
        Vector3::new(e, -v_n[0] * self.inv_rm_h, -e * self.tan_lat)
    }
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
    fn earth_point_matches_the_free_functions() {
        let v = Vector3::new(3.0, -2.0, 0.1);
        for (lat, h) in [(0.0, 0.0), (0.6458, -150.0), (-1.2, 3000.0)] {
            let p = EarthPoint::at(lat, h);
            assert!((p.rm_h - meridian_radius(lat) - h).abs() < 1e-8);
            assert!((p.rt_h - transverse_radius(lat) - h).abs() < 1e-8);
            assert!((p.g - gravity(lat, h)).abs() < 1e-14);
            assert!((p.omega_ie_n() - omega_ie_n(lat)).norm() < 1e-19);
            assert!((p.omega_en_n(&v) - omega_en_n(lat, h, &v)).norm() < 1e-19);
            for d in [1e-8, -3e-6, 1e-4] {
                let q = p.offset(d, h);
                let r = EarthPoint::at(lat + d, h);
                assert!(
                    (q.sin_lat - r.sin_lat).abs() < 4e-16 && (q.cos_lat - r.cos_lat).abs() < 4e-16
                );
            }
        }
    }

    #[test]
    fn wrap_pi_maps_into_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_pi(PI), PI);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_pi(0.3) - 0.3).abs() < 1e-15);
    }
}
