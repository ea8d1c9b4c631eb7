//! Forward kinematics of any hand model: link frames, fingertips and taxels
//! in the palm frame. For PAMH the link frames are the products of Paul's A
//! matrices, eqs. (10)-(13); taxels follow eq. (15), `S^p = A_{i,0} ... A_{i,j} S^{i,j}`.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::hand::error::Result;
use crate::hand::model::{HandModel, JointKind};

/// Position and outward normal of one taxel in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaxelPose {
    /// Centre (m).
    pub position: Vector3<f64>,
    /// Unit outward normal.
    pub normal: Vector3<f64>,
}

impl HandModel {
    /// Frames of all links in the palm frame for a joint vector (checked:
    /// length, finite values, limits).
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        self.check_joints(q)?;
        let mut out = vec![Isometry3::identity(); self.links.len()];
        self.link_poses_into(q, &mut out);
        Ok(out)
    }

    /// Checked forward kinematics of links and taxels into caller buffers
    /// (`links.len()` frames, `taxels.len()` poses): no allocation.
    pub fn fk_into(
        &self,
        q: &[f64],
        links: &mut [Isometry3<f64>],
        taxels: &mut [TaxelPose],
    ) -> Result<()> {
        self.check_joints(q)?;
        if links.len() != self.links.len() || taxels.len() != self.taxels.len() {
            return Err(crate::hand::error::HandError::BadArgument(
                "fk_into: buffer sizes differ from the model".into(),
            ));
        }
        self.link_poses_into(q, links);
        for (t, out) in self.taxels.iter().zip(taxels.iter_mut()) {
            let p = links[t.link];
            out.position = (p * Point3::from(t.position)).coords;
            out.normal = p.rotation * t.normal.into_inner();
        }
        Ok(())
    }

    /// Unchecked forward kinematics into a buffer of `links.len()` frames;
    /// `q` must have `dof()` values.
    pub(crate) fn link_poses_into(&self, q: &[f64], out: &mut [Isometry3<f64>]) {
        out[0] = Isometry3::identity();
        for &k in &self.topo {
            let j = &self.joints[k];
            let v = self.joint_value(k, q);
            let motion = joint_motion(j.kind, &j.axis, v);
            out[j.child] = out[j.parent] * j.origin * motion;
        }
    }

    /// Taxel centres and normals in the palm frame, eq. (15).
    pub fn taxel_poses(&self, q: &[f64]) -> Result<Vec<TaxelPose>> {
        let poses = self.link_poses(q)?;
        self.taxels_from_links(&poses)
    }

    /// Taxels from already computed link frames (`links.len()` of them).
    pub fn taxels_from_links(&self, poses: &[Isometry3<f64>]) -> Result<Vec<TaxelPose>> {
        if poses.len() != self.links.len() {
            return Err(crate::hand::error::HandError::SizeMismatch {
                input: poses.len(),
                required: self.links.len(),
            });
        }
        Ok(self
            .taxels
            .iter()
            .map(|t| {
                let p = poses[t.link];
                TaxelPose {
                    position: (p * Point3::from(t.position)).coords,
                    normal: p.rotation * t.normal.into_inner(),
                }
            })
            .collect())
    }

    /// Fingertip point of finger `f` in the palm frame.
    pub fn fingertip(&self, q: &[f64], f: usize) -> Result<Vector3<f64>> {
        let finger =
            self.fingers
                .get(f)
                .ok_or_else(|| crate::hand::error::HandError::NotFound {
                    kind: "finger",
                    name: f.to_string(),
                })?;
        let poses = self.link_poses(q)?;
        Ok((poses[finger.tip_link] * Point3::from(finger.tip_point)).coords)
    }
}

/// The motion of a joint by value `v`.
pub(crate) fn joint_motion(kind: JointKind, axis: &Unit<Vector3<f64>>, v: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, v),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * v),
            UnitQuaternion::identity(),
        ),
        JointKind::Fixed => Isometry3::identity(),
    }
}
