//! The eq. (4) study: does mutual contrariness of three contact screws
//! restrain the object?
//!
//! "Feeling by Grasping" (1984) states that when the line screws of three
//! frictionless contacts are mutually contrary, eq. (4),
//! `g(N1, N2) < 0, g(N2, N3) < 0, g(N3, N1) < 0`, only the reciprocal
//! three-system of twists remains compatible with the grasp. This program
//! measures that claim. For random contact triplets on random convex objects
//! it records whether eq. (4) holds and whether the exact test says that no
//! repelling twist is compatible, which by Stiemke's alternative is the
//! existence of a strictly positive equilibrium `sum l_i N_i = 0` (the LP
//! [`strictly_positive_combination`]). On a subsample the LP verdict is checked
//! against the independent enumeration of repelling rays in
//! [`compatible_twists`]. A last table sweeps near-equilibrium triplets to
//! show where the tolerances of the two tests part.
//!
//! ```text
//! cargo run --release -p feelgrasp --example contrary_study -- \
//!     [--triplets N] [--seed S] [--check-every K]
//! ```
//!
//! `N` triplets (default 100 000) are split evenly over eight families, plus
//! `N / 100` per decade of the sweep; every `K`th (default 10) is cross-checked
//! (every one in the sweep).
//!
//! The report (Markdown) goes to stdout; the same seed gives the same report.

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::io::Write as _;

use feelgrasp::closure::{
    classify_twist, compatible_twists, mutually_contrary, strictly_positive_combination,
    ScrewScale, TwistRelation, Verdict,
};
use feelgrasp::linalg::rank;
use feelgrasp::screw::{reciprocal_product, Screw};
use nalgebra::{
    DMatrix, DVector, Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector4,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A contact: a point on the surface and the inward unit normal.
#[derive(Clone, Copy, Debug)]
struct Contact {
    p: Vector3<f64>,
    n: Vector3<f64>,
}

/// A convex object in its own frame, with the origin strictly inside.
enum Shape {
    Sphere(f64),
    /// Semi-axes along x, y, z.
    Ellipsoid(Vector3<f64>),
    /// Radius and half-height; the axis is z.
    Cylinder(f64, f64),
    /// Halfspaces `u . x <= c` with unit `u` and `c > 0` (boxes too).
    Polytope(Vec<(Vector3<f64>, f64)>),
}

impl Shape {
    /// The boundary point hit by the ray from the origin along `d`, with the
    /// inward unit normal there.
    fn cast(&self, d: &Vector3<f64>) -> Contact {
        let d = d.normalize();
        match self {
            Shape::Sphere(r) => Contact { p: d * *r, n: -d },
            Shape::Ellipsoid(a) => {
                let q = d.component_div(a);
                let p = d / q.norm();
                let grad = p.component_div(&a.component_mul(a));
                Contact {
                    p,
                    n: -grad.normalize(),
                }
            }
            Shape::Cylinder(r, h) => {
                // Division by zero gives infinity: a ray parallel to a surface misses it.
                let (t_side, t_cap) = (r / d.x.hypot(d.y), h / d.z.abs());
                let p = d * t_side.min(t_cap);
                let n = if t_side <= t_cap {
                    -Vector3::new(p.x, p.y, 0.0).normalize()
                } else {
                    Vector3::new(0.0, 0.0, -d.z.signum())
                };
                Contact { p, n }
            }
            Shape::Polytope(planes) => {
                let (t, u) = planes
                    .iter()
                    .filter(|(u, _)| u.dot(&d) > 0.0)
                    .map(|(u, c)| (c / u.dot(&d), *u))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .expect("a bounded polytope stops every ray");
                Contact { p: d * t, n: -u }
            }
        }
    }
}

/// How the objects and the three contacts on them are drawn.
#[derive(Clone, Copy)]
enum Family {
    Sphere,
    Ellipsoid,
    Box,
    Cylinder,
    Polytope,
    SphereGreatCircle,
    CylinderSection,
    EllipsoidPrincipalSection,
    /// Great-circle contacts whose points are moved by `r 10^(d + u)` (one
    /// `u` uniform in `[0, 1)` per triplet), each in its own random
    /// direction: near equilibrium, yet generic.
    NearGreatCircle(i32),
}

const FAMILIES: [Family; 8] = [
    Family::Sphere,
    Family::Ellipsoid,
    Family::Box,
    Family::Cylinder,
    Family::Polytope,
    Family::SphereGreatCircle,
    Family::CylinderSection,
    Family::EllipsoidPrincipalSection,
];

impl Family {
    fn name(self) -> String {
        match self {
            Family::Sphere => "sphere".into(),
            Family::Ellipsoid => "ellipsoid".into(),
            Family::Box => "box".into(),
            Family::Cylinder => "cylinder".into(),
            Family::Polytope => "random polytope".into(),
            Family::SphereGreatCircle => "sphere, one great circle".into(),
            Family::CylinderSection => "cylinder, one cross-section".into(),
            Family::EllipsoidPrincipalSection => "ellipsoid, one principal section".into(),
            Family::NearGreatCircle(d) => format!("points moved by 1e{d} r to 1e{} r", d + 1),
        }
    }

    /// A random object of the family, posed at random, and three contacts.
    fn sample(self, rng: &mut ChaCha8Rng) -> [Contact; 3] {
        let size = |rng: &mut ChaCha8Rng| rng.gen_range(0.2..2.0);
        let axes = |rng: &mut ChaCha8Rng| Vector3::new(size(rng), size(rng), size(rng));
        // A direction in the plane z = 0 of the object frame; the random pose
        // below makes that plane random in the world.
        let in_plane = |rng: &mut ChaCha8Rng| {
            let a: f64 = rng.gen_range(0.0..TAU);
            Vector3::new(a.cos(), a.sin(), 0.0)
        };
        let local: [Contact; 3] = match self {
            Family::Sphere => cast3(&Shape::Sphere(size(rng)), rng),
            Family::Ellipsoid => cast3(&Shape::Ellipsoid(axes(rng)), rng),
            Family::Box => {
                let h = axes(rng);
                let faces = (0..3).flat_map(|i| [1.0, -1.0].map(|s| (Vector3::ith(i, s), h[i])));
                cast3(&Shape::Polytope(faces.collect()), rng)
            }
            Family::Cylinder => cast3(&Shape::Cylinder(size(rng), size(rng)), rng),
            Family::Polytope => cast3(&random_polytope(rng), rng),
            Family::SphereGreatCircle => {
                let s = Shape::Sphere(size(rng));
                [(); 3].map(|_| s.cast(&in_plane(rng)))
            }
            Family::CylinderSection => {
                let (r, h) = (size(rng), size(rng));
                let z = rng.gen_range(-h..h);
                [(); 3].map(|_| {
                    let d = in_plane(rng);
                    Contact {
                        p: d * r + Vector3::z() * z,
                        n: -d,
                    }
                })
            }
            Family::EllipsoidPrincipalSection => {
                let s = Shape::Ellipsoid(axes(rng));
                [(); 3].map(|_| s.cast(&in_plane(rng)))
            }
            Family::NearGreatCircle(d) => {
                let r = size(rng);
                let shift = r * 10f64.powf(d as f64 + rng.gen_range(0.0..1.0));
                [(); 3].map(|_| {
                    let c = Shape::Sphere(r).cast(&in_plane(rng));
                    Contact {
                        p: c.p + unit_vector(rng) * shift,
                        n: c.n,
                    }
                })
            }
        };
        let pose = random_pose(rng);
        local.map(|c| Contact {
            p: pose * nalgebra::Point3::from(c.p).coords,
            n: pose.rotation * c.n,
        })
    }
}

/// Three contacts hit by rays from the origin along random directions.
fn cast3(shape: &Shape, rng: &mut ChaCha8Rng) -> [Contact; 3] {
    [(); 3].map(|_| shape.cast(&unit_vector(rng)))
}

/// A uniformly distributed unit vector (rejection from the cube).
fn unit_vector(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        let n2: f64 = v.norm_squared();
        if n2 > 1e-6 && n2 <= 1.0 {
            return v / n2.sqrt();
        }
    }
}

/// A uniformly random rotation (from a uniform point of the unit 4-ball) and
/// a translation in `[-2, 2]^3`.
fn random_pose(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
    let q = loop {
        let q = Vector4::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        if q.norm_squared() > 1e-6 && q.norm_squared() <= 1.0 {
            break UnitQuaternion::from_quaternion(Quaternion::from(q));
        }
    };
    let t = Vector3::from_fn(|_, _| rng.gen_range(-2.0..2.0));
    Isometry3::from_parts(Translation3::from(t), q)
}

/// `{x : q_k . x <= 1}` for 6 to 20 random points `q_k` at distances 0.5 to 2
/// from the origin: the polar of their hull, a random convex polytope. Redrawn
/// until bounded, i.e. until the normals positively span space (checked with
/// the library's LP and rank).
fn random_polytope(rng: &mut ChaCha8Rng) -> Shape {
    loop {
        let k = rng.gen_range(6..=20);
        let planes: Vec<(Vector3<f64>, f64)> = (0..k)
            .map(|_| (unit_vector(rng), 1.0 / rng.gen_range(0.5..2.0)))
            .collect();
        let normals: Vec<DVector<f64>> = planes
            .iter()
            .map(|(u, _)| DVector::from_column_slice(u.as_slice()))
            .collect();
        let spans = rank(&DMatrix::from_columns(&normals)) == Ok(3)
            && strictly_positive_combination(&normals).verdict == Verdict::Yes;
        if spans {
            return Shape::Polytope(planes);
        }
    }
}

/// Counts for one family.
#[derive(Default)]
struct Tally {
    triplets: usize,
    /// `[eq. (4) holds][restrained]`.
    cells: [[usize; 2]; 2],
    all_repelling: usize,
    some_reciprocal: usize,
    unknown: usize,
    /// Eq. (4) triplets for which `T = -(N1 + N2 + N3)` breaks all contacts.
    witness: usize,
    /// Largest `|g(N_i, N_j)|` among restrained triplets.
    max_g_restrained: f64,
    checked: usize,
    agree: usize,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.triplets += o.triplets;
        (0..4).for_each(|k| self.cells[k / 2][k % 2] += o.cells[k / 2][k % 2]);
        self.all_repelling += o.all_repelling;
        self.some_reciprocal += o.some_reciprocal;
        self.unknown += o.unknown;
        self.witness += o.witness;
        self.max_g_restrained = self.max_g_restrained.max(o.max_g_restrained);
        self.checked += o.checked;
        self.agree += o.agree;
    }
}

/// Runs `count` triplets of `family` on its own random `stream`,
/// cross-checking every `every`th; inputs worth a look (cross-check
/// disagreements, eq. (4) with restraint) are pushed to `odd`.
fn run(
    family: Family,
    stream: u64,
    count: usize,
    seed: u64,
    every: usize,
    odd: &mut Vec<String>,
) -> Tally {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut t = Tally::default();
    for i in 0..count {
        let contacts = family.sample(&mut rng);
        // Sampled normals are unit vectors: N = (n; p x n), eq. (1).
        let screws = contacts.map(|c| Screw::line_unchecked(c.p, c.n));
        let scale = ScrewScale::of_points(&contacts.map(|c| c.p));
        let pairs = [(0, 1), (1, 2), (2, 0)];
        let g = pairs.map(|(a, b)| reciprocal_product(&screws[a], &screws[b]));
        // The library's zero rule: |g(A, B)| <= 1e-9 L |A'| |B'| counts as
        // reciprocal, A' the screw with its moment about c divided by L.
        let tol = pairs.map(|(a, b)| {
            1e-9 * scale.length()
                * scale.scaled_screw(&screws[a]).norm()
                * scale.scaled_screw(&screws[b]).norm()
        });
        t.all_repelling += usize::from((0..3).all(|k| g[k] > tol[k]));
        t.some_reciprocal += usize::from((0..3).any(|k| g[k].abs() <= tol[k]));
        let c4 = mutually_contrary(&screws, &scale);
        if c4 {
            let twist = -(screws[0] + screws[1] + screws[2]);
            let rel = classify_twist(&screws, &twist, &scale);
            t.witness += usize::from(rel.iter().all(|&r| r == TwistRelation::Repelling));
        }
        let vectors = screws.map(|s| DVector::from_column_slice(s.to_vector().as_slice()));
        let verdict = strictly_positive_combination(&vectors).verdict;
        let restrained = verdict == Verdict::Yes;
        t.unknown += usize::from(verdict == Verdict::Unknown);
        if restrained {
            let gmax = g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            t.max_g_restrained = t.max_g_restrained.max(gmax);
        }
        t.cells[usize::from(c4)][usize::from(restrained)] += 1;
        t.triplets += 1;
        let input = || {
            let c = contacts.map(|c| (c.p.as_slice().to_vec(), c.n.as_slice().to_vec()));
            format!(
                "{} #{i}: (point, inward normal) {c:?}, g {g:?}",
                family.name()
            )
        };
        if c4 && restrained {
            odd.push(format!(
                "eq. (4) holds and the LP says restrained: {}",
                input()
            ));
        }
        if every > 0 && i % every == 0 {
            t.checked += 1;
            match compatible_twists(&screws, &scale) {
                Ok(ct) if ct.repelling_rays.is_empty() == ct.equilibrium.is_yes() => t.agree += 1,
                other => odd.push(format!(
                    "rays and LP disagree (rank, rays, equilibrium) {:?}: {}",
                    other.map(|ct| (ct.rank, ct.repelling_rays.len(), ct.equilibrium)),
                    input()
                )),
            }
        }
    }
    t
}

fn pct(a: usize, n: usize) -> String {
    format!("{a} ({:.2}%)", 100.0 * a as f64 / n.max(1) as f64)
}

/// The head of the tables of counts.
const TABLE_HEAD: &str = "\
| family | triplets | eq. (4) | all pairs repelling | a pair reciprocal | R | LP unknown \
| (4), R | (4), not R | not (4), R | not (4), not R | witness repels | max abs g if R | rays = LP |
| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |";

/// Appends a Markdown table, one row per `(name, tally)`, to `out`.
fn print_table(out: &mut String, rows: &[(String, &Tally)]) {
    let _ = writeln!(out, "{TABLE_HEAD}");
    for (name, t) in rows {
        let n = t.triplets;
        let [[nn, nr], [cn, cr]] = t.cells;
        let gmax = match nr + cr {
            0 => "-".to_string(),
            _ => format!("{:.1e}", t.max_g_restrained),
        };
        let _ = writeln!(
            out,
            "| {name} | {n} | {} | {} | {} | {} | {} | {cr} | {cn} | {nr} | {nn} \
             | {} of {} | {gmax} | {} of {} |",
            pct(cn + cr, n),
            pct(t.all_repelling, n),
            pct(t.some_reciprocal, n),
            pct(nr + cr, n),
            t.unknown,
            t.witness,
            cn + cr,
            t.agree,
            t.checked,
        );
    }
}

fn main() {
    let (mut triplets, mut seed, mut every) = (100_000usize, 1984u64, 10usize);
    let args: Vec<String> = std::env::args().skip(1).collect();
    for pair in args.chunks(2) {
        match (
            pair[0].as_str(),
            pair.get(1).and_then(|v| v.parse::<u64>().ok()),
        ) {
            ("--triplets", Some(v)) => triplets = v as usize,
            ("--seed", Some(v)) => seed = v,
            ("--check-every", Some(v)) => every = v as usize,
            _ => {
                eprintln!("usage: contrary_study [--triplets N] [--seed S] [--check-every K]");
                std::process::exit(2);
            }
        }
    }

    let mut odd = Vec::new();
    let mut report = String::new();
    // Collected and written once, so that a closed pipe is not an error.
    macro_rules! say {
        ($($arg:tt)*) => {
            let _ = writeln!(report, $($arg)*);
        };
    }
    let (per, extra) = (triplets / FAMILIES.len(), triplets % FAMILIES.len());
    let tallies: Vec<Tally> = FAMILIES
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let count = per + usize::from(k < extra);
            run(f, k as u64, count, seed, every, &mut odd)
        })
        .collect();
    let mut total = Tally::default();
    for t in &tallies {
        total.add(t);
    }
    let mut rows: Vec<(String, &Tally)> = FAMILIES.iter().map(|f| f.name()).zip(&tallies).collect();
    rows.push(("**all**".into(), &total));

    say!("# Eq. (4) study: {triplets} triplets, seed {seed}\n");
    say!(
        "R: a strictly positive equilibrium exists (LP), so no repelling twist is compatible. \
         Witness: `T = -(N1 + N2 + N3)` repels all three contacts. Rays = LP: cross-checked \
         triplets whose `repelling_rays` is empty iff `equilibrium` is Yes.\n"
    );
    print_table(&mut report, &rows);
    let [[nn, nr], [cn, cr]] = total.cells;
    say!("\n## Confusion matrix, all families\n");
    say!("| | R (only reciprocal twists) | not R (a repelling twist exists) |");
    say!("| --- | ---: | ---: |");
    say!("| eq. (4) holds | {cr} | {cn} |\n| eq. (4) fails | {nr} | {nn} |");

    let sweep: Vec<(Family, Tally)> = (3u32..=16)
        .rev()
        .map(|d| {
            let f = Family::NearGreatCircle(-(d as i32));
            let count = triplets / 100;
            (f, run(f, 100 + u64::from(d), count, seed, 1, &mut odd))
        })
        .collect();
    let rows: Vec<(String, &Tally)> = sweep.iter().map(|(f, t)| (f.name(), t)).collect();
    say!("\n## Near-equilibrium sweep: great-circle contacts, points moved off by r 10^d\n");
    print_table(&mut report, &rows);
    say!("\n## Inputs worth a look ({} in all, first 3)\n", odd.len());
    for line in odd.iter().take(3) {
        say!("- {line}");
    }
    let _ = std::io::stdout().write_all(report.as_bytes());
}
