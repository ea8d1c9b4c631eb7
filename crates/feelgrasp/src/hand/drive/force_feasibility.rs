//! Can the hand hold the object? The grasp-force program of
//! [`crate::restraint::closure::grasp_forces`] with the joints in it: the torques
//! `tau = sum_i J_i^T f_i` that hold contact forces `f_i` (the hand pushes
//! on the object with `f_i`, so its joints must supply `J^T f_i`; Murray, Li
//! and Sastry, ch. 5, eq. 5.14) must stay within what each drive can give,
//! `|tau_k| <= tau_max,k`, the joint torque limit the motor gives through
//! the cam and lead screw ([`Actuator::joint_torque_limit`]). Within the
//! margin `t` of the grasp-force program the limits tighten to
//! `tau_max,k (1 - t / f_max)`.
//!
//! [`Actuator::joint_torque_limit`]: crate::hand::actuation::Actuator::joint_torque_limit

use nalgebra::{DMatrix, Point3, Vector3, Vector6};
use serde::Serialize;

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;
use crate::restraint::closure::grasp_forces::{
    solve, ContactForce, ForceContact, ForceError, ForceProblem, ForceVerdict, JointCoupling,
};

/// A contact made by the hand: the contact, in the palm frame, and the
/// Jacobian of the finger point that makes it (3 rows, the point's linear
/// velocity, or 6 rows with the link's angular velocity, which soft-finger
/// torsion loads; one column per joint of the joint vector).
#[derive(Clone, Debug, PartialEq)]
pub struct HandContact {
    /// Point, inward normal, friction and torsion, palm frame.
    pub contact: ForceContact,
    /// `3 x dof` or `6 x dof`.
    pub jacobian: DMatrix<f64>,
}

/// Contact forces to find with the hand: [`ForceProblem`]'s fields, all in
/// the palm frame, and the joints' torque limits.
#[derive(Clone, Debug, PartialEq)]
pub struct HandForceProblem {
    /// The contacts with their Jacobians.
    pub contacts: Vec<HandContact>,
    /// Point about which the external moment is given (palm frame).
    pub reference: Vector3<f64>,
    /// External wrench on the object `(force; moment about reference)`.
    pub external: Vector6<f64>,
    /// Smallest normal force (N).
    pub min_normal: f64,
    /// Largest normal force (N).
    pub max_normal: f64,
    /// `tau_max,k` of each joint (N m), joint vector order.
    pub torque_limits: Vec<f64>,
}

/// The answer of [`hand_grasp_forces`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HandForces {
    /// Feasible (with the margin of the grasp-force program), infeasible
    /// or unknown.
    #[serde(flatten)]
    pub verdict: ForceVerdict,
    /// The contact forces; empty unless feasible.
    pub forces: Vec<ContactForce>,
    /// The joint torques `sum J_i^T f_i` (N m); empty unless feasible.
    pub torques: Vec<f64>,
    /// `min_k (tau_max,k - |tau_k|)` (N m); NaN unless feasible.
    pub torque_margin: f64,
    /// The joint attaining it (0 unless feasible).
    pub critical_joint: usize,
}

/// Finds contact forces the hand can hold: balanced, in their cones, with
/// normal forces in the limits and joint torques within the drives' limits,
/// maximising the margin of [`crate::restraint::closure::grasp_forces`].
pub fn hand_grasp_forces(p: &HandForceProblem) -> std::result::Result<HandForces, ForceError> {
    let object = ForceProblem {
        contacts: p.contacts.iter().map(|c| c.contact).collect(),
        reference: p.reference,
        external: p.external,
        min_normal: p.min_normal,
        max_normal: p.max_normal,
    };
    let jacobians: Vec<DMatrix<f64>> = p.contacts.iter().map(|c| c.jacobian.clone()).collect();
    let s = solve(
        &object,
        Some(JointCoupling {
            jacobians: &jacobians,
            limits: &p.torque_limits,
        }),
    )?;
    let (mut torque_margin, mut critical_joint) = (f64::INFINITY, 0);
    for (k, (tau, lim)) in s.torques.iter().zip(&p.torque_limits).enumerate() {
        let m = lim - tau.abs();
        if m < torque_margin {
            (torque_margin, critical_joint) = (m, k);
        }
    }
    if s.torques.is_empty() {
        torque_margin = f64::NAN;
    }
    Ok(HandForces {
        verdict: s.answer.verdict,
        forces: s.answer.forces,
        torques: s.torques,
        torque_margin,
        critical_joint,
    })
}

impl HandModel {
    /// The joint torque limit of each free joint's drive (N m), joint
    /// vector order: the torques [`hand_grasp_forces`] allows.
    pub fn drive_torque_limits(&self) -> Vec<f64> {
        self.free_joints()
            .map(|j| j.actuator.joint_torque_limit)
            .collect()
    }

    /// The contact a finger makes at `point` (coordinates in `link`'s
    /// frame) with the palm-frame inward `normal` of the object there: the
    /// point in the palm frame and its 6-row Jacobian at joint vector `q`.
    pub fn hand_contact(
        &self,
        q: &[f64],
        link: usize,
        point: &Vector3<f64>,
        normal: &Vector3<f64>,
        mu: f64,
        torsion: f64,
    ) -> Result<HandContact> {
        let jacobian = self.jacobian(q, link, point)?;
        if !normal.iter().all(|v| v.is_finite()) || normal.norm() < 1e-12 {
            return Err(HandError::BadArgument(
                "contact normal must be finite and non-zero".into(),
            ));
        }
        let poses = self.link_poses(q)?;
        let palm = (poses[link] * Point3::from(*point)).coords;
        Ok(HandContact {
            contact: ForceContact {
                point: palm,
                normal: normal.normalize(),
                mu,
                torsion,
            },
            jacobian,
        })
    }
}
