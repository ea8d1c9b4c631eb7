//! Which touches the hand's taxels can feel. A `feel` grasp is for the
//! tactile data, so a finger whose force no taxel would read is worth
//! nothing to it: the PAMH's 63 taxels are flat arrays laid on round digits
//! (eq. 14), and parts of a digit's surface lie under none of them (the
//! fingertip cap curves away between the fingertip array and the last
//! ventral row; the digit's back and sides carry none).
//!
//! A touching link's force can be felt only if some taxel of its body (the
//! link, or a link fixed to it: the PAMH's fingertip array sits on the tip
//! link, fixed to digit 3, whose capsule ends in the fingertip cap) comes
//! within [`PRESS`] of the object's surface, the skin's largest press in
//! the execution ([`crate::feel::execute::ExecuteOptions`]'s `max_depth`):
//! a diagonal of its rectangle within that distance of the true mesh, or
//! its centre inside the object. That is a necessary condition for a
//! reading; the execution with the skin model ([`crate::feel::taxels`])
//! decides what is read.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::hand::model::HandModel;
use crate::hand::segment_mesh::segment_mesh_within;
use crate::object::queries::MeshQuery;

/// How close a taxel must come to the object's surface to read it (m).
pub const PRESS: f64 = 0.001;

/// Whether `a` and `b` are one rigid body: the same link, or links joined
/// by fixed joints only.
pub fn same_body(hand: &HandModel, a: usize, b: usize) -> bool {
    a == b || hand.fixed_offset(a, b).is_some() || hand.fixed_offset(b, a).is_some()
}

/// Whether some taxel of the body of `link` comes within [`PRESS`] of the
/// object's surface, the hand's links at `links` (palm frame) and its palm
/// at `palm` (object frame). A body without taxels feels nothing.
pub fn link_can_feel(
    hand: &HandModel,
    links: &[Isometry3<f64>],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    link: usize,
) -> bool {
    hand.taxels
        .iter()
        .filter(|t| same_body(hand, t.link, link))
        .any(|t| {
            let pose = palm * links[t.link];
            let frame = t.frame();
            let (a, b) = (
                frame.column(0) * (0.5 * t.size[0]),
                frame.column(1) * (0.5 * t.size[1]),
            );
            let at = |u: f64, v: f64| -> Vector3<f64> {
                (pose * Point3::from(t.position + a * u + b * v)).coords
            };
            let centre = at(0.0, 0.0);
            segment_mesh_within(object, &at(-1.0, -1.0), &at(1.0, 1.0), PRESS)
                || segment_mesh_within(object, &at(-1.0, 1.0), &at(1.0, -1.0), PRESS)
                || object.contains(&centre)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::pamh::Pamh;
    use crate::object::primitives::icosphere;

    /// A 2 cm ball touching finger 1's digit 3 (PAMH at its middle joints,
    /// palm at the origin) at the point of its surface at `local` (digit-3
    /// frame) with outward normal `dir`.
    fn ball_touching(pamh: &Pamh, local: Vector3<f64>, dir: Vector3<f64>) -> MeshQuery {
        let m = &pamh.model;
        let links = m.link_poses(&m.mid_joints()).unwrap();
        let d3 = links[m.fingers[1].digits[2]];
        let touch = (d3 * Point3::from(local)).coords;
        let centre = touch + d3.rotation * dir.normalize() * 0.02;
        let mesh = icosphere(0.02, 4)
            .unwrap()
            .transformed(&nalgebra::Matrix3::identity(), &centre);
        MeshQuery::new(&mesh).unwrap()
    }

    #[test]
    fn the_fingertip_and_the_ventral_pad_feel_the_cap_between_does_not() {
        let pamh = Pamh::builtin();
        let m = &pamh.model;
        let links = m.link_poses(&m.mid_joints()).unwrap();
        let d3 = m.fingers[1].digits[2];
        let (l3, r) = (pamh.params.digit_lengths[2], pamh.params.half_thickness);
        let palm = Isometry3::identity();
        let feels = |local: Vector3<f64>, dir: Vector3<f64>| {
            let q = ball_touching(&pamh, local, dir);
            link_can_feel(m, &links, &palm, &q, d3)
        };
        // The cap at angle a from the digit's axis (x) toward its ventral
        // side (y).
        let cap = |a: f64| {
            let d = Vector3::new(a.cos(), a.sin(), 0.0);
            (Vector3::new(l3, 0.0, 0.0) + d * r, d)
        };
        // The very tip: the fingertip array (on the tip link, fixed to
        // digit 3) touches the ball.
        let (p, d) = cap(0.0);
        assert!(feels(p, d));
        // Between the fingertip array and the ventral pad: the 2 cm ball
        // is more than 1 mm from every taxel.
        let (p, d) = cap(1.0);
        assert!(!feels(p, d));
        // The middle of the ventral pad.
        assert!(feels(Vector3::new(0.5 * l3, r, 0.0), Vector3::y()));
        // The back of the digit carries no taxel.
        assert!(!feels(Vector3::new(0.5 * l3, -r, 0.0), -Vector3::y()));
        // Digit 2 has taxels of its own, but not digit 3's body's.
        let q = ball_touching(&pamh, Vector3::new(0.5 * l3, r, 0.0), Vector3::y());
        assert!(same_body(m, m.fingers[1].tip_link, d3));
        assert!(!same_body(m, m.fingers[1].digits[1], d3));
        assert!(link_can_feel(m, &links, &palm, &q, m.fingers[1].tip_link));
    }
}
