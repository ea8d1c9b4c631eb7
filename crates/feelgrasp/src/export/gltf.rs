//! A view's scene as glTF 2.0 (Khronos, "glTF 2.0 Specification"), for
//! other viewers: the table, the object on it, and per grasp the hand's
//! links posed at the grasp, its contacts (balls) and their inward normals
//! (lines ending at the contact), written with `gltf-json`.
//!
//! glTF is `+y` up, the table frame `+z` up: every root node turns the
//! table frame into glTF's (a rotation of -90 degrees about `x`, so table
//! `(x, y, z)` is glTF `(x, z, -y)`). Lengths stay in metres.
//!
//! Node names: `table`, `object`, `grasp_K` (the hand at the grasp of rank
//! `K`, or `felt_K` for step `K` of `feel`), under it `grasp_K/LINK` for
//! each link with geometry, `grasp_K/contact_I` and `grasp_K/normals`. Each
//! grasp is a glTF scene of its own holding `table`, `object` and that
//! grasp; the first is the default scene.
//!
//! The output is a `.gltf` (JSON with the buffer embedded as a base64 data
//! URI) or a `.glb` (the binary container).

use std::collections::BTreeMap;

use gltf_json as json;
use json::validation::{Checked, USize64};
use json::Index;

use super::error::{ExportError, Result};
use crate::hand::mesh::capsule_mesh;
use crate::view::scene::{GraspKind, GraspView, HandView, MeshData, Scene};

/// The container to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GltfFormat {
    /// JSON with the buffer as a base64 data URI (`.gltf`).
    Embedded,
    /// The binary container (`.glb`).
    Binary,
}

/// The quaternion `(x, y, z, w)` of the table frame in glTF's.
const Z_UP_TO_Y_UP: [f32; 4] = [
    -std::f32::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
    std::f32::consts::FRAC_1_SQRT_2,
];

/// RGBA colours of the materials, in the order of [`Colour`].
const COLOURS: [(&str, [f32; 4]); 5] = [
    ("object", [0.85, 0.59, 0.17, 1.0]),
    ("hand", [0.23, 0.40, 0.84, 1.0]),
    ("table", [0.81, 0.81, 0.79, 1.0]),
    ("contact", [0.83, 0.11, 0.11, 1.0]),
    ("normal", [0.11, 0.43, 0.16, 1.0]),
];

#[derive(Clone, Copy)]
enum Colour {
    Object,
    Hand,
    Table,
    Contact,
    Normal,
}

/// Collects the buffer, accessors, meshes and nodes.
struct Builder {
    root: json::Root,
    bytes: Vec<u8>,
}

impl Builder {
    fn new() -> Self {
        let mut root = json::Root {
            asset: json::Asset {
                generator: Some(format!("feelgrasp {}", env!("CARGO_PKG_VERSION"))),
                version: "2.0".into(),
                ..Default::default()
            },
            ..Default::default()
        };
        for (name, rgba) in COLOURS {
            root.push(json::Material {
                name: Some(name.into()),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor(rgba),
                    metallic_factor: json::material::StrengthFactor(0.1),
                    roughness_factor: json::material::StrengthFactor(0.6),
                    ..Default::default()
                },
                double_sided: true,
                ..Default::default()
            });
        }
        Builder {
            root,
            bytes: Vec::new(),
        }
    }

    /// Appends `data` (4-byte aligned) as a buffer view.
    fn view(&mut self, data: &[u8], target: json::buffer::Target) -> Index<json::buffer::View> {
        pad4(&mut self.bytes, 0);
        let offset = self.bytes.len();
        self.bytes.extend_from_slice(data);
        self.root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(data.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: Some(Checked::Valid(target)),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn accessor(
        &mut self,
        view: Index<json::buffer::View>,
        count: usize,
        component: json::accessor::ComponentType,
        type_: json::accessor::Type,
        bounds: Option<([f32; 3], [f32; 3])>,
    ) -> Index<json::Accessor> {
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(type_),
            min: bounds.map(|b| json::Value::from(b.0.to_vec())),
            max: bounds.map(|b| json::Value::from(b.1.to_vec())),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A mesh of one primitive: triangles, or lines when `lines`.
    fn mesh(&mut self, name: &str, m: &MeshData, colour: Colour, lines: bool) -> Index<json::Mesh> {
        let positions: Vec<u8> = m.positions.iter().flat_map(|v| v.to_le_bytes()).collect();
        let indices: Vec<u8> = m.indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let pv = self.view(&positions, json::buffer::Target::ArrayBuffer);
        let pa = self.accessor(
            pv,
            m.vertex_count(),
            json::accessor::ComponentType::F32,
            json::accessor::Type::Vec3,
            m.bounds(),
        );
        let iv = self.view(&indices, json::buffer::Target::ElementArrayBuffer);
        let ia = self.accessor(
            iv,
            m.indices.len(),
            json::accessor::ComponentType::U32,
            json::accessor::Type::Scalar,
            None,
        );
        let mode = if lines {
            json::mesh::Mode::Lines
        } else {
            json::mesh::Mode::Triangles
        };
        self.root.push(json::Mesh {
            name: Some(name.into()),
            primitives: vec![json::mesh::Primitive {
                attributes: BTreeMap::from([(Checked::Valid(json::mesh::Semantic::Positions), pa)]),
                extensions: None,
                extras: Default::default(),
                indices: Some(ia),
                material: Some(Index::new(colour as u32)),
                mode: Checked::Valid(mode),
                targets: None,
            }],
            extensions: None,
            extras: Default::default(),
            weights: None,
        })
    }

    fn node(&mut self, node: json::Node) -> Index<json::Node> {
        self.root.push(node)
    }
}

fn named(name: String) -> json::Node {
    json::Node {
        name: Some(name),
        ..Default::default()
    }
}

/// The node name of a grasp: `grasp_K` or `felt_K`.
pub fn grasp_node_name(g: &GraspView) -> String {
    match g.kind {
        GraspKind::Planned => format!("grasp_{}", g.number),
        GraspKind::Felt => format!("felt_{}", g.number),
    }
}

/// The scene's table (a thin box under `z = 0`), object and the grasps
/// `grasps` (indices into `scene.grasps`) as glTF.
pub fn gltf(
    scene: &Scene,
    hand: &HandView,
    grasps: &[usize],
    format: GltfFormat,
) -> Result<Vec<u8>> {
    let mut b = Builder::new();
    let h = scene.table.half_size as f32;
    let [cx, cy] = scene.table.center.map(|v| v as f32);
    let table = MeshData {
        positions: (0..8)
            .flat_map(|i| {
                let s = |bit: usize| if i >> bit & 1 == 1 { 1.0 } else { -1.0 };
                [cx + s(0) * h, cy + s(1) * h, -0.002 + s(2) * 0.002]
            })
            .collect(),
        indices: [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ]
        .iter()
        .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
        .collect(),
    };
    let table_mesh = b.mesh("table", &table, Colour::Table, false);
    let object_mesh = b.mesh("object", &scene.object, Colour::Object, false);
    let mut roots = Vec::new();
    for (name, mesh) in [("table", table_mesh), ("object", object_mesh)] {
        roots.push(b.node(json::Node {
            mesh: Some(mesh),
            rotation: Some(json::scene::UnitQuaternion(Z_UP_TO_Y_UP)),
            ..named(name.into())
        }));
    }
    let link_meshes: Vec<Option<Index<json::Mesh>>> = hand
        .links
        .iter()
        .map(|l| {
            l.mesh
                .as_ref()
                .map(|m| b.mesh(&l.name, m, Colour::Hand, false))
        })
        .collect();
    let ball = capsule_mesh(&Default::default(), &Default::default(), 0.012 * scene.size);
    let ball = b.mesh(
        "contact",
        &MeshData::from_tri_mesh(&ball),
        Colour::Contact,
        false,
    );
    let mut scenes = Vec::new();
    for &k in grasps {
        let g = scene.grasps.get(k).ok_or_else(|| {
            ExportError::bad(
                "grasp",
                format!("{k}: the scene has {} grasps", scene.grasps.len()),
            )
        })?;
        let top = grasp_node_name(g);
        let mut children = Vec::new();
        for (i, frame) in g.links.iter().enumerate() {
            let (Some(mesh), Some(link)) =
                (link_meshes.get(i).copied().flatten(), hand.links.get(i))
            else {
                continue;
            };
            children.push(b.node(json::Node {
                mesh: Some(mesh),
                matrix: Some(frame.map(|v| v as f32)),
                ..named(format!("{top}/{}", link.name))
            }));
        }
        let mut normals = MeshData {
            positions: Vec::new(),
            indices: Vec::new(),
        };
        for (i, c) in g.contacts.iter().enumerate() {
            children.push(b.node(json::Node {
                mesh: Some(ball),
                translation: Some(c.point.map(|v| v as f32)),
                ..named(format!("{top}/contact_{}", i + 1))
            }));
            let len = 0.2 * scene.size;
            let start = [0, 1, 2].map(|a| (c.point[a] - len * c.normal[a]) as f32);
            let base = normals.vertex_count() as u32;
            normals.positions.extend(start);
            normals.positions.extend(c.point.map(|v| v as f32));
            normals.indices.extend([base, base + 1]);
        }
        if !g.contacts.is_empty() {
            let mesh = b.mesh(&format!("{top}/normals"), &normals, Colour::Normal, true);
            children.push(b.node(json::Node {
                mesh: Some(mesh),
                ..named(format!("{top}/normals"))
            }));
        }
        let node = b.node(json::Node {
            children: Some(children),
            rotation: Some(json::scene::UnitQuaternion(Z_UP_TO_Y_UP)),
            ..named(top.clone())
        });
        scenes.push(json::Scene {
            name: Some(top),
            nodes: vec![roots[0], roots[1], node],
            extensions: None,
            extras: Default::default(),
        });
    }
    if scenes.is_empty() {
        scenes.push(json::Scene {
            name: Some("object".into()),
            nodes: roots.clone(),
            extensions: None,
            extras: Default::default(),
        });
    }
    for s in scenes {
        b.root.push(s);
    }
    b.root.scene = Some(Index::new(0));
    pad4(&mut b.bytes, 0);
    let uri = match format {
        GltfFormat::Embedded => Some(format!(
            "data:application/octet-stream;base64,{}",
            base64(&b.bytes)
        )),
        GltfFormat::Binary => None,
    };
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.bytes.len()),
        name: None,
        uri,
        extensions: None,
        extras: Default::default(),
    });
    let text = b
        .root
        .to_string()
        .map_err(|e| ExportError::Internal(format!("glTF JSON: {e}")))?;
    Ok(match format {
        GltfFormat::Embedded => text.into_bytes(),
        GltfFormat::Binary => glb(text.into_bytes(), &b.bytes),
    })
}

/// Pads `bytes` with `fill` to a multiple of 4 bytes (glTF's alignment).
fn pad4(bytes: &mut Vec<u8>, fill: u8) {
    bytes.resize(bytes.len().div_ceil(4) * 4, fill);
}

/// The binary container: a 12-byte header, the JSON chunk (padded with
/// spaces) and the binary chunk (padded with zeros), each 4-byte aligned.
fn glb(mut json_bytes: Vec<u8>, bin: &[u8]) -> Vec<u8> {
    pad4(&mut json_bytes, b' ');
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

/// Standard base64 (RFC 4648, with padding).
///
/// ```
/// assert_eq!(feelgrasp::export::gltf::base64(b"glTF!"), "Z2xURiE=");
/// ```
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let n = chunk.len();
        let v = (u32::from(chunk[0]) << 16)
            | (u32::from(*chunk.get(1).unwrap_or(&0)) << 8)
            | u32::from(*chunk.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= n {
                out.push(ALPHABET[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
