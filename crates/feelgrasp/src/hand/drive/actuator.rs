//! One joint's drive: a threaded rod against a cam, `theta = ratio * phi`,
//! whose thread friction depends only on the joint torque (lead-screw
//! efficiency `eta = tan(lead) / tan(lead + friction)`). The hand model
//! holds one per joint; [`super::actuation`] uses them for the hand's
//! forces and servos.

use serde::{Deserialize, Serialize};

use crate::hand::error::{HandError, Result};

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
