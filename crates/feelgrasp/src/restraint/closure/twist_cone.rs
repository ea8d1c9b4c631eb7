//! The cone of compatible twists, paper eqs. (2)-(3).
//!
//! For contact screws `N_i`, the twists that keep or break every contact
//! (none penetrating) form the polyhedral cone `C = {T : g(N_i, T) >= 0}`.
//! Writing `K` for the matrix with rows `(N_i.s0, N_i.s)`, so that
//! `K T = (g(N_i, T))_i` for `T = (w; v)`:
//!
//! - `null K` is the **reciprocal** subspace: twists that keep every contact
//!   (for three independent contacts, the paper's "three-system");
//! - `C = null K + P`, where `P = C ∩ row K` is pointed; its extreme rays are
//!   the **repelling rays**, each breaking some contacts while keeping the
//!   rest;
//! - `P = {0}` (only reciprocal twists remain) exactly when the contacts admit
//!   a strictly positive equilibrium `sum l_i N_i = 0` (Stiemke's
//!   alternative). Both are computed independently here.
//!
//! All of it is computed in the scaled coordinates of a [`ScrewScale`]
//! (moments about the grasp's reference point `c` over its length `L`,
//! twists as `(L w; v_c)`), where every entry is of order one, so the rank
//! decision and the sign tests do not depend on where the origin is or on
//! the grasp's size. The twists returned are about the origin, like the
//! screws.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::lp::strictly_positive_combination;
use super::reciprocal::{ScrewScale, ZERO_TOL};
use super::Verdict;
use crate::restraint::error::QualityError;
use crate::restraint::linalg::row_and_null_space;
use crate::restraint::screw::{Screw, Twist};

/// Largest number of candidate ray supports enumerated.
pub const MAX_RAY_CANDIDATES: usize = 200_000;

/// The compatible-twist cone of a set of contact screws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompatibleTwists {
    /// Rank of `K` (of the contact screws).
    pub rank: usize,
    /// A basis of the reciprocal twists, as twists `(w; v)` about the
    /// origin; orthonormal in the scaled coordinates `(L w; v_c)`.
    pub reciprocal_basis: Vec<Twist>,
    /// Extreme rays of the pointed part, repelling twists about the origin;
    /// of unit length in the scaled coordinates `(L w; v_c)`.
    pub repelling_rays: Vec<Twist>,
    /// A strictly positive equilibrium of the screws exists (LP).
    pub equilibrium: Verdict,
}

/// The rows `(N'.s0, N'.s)` of the scaled screws `N'`, which turn a scaled
/// twist `(L w; v_c)` into `g(N, T)`.
fn constraint_matrix(screws: &[Screw], scale: &ScrewScale) -> DMatrix<f64> {
    let scaled: Vec<_> = screws.iter().map(|n| scale.scaled_screw(n)).collect();
    DMatrix::from_fn(screws.len(), 6, |i, j| scaled[i][(j + 3) % 6])
}

fn binomial(n: usize, k: usize) -> usize {
    if k > n {
        return 0;
    }
    let mut r: u128 = 1;
    for i in 0..k.min(n - k) {
        r = r * (n - i) as u128 / (i + 1) as u128;
        if r > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    r as usize
}

/// Visits every `k`-subset of `0..n` in lexicographic order.
fn for_each_subset(n: usize, k: usize, mut f: impl FnMut(&[usize])) {
    if k > n {
        return;
    }
    let mut idx: Vec<usize> = (0..k).collect();
    loop {
        f(&idx);
        // The rightmost index that can still move right.
        let mut i = k;
        while i > 0 && idx[i - 1] == i - 1 + n - k {
            i -= 1;
        }
        if i == 0 {
            return;
        }
        idx[i - 1] += 1;
        for j in i..k {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

/// The compatible-twist cone of `screws` (line screws of the contacts, about
/// the origin), with the zero tests made in the coordinates of `scale`.
///
/// Errors with [`QualityError::TooLarge`] when enumerating the extreme rays
/// would take more than [`MAX_RAY_CANDIDATES`] candidate supports, and with
/// [`QualityError::Decomposition`] when a singular value decomposition fails
/// (non-finite screws).
pub fn compatible_twists(
    screws: &[Screw],
    scale: &ScrewScale,
) -> Result<CompatibleTwists, QualityError> {
    let k_mat = constraint_matrix(screws, scale);
    let (row, null) = row_and_null_space(&k_mat)?;
    let r = row.len();
    let reciprocal_basis = null.iter().map(|z| scale.twist_from_scaled(z)).collect();
    let rays = repelling_rays(&k_mat, &row)?
        .iter()
        .map(|z| scale.twist_from_scaled(z))
        .collect();
    Ok(CompatibleTwists {
        rank: r,
        reciprocal_basis,
        repelling_rays: rays,
        equilibrium: equilibrium_in(&k_mat, &row),
    })
}

/// Do the screws admit a strictly positive equilibrium `sum l_i N_i = 0`?
/// (Then only reciprocal twists are compatible.) Decided on the screws'
/// numerically significant part, the same rank decision the repelling rays
/// use, so that the two never contradict each other on nearly dependent sets.
/// Unknown when the decomposition fails (non-finite screws).
pub fn equilibrium(screws: &[Screw], scale: &ScrewScale) -> Verdict {
    let k_mat = constraint_matrix(screws, scale);
    match row_and_null_space(&k_mat) {
        Ok((row, _)) => equilibrium_in(&k_mat, &row),
        Err(_) => Verdict::Unknown,
    }
}

/// The LP of [`strictly_positive_combination`] on the rows of `K B`.
fn equilibrium_in(k_mat: &DMatrix<f64>, row: &[DVector<f64>]) -> Verdict {
    if row.is_empty() {
        // Every screw is (numerically) zero: any positive weights balance.
        return Verdict::from(k_mat.nrows() > 0);
    }
    let b = DMatrix::from_columns(row);
    let m = k_mat * b;
    let vectors: Vec<DVector<f64>> = (0..m.nrows()).map(|i| m.row(i).transpose()).collect();
    strictly_positive_combination(&vectors).verdict
}

/// Extreme rays of `{T in row K : K T >= 0}`. With `B` an orthonormal basis
/// of `row K` and `M = K B` (rank `r`), every extreme ray of `{z : M z >= 0}`
/// is cut out by `r - 1` independent active rows; each candidate support is
/// tried and kept when the rest of `M z` is non-negative. The rays are unit
/// vectors in the coordinates of `K`'s columns.
fn repelling_rays(
    k_mat: &DMatrix<f64>,
    row: &[DVector<f64>],
) -> Result<Vec<DVector<f64>>, QualityError> {
    let r = row.len();
    let k = k_mat.nrows();
    if r == 0 {
        return Ok(Vec::new());
    }
    let candidates = binomial(k, r - 1);
    if candidates > MAX_RAY_CANDIDATES {
        return Err(QualityError::TooLarge {
            what: "candidate supports of repelling rays",
            count: candidates,
            limit: MAX_RAY_CANDIDATES,
        });
    }
    let b = DMatrix::from_columns(row);
    let m = k_mat * &b; // k x r
    let row_norm: Vec<f64> = (0..k).map(|i| m.row(i).norm()).collect();
    let tol = ZERO_TOL;
    let mut rays: Vec<DVector<f64>> = Vec::new();
    let mut failure = None;
    for_each_subset(k, r - 1, |subset| {
        let z = if subset.is_empty() {
            DVector::from_element(1, 1.0)
        } else {
            let sub = DMatrix::from_fn(subset.len(), r, |i, j| m[(subset[i], j)]);
            let (srow, snull) = match row_and_null_space(&sub) {
                Ok(spaces) => spaces,
                Err(e) => {
                    failure.get_or_insert(e);
                    return;
                }
            };
            if srow.len() != r - 1 || snull.len() != 1 {
                return;
            }
            snull[0].clone()
        };
        let mz = &m * &z;
        let nonneg = (0..k).all(|i| mz[i] >= -tol * row_norm[i]);
        let nonpos = (0..k).all(|i| mz[i] <= tol * row_norm[i]);
        let z = match (nonneg, nonpos) {
            (true, false) => z,
            (false, true) => -z,
            _ => return,
        };
        let t = &b * z;
        let t = &t / t.norm();
        if !rays.iter().any(|q| (q - &t).norm() < 1e-7) {
            rays.push(t);
        }
    });
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(rays),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_are_all_visited_once() {
        let mut seen = Vec::new();
        for_each_subset(5, 3, |s| seen.push(s.to_vec()));
        assert_eq!(seen.len(), binomial(5, 3));
        assert_eq!(seen.first().unwrap(), &vec![0, 1, 2]);
        assert_eq!(seen.last().unwrap(), &vec![2, 3, 4]);
        let mut count = 0;
        for_each_subset(4, 0, |_| count += 1);
        assert_eq!(count, 1);
    }
}
