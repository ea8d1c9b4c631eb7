//! Workspace and collision space, eqs. (5)-(9): volumes against closed
//! forms, convergence under refinement, membership of FK points.

use std::f64::consts::PI;

use feelgrasp::hand::workspace::{digit_workspace, hand_lattice};
use feelgrasp::hand::{Pamh, Workspace};
use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};

const R: f64 = 0.007;

fn wp_volume(h: &Pamh, link: &str, res: f64) -> f64 {
    let l = hand_lattice(&h.model, res).unwrap();
    let link = h.model.link_index(link).unwrap();
    digit_workspace(&h.model, link, &l).unwrap().volume()
}

#[test]
fn fixed_digit_is_its_capsule() {
    // WP_{1,1}: the fixed digit 1 of finger 1, a capsule of length L1.
    let h = Pamh::builtin();
    let exact = PI * R * R * 0.030 + 4.0 / 3.0 * PI * R.powi(3);
    let v1 = wp_volume(&h, "f1_d1", 0.001);
    let v2 = wp_volume(&h, "f1_d1", 0.0005);
    assert!(((v1 - exact) / exact).abs() < 0.08, "{v1} vs {exact}");
    assert!(((v2 - exact) / exact).abs() < 0.04, "{v2} vs {exact}");
}

#[test]
fn swept_digit_matches_steiners_formula() {
    // WP_{1,2}: digit 2 of finger 1 sweeps a planar sector of radius L2 and
    // angle 105 deg; its r-offset has volume 2 A r + (pi/2) P r^2 + (4/3) pi r^3.
    let h = Pamh::builtin();
    let l2: f64 = 0.045;
    let span = 105f64.to_radians();
    let area = 0.5 * span * l2 * l2;
    let perim = 2.0 * l2 + span * l2;
    let exact = 2.0 * area * R + PI / 2.0 * perim * R * R + 4.0 / 3.0 * PI * R.powi(3);
    let errs: Vec<f64> = [0.002, 0.001, 0.0005]
        .iter()
        .map(|&res| ((wp_volume(&h, "f1_d2", res) - exact) / exact).abs())
        .collect();
    // First-order accurate: a few per cent at 1 mm and below.
    assert!(errs[1] < 0.04 && errs[2] < 0.03, "{errs:?}");
}

#[test]
fn finger_workspace_converges_under_refinement() {
    let h = Pamh::builtin();
    let vol = |res: f64| {
        let l = hand_lattice(&h.model, res).unwrap();
        h.model.fingers[1]
            .digits
            .iter()
            .map(|&d| digit_workspace(&h.model, d, &l).unwrap())
            .reduce(|mut a, b| {
                a.union_with(&b);
                a
            })
            .unwrap()
            .volume()
    };
    let v: Vec<f64> = [0.004, 0.002, 0.001, 0.0005]
        .iter()
        .map(|&r| vol(r))
        .collect();
    let d1 = (v[0] - v[3]).abs();
    let d3 = (v[2] - v[3]).abs();
    assert!(d3 < d1 / 3.0, "{v:?}");
    assert!(d3 / v[3] < 0.03, "{v:?}");
}

#[test]
fn fk_points_lie_in_their_workspaces() {
    let h = Pamh::builtin();
    let res = 0.002;
    let ws = Workspace::compute(&h.model, res).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let lim = h.model.limits();
    for _ in 0..300 {
        let q: Vec<f64> = lim.iter().map(|(a, b)| rng.gen_range(*a..=*b)).collect();
        let poses = h.model.link_poses(&q).unwrap();
        for (i, f) in h.model.fingers.iter().enumerate() {
            for (j, &d) in f.digits.iter().enumerate() {
                // A point of the digit's capsule, well inside its surface.
                let s: f64 = rng.gen_range(0.0..1.0);
                let len = [0.030, 0.045, 0.035][j];
                let x = if j == 0 { -len * s } else { len * s };
                let off = Vector3::new(0.0, rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                let off = if off.norm() > 0.0 {
                    off.normalize() * (R - 1.8 * res)
                } else {
                    off
                };
                let p = (poses[d] * Point3::new(x, off.y, off.z)).coords;
                assert!(
                    ws.digits[i][j].contains(&p),
                    "finger {i} digit {} q {q:?}",
                    j + 1
                );
                assert!(ws.finger_reaches(i, &p) && ws.whole.contains(&p));
            }
        }
        for t in h.model.taxel_poses(&q).unwrap() {
            assert!(ws.whole.contains(&(t.position - t.normal * R)));
        }
    }
    // Collision space: the gap between the opposed fingers is in WD_1 n WD_2;
    // the tip of straight finger 1 is out of finger 2's reach.
    assert!(ws.in_pair(1, 2, &Vector3::new(0.0, 0.0, 0.06)));
    assert!(ws.collision.contains(&Vector3::new(0.0, 0.0, 0.06)));
    let tip1 = Vector3::new(0.0, 0.035, 0.110);
    assert!(ws.finger_reaches(1, &tip1) && !ws.in_pair(1, 2, &tip1));
    let cs: f64 = ws.collision.volume();
    assert!(cs > 0.0 && cs < ws.whole.volume());
    // CS is the union of the pairwise intersections.
    let mut u = ws.pairs[0].1.clone();
    for (_, s) in &ws.pairs[1..] {
        u.union_with(s);
    }
    assert_eq!(u, ws.collision);
}

#[test]
fn bad_resolutions_are_errors() {
    let h = Pamh::builtin();
    assert!(Workspace::compute(&h.model, 0.0).is_err());
    assert!(Workspace::compute(&h.model, f64::NAN).is_err());
    assert!(Workspace::compute(&h.model, 1e-6).is_err());
}

#[test]
fn interference_is_checked_only_in_the_collision_space() {
    use feelgrasp::hand::collision::check_grasp_interference;
    let h = Pamh::builtin();
    let ws = Workspace::compute(&h.model, 0.003).unwrap();
    // Straight fingers: opposed fingers 70 mm apart, capsules of 7 mm: 56 mm gap.
    let q = vec![0.0; 7];
    let d = h.model.finger_distance(&q, 1, 2).unwrap();
    assert!((d - (0.070 - 2.0 * R)).abs() < 1e-9, "{d}");
    // Both opposed fingers bent 90 deg at joint 2: digit 2 of each lies
    // along the y axis at z = 30 mm; tips of digit 2 at y = 35 - 45 = -10
    // and -35 + 45 = 10 mm: overlapping capsules.
    let mut bent = vec![0.0; 7];
    bent[3] = std::f64::consts::FRAC_PI_2;
    bent[5] = std::f64::consts::FRAC_PI_2;
    assert!(h.model.fingers_collide(&bent, 1, 2).unwrap());
    let gap = Vector3::new(0.0, 0.0, 0.03);
    let far1 = Vector3::new(0.0, 0.035, 0.110);
    let far2 = Vector3::new(0.0, -0.035, 0.110);
    // Every pair of fingers is checked; the pair (1, 2) is the last of three.
    let r = check_grasp_interference(&h.model, &ws, &bent, &[(1, gap), (2, gap)]).unwrap();
    assert_eq!(r[2].fingers, (1, 2));
    assert!(r[2].in_collision_space && r[2].collides());
    let r = check_grasp_interference(&h.model, &ws, &q, &[(1, far1), (2, far2)]).unwrap();
    assert!(!r[2].in_collision_space);
    assert!((r[2].distance - (0.070 - 2.0 * R)).abs() < 1e-9);
    // The thumb at psi = 90 deg stands 10 mm from finger 1's fixed digit:
    // the proposed track radius makes them interfere there.
    let mut t = vec![0.0; 7];
    t[0] = std::f64::consts::FRAC_PI_2;
    assert!(h.model.fingers_collide(&t, 0, 1).unwrap());
    assert!(!h.model.fingers_collide(&q, 0, 1).unwrap());
    assert!(h.model.finger_distance(&q, 1, 1).is_err());
}

proptest::proptest! {
    #[test]
    fn segment_distance_matches_dense_sampling(
        a in proptest::array::uniform3(-1.0f64..1.0), b in proptest::array::uniform3(-1.0f64..1.0),
        c in proptest::array::uniform3(-1.0f64..1.0), d in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        use feelgrasp::hand::collision::segment_segment_distance;
        let (a, b, c, d) = (Vector3::from(a), Vector3::from(b), Vector3::from(c), Vector3::from(d));
        let exact = segment_segment_distance(&a, &b, &c, &d);
        // Dense sampling of one segment against the exact point-segment distance.
        let n = 2000;
        let sampled = (0..=n)
            .map(|k| feelgrasp::hand::workspace::segment_distance(&(a + (b - a) * (k as f64 / n as f64)), &c, &d))
            .fold(f64::INFINITY, f64::min);
        proptest::prop_assert!(exact <= sampled + 1e-12);
        proptest::prop_assert!(sampled - exact <= (b - a).norm() / n as f64 + 1e-12);
    }
}
