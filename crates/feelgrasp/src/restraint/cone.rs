//! Friction cones: the tangent basis and the linearised cone's edges, used
//! by a grasp's primitive wrenches ([`super::grasp`]) and by the closure
//! tests ([`super::closure`]); also at `closure::friction`.
//!
//! Convention (DESIGN.md): the cone with `m` edges has
//! `f_k = n + mu (cos a_k t1 + sin a_k t2)`, `a_k = 2 pi k / m`, normal
//! component 1. `t1` comes from the coordinate axis `e` with the smallest
//! `|n_i|` (lowest index on ties): `t1 = normalize(e - (e . n) n)`,
//! `t2 = n x t1`. The polygon is inscribed in the exact cone, and contains the
//! exact cone of friction `mu cos(pi / m)`.

use nalgebra::Vector3;

/// The tangent basis `(t1, t2)` of the unit normal `n`, so that
/// `(t1, t2, n)` is right-handed and orthonormal.
///
/// ```
/// use feelgrasp::closure::tangent_basis;
/// use nalgebra::Vector3;
/// let (t1, t2) = tangent_basis(&Vector3::z());
/// assert_eq!((t1, t2), (Vector3::x(), Vector3::y()));
/// ```
pub fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = n.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        0
    } else if a.y <= a.z {
        1
    } else {
        2
    };
    let mut e = Vector3::zeros();
    e[axis] = 1.0;
    let t1 = (e - n * e.dot(n)).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// The `m` edges of the linearised friction cone at unit normal `n`, each with
/// normal component 1.
pub fn cone_edges(n: &Vector3<f64>, mu: f64, m: usize) -> Vec<Vector3<f64>> {
    let (t1, t2) = tangent_basis(n);
    (0..m)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / m as f64;
            n + (t1 * a.cos() + t2 * a.sin()) * mu
        })
        .collect()
}
