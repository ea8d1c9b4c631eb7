//! The yes-or-no answers a planner asks of the posed hand, cheaper than
//! the full report of [`HandClearance::check`]: the first class in which
//! a link penetrates, the table tests alone (the links fixed to the palm
//! before any joint angles are known), and the distance of the links that
//! make no contact from the object.

use nalgebra::{Isometry3, Vector3};

use super::{table_separation, HandClearance, PairClass, Scene};
use crate::hand::error::{HandError, Result};
use crate::hand::link_object::object_penetrates;
use crate::hand::penetration::links_penetrate;
use crate::object::queries::MeshQuery;

impl HandClearance {
    /// The verdict of [`HandClearance::check`] without its figures: the
    /// first class (table, hand, object) in which a link penetrates deeper
    /// than `tolerance`, or `None` when the hand is clear. The object is
    /// tested last and by intersection with the links shrunk by the
    /// tolerance, which visits only the triangles near them: on a large
    /// mesh this is many times faster than measuring every distance.
    pub fn verdict(&self, q: &[f64], scene: &Scene, tolerance: f64) -> Result<Option<PairClass>> {
        self.verdict_on(q, scene, tolerance, None)
    }

    /// [`HandClearance::verdict`] on the links marked in `links` alone
    /// (one flag per link): their table and object tests, and the pairs
    /// with a marked link. For a caller that knows the rest clear, as the
    /// planner's approach does for the links the closing does not move.
    pub fn verdict_of_links(
        &self,
        q: &[f64],
        scene: &Scene,
        tolerance: f64,
        links: &[bool],
    ) -> Result<Option<PairClass>> {
        if links.len() != self.shapes.len() {
            return Err(HandError::BadArgument(format!(
                "{} link flags for a hand of {} links",
                links.len(),
                self.shapes.len()
            )));
        }
        self.verdict_on(q, scene, tolerance, Some(links))
    }

    fn verdict_on(
        &self,
        q: &[f64],
        scene: &Scene,
        tolerance: f64,
        only: Option<&[bool]>,
    ) -> Result<Option<PairClass>> {
        let marked = |l: usize| only.is_none_or(|m| m[l]);
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(HandError::BadArgument(format!(
                "clearance tolerance must be finite and non-negative, got {tolerance}"
            )));
        }
        let mut poses = self.hand.link_poses(q)?;
        for p in poses.iter_mut() {
            *p = scene.palm_pose * *p;
        }
        if let Some(r) = scene.resting_pose {
            let inv = r.inverse();
            let (origin, up) = (inv.translation.vector, inv.rotation * Vector3::z());
            for (l, shapes) in self.shapes.iter().enumerate() {
                if self.skips_on_table(l) || !marked(l) {
                    continue;
                }
                for s in shapes {
                    if table_separation(&poses[l], s, &origin, &up)?.signed_distance < -tolerance {
                        return Ok(Some(PairClass::HandTable));
                    }
                }
            }
        }
        for &(a, b) in &self.pairs {
            if !(marked(a) || marked(b)) {
                continue;
            }
            if links_penetrate(
                &poses[a],
                &self.shapes[a],
                &poses[b],
                &self.shapes[b],
                tolerance,
            )? {
                return Ok(Some(PairClass::HandHand));
            }
        }
        if let Some(mesh) = scene.object {
            if !mesh.is_oriented() {
                return Err(HandError::BadArgument(
                    "the object query has no pseudo-normals: build it with MeshQuery::new".into(),
                ));
            }
            for (l, shapes) in self.shapes.iter().enumerate() {
                if !marked(l) {
                    continue;
                }
                for s in shapes {
                    if object_penetrates(&poses[l], s, mesh, tolerance)? {
                        return Ok(Some(PairClass::HandObject));
                    }
                }
            }
        }
        Ok(None)
    }
}

impl HandClearance {
    /// The same hand for a caller that has run
    /// [`HandClearance::rigid_clear_of_table`] on every palm pose it will
    /// ask about, at the strictest height it will ask for: the table tests
    /// of [`HandClearance::verdict`] and [`HandClearance::clear_of_table`]
    /// then leave out the links fixed to the root, whose answer it knows
    /// (the planner: the palm plate's support point costs a pass over its
    /// vertices on every test). The other tests are unchanged.
    pub fn with_rigid_links_on_table_checked(mut self) -> HandClearance {
        self.rigid_checked = true;
        self
    }

    fn skips_on_table(&self, link: usize) -> bool {
        self.rigid_checked && self.rigid.iter().any(|(l, _)| *l == link)
    }

    /// Whether the links fixed to the root (the palm and what is bolted to
    /// it) stay clear of the table, within `tolerance` (m) of penetration
    /// (a negative `tolerance` asks for that much height above it), with
    /// the palm at `palm_pose` (object frame): the verdict's table test on
    /// the links whose place needs no joint angles, so a planner can run it
    /// before the inverse kinematics.
    pub fn rigid_clear_of_table(
        &self,
        palm_pose: &Isometry3<f64>,
        resting_pose: &Isometry3<f64>,
        tolerance: f64,
    ) -> Result<bool> {
        let inv = resting_pose.inverse();
        let (origin, up) = (inv.translation.vector, inv.rotation * Vector3::z());
        for (l, pose) in &self.rigid {
            let w = palm_pose * pose;
            for s in &self.shapes[*l] {
                if table_separation(&w, s, &origin, &up)?.signed_distance < -tolerance {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Whether every link with geometry stays at least `height` above the
    /// table (the object resting at `resting_pose` on it) with the palm at
    /// `palm_pose` (object frame): the verdict's table test alone.
    pub fn clear_of_table(
        &self,
        q: &[f64],
        palm_pose: &Isometry3<f64>,
        resting_pose: &Isometry3<f64>,
        height: f64,
    ) -> Result<bool> {
        if !height.is_finite() {
            return Err(HandError::BadArgument(format!(
                "table height must be finite, got {height}"
            )));
        }
        let poses = self.hand.link_poses(q)?;
        let inv = resting_pose.inverse();
        let (origin, up) = (inv.translation.vector, inv.rotation * Vector3::z());
        for (l, shapes) in self.shapes.iter().enumerate() {
            if self.skips_on_table(l) {
                continue;
            }
            let w = palm_pose * poses[l];
            for s in shapes {
                if table_separation(&w, s, &origin, &up)?.signed_distance < height {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Whether every link with geometry, bar the links `skip`, stays at
    /// least `margin` off the object (`object` built with
    /// [`MeshQuery::new`]) with the palm at `palm_pose` (object frame): the
    /// verdict's penetration test at depth `-margin`, with no distances
    /// measured.
    pub fn links_clear_of_object(
        &self,
        q: &[f64],
        palm_pose: &Isometry3<f64>,
        object: &MeshQuery,
        skip: &[usize],
        margin: f64,
    ) -> Result<bool> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(HandError::BadArgument(format!(
                "object margin must be finite and non-negative, got {margin}"
            )));
        }
        if !object.is_oriented() {
            return Err(HandError::BadArgument(
                "the object query has no pseudo-normals: build it with MeshQuery::new".into(),
            ));
        }
        let poses = self.hand.link_poses(q)?;
        for (l, shapes) in self.shapes.iter().enumerate() {
            if skip.contains(&l) {
                continue;
            }
            let w = palm_pose * poses[l];
            for s in shapes {
                if object_penetrates(&w, s, object, -margin)? {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }
}
