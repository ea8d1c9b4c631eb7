//! The joints that move a link, and Jacobians of points on links with
//! respect to the joint vector.

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};

use crate::hand::error::{check_index, HandError, Result};
use crate::hand::model::{HandModel, JointKind, Source};

impl HandModel {
    /// Independent joint indices (into the joint vector) that move `link`,
    /// from the root outward.
    ///
    /// # Panics
    /// When `link` is not a link (see [`HandModel::try_chain_dofs`]).
    pub fn chain_dofs(&self, link: usize) -> Vec<usize> {
        self.try_chain_dofs(link).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`HandModel::chain_dofs`], with [`HandError::IndexOutOfRange`] for
    /// a link index past the links.
    pub fn try_chain_dofs(&self, link: usize) -> Result<Vec<usize>> {
        check_index("link", link, 0..self.links.len())?;
        let mut out = Vec::new();
        let mut cur = link;
        while let Some(k) = self.parent_joint.get(cur).copied().flatten() {
            match self.sources[k] {
                Source::Free(i) | Source::Mimic { index: i, .. } => {
                    if !out.contains(&i) {
                        out.push(i)
                    }
                }
                Source::Fixed => {}
            }
            cur = self.joints[k].parent;
        }
        out.reverse();
        Ok(out)
    }

    /// The 6 x dof geometric Jacobian of a point fixed in `link` (local
    /// coordinates `point`): rows 0-2 the linear velocity `z_k x (x - o_k)`
    /// (revolute) or `z_k` (prismatic), rows 3-5 the angular velocity `z_k`,
    /// each column the velocity per unit rate of that joint (mimic joints
    /// add their multiplier times their own column).
    pub fn jacobian(&self, q: &[f64], link: usize, point: &Vector3<f64>) -> Result<DMatrix<f64>> {
        if link >= self.links.len() {
            return Err(HandError::NotFound {
                kind: "link",
                name: link.to_string(),
            });
        }
        let poses = self.link_poses(q)?;
        Ok(self.jacobian_from_links(&poses, link, point))
    }

    /// Jacobian from already computed link frames.
    pub(crate) fn jacobian_from_links(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
        point: &Vector3<f64>,
    ) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(6, self.dof());
        let x = (poses[link] * Point3::from(*point)).coords;
        let mut cur = link;
        while let Some(k) = self.parent_joint[cur] {
            let j = &self.joints[k];
            let (col, factor) = match self.sources[k] {
                Source::Fixed => (None, 0.0),
                Source::Free(i) => (Some(i), 1.0),
                Source::Mimic {
                    index, multiplier, ..
                } => (Some(index), multiplier),
            };
            if let Some(c) = col {
                let frame = poses[j.parent] * j.origin;
                let z = frame.rotation * j.axis.into_inner();
                let o = frame.translation.vector;
                let (lin, ang): (Vector3<f64>, Vector3<f64>) = match j.kind {
                    JointKind::Revolute => (z.cross(&(x - o)), z),
                    JointKind::Prismatic => (z, Vector3::zeros()),
                    JointKind::Fixed => (Vector3::zeros(), Vector3::zeros()),
                };
                for r in 0..3 {
                    jac[(r, c)] += factor * lin[r];
                    jac[(r + 3, c)] += factor * ang[r];
                }
            }
            cur = j.parent;
        }
        jac
    }
}
