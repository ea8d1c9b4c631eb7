//! The cones of [`super::SmallSocp`]: nonnegative rows and second-order
//! cones, their Jordan algebra (the product `x o y`, its inverse, the
//! identity `e`), the Nesterov-Todd scaling of an iterate and the longest
//! step inside the cones (Vandenberghe 2010, sections 3-4 and 7).

use super::dense::dot;

/// A block of inequality rows: nonnegative entries, or one second-order
/// cone `{(x0, x1) : |x1| <= x0}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Block {
    Nonneg { start: usize, len: usize },
    Soc { start: usize, len: usize },
}

/// The Nesterov-Todd scaling `W` of an iterate `(s, z)`, the symmetric
/// matrix, block by block, with `W z = W^{-1} s = lambda` (CVXOPT's
/// section 4): `w_i = sqrt(s_i / z_i)` on nonnegative rows; on a
/// second-order cone `W = beta (2 v v^T - J)`, `J = diag(1, -1, ..)`.
pub(super) struct Scaling {
    /// Nonnegative rows: `w_i`; second-order cones: `v`.
    pub w: Vec<f64>,
    /// `beta` per block (1 for nonnegative blocks).
    pub beta: Vec<f64>,
    /// `W z`.
    pub lambda: Vec<f64>,
}

/// The cones' degree: one per nonnegative row, one per second-order cone.
pub(super) fn degree(blocks: &[Block]) -> usize {
    blocks
        .iter()
        .map(|b| match *b {
            Block::Nonneg { len, .. } => len,
            Block::Soc { .. } => 1,
        })
        .sum()
}

/// `x0^2 - |x1|^2` as a product, so that it keeps its digits near the
/// boundary.
pub(super) fn soc_det(x: &[f64]) -> f64 {
    let r = x[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
    (x[0] - r) * (x[0] + r)
}

impl Scaling {
    pub(super) fn new(m: usize, blocks: usize) -> Self {
        Scaling {
            w: vec![0.0; m],
            beta: vec![1.0; blocks],
            lambda: vec![0.0; m],
        }
    }

    /// The scaling of `(s, z)`; false unless both are interior.
    pub(super) fn update(&mut self, blocks: &[Block], s: &[f64], z: &[f64]) -> bool {
        for (bi, b) in blocks.iter().enumerate() {
            match *b {
                Block::Nonneg { start, len } => {
                    for i in start..start + len {
                        if !(s[i] > 0.0 && z[i] > 0.0) {
                            return false;
                        }
                        self.w[i] = (s[i] / z[i]).sqrt();
                    }
                }
                Block::Soc { start, len } => {
                    let (sb, zb) = (&s[start..start + len], &z[start..start + len]);
                    let (sdet, zdet) = (soc_det(sb), soc_det(zb));
                    if !(sdet > 0.0 && zdet > 0.0 && sb[0] > 0.0 && zb[0] > 0.0) {
                        return false;
                    }
                    let (sr, zr) = (sdet.sqrt(), zdet.sqrt());
                    let gamma = ((1.0 + dot(sb, zb) / (sr * zr)) / 2.0).sqrt();
                    // w~ = (s/|s| + J z/|z|) / (2 gamma), det w~ = 1; v = w~^(1/2).
                    let wb0 = (sb[0] / sr + zb[0] / zr) / (2.0 * gamma);
                    let scale = (2.0 * (wb0 + 1.0)).sqrt();
                    self.w[start] = (wb0 + 1.0) / scale;
                    for k in 1..len {
                        let wbk = (sb[k] / sr - zb[k] / zr) / (2.0 * gamma);
                        self.w[start + k] = wbk / scale;
                    }
                    self.beta[bi] = (sr / zr).sqrt();
                }
            }
        }
        let mut lambda = std::mem::take(&mut self.lambda);
        apply_w(blocks, self, z, &mut lambda);
        self.lambda = lambda;
        true
    }
}

/// The Nesterov-Todd scaling of `(s, z)`, `None` unless both are interior.
#[cfg(test)]
pub(super) fn scaling(blocks: &[Block], s: &[f64], z: &[f64]) -> Option<Scaling> {
    let mut w = Scaling::new(s.len(), blocks.len());
    w.update(blocks, s, z).then_some(w)
}

/// `out = W x`: `beta (2 v (v . x) - J x)` on a second-order cone.
pub(super) fn apply_w(blocks: &[Block], w: &Scaling, x: &[f64], out: &mut [f64]) {
    for (bi, b) in blocks.iter().enumerate() {
        match *b {
            Block::Nonneg { start, len } => {
                for i in start..start + len {
                    out[i] = w.w[i] * x[i];
                }
            }
            Block::Soc { start, len } => {
                let (v, xb) = (&w.w[start..start + len], &x[start..start + len]);
                let (beta, vx) = (w.beta[bi], dot(v, xb));
                out[start] = beta * (2.0 * v[0] * vx - xb[0]);
                for k in 1..len {
                    out[start + k] = beta * (2.0 * v[k] * vx + xb[k]);
                }
            }
        }
    }
}

/// `out = W^{-1} x`: `(2 J v (v . J x) - J x) / beta` on a second-order cone.
pub(super) fn apply_w_inverse(blocks: &[Block], w: &Scaling, x: &[f64], out: &mut [f64]) {
    for (bi, b) in blocks.iter().enumerate() {
        match *b {
            Block::Nonneg { start, len } => {
                for i in start..start + len {
                    out[i] = x[i] / w.w[i];
                }
            }
            Block::Soc { start, len } => {
                let (v, xb) = (&w.w[start..start + len], &x[start..start + len]);
                let beta = w.beta[bi];
                let vjx = v[0] * xb[0] - dot(&v[1..], &xb[1..]);
                out[start] = (2.0 * v[0] * vjx - xb[0]) / beta;
                for k in 1..len {
                    out[start + k] = (-2.0 * v[k] * vjx + xb[k]) / beta;
                }
            }
        }
    }
}

/// The Jordan product `x o y`: entrywise on nonnegative rows,
/// `(x . y, x0 y1 + y0 x1)` on a second-order cone.
pub(super) fn jordan_product(blocks: &[Block], x: &[f64], y: &[f64], out: &mut [f64]) {
    for b in blocks {
        match *b {
            Block::Nonneg { start, len } => {
                for i in start..start + len {
                    out[i] = x[i] * y[i];
                }
            }
            Block::Soc { start, len } => {
                let (xb, yb) = (&x[start..start + len], &y[start..start + len]);
                out[start] = dot(xb, yb);
                for k in 1..len {
                    out[start + k] = xb[0] * yb[k] + yb[0] * xb[k];
                }
            }
        }
    }
}

/// Solves `l o x = r` for `x` (`l` interior).
pub(super) fn jordan_divide(blocks: &[Block], l: &[f64], r: &[f64], out: &mut [f64]) {
    for b in blocks {
        match *b {
            Block::Nonneg { start, len } => {
                for i in start..start + len {
                    out[i] = r[i] / l[i];
                }
            }
            Block::Soc { start, len } => {
                let (lb, rb) = (&l[start..start + len], &r[start..start + len]);
                let x0 = (lb[0] * rb[0] - dot(&lb[1..], &rb[1..])) / soc_det(lb);
                out[start] = x0;
                for k in 1..len {
                    out[start + k] = (rb[k] - x0 * lb[k]) / lb[0];
                }
            }
        }
    }
}

/// `x += a e`, `e` the cones' identity (ones; `(1, 0, ..)` per cone).
pub(super) fn add_identity(blocks: &[Block], a: f64, x: &mut [f64]) {
    for b in blocks {
        match *b {
            Block::Nonneg { start, len } => x[start..start + len].iter_mut().for_each(|v| *v += a),
            Block::Soc { start, .. } => x[start] += a,
        }
    }
}

/// Moves `x` into the cones' interior as CVXOPT's starting point does:
/// with `t` the largest `-lambda_min` over the blocks (`x0 - |x1|` on a
/// second-order cone), `x += (1 + t) e` when `t >= -1e-8 max(|x|, 1)`.
pub(super) fn shift_into_cone(blocks: &[Block], x: &mut [f64]) {
    let mut t = f64::NEG_INFINITY;
    for b in blocks {
        match *b {
            Block::Nonneg { start, len } => {
                for v in &x[start..start + len] {
                    t = t.max(-v);
                }
            }
            Block::Soc { start, len } => {
                let r = x[start + 1..start + len]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt();
                t = t.max(r - x[start]);
            }
        }
    }
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if t >= -1e-8 * norm.max(1.0) {
        add_identity(blocks, 1.0 + t, x);
    }
}

/// The largest `a` (infinite if none) with `x + a dx` in the cones, `x`
/// interior: on a second-order cone the first positive root of
/// `det(x + a dx) = 0`.
pub(super) fn max_step(blocks: &[Block], x: &[f64], dx: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    for b in blocks {
        match *b {
            Block::Nonneg { start, len } => {
                for i in start..start + len {
                    if dx[i] < 0.0 {
                        best = best.min(-x[i] / dx[i]);
                    }
                }
            }
            Block::Soc { start, len } => {
                let (xb, db) = (&x[start..start + len], &dx[start..start + len]);
                let a = db[0] * db[0] - dot(&db[1..], &db[1..]);
                let bq = 2.0 * (xb[0] * db[0] - dot(&xb[1..], &db[1..]));
                let c = soc_det(xb);
                best = best.min(first_positive_root(a, bq, c));
            }
        }
    }
    best
}

/// The smallest positive root of `a t^2 + b t + c` (`c > 0`), infinite if
/// none; the roots taken in the form that loses no digits.
pub(super) fn first_positive_root(a: f64, b: f64, c: f64) -> f64 {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if a.abs() <= 1e-14 * scale {
        return if b < 0.0 { -c / b } else { f64::INFINITY };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let roots = [q / a, if q != 0.0 { c / q } else { f64::INFINITY }];
    roots
        .into_iter()
        .filter(|r| *r > 0.0)
        .fold(f64::INFINITY, f64::min)
}
