//! The approach: a grasp is kept only if the hand can get there. The palm
//! is placed at its pose with the hand open (the preshape) and the joints
//! close along a straight line to the grasp; the preshape and the closing
//! path must clear the object, the table and the hand itself, and every
//! link must stay [`TABLE_CLEARANCE`] above the table in the grasp and on
//! the way (a finger that rests on the table drags on it and is stopped
//! short of its contact, as seen in simulation).

use nalgebra::{Isometry3, Translation3};

use super::touch::Configuration;
use crate::hand::clearance::{HandClearance, Scene};
use crate::hand::model::HandModel;
use crate::hand::Result;
use crate::object::queries::MeshQuery;

/// Smallest height of every link above the table, in the grasp and along
/// its approach (m).
pub const TABLE_CLEARANCE: f64 = 0.0005;

/// Smallest distance from the object of every link that makes no planned
/// contact (m): a link left touching makes a contact the plan does not
/// know of, which takes load off the planned ones (seen in simulation: a
/// digit 2 lying on a flat face stops its digit 3 short of its contact).
pub const OBJECT_CLEARANCE: f64 = 0.001;

/// Joints whose axis lies within this angle of the palm normal are spread
/// joints (the thumb's psi, a Barrett hand's spread), kept in the preshape.
const SPREAD_AXIS_COS: f64 = 0.9;

/// How far each flexing joint opens toward its lower limit, tried in turn.
const OPENINGS: [f64; 5] = [0.5, 0.3, 0.75, 0.15, 1.0];

/// Points of the closing path checked, as fractions of the way from the
/// preshape to the grasp (the grasp itself is checked by the clearance
/// stage).
const PATH: [f64; 3] = [0.0, 1.0 / 3.0, 2.0 / 3.0];

/// The hand opened by `share` from the grasp `q`: every flexing joint
/// `share` of the way back to its lower limit (the open hand for the PAMH
/// and the Barrett-like hand), spread joints as in the grasp.
pub fn open_hand(hand: &HandModel, q: &[f64], share: f64) -> Result<Vec<f64>> {
    let poses = hand.link_poses(q)?;
    let mut out = q.to_vec();
    for (k, j) in hand.free_joints().enumerate() {
        let axis = poses[j.child].rotation * j.axis.into_inner();
        if axis.z.abs() < SPREAD_AXIS_COS {
            out[k] = q[k] + share * (j.lower - q[k]);
        }
    }
    Ok(out)
}

/// The first preshape of `OPENINGS` whose closing path to configuration
/// `c` is clear, or why none is; `c` must have passed the clearance stage
/// ([`super::grasp_check::clearance_fault`]) at `tolerance`.
pub fn approach(
    clear: &HandClearance,
    c: &Configuration,
    object: &MeshQuery,
    on_table: &Isometry3<f64>,
    tolerance: f64,
) -> Result<std::result::Result<Vec<f64>, &'static str>> {
    // The grasp itself has passed the clearance stage (the object, the
    // table and the hand itself at `tolerance`); here its links must also
    // stay TABLE_CLEARANCE above the table.
    if !clear.clear_of_table(&c.joints, &c.palm, on_table, TABLE_CLEARANCE - tolerance)? {
        return Ok(Err("a link is within 0.5 mm of the table"));
    }
    // The table raised by the clearance for the path.
    let raised = Translation3::new(0.0, 0.0, -TABLE_CLEARANCE) * on_table;
    let scene = Scene {
        palm_pose: c.palm,
        object: Some(object),
        resting_pose: Some(raised),
    };
    let hand = clear.hand();
    let touching: Vec<usize> = c.touches.iter().map(|t| t.link).collect();
    if !clear.links_clear_of_object(&c.joints, &c.palm, object, &touching, OBJECT_CLEARANCE)? {
        return Ok(Err("a link without a contact is within 1 mm of the object"));
    }
    let at_grasp = hand.link_poses(&c.joints)?;
    for share in OPENINGS {
        let open = open_hand(hand, &c.joints, share)?;
        // The links the closing does not move (the palm, the digits on
        // unchanged joints) are where the grasp has them, which the
        // clearance stage and the tests above cleared at the same
        // tolerances: the path is checked for the links that move.
        let moving: Vec<bool> = hand
            .link_poses(&open)?
            .iter()
            .zip(&at_grasp)
            .map(|(a, b)| a != b)
            .collect();
        let mut clear_path = true;
        for t in PATH {
            let q: Vec<f64> = open
                .iter()
                .zip(&c.joints)
                .map(|(a, b)| a + t * (b - a))
                .collect();
            if clear
                .verdict_of_links(&q, &scene, tolerance, &moving)?
                .is_some()
            {
                clear_path = false;
                break;
            }
        }
        if clear_path {
            return Ok(Ok(open));
        }
    }
    Ok(Err(
        "no preshape opens the hand clear of the object and the table",
    ))
}
