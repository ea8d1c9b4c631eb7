//! Small dense linear-algebra helpers: numerical rank and subspace bases.
//!
//! Every singular value decomposition here is capped: nalgebra's `SVD::new`
//! iterates until convergence, which never comes on some inputs, so
//! [`svd`] runs `SVD::try_new` with [`SVD_MAX_ITERATIONS`] and reports a
//! [`LinalgError`] instead of hanging. Matrices with NaN or infinite entries
//! are refused before the decomposition starts.

use nalgebra::{DMatrix, DVector, SVD};
use thiserror::Error;

/// Relative tolerance on singular values: `sigma <= RANK_TOL * sigma_max` is zero.
pub const RANK_TOL: f64 = 1e-9;

/// Largest number of implicit-shift QR sweeps one decomposition may take.
/// A 6 x 6 matrix typically converges in a few dozen; the cap is generous.
pub const SVD_MAX_ITERATIONS: usize = 10_000;

/// Convergence threshold of the decomposition's off-diagonal entries,
/// relative to the (internally normalised) matrix.
const SVD_EPS: f64 = f64::EPSILON;

/// Why a decomposition gave no answer.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum LinalgError {
    /// An entry of the matrix is NaN or infinite.
    #[error(
        "the {rows} x {cols} matrix is not finite: its entry ({row}, {col}) is NaN or infinite"
    )]
    NonFinite {
        /// Rows of the matrix.
        rows: usize,
        /// Columns of the matrix.
        cols: usize,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
    },
    /// The iteration cap was reached before convergence.
    #[error("the singular value decomposition did not converge within {iterations} iterations")]
    NotConverged {
        /// The cap, [`SVD_MAX_ITERATIONS`].
        iterations: usize,
    },
}

/// The SVD of `m` (non-empty), singular values largest first, with at most
/// [`SVD_MAX_ITERATIONS`] iterations.
pub fn svd(
    m: &DMatrix<f64>,
    compute_u: bool,
    compute_v: bool,
) -> Result<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, LinalgError> {
    svd_capped(m, compute_u, compute_v, SVD_MAX_ITERATIONS)
}

/// [`svd`] with an explicit iteration cap (at least 1).
fn svd_capped(
    m: &DMatrix<f64>,
    compute_u: bool,
    compute_v: bool,
    max_iterations: usize,
) -> Result<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, LinalgError> {
    check_finite(m)?;
    // `try_new` treats 0 as "no cap"; never pass it.
    let cap = max_iterations.max(1);
    SVD::try_new(m.clone(), compute_u, compute_v, SVD_EPS, cap)
        .ok_or(LinalgError::NotConverged { iterations: cap })
}

/// The first non-finite entry of `m`, as an error.
fn check_finite(m: &DMatrix<f64>) -> Result<(), LinalgError> {
    match m.iter().position(|x| !x.is_finite()) {
        // nalgebra stores columns first.
        Some(k) => Err(LinalgError::NonFinite {
            rows: m.nrows(),
            cols: m.ncols(),
            row: k % m.nrows(),
            col: k / m.nrows(),
        }),
        None => Ok(()),
    }
}

/// Singular values of `m`, largest first (none for an empty matrix).
pub fn singular_values(m: &DMatrix<f64>) -> Result<Vec<f64>, LinalgError> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(Vec::new());
    }
    let mut s: Vec<f64> = svd(m, false, false)?
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    Ok(s)
}

/// Numerical rank of `m` with the relative tolerance [`RANK_TOL`].
pub fn rank(m: &DMatrix<f64>) -> Result<usize, LinalgError> {
    let s = singular_values(m)?;
    let Some(&top) = s.first() else { return Ok(0) };
    if top <= 1e-300 {
        return Ok(0);
    }
    Ok(s.iter().filter(|&&x| x > RANK_TOL * top).count())
}

/// Orthonormal bases of a row space and a null space.
pub type Subspaces = (Vec<DVector<f64>>, Vec<DVector<f64>>);

/// Orthonormal bases of the row space and of the null space of `m`
/// (`m` has `ncols` columns; both bases are vectors of that length).
pub fn row_and_null_space(m: &DMatrix<f64>) -> Result<Subspaces, LinalgError> {
    let n = m.ncols();
    if n == 0 {
        return Ok((Vec::new(), Vec::new()));
    }
    check_finite(m)?;
    // Pad with zero rows so the SVD returns all n right singular vectors.
    let rows = m.nrows().max(n);
    let mut padded = DMatrix::zeros(rows, n);
    padded.view_mut((0, 0), (m.nrows(), n)).copy_from(m);
    let decomposition = svd(&padded, false, true)?;
    let Some(v_t) = decomposition.v_t else {
        unreachable!("the SVD was asked for V^T")
    };
    let top = decomposition
        .singular_values
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let mut row = Vec::new();
    let mut null = Vec::new();
    for (i, s) in decomposition.singular_values.iter().enumerate() {
        let v = v_t.row(i).transpose();
        if top > 1e-300 && *s > RANK_TOL * top {
            row.push(v);
        } else {
            null.push(v);
        }
    }
    Ok((row, null))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exhausted_cap_is_an_error_not_a_hang() {
        // A generic 6 x 6 matrix needs more than one QR sweep.
        let m = DMatrix::from_fn(6, 6, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 + 0.1 * (i + j) as f64
        });
        assert_eq!(
            svd_capped(&m, false, false, 1).err(),
            Some(LinalgError::NotConverged { iterations: 1 })
        );
        assert!(svd_capped(&m, false, false, SVD_MAX_ITERATIONS).is_ok());
    }
}
