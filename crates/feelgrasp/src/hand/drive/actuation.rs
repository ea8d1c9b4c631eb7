//! Actuation and force feasibility. PAMH drives each joint with a threaded
//! rod against a cam so that the joint angle is proportional to the rod's
//! rotation (`theta = ratio * phi`), and the thread friction depends only on
//! the joint torque (paper, section on the model of the gripper; lead-screw
//! efficiency after the usual power-screw formula `eta = tan(lead) /
//! tan(lead + friction)`).

use nalgebra::{DVector, Vector3};

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;

pub use super::actuator::{Actuator, DriveResponse, DriveState};

/// A contact force applied by a finger at a point of one of its links.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerForce {
    /// Link index where the force acts.
    pub link: usize,
    /// Point in the link frame.
    pub point: Vector3<f64>,
    /// Force the finger applies to the object, palm frame (N).
    pub force: Vector3<f64>,
}

/// The answer to "can the hand exert these contact forces here?".
#[derive(Debug, Clone, PartialEq)]
pub struct ForceCheck {
    /// Joint torques `tau = sum J^T f` (N m), joint vector order. These
    /// are the torques the joints must apply to hold the forces.
    pub torques: Vec<f64>,
    /// Rod torques the motors must give (N m).
    pub rod_torques: Vec<f64>,
    /// `min_k (limit_k - |tau_k|)` (N m): positive when feasible.
    pub margin: f64,
    /// Joint with the smallest margin.
    pub critical_joint: usize,
    /// Whether every joint is within its limit.
    pub feasible: bool,
}

impl HandModel {
    /// Joint torques for contact forces and whether the drives can give them.
    pub fn check_forces(&self, q: &[f64], forces: &[FingerForce]) -> Result<ForceCheck> {
        let poses = self.link_poses(q)?;
        let mut tau = DVector::zeros(self.dof());
        for f in forces {
            if f.link >= self.links.len() {
                return Err(HandError::NotFound {
                    kind: "link",
                    name: f.link.to_string(),
                });
            }
            if !(f.force.iter().chain(f.point.iter()).all(|v| v.is_finite())) {
                return Err(HandError::BadArgument("non-finite contact force".into()));
            }
            let jac = self.jacobian_from_links(&poses, f.link, &f.point);
            tau += jac.rows(0, 3).transpose() * f.force;
        }
        let mut margin = f64::INFINITY;
        let mut critical = 0;
        let mut rod = Vec::with_capacity(self.dof());
        for (i, j) in self.free_joints().enumerate() {
            let m = j.actuator.joint_torque_limit - tau[i].abs();
            if m < margin {
                margin = m;
                critical = i;
            }
            rod.push(j.actuator.rod_torque(tau[i]));
        }
        if self.dof() == 0 {
            margin = 0.0;
        }
        Ok(ForceCheck {
            torques: tau.iter().copied().collect(),
            rod_torques: rod,
            margin,
            critical_joint: critical,
            feasible: margin >= 0.0,
        })
    }
}

/// Which loop drives a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ServoMode {
    /// Linear position loop: rod torque `kp (target - theta) - kd omega`.
    Position {
        /// Target joint angle (rad).
        target: f64,
    },
    /// Force loop: the joint is to exert this torque (N m).
    Force {
        /// Target joint torque (N m).
        torque: f64,
    },
}

/// A joint-level model of one PAMH drive: a position or force loop whose
/// rod torque passes through the screw ([`Actuator::respond`]: thread
/// friction a function of the torque alone), saturated at the motor limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointServo {
    /// The drive.
    pub actuator: Actuator,
    /// Position gain (rod N m per joint rad).
    pub kp: f64,
    /// Velocity gain (rod N m s per joint rad).
    pub kd: f64,
    /// Joint-side inertia (kg m^2) seen by the loop.
    pub inertia: f64,
    /// Joint limits (rad).
    pub limits: (f64, f64),
    /// Joint angle (rad).
    pub theta: f64,
    /// Joint rate (rad/s).
    pub omega: f64,
}

impl JointServo {
    /// Motor (rod) torque commanded in a mode, saturated at the motor limit.
    pub fn command(&self, mode: ServoMode) -> f64 {
        let lim = self.actuator.motor_torque_limit();
        let u = match mode {
            ServoMode::Position { target } => {
                self.kp * (target - self.theta) - self.kd * self.omega
            }
            ServoMode::Force { torque } => self.actuator.rod_torque(torque),
        };
        u.clamp(-lim, lim)
    }

    /// Joint torque delivered for a rod torque: `u eta / ratio` (friction
    /// `(1 - eta)` of the input, a function of the torque alone).
    pub fn joint_torque(&self, rod_torque: f64) -> f64 {
        rod_torque * self.actuator.efficiency() / self.actuator.ratio
    }

    /// Advances the joint by `dt` seconds under a mode and an external joint
    /// torque (e.g. `-J^T f` of a contact force); whether the screw holds,
    /// and the torque it passes on, come from [`Actuator::respond`]: a
    /// position servo at its target (zero command) holds a back-driving load
    /// only by the thread friction, i.e. only when the screw is
    /// self-locking. Returns the joint torque the drive applied.
    pub fn step(&mut self, mode: ServoMode, external: f64, dt: f64) -> Result<f64> {
        if !(dt.is_finite()
            && dt > 0.0
            && external.is_finite()
            && self.inertia.is_finite()
            && self.inertia > 0.0)
        {
            return Err(HandError::BadArgument(
                "servo step needs dt > 0, a finite load and a positive inertia".into(),
            ));
        }
        let response = self.actuator.respond(self.command(mode), external);
        if response.state == DriveState::Holding {
            // The screw holds: neither the load nor the motor turns the rod.
            self.omega = 0.0;
            return Ok(response.joint_torque);
        }
        let drive = response.joint_torque;
        let net = drive + external;
        self.omega += net / self.inertia * dt;
        self.theta += self.omega * dt;
        if self.theta < self.limits.0 || self.theta > self.limits.1 {
            self.theta = self.theta.clamp(self.limits.0, self.limits.1);
            self.omega = 0.0;
        }
        Ok(drive)
    }
}
