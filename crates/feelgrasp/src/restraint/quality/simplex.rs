//! Starting simplices and the plane algebra of 6-D facets.

use super::support::{Support, V6};

/// The hyperplane `n . x = d` (unit `n`, either orientation) through six
/// points; `None` if they are (nearly) affinely dependent.
#[allow(clippy::needless_range_loop)] // the textbook index form
pub(crate) fn hyperplane_through(p: [&V6; 6], scale: f64) -> Option<(V6, f64)> {
    // Rows p_i - p_0; full-pivot Gaussian elimination leaves one free
    // column. Columns are swapped in place (`perm` records where each
    // coordinate went), so every index below is direct.
    let mut a = [[0.0f64; 6]; 5];
    for i in 0..5 {
        for c in 0..6 {
            a[i][c] = p[i + 1][c] - p[0][c];
        }
    }
    let mut perm = [0usize, 1, 2, 3, 4, 5];
    let eps = 1e-13 * scale;
    for r in 0..5 {
        let (mut bi, mut bj, mut best) = (r, r, 0.0f64);
        for i in r..5 {
            for j in r..6 {
                let v = a[i][j].abs();
                if v > best {
                    best = v;
                    bi = i;
                    bj = j;
                }
            }
        }
        if best.is_nan() || best <= eps {
            return None;
        }
        a.swap(r, bi);
        if bj != r {
            for row in a.iter_mut() {
                row.swap(r, bj);
            }
            perm.swap(r, bj);
        }
        let pivot = a[r][r];
        for i in r + 1..5 {
            let f = a[i][r] / pivot;
            if f != 0.0 {
                for c in r..6 {
                    a[i][c] -= f * a[r][c];
                }
            }
        }
    }
    // Back substitution with the free (last) column set to 1.
    let mut x = [0.0f64; 6];
    x[5] = 1.0;
    for r in (0..5).rev() {
        let mut s = 0.0;
        for c in r + 1..6 {
            s += a[r][c] * x[c];
        }
        x[r] = -s / a[r][r];
    }
    let mut n = V6::zeros();
    for c in 0..6 {
        n[perm[c]] = x[c];
    }
    let len = n.norm();
    if !len.is_finite() || len <= 0.0 {
        return None;
    }
    n /= len;
    let mut d = 0.0;
    for q in &p {
        d += n.dot(q);
    }
    d /= 6.0;
    Some((n, d))
}

/// A 6-simplex with its outward facet planes `(n, d)`, facet `k` opposite
/// vertex `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Simplex {
    /// The seven vertices.
    pub points: [V6; 7],
    /// Unit outward normal and offset of each facet.
    pub planes: [(V6, f64); 7],
}

impl Simplex {
    /// The simplex on seven points, its planes from the barycentric
    /// coordinates: with `D = [p_1 - p_0, ..., p_6 - p_0]`, `lambda_k(x)` for
    /// `k >= 1` is row `k - 1` of `D^-1` applied to `x - p_0`, and
    /// `lambda_0 = 1 - sum lambda_k`. Facet `k` is `lambda_k = 0`, with
    /// `lambda_k > 0` inside. `None` when the points are affinely dependent.
    pub fn new(points: [V6; 7]) -> Option<Simplex> {
        let mut d = [[0.0f64; 6]; 6];
        for c in 0..6 {
            let e = points[c + 1] - points[0];
            for r in 0..6 {
                d[r][c] = e[r];
            }
        }
        let inv = invert(d)?;
        // Gradient a_k and value at the origin b_k of each lambda_k.
        let mut grads = [(V6::zeros(), 0.0); 7];
        let mut sum = V6::zeros();
        for k in 0..6 {
            let row = V6::from_fn(|c, _| inv[k][c]);
            grads[k + 1] = (row, -row.dot(&points[0]));
            sum += row;
        }
        grads[0] = (-sum, 1.0 + sum.dot(&points[0]));
        let mut planes = [(V6::zeros(), 0.0); 7];
        for (plane, (a, b)) in planes.iter_mut().zip(grads) {
            let len = a.norm();
            if !len.is_finite() || len <= 0.0 {
                return None;
            }
            *plane = (-a / len, b / len);
        }
        Some(Simplex { points, planes })
    }
}

/// Inverse of a small square matrix by Gauss-Jordan elimination with
/// partial pivoting; `None` when a pivot vanishes relative to the matrix's
/// scale.
#[allow(clippy::needless_range_loop)] // the textbook index form
fn invert<const N: usize>(mut a: [[f64; N]; N]) -> Option<[[f64; N]; N]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut inv = [[0.0f64; N]; N];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..N {
        let mut p = c;
        for r in c + 1..N {
            if a[r][c].abs() > a[p][c].abs() {
                p = r;
            }
        }
        let pivot = a[p][c];
        if pivot.is_nan() || pivot.abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(c, p);
        inv.swap(c, p);
        let f = 1.0 / pivot;
        for k in 0..N {
            a[c][k] *= f;
            inv[c][k] *= f;
        }
        let (pa, pi) = (a[c], inv[c]);
        for r in 0..N {
            if r != c {
                let m = a[r][c];
                for k in 0..N {
                    a[r][k] -= m * pa[k];
                    inv[r][k] -= m * pi[k];
                }
            }
        }
    }
    Some(inv)
}

/// Seven affinely independent points of the set, found through its support
/// map, or `None` when the set lies in a hyperplane (is not 6-dimensional).
pub(crate) fn spanning_simplex<S: Support>(set: &S) -> Option<Simplex> {
    let tol = 1e-9 * set.radius().max(1e-300);
    let (p0, _) = set.support(&V6::from_element(1.0));
    let mut pts = vec![p0];
    let mut basis: Vec<V6> = Vec::new(); // orthonormal basis of span(p_i - p_0)
    while pts.len() < 7 {
        // An orthonormal basis of the complement of `basis`.
        let mut comp: Vec<V6> = Vec::new();
        for e in 0..6 {
            let mut v = V6::zeros();
            v[e] = 1.0;
            for b in basis.iter().chain(comp.iter()) {
                v -= b * b.dot(&v);
            }
            if v.norm() > 1e-6 {
                comp.push(v.normalize());
            }
        }
        let mut best: Option<(f64, V6)> = None;
        for v in &comp {
            for dir in [*v, -v] {
                let (q, _) = set.support(&dir);
                let extent = dir.dot(&(q - p0));
                if best.as_ref().is_none_or(|(e, _)| extent > *e) {
                    best = Some((extent, q));
                }
            }
        }
        let (extent, q) = best?;
        if extent.is_nan() || extent <= tol {
            return None;
        }
        let mut u = q - p0;
        for b in &basis {
            u -= b * b.dot(&u);
        }
        basis.push(u.normalize());
        pts.push(q);
    }
    let mut out = [V6::zeros(); 7];
    out.copy_from_slice(&pts);
    Simplex::new(out)
}
