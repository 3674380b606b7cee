//! Covariance health: the positive-semi-definiteness check, the repair, and the projection
//! of the quaternion block onto the tangent space of the attitude.

use super::{initial_covariance, Filter};
use crate::error_model::MatN;
use crate::kalman;
use crate::state::{N, Q0};
use nalgebra::{Matrix4, Vector4};

impl<const REFERENCE: bool> Filter<REFERENCE> {
    /// Checks that P is finite and positive semi-definite; repairs it if not (non-finite: back
    /// to the initial covariance; indefinite: negative eigenvalues clamped to zero). Returns
    /// whether it repaired anything.
    pub(super) fn repair_covariance(&mut self) -> bool {
        if !self.p.iter().all(|v| v.is_finite()) {
            let attitude = self.nav.q_bn;
            let mut fresh = initial_covariance(&self.cfg);
            project_norm_direction(&mut fresh, &attitude);
            self.p = fresh;
            return true;
        }
        if is_positive_semidefinite(&self.p) {
            return false;
        }
        let eig = self.p.symmetric_eigen();
        let lambda = eig.eigenvalues.map(|l| l.max(0.0));
        self.p = eig.eigenvectors * MatN::from_diagonal(&lambda) * eig.eigenvectors.transpose();
        project_norm_direction(&mut self.p, &self.nav.q_bn);
        true
    }
}

/// Whether the symmetric `p` is positive semi-definite, judged on its correlation matrix
/// (scale-free) with a 1e-9 tolerance: whether `C + 1e-9 I` (a zero-variance state counted as
/// uncorrelated) has a Cholesky factor. The factorisation runs on the lower triangle in place,
/// stopping at the first pivot that is not positive.
fn is_positive_semidefinite(p: &MatN) -> bool {
    let mut s = [0.0; N];
    for (k, sk) in s.iter_mut().enumerate() {
        let d = p[(k, k)];
        if d < 0.0 {
            return false;
        }
        *sk = if d > 0.0 { 1.0 / d.sqrt() } else { 0.0 };
    }
    let mut l = [[0.0f64; N]; N];
    for i in 0..N {
        for j in 0..i {
            l[i][j] = p[(i, j)] * s[i] * s[j];
        }
        let unit = if s[i] == 0.0 { 1.0 } else { 0.0 };
        l[i][i] = 1e-9 + p[(i, i)] * s[i] * s[i] + unit;
    }
    for j in 0..N {
        let (row_j, rest) = l.split_at_mut(j + 1);
        let lj = &mut row_j[j];
        let d = lj[..j].iter().fold(lj[j], |d, x| d - x * x);
        // (NaN fails too.)
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ljj = d.sqrt();
        lj[j] = ljj;
        let inv = 1.0 / ljj;
        for li in rest.iter_mut() {
            let v = li[..j]
                .iter()
                .zip(&lj[..j])
                .fold(li[j], |v, (a, b)| v - a * b);
            li[j] = v * inv;
        }
    }
    true
}

/// Projects the quaternion rows and columns of `p` onto the tangent space `I − Q Qᵀ` of the
/// unit quaternion `q`, removing any variance along the norm direction.
pub(super) fn project_norm_direction(p: &mut MatN, q: &Vector4<f64>) {
    let t = Matrix4::identity() - q * q.transpose();
    let rows = t * p.fixed_rows::<4>(Q0);
    p.fixed_rows_mut::<4>(Q0).copy_from(&rows);
    let cols = p.fixed_columns::<4>(Q0) * t;
    p.fixed_columns_mut::<4>(Q0).copy_from(&cols);
    kalman::symmetrize(p);
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::kalman;
    use nalgebra::SMatrix;

    #[test]
    fn the_psd_check_agrees_with_nalgebras_cholesky() {
        let by_nalgebra = |p: &MatN| {
            let s: Vec<f64> = (0..N)
                .map(|k| {
                    let d = p[(k, k)];
                    if d > 0.0 {
                        1.0 / d.sqrt()
                    } else {
                        0.0
                    }
                })
                .collect();
            if (0..N).any(|k| p[(k, k)] < 0.0) {
                return false;
            }
            let c = MatN::from_fn(|i, j| {
                let unit = if i == j && s[i] == 0.0 { 1.0 } else { 0.0 };
                let eps = if i == j { 1e-9 } else { 0.0 };
                eps + p[(i, j)] * s[i] * s[j] + unit
            });
            c.cholesky().is_some()
        };
        let mut rng = crate::sim::rng::Rng::new(3);
        let mut rnd = || rng.uniform() - 0.5;
        let (mut psd, mut not) = (0, 0);
        for case in 0..400 {
            let a = MatN::from_fn(|_, _| rnd());
            let mut p = a * a.transpose();
            match case % 4 {
                // Indefinite: one eigen-direction pushed negative.
                1 => {
                    let v = MatN::from_fn(|i, _| if i == case % N { 1.0 } else { 0.1 * rnd() });
                    let v = v.column(0).into_owned();
                    p -= v * v.transpose() * (2.0 * p.norm());
                }
                // A state with zero variance (and no correlation).
                2 => {
                    let k = case % N;
                    for j in 0..N {
                        p[(k, j)] = 0.0;
                        p[(j, k)] = 0.0;
                    }
                }
                // Rank deficient: within the 1e-9 tolerance.
                3 => {
                    let b = SMatrix::<f64, N, 10>::from_fn(|_, _| rnd());
                    p = b * b.transpose();
                }
                _ => {}
            }
            kalman::symmetrize(&mut p);
            let ours = is_positive_semidefinite(&p);
            assert_eq!(ours, by_nalgebra(&p), "case {case}");
            if ours {
                psd += 1;
            } else {
                not += 1;
            }
        }
        assert!(psd > 100 && not > 50, "{psd} {not}");
    }
}
