//! Pure linear algebra of the Kalman filter: propagation, Joseph-form update, symmetry.

use crate::aiding::MatH;
use crate::error_model::Mat15;
use crate::state::N;
use nalgebra::{SMatrix, Vector2};

/// A 15-vector.
pub type Vec15 = SMatrix<f64, N, 1>;

/// Makes `p` exactly symmetric.
pub fn symmetrize(p: &mut Mat15) {
    for i in 0..N {
        for j in (i + 1)..N {
            let m = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = m;
            p[(j, i)] = m;
        }
    }
}

/// `P ← Φ P Φᵀ + Q_d`, symmetrised.
pub fn propagate(p: &mut Mat15, phi: &Mat15, qd: &Mat15) {
    *p = phi * *p * phi.transpose() + qd;
    symmetrize(p);
}

/// Result of a measurement update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Update {
    /// The error-state estimate `K z`.
    pub dx: Vec15,
    /// The posterior covariance (Joseph form, symmetrised).
    pub p: Mat15,
    /// Innovation covariance `S = H P Hᵀ + R`.
    pub s: SMatrix<f64, 2, 2>,
    /// Normalised innovation squared `zᵀ S⁻¹ z`.
    pub nis: f64,
}

/// Joseph-form update of `p` with innovation `z`, matrix `h` and noise `r`. Returns `None`
/// when `S` is not positive definite (nothing is changed then).
pub fn update(p: &Mat15, z: &Vector2<f64>, h: &MatH, r: &SMatrix<f64, 2, 2>) -> Option<Update> {
    let pht = p * h.transpose();
    let s = h * pht + r;
    let s = 0.5 * (s + s.transpose());
    let chol = s.cholesky()?;
    let s_inv = chol.inverse();
    let k = pht * s_inv;
    let dx = k * z;
    let ikh = Mat15::identity() - k * h;
    let mut p_new = ikh * p * ikh.transpose() + k * r * k.transpose();
    symmetrize(&mut p_new);
    let nis = (z.transpose() * s_inv * z)[(0, 0)];
    Some(Update {
        dx,
        p: p_new,
        s,
        nis,
    })
}
