//! Joint torques from contact forces (tau = J^T f) against hand-computed
//! cases, the lead-screw drive and the joint servo model.

use feelgrasp::hand::{DriveState, FingerForce, JointServo, Pamh, ServoMode};
use nalgebra::Vector3;

#[test]
fn force_along_a_straight_finger_needs_no_torque() {
    let h = Pamh::builtin();
    let q = vec![0.0; 7];
    for i in 0..3 {
        let tip = h.model.fingers[i].tip_link;
        // Pressing along the finger's axis (the palm normal).
        let f = FingerForce {
            link: tip,
            point: Vector3::zeros(),
            force: Vector3::new(0.0, 0.0, 3.0),
        };
        let c = h.model.check_forces(&q, &[f]).unwrap();
        assert!(c.torques.iter().all(|t| t.abs() < 1e-15), "{:?}", c.torques);
        assert!(c.feasible && (c.margin - 0.3).abs() < 1e-12);
    }
}

#[test]
fn perpendicular_force_gives_lever_times_force() {
    // Finger 1 straight: joint 2 at z = 30 mm, joint 3 at 75 mm, tip at
    // 110 mm. A 1 N force toward -y at the tip: |L x F| = 0.080 N m at
    // joint 2 and 0.035 N m at joint 3, nothing elsewhere.
    let h = Pamh::builtin();
    let q = vec![0.0; 7];
    let tip = h.model.fingers[1].tip_link;
    let f = |n: f64| FingerForce {
        link: tip,
        point: Vector3::zeros(),
        force: Vector3::new(0.0, -n, 0.0),
    };
    let c = h.model.check_forces(&q, &[f(1.0)]).unwrap();
    let want = [0.0, 0.0, 0.0, 0.080, 0.035, 0.0, 0.0];
    for (t, w) in c.torques.iter().zip(want) {
        assert!((t - w).abs() < 1e-12, "{:?}", c.torques);
    }
    assert!(c.feasible && (c.margin - 0.220).abs() < 1e-12 && c.critical_joint == 3);
    // 5 N: 0.4 N m at joint 2 exceeds the 0.3 N m limit.
    let c = h.model.check_forces(&q, &[f(5.0)]).unwrap();
    assert!(!c.feasible && (c.margin + 0.1).abs() < 1e-12);
    // Rod torque through the screw: 0.02 * 0.08 / eta, eta = tan 5 deg / tan 13.5 deg.
    let c = h.model.check_forces(&q, &[f(1.0)]).unwrap();
    let eta = 5f64.to_radians().tan() / 13.5f64.to_radians().tan();
    assert!((c.rod_torques[3] - 0.02 * 0.08 / eta).abs() < 1e-15);
}

#[test]
fn lead_screw_efficiency_and_friction() {
    let h = Pamh::builtin();
    let a = h.params.actuator;
    let eta = a.efficiency();
    assert!((eta - 0.364_416).abs() < 1e-6, "{eta}");
    assert!(a.self_locking());
    // Friction depends on the torque only: the same at any angle, linear in |tau|.
    assert!((a.friction_torque(0.2) - 2.0 * a.friction_torque(0.1)).abs() < 1e-15);
    assert!((a.rod_torque(0.1) - (0.02 * 0.1 + a.friction_torque(0.1))).abs() < 1e-15);
    assert!((a.rod_angle(0.5) - 25.0).abs() < 1e-12);
    assert!((a.motor_torque_limit() - 0.02 * 0.3 / eta).abs() < 1e-15);
}

#[test]
fn position_and_force_servos() {
    let h = Pamh::builtin();
    let mut s = JointServo {
        actuator: h.params.actuator,
        kp: 0.05,
        kd: 0.004,
        inertia: 1e-5,
        limits: (0.0, std::f64::consts::FRAC_PI_2),
        theta: 0.0,
        omega: 0.0,
    };
    // A linear position loop with no load settles on the target.
    for _ in 0..20000 {
        s.step(ServoMode::Position { target: 0.8 }, 0.0, 1e-4)
            .unwrap();
    }
    assert!((s.theta - 0.8).abs() < 1e-3, "{}", s.theta);
    // Force mode: the drive delivers the wanted torque (within the motor limit).
    let u = s.command(ServoMode::Force { torque: 0.1 });
    assert!((s.joint_torque(u) - 0.1).abs() < 1e-12);
    let u = s.command(ServoMode::Force { torque: 1.0 });
    assert!((s.joint_torque(u) - 0.3).abs() < 1e-12);
    // A self-locking screw holds against a load the motor does not overcome.
    let before = s.theta;
    s.step(ServoMode::Force { torque: 0.05 }, -0.2, 1e-3)
        .unwrap();
    assert_eq!(s.theta, before);
    assert!(s.step(ServoMode::Force { torque: 0.0 }, 0.0, 0.0).is_err());
}

/// A servo on `actuator` at rest at `theta`.
fn servo_at(actuator: feelgrasp::hand::Actuator, theta: f64) -> JointServo {
    JointServo {
        actuator,
        kp: 0.05,
        kd: 0.004,
        inertia: 1e-5,
        limits: (-std::f64::consts::PI, std::f64::consts::PI),
        theta,
        omega: 0.0,
    }
}

#[test]
fn position_servo_at_its_target_is_held_by_the_thread_friction_alone() {
    // PAMH's screw: lead 5 deg, friction 8.5 deg. Shigley's self-locking
    // condition pi f d_m > l, with f = tan(friction) and l / (pi d_m) =
    // tan(lead), reads tan 8.5 deg > tan 5 deg: the screw holds with the
    // motor off. A position servo resting at its target commands zero rod
    // torque; a back-driving load of either sign must not move it.
    let h = Pamh::builtin();
    for load in [-0.2, 0.2, -5.0] {
        let mut s = servo_at(h.params.actuator, 0.8);
        let mode = ServoMode::Position { target: 0.8 };
        assert_eq!(s.command(mode), 0.0);
        for _ in 0..1000 {
            let applied = s.step(mode, load, 1e-4).unwrap();
            assert_eq!(applied, -load);
        }
        assert_eq!((s.theta, s.omega), (0.8, 0.0), "load {load}");
    }
}

/// A screw of mean diameter `dm`, lead `l` and thread friction `f` (Shigley's
/// variables) driving a joint through `ratio`.
struct Screw {
    dm: f64,
    l: f64,
    f: f64,
    ratio: f64,
}

impl Screw {
    fn actuator(&self) -> feelgrasp::hand::Actuator {
        feelgrasp::hand::Actuator {
            ratio: self.ratio,
            lead_angle: (self.l / (std::f64::consts::PI * self.dm)).atan(),
            friction_angle: self.f.atan(),
            joint_torque_limit: 10.0,
        }
    }
    /// Axial load carrying a joint torque `tau`: the lossless screw needs
    /// `F l / (2 pi) = ratio tau` at the rod.
    fn axial(&self, tau: f64) -> f64 {
        2.0 * std::f64::consts::PI * self.ratio * tau / self.l
    }
    /// Shigley eq. (8-1): torque to raise the load.
    fn raise(&self, tau: f64) -> f64 {
        let pi = std::f64::consts::PI;
        self.axial(tau) * self.dm / 2.0 * (self.l + pi * self.f * self.dm)
            / (pi * self.dm - self.f * self.l)
    }
    /// Shigley eq. (8-2): torque to lower the load (negative: it lowers by itself).
    fn lower(&self, tau: f64) -> f64 {
        let pi = std::f64::consts::PI;
        self.axial(tau) * self.dm / 2.0 * (pi * self.f * self.dm - self.l)
            / (pi * self.dm + self.f * self.l)
    }
}

#[test]
fn a_screw_that_is_not_self_locking_is_back_driven_at_zero_command() {
    // Lead 4 mm on an 8 mm screw (lead angle 9.04 deg), f = 0.08 (4.57
    // deg): pi f d_m = 2.01 mm < l, not self-locking.
    let screw = Screw {
        dm: 0.008,
        l: 0.004,
        f: 0.08,
        ratio: 0.02,
    };
    let a = screw.actuator();
    assert!(!a.self_locking());
    let load = -0.2; // joint torque the load applies, N m
    assert!(screw.lower(0.2) < 0.0);
    // The position servo at its target: zero command, and nothing in the
    // thread holds the load, which accelerates the joint as if free.
    let mut s = servo_at(a, 0.8);
    let dt = 1e-4;
    s.step(ServoMode::Position { target: 0.8 }, load, dt)
        .unwrap();
    assert!((s.omega - load / 1e-5 * dt).abs() < 1e-12, "{}", s.omega);
    assert!(s.theta < 0.8);
}

#[test]
fn the_holding_band_is_shigleys_raising_and_lowering_torques() {
    let pi = std::f64::consts::PI;
    let free = Screw {
        dm: 0.008,
        l: 0.004,
        f: 0.08,
        ratio: 0.02,
    };
    let locking = Screw {
        dm: 0.008,
        l: 0.001,
        f: 0.15,
        ratio: 0.02,
    };
    assert!(pi * locking.f * locking.dm > locking.l && locking.actuator().self_locking());
    for screw in [&free, &locking] {
        let a = screw.actuator();
        let tau = 0.2;
        // The load pushes the joint negative; the motor holds it with a
        // positive rod torque between -T_L and T_R.
        let load = -tau;
        let (low, high) = (-screw.lower(tau), screw.raise(tau));
        let (bl, bh) = a.holding_band(load);
        assert!((bl - low).abs() < 1e-15 && (bh - high).abs() < 1e-15);
        let respond = |u: f64| a.respond(u, load);
        let e = 1e-9;
        assert_eq!(respond(high - e).state, DriveState::Holding);
        assert_eq!(respond(high - e).joint_torque, tau);
        assert_eq!(respond(high + e).state, DriveState::Driving);
        assert_eq!(respond(low + e).state, DriveState::Holding);
        if screw.lower(tau) < 0.0 {
            // Just below the band the load turns the screw back; the nut
            // resists with the force F that the rod torque u holds when
            // lowering, u = F d_m/2 (l - pi f d_m)/(pi d_m + f l): joint
            // torque F l / (2 pi ratio).
            let u = 0.5 * low;
            let r = respond(u);
            assert_eq!(r.state, DriveState::BackDriven);
            let f = u
                / (screw.dm / 2.0 * (screw.l - pi * screw.f * screw.dm)
                    / (pi * screw.dm + screw.f * screw.l));
            let want = f * screw.l / (2.0 * pi * screw.ratio);
            assert!((r.joint_torque - want).abs() < 1e-12 * tau, "{r:?} {want}");
            assert!(r.joint_torque > 0.0 && r.joint_torque < tau);
        } else {
            // Self-locking: zero and even a small push with the load hold.
            assert_eq!(respond(0.0).state, DriveState::Holding);
            assert_eq!(respond(0.5 * low).state, DriveState::Holding);
            assert_eq!(respond(low - e).state, DriveState::Driving);
        }
    }
}

#[test]
fn a_free_screw_held_inside_its_band_stays_put() {
    // Force mode asking for 0.15 N m against a 0.2 N m load: the rod
    // torque 0.02 * 0.15 / eta lies inside Shigley's band, so the thread
    // friction makes up the difference and the joint does not move.
    let screw = Screw {
        dm: 0.008,
        l: 0.004,
        f: 0.08,
        ratio: 0.02,
    };
    let mut s = servo_at(screw.actuator(), 0.3);
    let u = s.command(ServoMode::Force { torque: 0.15 });
    assert!(u > -screw.lower(0.2) && u < screw.raise(0.2));
    for _ in 0..100 {
        let applied = s
            .step(ServoMode::Force { torque: 0.15 }, -0.2, 1e-4)
            .unwrap();
        assert_eq!(applied, 0.2);
    }
    assert_eq!(s.theta, 0.3);
}
