//! Actuation and force feasibility. PAMH drives each joint with a threaded
//! rod against a cam so that the joint angle is proportional to the rod's
//! rotation (`theta = ratio * phi`), and the thread friction depends only on
//! the joint torque (paper, section on the model of the gripper; lead-screw
//! efficiency after the usual power-screw formula `eta = tan(lead) /
//! tan(lead + friction)`).

use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;

/// The drive of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Actuator {
    /// `theta = ratio * phi` (joint angle per rod angle).
    pub ratio: f64,
    /// Screw lead angle (rad); `friction_angle = 0` and `lead_angle = pi/4`
    /// with `ratio = 1` is a direct, lossless drive.
    pub lead_angle: f64,
    /// Thread friction angle (rad).
    pub friction_angle: f64,
    /// Largest joint torque the drive can apply (N m), with friction.
    pub joint_torque_limit: f64,
}

impl Actuator {
    /// A lossless direct drive with a joint torque limit.
    pub fn direct(joint_torque_limit: f64) -> Self {
        Actuator {
            ratio: 1.0,
            lead_angle: std::f64::consts::FRAC_PI_4,
            friction_angle: 0.0,
            joint_torque_limit,
        }
    }

    /// Checks the drive: ratio and torque limit positive, lead angle in
    /// (0, pi/2), friction angle non-negative, their sum below pi/2.
    pub fn validate(&self) -> Result<()> {
        let h = std::f64::consts::FRAC_PI_2;
        let ok = self.ratio.is_finite()
            && self.ratio > 0.0
            && self.lead_angle > 0.0
            && self.friction_angle >= 0.0
            && self.lead_angle + self.friction_angle < h
            && self.joint_torque_limit > 0.0
            && !self.joint_torque_limit.is_nan();
        if ok {
            Ok(())
        } else {
            Err(HandError::Invalid(format!("bad drive {self:?}")))
        }
    }

    /// Efficiency when the motor drives the load: `tan(lead) / tan(lead + friction)`.
    pub fn efficiency(&self) -> f64 {
        self.lead_angle.tan() / (self.lead_angle + self.friction_angle).tan()
    }

    /// Whether the load cannot back-drive the screw: friction angle >= lead
    /// angle, Shigley's condition `pi f d_m >= l` (Budynas and Nisbett,
    /// *Shigley's Mechanical Engineering Design*, 10th ed., sec. 8-2, eq. 8-3,
    /// `f = tan(friction)`, `l / (pi d_m) = tan(lead)`).
    pub fn self_locking(&self) -> bool {
        self.friction_angle >= self.lead_angle
    }

    /// Efficiency when the load drives the motor (back-driving):
    /// `tan(lead - friction) / tan(lead)`, from Shigley's torque to lower a
    /// load, `T_L = (F d_m / 2) tan(friction - lead)` (eq. 8-2). Zero or
    /// negative when the screw is self-locking.
    pub fn back_efficiency(&self) -> f64 {
        (self.lead_angle - self.friction_angle).tan() / self.lead_angle.tan()
    }

    /// The rod torques, counted against a joint load `load`, at which the
    /// screw stands still under it: from `ratio |load| eta_b` (below it the
    /// load turns the screw back; Shigley's `-T_L`) to `ratio |load| / eta`
    /// (above it the motor turns the screw against the load; Shigley's
    /// `T_R`, eq. 8-1). The load `tau` stands for Shigley's axial load through
    /// `F l / (2 pi) = ratio |tau|`, the torque of a lossless screw. A
    /// self-locking screw's band contains zero: it holds with the motor off.
    pub fn holding_band(&self, load: f64) -> (f64, f64) {
        let l = self.ratio * load.abs();
        (l * self.back_efficiency(), l / self.efficiency())
    }

    /// What the drive does with the rod torque `rod_torque` under the joint
    /// torque `load` the outside applies (e.g. `-J^T f` of a contact force
    /// pushing the finger back), quasi-statically with a massless rod:
    ///
    /// - no load: the motor drives, joint torque `u eta / ratio`;
    /// - the rod torque against the load inside [`holding_band`](Self::holding_band):
    ///   the thread friction holds, joint torque `-load`;
    /// - above the band: the motor drives against the load, `u eta / ratio`;
    /// - below it, the motor still pushing against the load: the load
    ///   back-drives the screw, which brakes with `u / (ratio eta_b)`
    ///   (Shigley's lowering torque solved for the nut's force);
    /// - below it, the motor pushing with the load: the motor drives,
    ///   `u eta / ratio`.
    ///
    /// A zero rod torque (a position servo at its target) thus holds a load
    /// exactly when the screw is self-locking: the thread friction alone.
    pub fn respond(&self, rod_torque: f64, load: f64) -> DriveResponse {
        let forward = rod_torque * self.efficiency() / self.ratio;
        if load == 0.0 {
            return DriveResponse {
                state: DriveState::Driving,
                joint_torque: forward,
            };
        }
        // The rod torque's component against the load.
        let against = -load.signum() * rod_torque;
        let (low, high) = self.holding_band(load);
        let (state, joint_torque) = if against > high {
            (DriveState::Driving, forward)
        } else if against >= low {
            (DriveState::Holding, -load)
        } else if against >= 0.0 {
            // low > against >= 0, so eta_b > 0: not self-locking.
            let braking = rod_torque / (self.ratio * self.back_efficiency());
            (DriveState::BackDriven, braking)
        } else {
            (DriveState::Driving, forward)
        };
        DriveResponse {
            state,
            joint_torque,
        }
    }

    /// Rod (motor) torque that makes the joint exert `tau`: `ratio * |tau| /
    /// eta` with the sign of `tau`. The friction part `ratio |tau| (1/eta - 1)`
    /// depends on the torque alone, not on the joint angle.
    pub fn rod_torque(&self, tau: f64) -> f64 {
        self.ratio * tau / self.efficiency()
    }

    /// Friction torque at the rod while exerting `tau`.
    pub fn friction_torque(&self, tau: f64) -> f64 {
        self.ratio * tau.abs() * (1.0 / self.efficiency() - 1.0)
    }

    /// Rod angle for a joint angle.
    pub fn rod_angle(&self, theta: f64) -> f64 {
        theta / self.ratio
    }

    /// The motor torque limit matching `joint_torque_limit`.
    pub fn motor_torque_limit(&self) -> f64 {
        self.rod_torque(self.joint_torque_limit)
    }
}

/// Whether the screw stands still, and who turns it when it does not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveState {
    /// The thread friction (and the motor) hold the load: no motion.
    Holding,
    /// The motor turns the screw.
    Driving,
    /// The load turns the screw back against the motor.
    BackDriven,
}

/// The answer of [`Actuator::respond`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriveResponse {
    /// Holding, driving or back-driven.
    pub state: DriveState,
    /// Joint torque the drive applies to the joint (N m).
    pub joint_torque: f64,
}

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
