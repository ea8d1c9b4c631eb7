//! The data of a 3-D view, as the page reads it (JSON, see `page.js`) and as
//! the glTF export writes it. Every position is in the table frame (the
//! table is the plane `z = 0`, `+z` up), in metres; a pose is a 4x4 matrix
//! in column-major order (three.js's `Matrix4.fromArray`); the hand's link
//! meshes are in their link frames and shared by every grasp, and the
//! workspace clouds are in the palm frame (each grasp poses them at its palm).

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use crate::hand::mesh::TriMesh;

/// An indexed triangle mesh, flat: `positions` holds `x, y, z` per vertex.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshData {
    /// Vertex coordinates, three per vertex (m).
    pub positions: Vec<f32>,
    /// Three vertex indices per triangle (counter-clockwise seen from outside).
    pub indices: Vec<u32>,
}

impl MeshData {
    /// The mesh of `vertices` and `triangles`, each vertex moved by `pose`.
    ///
    /// ```
    /// use feelgrasp::view::MeshData;
    /// use nalgebra::{Isometry3, Vector3};
    /// let m = MeshData::new(&[Vector3::new(1.0, 0.0, 0.0)], &[], &Isometry3::translation(0.0, 0.0, 2.0));
    /// assert_eq!(m.positions, vec![1.0, 0.0, 2.0]);
    /// assert_eq!(m.vertex_count(), 1);
    /// ```
    pub fn new(vertices: &[Vector3<f64>], triangles: &[[u32; 3]], pose: &Isometry3<f64>) -> Self {
        let positions = vertices
            .iter()
            .flat_map(|v| {
                let p = pose * Point3::from(*v);
                [p.x as f32, p.y as f32, p.z as f32]
            })
            .collect();
        MeshData {
            positions,
            indices: triangles.iter().flatten().copied().collect(),
        }
    }

    /// The mesh of a hand link's shapes (link frame).
    pub fn from_tri_mesh(m: &TriMesh) -> Self {
        let triangles: Vec<[u32; 3]> = m.triangles.iter().map(|t| t.map(|i| i as u32)).collect();
        MeshData::new(&m.vertices, &triangles, &Isometry3::identity())
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len() / 3
    }

    /// The smallest and largest coordinates, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self.positions.chunks_exact(3);
        let first = it.next()?;
        let (mut lo, mut hi) = (
            [first[0], first[1], first[2]],
            [first[0], first[1], first[2]],
        );
        for p in it {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }
}

/// One link of the hand.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkView {
    /// The link's name (the URDF's).
    pub name: String,
    /// Its shapes as one mesh in the link frame; `None` for a link without
    /// geometry.
    pub mesh: Option<MeshData>,
}

/// The hand, shared by every grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandView {
    /// The hand's name.
    pub name: String,
    /// Its links, in the model's order (the order of [`GraspView::links`]).
    pub links: Vec<LinkView>,
}

/// The workspace `W` and collision space `CS` (eqs. 5-9) as voxel centres
/// in the palm frame, flat `x, y, z`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Clouds {
    /// Voxel side (m).
    pub resolution: f64,
    /// Centres of `W`'s voxels (every `stride`-th when there are many).
    pub workspace: Vec<f32>,
    /// Centres of `CS`'s voxels.
    pub collision: Vec<f32>,
    /// Voxels of `W` and `CS` before thinning.
    pub counts: [usize; 2],
}

/// The table under the object: a square around it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TableView {
    /// Its centre's `x, y`.
    pub center: [f64; 2],
    /// Half its side (m).
    pub half_size: f64,
}

/// One contact of a grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactView {
    /// The finger that touches.
    pub finger: String,
    /// The spot that touches (a pad's name or `tip`), when known.
    pub spot: Option<String>,
    /// The point.
    pub point: [f64; 3],
    /// The inward unit normal (the direction the finger pushes).
    pub normal: [f64; 3],
    /// The force the finger applies to the object (N), when known.
    pub force: Option<[f64; 3]>,
}

/// One taxel, posed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaxelView {
    /// Its name, e.g. `f1_d2_r0_c2`.
    pub name: String,
    /// Its centre.
    pub position: [f64; 3],
    /// Its outward unit normal.
    pub normal: [f64; 3],
    /// The unit direction of its first side (along the digit).
    pub along: [f64; 3],
    /// Its side lengths (m), along the digit and across it.
    pub size: [f64; 2],
    /// The pressure it read (Pa), `None` without a reading.
    pub pressure: Option<f64>,
}

/// Where a grasp of the view comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspKind {
    /// A grasp of the plan, at its planned joint angles.
    Planned,
    /// A grasp `feel` carried out, at the joint angles it reached.
    Felt,
}

/// The hand at one grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspView {
    /// A short label, e.g. `#1 score 0.589`.
    pub label: String,
    /// Planned or felt.
    pub kind: GraspKind,
    /// The rank in its plan (planned grasps) or the step of the exploration
    /// (felt ones).
    pub number: usize,
    /// A line or two about it for the panel.
    pub info: String,
    /// The palm (the hand's root link) in the table frame.
    pub palm: [f64; 16],
    /// Every link's frame in the table frame, as [`HandView::links`].
    pub links: Vec<[f64; 16]>,
    /// The contacts.
    pub contacts: Vec<ContactView>,
    /// The taxels.
    pub taxels: Vec<TaxelView>,
}

/// One stage of the elimination funnel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FunnelStage {
    /// The stage's name.
    pub name: String,
    /// What it counts.
    pub unit: String,
    /// Items in.
    pub input: usize,
    /// Items out.
    pub output: usize,
    /// Items not tried.
    pub not_tried: usize,
    /// Its commonest reason of elimination, with the count.
    pub reason: Option<String>,
}

/// One object with its grasps: what one plan shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// The object's name (its source, or a batch's object id).
    pub name: String,
    /// The plan's goal.
    pub goal: String,
    /// The friction coefficient (the cones' half angle is `atan(mu)`).
    pub mu: f64,
    /// A length for drawing marks: the object's bounding-box diagonal,
    /// within 5 cm to 50 cm.
    pub size: f64,
    /// The object's mesh, on its table.
    pub object: MeshData,
    /// The table.
    pub table: TableView,
    /// The grasps: the plan's, best first, then the felt ones.
    pub grasps: Vec<GraspView>,
    /// The grasp shown first (index into `grasps`).
    pub default_grasp: usize,
    /// The elimination funnel.
    pub funnel: Vec<FunnelStage>,
    /// Why the plan is empty, when it is.
    pub empty_because: Option<String>,
    /// Contacts implied by the taxels of every felt grasp.
    pub felt: Vec<[f64; 3]>,
    /// Remarks (what was left out, and why).
    pub notes: Vec<String>,
}

/// A whole page: the hand, its clouds, and one scene per plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Page {
    /// The page's title.
    pub title: String,
    /// The hand.
    pub hand: HandView,
    /// The workspace clouds, when computed.
    pub clouds: Option<Clouds>,
    /// The scenes, at least one.
    pub scenes: Vec<Scene>,
}

/// A pose as a column-major 4x4 matrix.
pub fn matrix(p: &Isometry3<f64>) -> [f64; 16] {
    let m = p.to_homogeneous();
    let mut out = [0.0; 16];
    out.copy_from_slice(m.as_slice());
    out
}
