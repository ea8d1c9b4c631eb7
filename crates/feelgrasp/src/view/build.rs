//! Building a view from a plan, the object's mesh and the hand: the object
//! on its table, the hand's links posed by forward kinematics at each
//! grasp's joint angles and palm pose, the contacts, the taxels (coloured by
//! the pressures `feel` read, when given), the workspace clouds and the
//! elimination funnel.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Vector3};

use super::input::{palm_from_taxels, ExecutionEntry, FeelInput, PlanInput};
use super::scene::{
    matrix, Clouds, ContactView, FunnelStage, GraspKind, GraspView, HandView, LinkView, MeshData,
    Page, Scene, TableView, TaxelView,
};
use crate::export::error::{ExportError, Result};
use crate::hand::mesh::link_mesh;
use crate::hand::workspace::Workspace;
use crate::hand::HandModel;
use crate::object::Mesh;

/// How to build a view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    /// Voxel side of the workspace clouds (m); `None` leaves them out.
    pub workspace_resolution: Option<f64>,
    /// Most points of each cloud: beyond it every `k`-th voxel is kept.
    pub max_cloud_points: usize,
    /// Most planned grasps per scene (best first).
    pub max_grasps: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            workspace_resolution: Some(0.004),
            max_cloud_points: 30_000,
            max_grasps: 20,
        }
    }
}

/// What one scene is built from.
#[derive(Debug, Clone, Copy)]
pub struct SceneInput<'a> {
    /// The plan.
    pub plan: &'a PlanInput,
    /// The object's mesh (object frame), the one the plan names.
    pub mesh: &'a Mesh,
    /// What `feel` read, if anything.
    pub feel: Option<&'a FeelInput>,
    /// The scene's name [default: the object's source].
    pub name: Option<&'a str>,
}

/// The hand's links as meshes in their frames.
pub fn hand_view(hand: &HandModel) -> HandView {
    HandView {
        name: hand.name.clone(),
        links: hand
            .links
            .iter()
            .map(|l| LinkView {
                name: l.name.clone(),
                mesh: link_mesh(l).map(|m| MeshData::from_tri_mesh(&m)),
            })
            .collect(),
    }
}

/// The workspace and collision space at `resolution` (m), palm frame,
/// thinned to at most `max_points` each.
pub fn clouds(hand: &HandModel, resolution: f64, max_points: usize) -> Result<Clouds> {
    if !(resolution.is_finite() && resolution >= 0.001) {
        return Err(ExportError::bad(
            "workspace resolution",
            format!("{resolution} m: must be at least 0.001 m"),
        ));
    }
    let ws = Workspace::compute(hand, resolution)?;
    let thin = |points: Vec<Vector3<f64>>| -> (Vec<f32>, usize) {
        let n = points.len();
        let stride = n.div_ceil(max_points.max(1)).max(1);
        let flat = points
            .iter()
            .step_by(stride)
            .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
        (flat, n)
    };
    let (workspace, nw) = thin(ws.whole.centers());
    let (collision, nc) = thin(ws.collision.centers());
    Ok(Clouds {
        resolution,
        workspace,
        collision,
        counts: [nw, nc],
    })
}

/// A page of `scenes` with `hand`, its clouds computed as `opts` says.
pub fn page(title: &str, hand: &HandModel, scenes: Vec<Scene>, opts: &ViewOptions) -> Result<Page> {
    if scenes.is_empty() {
        return Err(ExportError::bad("plans", "a view needs at least one plan"));
    }
    let clouds = match opts.workspace_resolution {
        Some(r) => Some(clouds(hand, r, opts.max_cloud_points)?),
        None => None,
    };
    Ok(Page {
        title: title.to_string(),
        hand: hand_view(hand),
        clouds,
        scenes,
    })
}

/// The plan's joint names must be the hand's free joints, in order, and its
/// root link the hand's.
fn check_hand(input: &PlanInput, hand: &HandModel) -> Result<()> {
    let names: Vec<&str> = hand.free_joints().map(|j| j.name.as_str()).collect();
    let planned: Vec<&str> = input.plan.hand.joints.iter().map(String::as_str).collect();
    if names != planned {
        return Err(ExportError::bad(
            "hand.joints",
            format!("the plan's joints {planned:?} are not the hand's free joints {names:?}"),
        ));
    }
    if hand.links[0].name != input.plan.hand.root_link {
        return Err(ExportError::bad(
            "hand.root_link",
            format!(
                "{:?} is not the hand's root link {:?}",
                input.plan.hand.root_link, hand.links[0].name
            ),
        ));
    }
    Ok(())
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The links and taxels of `hand` at joints `q` with its palm at `palm`
/// (table frame); taxel pressures from `pressures` by name.
fn posed(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    pressures: Option<&BTreeMap<&str, f64>>,
) -> Result<(Vec<[f64; 16]>, Vec<TaxelView>)> {
    let links = hand.link_poses(q)?;
    let taxels = hand
        .taxels
        .iter()
        .map(|t| {
            let pose = palm * links[t.link];
            let n = t.normal.into_inner();
            TaxelView {
                name: t.name.clone(),
                position: arr((pose * Point3::from(t.position)).coords),
                normal: arr(pose.rotation * n),
                along: arr(pose.rotation * t.frame().column(0).into_owned()),
                size: t.size,
                pressure: pressures.map(|p| p.get(t.name.as_str()).copied().unwrap_or(0.0)),
            }
        })
        .collect();
    let frames = links.iter().map(|l| matrix(&(palm * l))).collect();
    Ok((frames, taxels))
}

/// The scene of one plan.
pub fn scene(input: &SceneInput, hand: &HandModel, opts: &ViewOptions) -> Result<Scene> {
    let plan = &input.plan.plan;
    check_hand(input.plan, hand)?;
    let on_table = plan.object_on_table();
    let object = MeshData::new(&input.mesh.vertices, &input.mesh.faces, &on_table);
    let (lo, hi) = object
        .bounds()
        .ok_or_else(|| ExportError::bad("object", "the mesh has no vertices"))?;
    let diagonal = (0..3)
        .map(|k| f64::from(hi[k] - lo[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let size = diagonal.clamp(0.05, 0.5);
    let table = TableView {
        center: [
            0.5 * f64::from(lo[0] + hi[0]),
            0.5 * f64::from(lo[1] + hi[1]),
        ],
        half_size: (1.5 * diagonal).max(0.15),
    };
    let mut grasps = Vec::new();
    let mut notes = Vec::new();
    for (g, extra) in plan.grasps.iter().zip(&input.plan.grasps) {
        if grasps.len() == opts.max_grasps {
            notes.push(format!(
                "{} more planned grasps not shown (the view shows the best {})",
                plan.grasps.len() - opts.max_grasps,
                opts.max_grasps
            ));
            break;
        }
        let q: Vec<f64> = plan
            .hand
            .joints
            .iter()
            .map(|j| g.joint_angles.get(j).copied().unwrap_or(0.0))
            .collect();
        let palm = on_table * g.palm_pose.isometry().unwrap_or_else(Isometry3::identity);
        let (links, taxels) = posed(hand, &q, &palm, None).map_err(|e| grasp_error(g.rank, e))?;
        let contacts: Vec<ContactView> = g
            .contacts
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let ex = extra.contacts.get(k);
                ContactView {
                    finger: c.finger.clone(),
                    spot: ex.and_then(|e| e.spot.clone()),
                    point: arr((on_table * Point3::from(c.point)).coords),
                    normal: arr(on_table.rotation * Vector3::from(c.normal).normalize()),
                    force: ex
                        .and_then(|e| e.force)
                        .map(|f| arr(on_table.rotation * Vector3::from(f))),
                }
            })
            .collect();
        let spots: Vec<String> = contacts
            .iter()
            .map(|c| format!("{} ({})", c.finger, c.spot.as_deref().unwrap_or("?")))
            .collect();
        let score = extra
            .score
            .map(|s| format!(" score {s:.3}"))
            .unwrap_or_default();
        grasps.push(GraspView {
            label: format!("#{}{score}", g.rank),
            kind: GraspKind::Planned,
            number: g.rank,
            info: format!(
                "planned grasp #{}{score}: {} contacts, {}",
                g.rank,
                contacts.len(),
                spots.join(", ")
            ),
            palm: matrix(&palm),
            links,
            contacts,
            taxels,
        });
    }
    let mut felt = Vec::new();
    let mut first_felt = None;
    if let Some(feel) = input.feel {
        for step in &feel.grasps {
            let Some(e) = &step.execution else { continue };
            felt.extend(
                e.taxels
                    .iter()
                    .filter_map(|t| t.point_object)
                    .map(|p| arr((on_table * Point3::from(p)).coords)),
            );
            match felt_grasp(step.step, e, hand, &on_table)? {
                Some(v) => {
                    first_felt.get_or_insert(grasps.len());
                    grasps.push(v);
                }
                None => notes.push(format!(
                    "felt grasp {}: not shown, its palm pose cannot be recovered from its taxels \
                     (fewer than two lit with different normals)",
                    step.step
                )),
            }
        }
    }
    let funnel = input
        .plan
        .report
        .stages
        .iter()
        .map(|s| FunnelStage {
            name: s.name.clone(),
            unit: s.unit.clone(),
            input: s.input,
            output: s.output,
            not_tried: s.not_tried,
            reason: s
                .reasons
                .first()
                .map(|r| format!("{} ({})", r.reason, r.count)),
        })
        .collect();
    Ok(Scene {
        name: input.name.unwrap_or(&plan.object.source).to_string(),
        goal: format!("{:?}", plan.goal).to_lowercase(),
        mu: plan.object.mu,
        size,
        object,
        table,
        grasps,
        default_grasp: first_felt.unwrap_or(0),
        funnel,
        empty_because: input.plan.report.empty_because.clone(),
        felt,
        notes,
    })
}

fn grasp_error(rank: usize, e: ExportError) -> ExportError {
    ExportError::bad(format!("grasps (rank {rank}).joint_angles"), e.to_string())
}

/// The hand as `feel` left it at one step, its taxels coloured by what they
/// read; `None` when the palm pose cannot be recovered.
fn felt_grasp(
    step: usize,
    e: &ExecutionEntry,
    hand: &HandModel,
    on_table: &Isometry3<f64>,
) -> Result<Option<GraspView>> {
    if e.joints.len() != hand.dof() {
        return Err(ExportError::bad(
            format!(
                "feel.json: grasps[{}].execution.joints",
                step.saturating_sub(1)
            ),
            format!(
                "{} values for a hand of {} joints",
                e.joints.len(),
                hand.dof()
            ),
        ));
    }
    let Some(palm_in_object) = palm_from_taxels(&e.taxels) else {
        return Ok(None);
    };
    let palm = on_table * palm_in_object;
    let pressures: BTreeMap<&str, f64> = e
        .taxels
        .iter()
        .map(|t| (t.name.as_str(), t.pressure))
        .collect();
    let (links, taxels) = posed(hand, &e.joints, &palm, Some(&pressures))
        .map_err(|err| ExportError::bad(format!("feel.json: step {step}"), err.to_string()))?;
    let contacts: Vec<ContactView> = e
        .taxels
        .iter()
        .filter_map(|t| {
            let (p, n) = (t.point_object?, t.normal_object?);
            let n = on_table.rotation * Vector3::from(n).normalize();
            Some(ContactView {
                finger: t.name.clone(),
                spot: Some(t.name.clone()),
                point: arr((on_table * Point3::from(p)).coords),
                normal: arr(n),
                force: Some(arr(n * t.force)),
            })
        })
        .collect();
    let lit = contacts.len();
    Ok(Some(GraspView {
        label: format!("felt {step} ({lit} taxels lit)"),
        kind: GraspKind::Felt,
        number: step,
        info: format!(
            "felt grasp {step}: the hand where feel stopped closing, {lit} of {} taxels lit",
            hand.taxels.len()
        ),
        palm: matrix(&palm),
        links,
        contacts,
        taxels,
    }))
}
