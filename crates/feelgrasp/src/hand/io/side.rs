//! The side file that names what URDF cannot say: fingers (digit links,
//! fingertip), taxels and drives. JSON, written next to an exported URDF as
//! `NAME.hand.json` and read with a loaded one.

use serde::{Deserialize, Serialize};

use crate::hand::actuation::Actuator;

/// A finger by link names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideFinger {
    /// Name.
    pub name: String,
    /// Digit links, proximal to distal.
    pub digits: Vec<String>,
    /// Link with the fingertip.
    pub tip_link: String,
    /// Fingertip point in the tip link frame (m).
    #[serde(default)]
    pub tip_point: [f64; 3],
    /// Fingertip outward normal in the tip link frame.
    #[serde(default = "x_axis")]
    pub tip_normal: [f64; 3],
}

fn x_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

/// A taxel by link name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideTaxel {
    /// Name.
    pub name: String,
    /// Finger index (in `fingers`).
    pub finger: usize,
    /// Digit number (1 = proximal).
    pub digit: usize,
    /// Row.
    pub row: usize,
    /// Column.
    pub col: usize,
    /// Link name.
    pub link: String,
    /// Centre in the link frame (m).
    pub position: [f64; 3],
    /// Outward normal in the link frame.
    pub normal: [f64; 3],
    /// Side lengths (m).
    pub size: [f64; 2],
}

/// A contact surface by link name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SidePad {
    /// Name.
    pub name: String,
    /// Finger index (in `fingers`).
    pub finger: usize,
    /// Digit number (1 = proximal).
    pub digit: usize,
    /// Link name.
    pub link: String,
    /// Centre in the link frame (m).
    pub center: [f64; 3],
    /// Outward normal in the link frame.
    pub normal: [f64; 3],
    /// Length direction in the link frame.
    pub along: [f64; 3],
    /// Half length and half width (m).
    pub half_size: [f64; 2],
}

/// The side file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideFile {
    /// Free text.
    #[serde(default)]
    pub comment: String,
    /// Fingers; if empty, every leaf link ends a finger.
    #[serde(default)]
    pub fingers: Vec<SideFinger>,
    /// Taxels.
    #[serde(default)]
    pub taxels: Vec<SideTaxel>,
    /// Contact surfaces.
    #[serde(default)]
    pub pads: Vec<SidePad>,
    /// Drives by joint name; others are direct drives limited by the URDF effort.
    #[serde(default)]
    pub actuators: std::collections::BTreeMap<String, Actuator>,
}
