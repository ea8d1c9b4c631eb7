//! Is the origin strictly inside the convex hull of a point set? Wolfe's
//! nearest-point method (Wolfe 1976, "Finding the nearest point in a
//! polytope"), stopped as soon as the answer is known.
//!
//! The iterate `x` is a convex combination of an affinely independent
//! "corral" of points. Each major step takes the point `q` minimising
//! `x . q`: if `x . q > 0` every point lies beyond the hyperplane `x . y = 0`
//! and the origin is outside (not force-closed); otherwise `q` joins the
//! corral and minor steps move `x` to the corral's nearest affine point,
//! dropping points whose weights vanish. A corral of seven points whose
//! weights are all strictly positive has the origin in the interior of its
//! simplex, hence of the hull.

// Index loops read as the formulas of these small dense kernels.
#![allow(clippy::needless_range_loop)]

use super::simplex::Simplex;
use super::support::V6;

/// Weights at or below this count as zero.
const WEIGHT_TOL: f64 = 1e-12;
/// Iteration limit (each major step adds a point that lowers `|x|`).
const MAX_ITERATIONS: usize = 256;

/// The answer of [`origin_inside`].
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // returned by value once per query
pub enum Inside {
    /// Some direction separates the origin from every point: not interior.
    Outside,
    /// A simplex of seven of the points that holds the origin in its
    /// interior (by more than the zero margin).
    Interior(Simplex),
    /// The origin lies on a lower-dimensional face of the corral (or the
    /// iteration stalled): decide with the exact hull.
    Undecided,
}

/// Solves the small symmetric positive system `a x = b` (size `n <= 6`) by
/// Cholesky; `None` when it is not safely positive definite.
fn cholesky_solve(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], n: usize) -> Option<()> {
    let scale = (0..n).map(|i| a[i][i]).fold(0.0, f64::max);
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.is_nan() || d <= 1e-13 * scale {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    Some(())
}

/// The corral: up to seven affinely independent points, their indices and
/// their Gram matrix `G_ij = c_i . c_j`, kept up to date as points come and go.
struct Corral {
    pts: [V6; 7],
    idx: [usize; 7],
    gram: [[f64; 7]; 7],
    len: usize,
}

impl Corral {
    fn new(p: V6, i: usize) -> Self {
        let mut c = Corral {
            pts: [V6::zeros(); 7],
            idx: [usize::MAX; 7],
            gram: [[0.0; 7]; 7],
            len: 0,
        };
        c.push(p, i);
        c
    }

    fn push(&mut self, p: V6, i: usize) {
        let k = self.len;
        self.pts[k] = p;
        self.idx[k] = i;
        for j in 0..k {
            let g = self.pts[j].dot(&p);
            self.gram[k][j] = g;
            self.gram[j][k] = g;
        }
        self.gram[k][k] = p.norm_squared();
        self.len += 1;
    }

    /// Removes point `i`, moving the last one into its place.
    fn swap_remove(&mut self, i: usize) {
        let last = self.len - 1;
        self.pts[i] = self.pts[last];
        self.idx[i] = self.idx[last];
        for j in 0..self.len {
            self.gram[i][j] = self.gram[last][j];
        }
        for j in 0..self.len {
            self.gram[j][i] = self.gram[j][last];
        }
        self.gram[i][i] = self.gram[last][last];
        self.len -= 1;
    }

    fn contains(&self, i: usize) -> bool {
        self.idx[..self.len].contains(&i)
    }

    /// Weights `a` (summing to 1) of the point of the corral's affine hull
    /// nearest the origin: with `y = c0 + sum b_i (c_i - c0)`, the normal
    /// equations of `D b = -c0`, their entries read off the Gram matrix.
    /// `None` if the corral is affinely dependent.
    fn affine_nearest(&self, a: &mut [f64; 7]) -> Option<()> {
        let k = self.len;
        if k == 1 {
            a[0] = 1.0;
            return Some(());
        }
        let g = &self.gram;
        let n = k - 1;
        let mut m = [[0.0; 6]; 6];
        let mut rhs = [0.0; 6];
        for i in 0..n {
            for j in 0..=i {
                m[i][j] = g[i + 1][j + 1] - g[i + 1][0] - g[0][j + 1] + g[0][0];
                m[j][i] = m[i][j];
            }
            rhs[i] = g[0][0] - g[i + 1][0];
        }
        cholesky_solve(&mut m, &mut rhs, n)?;
        let mut sum = 0.0;
        for i in 0..n {
            a[i + 1] = rhs[i];
            sum += rhs[i];
        }
        a[0] = 1.0 - sum;
        Some(())
    }
}

/// Decides whether the origin lies strictly inside `hull(points)`.
pub fn origin_inside(points: &[V6]) -> Inside {
    if points.len() < 7 {
        return Inside::Outside;
    }
    // One pass: the largest norm, the point nearest the origin, the mean.
    let (mut scale2, mut start, mut nearest) = (0.0f64, 0usize, f64::INFINITY);
    let mut mean = V6::zeros();
    for (i, p) in points.iter().enumerate() {
        let q = p.norm_squared();
        scale2 = scale2.max(q);
        if q < nearest {
            nearest = q;
            start = i;
        }
        mean += p;
    }
    if !scale2.is_finite() || scale2 <= 0.0 {
        return Inside::Outside;
    }
    // Quick certificate: every point beyond the hyperplane normal to the mean.
    if points.iter().all(|p| p.dot(&mean) > 0.0) {
        return Inside::Outside;
    }
    let mut corral = Corral::new(points[start], start);
    let mut lambda = [0.0f64; 7];
    lambda[0] = 1.0;
    let mut x = points[start];
    let mut alpha = [0.0f64; 7];
    for _ in 0..MAX_ITERATIONS {
        let xx = x.norm_squared();
        if xx <= 1e-26 * scale2 {
            // The origin is (numerically) in the corral's hull.
            let k = corral.len;
            return if k == 7 && lambda.iter().all(|&l| l > WEIGHT_TOL) {
                confirmed(corral.pts, scale2)
            } else if k == 6 {
                complete_simplex(points, &corral.pts[..6], &lambda[..6])
            } else {
                Inside::Undecided
            };
        }
        let (mut j, mut xq) = (0, f64::INFINITY);
        for (i, p) in points.iter().enumerate() {
            let h = x.dot(p);
            if h < xq {
                xq = h;
                j = i;
            }
        }
        if xq > 0.0 {
            return Inside::Outside;
        }
        if corral.contains(j) || corral.len == 7 {
            return Inside::Undecided;
        }
        corral.push(points[j], j);
        lambda[corral.len - 1] = 0.0;
        // Minor cycle.
        loop {
            let k = corral.len;
            if corral.affine_nearest(&mut alpha).is_none() {
                return Inside::Undecided;
            }
            if alpha[..k].iter().all(|&a| a > WEIGHT_TOL) {
                lambda[..k].copy_from_slice(&alpha[..k]);
                break;
            }
            // Move from lambda toward alpha until a weight hits zero.
            let mut theta = 1.0f64;
            for i in 0..k {
                if alpha[i] <= WEIGHT_TOL {
                    let t = lambda[i] / (lambda[i] - alpha[i]);
                    if t < theta {
                        theta = t;
                    }
                }
            }
            for i in 0..k {
                lambda[i] = (1.0 - theta) * lambda[i] + theta * alpha[i];
            }
            // Drop the vanished weights (at least one).
            let mut i = 0;
            let mut dropped = false;
            while i < corral.len {
                if lambda[i] <= WEIGHT_TOL {
                    let last = corral.len - 1;
                    corral.swap_remove(i);
                    lambda[i] = lambda[last];
                    dropped = true;
                } else {
                    i += 1;
                }
            }
            if !dropped || corral.len == 0 {
                return Inside::Undecided;
            }
            let total: f64 = lambda[..corral.len].iter().sum();
            for l in &mut lambda[..corral.len] {
                *l /= total;
            }
        }
        x = V6::zeros();
        for i in 0..corral.len {
            x += corral.pts[i] * lambda[i];
        }
        if corral.len == 7 {
            // A full simplex whose nearest affine point is the origin with
            // positive weights: the origin is interior.
            return confirmed(corral.pts, scale2);
        }
    }
    Inside::Undecided
}

/// The origin lies in the relative interior of a 5-simplex (six corral
/// points with weights `lambda`), typically a squeeze between two contacts.
/// With `v` normal to its hyperplane, take the farthest points `a` and `b`
/// on either side: if one side is empty the hyperplane supports the hull at
/// the origin (not interior); otherwise one pivot, as in the simplex method,
/// trades a corral point for `b` and leaves the origin strictly inside the
/// simplex of the other five, `a` and `b`.
fn complete_simplex(points: &[V6], corral: &[V6], lambda: &[f64]) -> Inside {
    // Normal of the corral's hyperplane (it passes through the origin).
    let scale = points.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let corners = [
        &corral[0], &corral[1], &corral[2], &corral[3], &corral[4], &corral[5],
    ];
    let Some((v, _)) = super::simplex::hyperplane_through(corners, scale) else {
        return Inside::Undecided;
    };
    let (mut a, mut ha, mut b, mut hb) = (V6::zeros(), 0.0f64, V6::zeros(), 0.0f64);
    for p in points {
        let h = v.dot(p);
        if h > ha {
            ha = h;
            a = *p;
        }
        if h < hb {
            hb = h;
            b = *p;
        }
    }
    if ha <= 1e-12 * scale || hb >= -1e-12 * scale {
        return Inside::Outside;
    }
    // b = sum beta_i c_i + beta_a a with sum beta = 1.
    let d = nalgebra::Matrix6::from_fn(|r, c| {
        if c < 5 {
            corral[c + 1][r] - corral[0][r]
        } else {
            a[r] - corral[0][r]
        }
    });
    let Some(beta) = d.lu().solve(&(b - corral[0])) else {
        return Inside::Undecided;
    };
    let mut beta_c = [0.0; 6];
    beta_c[0] = 1.0 - beta.iter().sum::<f64>();
    beta_c[1..6].copy_from_slice(&beta.as_slice()[..5]);
    let beta_a = beta[5];
    // Ratio test: the corral point whose weight lambda_i - t beta_i hits 0 first.
    let mut t = f64::INFINITY;
    let mut out = usize::MAX;
    for i in 0..6 {
        if beta_c[i] > 0.0 && lambda[i] / beta_c[i] < t {
            t = lambda[i] / beta_c[i];
            out = i;
        }
    }
    if out == usize::MAX || t.is_nan() || t <= WEIGHT_TOL || -t * beta_a <= WEIGHT_TOL {
        return Inside::Undecided;
    }
    let mut s = [V6::zeros(); 7];
    let mut n = 0;
    for i in 0..6 {
        if i != out {
            if lambda[i] - t * beta_c[i] <= WEIGHT_TOL {
                return Inside::Undecided;
            }
            s[n] = corral[i];
            n += 1;
        }
    }
    s[5] = a;
    s[6] = b;
    confirmed(s, scale * scale)
}

/// The simplex holds the origin in its interior by more than
/// [`EPSILON_ZERO`](super::EPSILON_ZERO) (its facet planes recomputed
/// accurately): then so does the hull. When the margin is thinner, the
/// origin may sit on the hull's boundary, and the exact hull decides.
fn confirmed(simplex: [V6; 7], scale2: f64) -> Inside {
    let margin = super::EPSILON_ZERO * scale2.sqrt().max(1.0);
    match Simplex::new(simplex) {
        Some(s) if s.planes.iter().all(|(_, d)| *d > margin) => Inside::Interior(s),
        _ => Inside::Undecided,
    }
}
