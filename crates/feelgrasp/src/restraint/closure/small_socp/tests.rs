//! The small solver against analytic optima and against clarabel, an
//! independent solver, on random programs and on the planner's own
//! grasp-force programs.

use clarabel::solver::SupportedConeT;
use nalgebra::{DMatrix, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cones::scaling;
use super::*;
use crate::restraint::closure::grasp_forces::{ForceContact, ForceProblem, JointCoupling, Layout};

const BLOCKS: [Block; 3] = [
    Block::Nonneg { start: 0, len: 3 },
    Block::Soc { start: 3, len: 3 },
    Block::Soc { start: 6, len: 4 },
];

/// A random point in the interior of [`BLOCKS`].
fn interior(rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; 10];
    for b in BLOCKS {
        match b {
            Block::Nonneg { start, len } => {
                for v in &mut x[start..start + len] {
                    *v = rng.gen_range(0.01..3.0);
                }
            }
            Block::Soc { start, len } => {
                let mut r: f64 = 0.0;
                for v in &mut x[start + 1..start + len] {
                    *v = rng.gen_range(-2.0..2.0);
                    r += *v * *v;
                }
                x[start] = r.sqrt() * rng.gen_range(1.001..2.0) + rng.gen_range(0.0..0.1);
            }
        }
    }
    x
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
}

#[test]
fn nesterov_todd_scaling_maps_z_and_s_to_one_point() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        let (s, z) = (interior(&mut rng), interior(&mut rng));
        let w = scaling(&BLOCKS, &s, &z).expect("interior");
        // lambda = W z = W^{-1} s, and W W^{-1} = I.
        let mut ws = vec![0.0; 10];
        apply_w_inverse(&BLOCKS, &w, &s, &mut ws);
        assert!(close(&w.lambda, &ws, 1e-9), "{:?} {:?}", w.lambda, ws);
        let mut back = vec![0.0; 10];
        apply_w(&BLOCKS, &w, &ws, &mut back);
        assert!(close(&back, &s, 1e-9));
        // lambda is interior, with the same s . z.
        assert!(scaling(&BLOCKS, &w.lambda, &w.lambda).is_some());
        assert!((dot(&w.lambda, &w.lambda) - dot(&s, &z)).abs() <= 1e-9 * dot(&s, &z));
    }
}

#[test]
fn jordan_divide_inverts_the_product_and_max_step_finds_the_boundary() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..200 {
        let (l, y) = (interior(&mut rng), interior(&mut rng));
        let mut r = vec![0.0; 10];
        jordan_product(&BLOCKS, &l, &y, &mut r);
        let mut x = vec![0.0; 10];
        jordan_divide(&BLOCKS, &l, &r, &mut x);
        assert!(close(&x, &y, 1e-9));
        // From l towards -y the cone is left at a finite step, and there
        // some block's smallest eigenvalue is zero.
        let dx: Vec<f64> = y.iter().map(|v| -v).collect();
        let a = max_step(&BLOCKS, &l, &dx);
        assert!(a.is_finite() && a > 0.0);
        let at: Vec<f64> = l.iter().zip(&dx).map(|(p, d)| p + a * d).collect();
        let smallest = BLOCKS
            .iter()
            .map(|b| match *b {
                Block::Nonneg { start, len } => at[start..start + len]
                    .iter()
                    .fold(f64::INFINITY, |m, v| m.min(*v)),
                Block::Soc { start, len } => {
                    at[start]
                        - at[start + 1..start + len]
                            .iter()
                            .map(|v| v * v)
                            .sum::<f64>()
                            .sqrt()
                }
            })
            .fold(f64::INFINITY, f64::min);
        assert!(smallest.abs() <= 1e-9, "{smallest}");
        // Along +y the cone is never left.
        assert_eq!(max_step(&BLOCKS, &l, &y), f64::INFINITY);
    }
}

/// `min c . x` over the unit ball `|x| <= 1` is `-|c|`, at `-c / |c|`.
#[test]
fn minimum_over_a_ball() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..50 {
        let c: Vec<f64> = (0..3).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let mut prog = ConeProgram::new(3);
        let mut rows = vec![(vec![], 1.0)];
        rows.extend((0..3).map(|i| (vec![(i, -1.0)], 0.0)));
        prog.push(SupportedConeT::SecondOrderConeT(4), rows);
        let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
        let x = SmallSocp::new(&prog, &c).unwrap().solve(&b).unwrap();
        let norm = dot(&c, &c).sqrt();
        let want: Vec<f64> = c.iter().map(|v| -v / norm).collect();
        assert!(close(&x, &want, 1e-6), "{x:?} {want:?}");
    }
}

/// `min x + 2 y` subject to `x - y = 1/2`, `0 <= x, y <= 1`: `(1/2, 0)`.
#[test]
fn linear_program_with_an_equality() {
    let mut prog = ConeProgram::new(2);
    prog.push(
        SupportedConeT::ZeroConeT(1),
        vec![(vec![(0, 1.0), (1, -1.0)], 0.5)],
    );
    let box_rows = (0..2)
        .flat_map(|i| [(vec![(i, -1.0)], 0.0), (vec![(i, 1.0)], 1.0)])
        .collect();
    prog.push(SupportedConeT::NonnegativeConeT(4), box_rows);
    let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
    let x = SmallSocp::new(&prog, &[1.0, 2.0])
        .unwrap()
        .solve(&b)
        .unwrap();
    assert!(close(&x, &[0.5, 0.0], 1e-7), "{x:?}");
    // An equality nothing meets is not answered.
    let mut prog2 = ConeProgram::new(2);
    prog2.push(
        SupportedConeT::ZeroConeT(2),
        vec![
            (vec![(0, 1.0), (1, -1.0)], 0.5),
            (vec![(0, 1.0), (1, -1.0)], 0.7),
        ],
    );
    let box_rows = (0..2)
        .flat_map(|i| [(vec![(i, -1.0)], 0.0), (vec![(i, 1.0)], 1.0)])
        .collect();
    prog2.push(SupportedConeT::NonnegativeConeT(4), box_rows);
    let b3: Vec<f64> = prog2.rows.iter().map(|r| r.1).collect();
    assert!(SmallSocp::new(&prog2, &[1.0, 2.0])
        .unwrap()
        .solve(&b3)
        .is_none());
}

/// A random program like the grasp-force one: `x` in a box, equalities met
/// by a point of the box, second-order cones and rows that the margin `t`
/// (last variable) tightens; maximise `t`, or a random objective.
fn random_program(rng: &mut ChaCha8Rng) -> (ConeProgram, Vec<f64>) {
    let nx = rng.gen_range(2..9);
    let n = nx + 1;
    let t = nx;
    let mut prog = ConeProgram::new(n);
    let p = rng.gen_range(0..nx.min(4));
    let hat: Vec<f64> = (0..nx).map(|_| rng.gen_range(-0.5..0.5)).collect();
    let eq: Vec<(Vec<(usize, f64)>, f64)> = (0..p)
        .map(|_| {
            let row: Vec<(usize, f64)> = (0..nx).map(|j| (j, rng.gen_range(-1.0..1.0))).collect();
            let b = row.iter().map(|(j, v)| v * hat[*j]).sum();
            (row, b)
        })
        .collect();
    prog.push(SupportedConeT::ZeroConeT(p), eq);
    let mut ge: Vec<(Vec<(usize, f64)>, f64)> = (0..nx)
        .flat_map(|i| [(vec![(i, -1.0)], 1.0), (vec![(i, 1.0)], 1.0)])
        .collect();
    for _ in 0..rng.gen_range(1..6) {
        let mut row: Vec<(usize, f64)> = (0..nx).map(|j| (j, rng.gen_range(-1.0..1.0))).collect();
        row.push((t, rng.gen_range(0.1..1.0)));
        ge.push((row, rng.gen_range(-0.5..1.0)));
    }
    let nge = ge.len();
    prog.push(SupportedConeT::NonnegativeConeT(nge), ge);
    for _ in 0..rng.gen_range(0..4) {
        let k = rng.gen_range(3..5);
        // (a . x + c - t, B x) in the cone: rows b - A x.
        let mut first: Vec<(usize, f64)> = (0..nx).map(|j| (j, rng.gen_range(-0.3..0.3))).collect();
        first.push((t, 1.0));
        let mut rows = vec![(first, rng.gen_range(0.5..2.0))];
        for _ in 1..k {
            let row = (0..nx).map(|j| (j, rng.gen_range(-1.0..1.0))).collect();
            rows.push((row, rng.gen_range(-0.2..0.2)));
        }
        prog.push(SupportedConeT::SecondOrderConeT(k), rows);
    }
    let q = if rng.gen_bool(0.7) {
        let mut q = vec![0.0; n];
        q[t] = -1.0;
        q
    } else {
        let mut q: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
        q[t] = -1.0;
        q
    };
    (prog, q)
}

/// The value of `q . x` and the largest violation of the program at `x`.
fn judge(prog: &ConeProgram, q: &[f64], x: &[f64]) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut row = 0;
    let s: Vec<f64> = prog
        .rows
        .iter()
        .map(|(e, b)| b - e.iter().map(|(j, v)| v * x[*j]).sum::<f64>())
        .collect();
    for cone in &prog.cones {
        match *cone {
            SupportedConeT::ZeroConeT(k) => {
                s[row..row + k]
                    .iter()
                    .for_each(|v| worst = worst.max(v.abs()));
                row += k;
            }
            SupportedConeT::NonnegativeConeT(k) => {
                s[row..row + k].iter().for_each(|v| worst = worst.max(-v));
                row += k;
            }
            SupportedConeT::SecondOrderConeT(k) => {
                let r = s[row + 1..row + k]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt();
                worst = worst.max(r - s[row]);
                row += k;
            }
            _ => unreachable!(),
        }
    }
    (dot(q, x), worst)
}

#[test]
fn random_programs_agree_with_clarabel() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut answered, total) = (0, 500);
    for case in 0..total {
        let (prog, q) = random_program(&mut rng);
        let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
        let reference = prog.minimize(&q).x.expect("clarabel solves it");
        let (want, _) = judge(&prog, &q, &reference);
        let Some(x) = SmallSocp::new(&prog, &q).unwrap().solve(&b) else {
            continue;
        };
        answered += 1;
        let (got, violation) = judge(&prog, &q, &x);
        assert!(violation <= 1e-7, "case {case}: violation {violation}");
        assert!(
            (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
            "case {case}: {got} against clarabel's {want}"
        );
    }
    assert!(
        answered >= total * 99 / 100,
        "answered {answered} of {total}"
    );
}

/// The planner's programs: random contacts on a 3 cm sphere with random
/// Jacobians (as tests/grasp_forces_cases.rs makes them), the margin
/// program of `grasp_forces` under a random load.
#[test]
fn grasp_force_programs_agree_with_clarabel() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let unit = |rng: &mut ChaCha8Rng| loop {
        let v = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    };
    let (mut answered, mut feasible, mut balanced, total) = (0, 0, 0, 400);
    for case in 0..total {
        let k = rng.gen_range(2..=4);
        let soft = rng.gen_bool(0.3);
        let contacts: Vec<ForceContact> = (0..k)
            .map(|_| {
                let p = unit(&mut rng) * 0.03;
                let mu = if rng.gen_bool(0.1) {
                    0.0
                } else {
                    rng.gen_range(0.2..1.0)
                };
                ForceContact {
                    point: p,
                    normal: (-p.normalize() + unit(&mut rng) * rng.gen_range(0.0..0.4)).normalize(),
                    mu,
                    torsion: if soft && mu > 0.0 { 0.005 } else { 0.0 },
                }
            })
            .collect();
        let jacobians: Vec<DMatrix<f64>> = (0..k)
            .map(|_| {
                DMatrix::from_fn(if soft { 6 } else { 3 }, 7, |_, _| {
                    rng.gen_range(-0.08..0.08)
                })
            })
            .collect();
        let limits: Vec<f64> = (0..7).map(|_| rng.gen_range(0.05..0.5)).collect();
        let g = unit(&mut rng) * rng.gen_range(0.0..3.0);
        let problem = ForceProblem {
            contacts,
            reference: Vector3::zeros(),
            external: Vector6::new(g.x, g.y, g.z, 0.0, 0.0, 0.0),
            min_normal: 0.1,
            max_normal: 10.0,
        };
        let joints = Some(JointCoupling {
            jacobians: &jacobians,
            limits: &limits,
        });
        let layout = Layout::new(&problem, &joints).unwrap();
        let Some(rhs) = layout.rhs(&problem.external) else {
            continue;
        };
        let nf = layout.nf;
        let mut prog = ConeProgram::new(nf + 1);
        layout.push_case(&mut prog, &problem, &rhs, 0, nf);
        let mut q = vec![0.0; nf + 1];
        q[nf] = -1.0;
        let reference = prog.minimize(&q).x.expect("clarabel solves it");
        let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
        balanced += 1;
        let Some(x) = SmallSocp::new(&prog, &q).unwrap().solve(&b) else {
            eprintln!("case {case} unanswered, clarabel t = {}", reference[nf]);
            continue;
        };
        answered += 1;
        let (_, violation) = judge(&prog, &q, &x);
        assert!(violation <= 1e-7, "case {case}: violation {violation}");
        assert!(
            (x[nf] - reference[nf]).abs() <= 1e-7,
            "case {case}: margin {} against clarabel's {}",
            x[nf],
            reference[nf]
        );
        feasible += usize::from(reference[nf] > 0.0);
    }
    assert!(answered == balanced, "answered {answered} of {balanced}");
    // Both verdicts occur.
    assert!(
        feasible > 20 && feasible + 20 < answered,
        "{feasible} of {answered}"
    );
}
