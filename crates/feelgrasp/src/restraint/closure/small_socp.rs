//! A dense primal-dual interior-point solver for the small second-order
//! cone programs of the force checks: tens of rows, a few variables, a
//! handful of equalities, solved thousands of times per plan.
//!
//! Clarabel (`lp.rs`) solves them right but is built for large sparse
//! programs: on the planner's 10-variable, 35-row grasp-force program its
//! sparse factorisations cost about 95 000 instructions per iteration.
//! Here the equalities are eliminated once through a null-space basis, and
//! each iteration factors a dense `d x d` matrix, `d` the null space's
//! dimension (4 for three hard fingers).
//!
//! The method is the path-following method with Nesterov-Todd scaling and
//! Mehrotra's predictor-corrector of CVXOPT's cone solvers (Vandenberghe,
//! "The CVXOPT linear and quadratic cone program solvers", 2010, sections
//! 2-4 and 7), without the self-dual embedding: it is meant for programs
//! known to be feasible and bounded, such as the grasp-force program of
//! [`super::grasp_forces`] (strictly feasible as the margin falls, bounded
//! above). It answers only with a point whose primal and dual residuals
//! and duality gap meet clarabel's default tolerances (1e-8), and goes on
//! towards 1e-10; anything else is `None`, and the caller asks clarabel, so
//! an answer of this solver is never more trusted than one of clarabel.

use clarabel::solver::SupportedConeT;
use nalgebra::{DMatrix, DVector};

use super::lp::ConeProgram;

mod cones;
mod dense;
#[cfg(test)]
mod tests;

use cones::{
    add_identity, apply_w, apply_w_inverse, degree, jordan_divide, jordan_product, max_step,
    shift_into_cone, Block, Scaling,
};
use dense::{amax, axpy, cholesky, cholesky_solve, dot};

/// Iterations before giving up (clarabel's programs here take 8-12).
const MAX_ITER: usize = 50;
/// Relative primal and dual residual and duality gap (absolute or
/// relative) an answer must meet: clarabel's defaults (`tol_feas`,
/// `tol_gap_abs`, `tol_gap_rel`).
const TOL: f64 = 1e-8;
/// The same, aimed for: the iterations go on to this, about one more, so
/// that margins are reproduced to about 1e-10 when the contacts move
/// rigidly with their frame (the ranking compares them); when round-off
/// stops them first, the last iterate that met [`TOL`] is the answer.
const TOL_AIM: f64 = 1e-10;
/// Share of the way to the cone's boundary a step may go.
const STEP: f64 = 0.99;
/// Largest number of variables handled here; bigger programs go to clarabel.
pub(crate) const MAX_VARIABLES: usize = 40;

/// `min q . x` subject to `A x = b_eq` and `h - G x` in the cones, the
/// program of a [`ConeProgram`] (zero-cone rows are `A`, the others `G`),
/// with the equalities eliminated: `x = x0 + N u`, `N` an orthonormal
/// basis of `A`'s null space and `x0 = A^+ b_eq`. Built once; solved for
/// any right-hand side `b` of the program's rows.
pub(crate) struct SmallSocp {
    /// Rows of the program that are equalities, and those that are not.
    eq_rows: Vec<usize>,
    ineq_rows: Vec<usize>,
    /// The equality matrix (`p x n`) and its pseudo-inverse (`n x p`).
    a: DMatrix<f64>,
    a_pinv: DMatrix<f64>,
    /// The inequality matrix (`m x n`).
    g: DMatrix<f64>,
    /// `N` (`n x d`).
    null: DMatrix<f64>,
    /// `G N`, row-major `m x d`, the reduced program's matrix.
    gn: Vec<f64>,
    /// `N^T q`.
    c: Vec<f64>,
    blocks: Vec<Block>,
}

impl SmallSocp {
    /// The program `min q . x` over `prog`; `None` when it has cones other
    /// than zero, nonnegative and second-order ones, more than
    /// [`MAX_VARIABLES`] variables, or no inequality.
    pub(crate) fn new(prog: &ConeProgram, q: &[f64]) -> Option<Self> {
        let n = prog.nvar;
        if n == 0 || n > MAX_VARIABLES || q.len() != n {
            return None;
        }
        let (mut eq_rows, mut ineq_rows, mut blocks) = (Vec::new(), Vec::new(), Vec::new());
        let mut row = 0;
        for cone in &prog.cones {
            let (len, kind) = match *cone {
                SupportedConeT::ZeroConeT(k) => (k, None),
                SupportedConeT::NonnegativeConeT(k) => (k, Some(false)),
                SupportedConeT::SecondOrderConeT(k) => (k, Some(true)),
                _ => return None,
            };
            match kind {
                None => eq_rows.extend(row..row + len),
                Some(soc) => {
                    let start = ineq_rows.len();
                    if len > 0 {
                        blocks.push(if soc {
                            Block::Soc { start, len }
                        } else {
                            Block::Nonneg { start, len }
                        });
                    }
                    ineq_rows.extend(row..row + len);
                }
            }
            row += len;
        }
        if row != prog.rows.len() || ineq_rows.is_empty() {
            return None;
        }
        let dense = |rows: &[usize]| {
            let mut out = DMatrix::zeros(rows.len(), n);
            for (i, &r) in rows.iter().enumerate() {
                for &(c, v) in &prog.rows[r].0 {
                    out[(i, c)] += v;
                }
            }
            out
        };
        let (a, g) = (dense(&eq_rows), dense(&ineq_rows));
        let (a_pinv, null) = null_space(&a)?;
        let gn_m = &g * &null;
        let (m, d) = gn_m.shape();
        let gn = (0..m * d).map(|k| gn_m[(k / d, k % d)]).collect();
        let c = (null.transpose() * DVector::from_column_slice(q))
            .iter()
            .copied()
            .collect();
        Some(SmallSocp {
            eq_rows,
            ineq_rows,
            a,
            a_pinv,
            g,
            null,
            gn,
            c,
            blocks,
        })
    }

    /// The minimiser for the right-hand side `b` (one entry per row of the
    /// program), or `None`: equalities no `x` meets (to 1e-9), or no answer
    /// within the tolerances (ask clarabel).
    pub(crate) fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let b_eq = DVector::from_iterator(self.eq_rows.len(), self.eq_rows.iter().map(|&r| b[r]));
        let x0 = &self.a_pinv * &b_eq;
        if !self.eq_rows.is_empty() {
            let residual = (&self.a * &x0 - &b_eq).amax();
            if residual > 1e-9 * b_eq.amax().max(1.0) {
                return None;
            }
        }
        let gx0 = &self.g * &x0;
        let h: Vec<f64> = self
            .ineq_rows
            .iter()
            .enumerate()
            .map(|(i, &r)| b[r] - gx0[i])
            .collect();
        let reduced = Reduced {
            g: &self.gn,
            m: self.ineq_rows.len(),
            d: self.c.len(),
            h: &h,
            c: &self.c,
            blocks: &self.blocks,
        };
        if reduced.d == 0 {
            // The equalities fix the point: whether it is in the cones is
            // clarabel's to say.
            return None;
        }
        let u = reduced.solve()?;
        let x = x0 + &self.null * DVector::from_column_slice(&u);
        Some(x.iter().copied().collect())
    }
}

/// `A^+` and an orthonormal basis of `A`'s null space, from the singular
/// value decomposition (singular values under `1e-12` of the largest count
/// as zero); `None` if the decomposition does not converge.
fn null_space(a: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let (p, n) = a.shape();
    if p == 0 {
        return Some((DMatrix::zeros(n, 0), DMatrix::identity(n, n)));
    }
    let svd = a.clone().try_svd(true, true, 1e-15, 200)?;
    let (u, v_t) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
    let top = svd.singular_values.max();
    let mut pinv = DMatrix::zeros(n, p);
    let mut range: Vec<DVector<f64>> = Vec::new();
    for (k, &sv) in svd.singular_values.iter().enumerate() {
        if sv > 1e-12 * top && sv > 0.0 {
            let v = v_t.row(k).transpose();
            pinv += &v * u.column(k).transpose() / sv;
            range.push(v);
        }
    }
    // The null space is the eigenspace of I - V_r V_r^T for eigenvalue 1.
    let mut proj = DMatrix::identity(n, n);
    for v in &range {
        proj -= v * v.transpose();
    }
    let eig = proj.symmetric_eigen();
    let keep: Vec<usize> = (0..n).filter(|&k| eig.eigenvalues[k] > 0.5).collect();
    let mut null = DMatrix::zeros(n, keep.len());
    for (j, &k) in keep.iter().enumerate() {
        null.set_column(j, &eig.eigenvectors.column(k));
    }
    Some((pinv, null))
}

/// The reduced program `min c . u` subject to `h - G u` in the cones
/// (`G` row-major `m x d`), and its dual `max -h . z` subject to
/// `G^T z + c = 0`, `z` in the cones.
struct Reduced<'a> {
    g: &'a [f64],
    m: usize,
    d: usize,
    h: &'a [f64],
    c: &'a [f64],
    blocks: &'a [Block],
}

impl Reduced<'_> {
    fn row(&self, i: usize) -> &[f64] {
        &self.g[i * self.d..(i + 1) * self.d]
    }

    fn gu(&self, u: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = dot(self.row(i), u);
        }
    }

    fn gtz(&self, z: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (i, zi) in z.iter().enumerate() {
            axpy(*zi, self.row(i), out);
        }
    }

    /// The primal-dual iterations; the primal minimiser `u` when converged.
    fn solve(&self) -> Option<Vec<f64>> {
        let (m, d) = (self.m, self.d);
        let nu = degree(self.blocks) as f64;
        // Start (CVXOPT's coneqp): u minimises |G u - h|^2 + 2 c . u, s = h - G u
        // and z = -s, both shifted into the cones' interiors.
        let mut gtg = vec![0.0; d * d];
        for i in 0..m {
            let row = self.row(i);
            for a in 0..d {
                axpy(row[a], row, &mut gtg[a * d..(a + 1) * d]);
            }
        }
        if !cholesky(&mut gtg, d) {
            return None;
        }
        let mut u = vec![0.0; d];
        self.gtz(self.h, &mut u);
        for (ui, ci) in u.iter_mut().zip(self.c) {
            *ui -= ci;
        }
        cholesky_solve(&gtg, d, &mut u);
        let mut s = vec![0.0; m];
        self.gu(&u, &mut s);
        for (si, hi) in s.iter_mut().zip(self.h) {
            *si = hi - *si;
        }
        let mut z: Vec<f64> = s.iter().map(|v| -v).collect();
        shift_into_cone(self.blocks, &mut s);
        shift_into_cone(self.blocks, &mut z);

        let (h_norm, c_norm) = (amax(self.h).max(1.0), amax(self.c).max(1.0));
        let mut rp = vec![0.0; m];
        let mut rd = vec![0.0; d];
        let mut rc = vec![0.0; m];
        let mut cross = vec![0.0; m];
        let mut w = Scaling::new(m, self.blocks.len());
        let mut kkt = Kkt::new(m, d);
        let (mut aff, mut dir) = (Direction::new(m, d), Direction::new(m, d));
        // The last iterate that met TOL.
        let mut good = None;
        for _ in 0..MAX_ITER {
            // Residuals: r_p = G u + s - h, r_d = G^T z + c.
            self.gu(&u, &mut rp);
            for i in 0..m {
                rp[i] += s[i] - self.h[i];
            }
            self.gtz(&z, &mut rd);
            for (r, c) in rd.iter_mut().zip(self.c) {
                *r += c;
            }
            let gap = dot(&s, &z);
            let (pcost, dcost) = (dot(self.c, &u), -dot(self.h, &z));
            let (pres, dres) = (amax(&rp) / h_norm, amax(&rd) / c_norm);
            let met = |tol: f64| {
                pres <= tol
                    && dres <= tol
                    && (gap <= tol || gap <= tol * pcost.abs().min(dcost.abs()))
            };
            if !u.iter().all(|v| v.is_finite()) {
                break;
            }
            if met(TOL_AIM) {
                return Some(u);
            }
            if met(TOL) {
                good = Some(u.clone());
            }
            if !w.update(self.blocks, &s, &z) || !kkt.factor(self, &w) {
                break;
            }
            let mu = gap / nu;
            // Predictor: the affine direction, lambda o (ds~ + dz~) = -lambda o lambda.
            jordan_product(self.blocks, &w.lambda, &w.lambda, &mut rc);
            rc.iter_mut().for_each(|v| *v = -*v);
            kkt.solve(self, &w, &rd, &rp, &rc, 1.0, &mut aff);
            let alpha_aff = aff.max_step(self.blocks, &w.lambda).min(1.0);
            let sigma = (1.0 - alpha_aff).powi(3);
            // Corrector: Mehrotra's second-order term and the centring.
            jordan_product(self.blocks, &aff.ds_scaled, &aff.dz_scaled, &mut cross);
            for i in 0..m {
                rc[i] -= cross[i];
            }
            add_identity(self.blocks, sigma * mu, &mut rc);
            kkt.solve(self, &w, &rd, &rp, &rc, 1.0 - sigma, &mut dir);
            let alpha = (STEP * dir.max_step(self.blocks, &w.lambda)).min(1.0);
            if alpha.is_nan() || alpha <= 0.0 {
                break;
            }
            axpy(alpha, &dir.du, &mut u);
            axpy(alpha, &dir.ds, &mut s);
            axpy(alpha, &dir.dz, &mut z);
        }
        good
    }
}

/// One search direction, with the scaled steps `ds~ = W^{-1} ds` and
/// `dz~ = W dz`.
struct Direction {
    du: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
    ds_scaled: Vec<f64>,
    dz_scaled: Vec<f64>,
}

impl Direction {
    fn new(m: usize, d: usize) -> Self {
        Direction {
            du: vec![0.0; d],
            ds: vec![0.0; m],
            dz: vec![0.0; m],
            ds_scaled: vec![0.0; m],
            dz_scaled: vec![0.0; m],
        }
    }

    /// The longest step that keeps both `s` and `z` in the cones, found in
    /// the scaled space: `s + a ds = W (lambda + a ds~)`, and `W` maps the
    /// cones onto themselves.
    fn max_step(&self, blocks: &[Block], lambda: &[f64]) -> f64 {
        max_step(blocks, lambda, &self.ds_scaled).min(max_step(blocks, lambda, &self.dz_scaled))
    }
}

/// The reduced Newton system `G~^T G~ du = ..`, `G~ = W^{-1} G`, factored,
/// and its work space.
struct Kkt {
    gt: Vec<f64>,
    h: Vec<f64>,
    t: Vec<f64>,
    r: Vec<f64>,
    d: usize,
}

impl Kkt {
    fn new(m: usize, d: usize) -> Self {
        Kkt {
            gt: vec![0.0; m * d],
            h: vec![0.0; d * d],
            t: vec![0.0; m],
            r: vec![0.0; m],
            d,
        }
    }

    /// Scales `G` by `W^{-1}` and factors `G~^T G~`.
    fn factor(&mut self, p: &Reduced, w: &Scaling) -> bool {
        let (m, d) = (p.m, self.d);
        for (bi, b) in p.blocks.iter().enumerate() {
            match *b {
                Block::Nonneg { start, len } => {
                    for i in start..start + len {
                        let inv = 1.0 / w.w[i];
                        for (o, g) in self.gt[i * d..(i + 1) * d].iter_mut().zip(p.row(i)) {
                            *o = g * inv;
                        }
                    }
                }
                Block::Soc { start, len } => {
                    // W^{-1} G = (2 J v (v^T J G) - J G) / beta, row by row.
                    let (v, inv) = (&w.w[start..start + len], 1.0 / w.beta[bi]);
                    let mut vjg = [0.0; MAX_VARIABLES];
                    let vjg = &mut vjg[..d];
                    for (k, vk) in v.iter().enumerate() {
                        axpy(if k == 0 { *vk } else { -vk }, p.row(start + k), vjg);
                    }
                    for (k, vk) in v.iter().enumerate() {
                        let sign = if k == 0 { 1.0 } else { -1.0 };
                        let i = start + k;
                        let out = &mut self.gt[i * d..(i + 1) * d];
                        for ((o, g), vj) in out.iter_mut().zip(p.row(i)).zip(vjg.iter()) {
                            *o = sign * (2.0 * vk * vj - g) * inv;
                        }
                    }
                }
            }
        }
        self.h.fill(0.0);
        for i in 0..m {
            let row = &self.gt[i * d..(i + 1) * d];
            for a in 0..d {
                axpy(row[a], row, &mut self.h[a * d..(a + 1) * d]);
            }
        }
        cholesky(&mut self.h, d)
    }

    /// Solves `G^T dz = -eta r_d`, `G du + ds = -eta r_p`,
    /// `lambda o (W^{-1} ds + W dz) = r_c` (CVXOPT's eq. 2.2 with `P = 0`
    /// and no equalities) into `out`: with `t = lambda \ r_c` and
    /// `r = eta W^{-1} r_p`, `du` solves `G~^T G~ du = -eta r_d - G~^T (r + t)`,
    /// then `dz~ = G~ du + r + t`, `ds~ = t - dz~`.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        p: &Reduced,
        w: &Scaling,
        rd: &[f64],
        rp: &[f64],
        rc: &[f64],
        eta: f64,
        out: &mut Direction,
    ) {
        let (m, d) = (p.m, self.d);
        jordan_divide(p.blocks, &w.lambda, rc, &mut self.t);
        apply_w_inverse(p.blocks, w, rp, &mut self.r);
        for i in 0..m {
            self.r[i] = eta * self.r[i] + self.t[i];
        }
        for (du, r) in out.du.iter_mut().zip(rd) {
            *du = -eta * r;
        }
        for i in 0..m {
            axpy(-self.r[i], &self.gt[i * d..(i + 1) * d], &mut out.du);
        }
        cholesky_solve(&self.h, d, &mut out.du);
        for i in 0..m {
            out.dz_scaled[i] = self.r[i] + dot(&self.gt[i * d..(i + 1) * d], &out.du);
            out.ds_scaled[i] = self.t[i] - out.dz_scaled[i];
        }
        apply_w_inverse(p.blocks, w, &out.dz_scaled, &mut out.dz);
        apply_w(p.blocks, w, &out.ds_scaled, &mut out.ds);
    }
}
