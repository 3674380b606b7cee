//! Pure linear algebra of the Kalman filter: propagation, Joseph-form update, symmetry.

use crate::aiding::MatH;
use crate::error_model::MatN;
use crate::state::N;
use nalgebra::{SMatrix, Vector2};

/// A vector of the error state.
pub type VecN = SMatrix<f64, N, 1>;

/// Makes `p` exactly symmetric.
pub fn symmetrize(p: &mut MatN) {
    for i in 0..N {
        for j in (i + 1)..N {
            let m = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = m;
            p[(j, i)] = m;
        }
    }
}

/// `P ← Φ P Φᵀ + Q_d`, symmetrised.
pub fn propagate(p: &mut MatN, phi: &MatN, qd: &MatN) {
    *p = phi * *p * phi.transpose() + qd;
    symmetrize(p);
}

/// Result of a measurement update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Update {
    /// The error-state estimate `K z`.
    pub dx: VecN,
    /// The posterior covariance (Joseph form, symmetrised).
    pub p: MatN,
    /// Innovation covariance `S = H P Hᵀ + R`.
    pub s: SMatrix<f64, 2, 2>,
    /// Normalised innovation squared `zᵀ S⁻¹ z`.
    pub nis: f64,
}

/// The gain of a measurement update, before the covariance is touched: enough to gate the
/// innovation, and then to form the posterior with [`Gain::joseph`] or
/// [`Gain::joseph_low_rank`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gain {
    /// `U = P Hᵀ` (N×2).
    pub pht: SMatrix<f64, N, 2>,
    /// Innovation covariance `S = H P Hᵀ + R` (symmetrised).
    pub s: SMatrix<f64, 2, 2>,
    /// Kalman gain `K = U S⁻¹`.
    pub k: SMatrix<f64, N, 2>,
    /// The error-state estimate `K z`.
    pub dx: VecN,
    /// Normalised innovation squared `zᵀ S⁻¹ z`.
    pub nis: f64,
}

/// The gain for innovation `z`, matrix `h` and noise `r`; `None` when `S` is not positive
/// definite.
pub fn gain(p: &MatN, z: &Vector2<f64>, h: &MatH, r: &SMatrix<f64, 2, 2>) -> Option<Gain> {
    let pht = p * h.transpose();
    let s = h * pht + r;
    let s = 0.5 * (s + s.transpose());
    let chol = s.cholesky()?;
    let s_inv = chol.inverse();
    let k = pht * s_inv;
    let dx = k * z;
    let nis = (z.transpose() * s_inv * z)[(0, 0)];
    Some(Gain { pht, s, k, dx, nis })
}

impl Gain {
    /// The Joseph-form posterior `(I − KH) P (I − KH)ᵀ + K R Kᵀ` by dense products,
    /// symmetrised (the reference form).
    pub fn joseph(&self, p: &MatN, h: &MatH, r: &SMatrix<f64, 2, 2>) -> MatN {
        let ikh = MatN::identity() - self.k * h;
        let mut p_new = ikh * p * ikh.transpose() + self.k * r * self.k.transpose();
        symmetrize(&mut p_new);
        p_new
    }

    /// The same Joseph-form posterior, expanded: with `U = P Hᵀ` and `S = H U + R`,
    /// `(I − KH) P (I − KH)ᵀ + K R Kᵀ = P − K Uᵀ − U Kᵀ + K S Kᵀ` for any `K` (so it keeps
    /// the Joseph form's first-order insensitivity to an error in `K`), computed as rank-2
    /// products on the upper triangle and mirrored: about a fifth of the dense form's flops.
    /// `p` must be symmetric.
    pub fn joseph_low_rank(&self, p: &MatN) -> MatN {
        let (k, u) = (&self.k, &self.pht);
        let ks = k * self.s;
        let mut out = *p;
        for j in 0..N {
            let (k0, k1, u0, u1) = (k[(j, 0)], k[(j, 1)], u[(j, 0)], u[(j, 1)]);
            for i in 0..=j {
                let v = p[(i, j)]
                    - (k[(i, 0)] * u0 + k[(i, 1)] * u1)
                    - (u[(i, 0)] * k0 + u[(i, 1)] * k1)
                    + (ks[(i, 0)] * k0 + ks[(i, 1)] * k1);
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
        out
    }
}

/// Joseph-form update of `p` with innovation `z`, matrix `h` and noise `r` ([`gain`], then
/// [`Gain::joseph`]). Returns `None` when `S` is not positive definite (nothing is changed
/// then).
pub fn update(p: &MatN, z: &Vector2<f64>, h: &MatH, r: &SMatrix<f64, 2, 2>) -> Option<Update> {
    let g = gain(p, z, h, r)?;
    Some(Update {
        dx: g.dx,
        p: g.joseph(p, h, r),
        s: g.s,
        nis: g.nis,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn the_low_rank_joseph_form_equals_the_dense_one() {
        // A random symmetric positive definite P, a dense H, and also a non-optimal gain.
        let mut rng = crate::sim::rng::Rng::new(7);
        let mut rnd = || rng.uniform() - 0.5;
        let a = MatN::from_fn(|_, _| rnd());
        let p = a * a.transpose() + MatN::identity() * 0.1;
        let h = MatH::from_fn(|_, _| rnd());
        let r = SMatrix::<f64, 2, 2>::new(0.3, 0.05, 0.05, 0.2);
        let z = Vector2::new(0.4, -0.2);
        let mut g = gain(&p, &z, &h, &r).unwrap();
        for perturb in [0.0, 0.05] {
            g.k += SMatrix::<f64, N, 2>::from_fn(|_, _| perturb * rnd());
            let dense = g.joseph(&p, &h, &r);
            let low = g.joseph_low_rank(&p);
            let scale = dense.abs().max();
            assert!((dense - low).abs().max() < 1e-13 * scale, "{perturb}");
            assert_eq!(low, low.transpose());
        }
    }
}
