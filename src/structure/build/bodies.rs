//! Phase 4 of building a structure: the rigid bodies. A joint puts a body at
//! its point with the first rod's frame (a ball: a second body for the second
//! rod); the second rod attaches through the pin angle about the body's d2
//! (pin), rigidly (weld) or to its own body (ball), at its initial relative
//! rotation. A supported node whose rotation is constrained (clamped,
//! about_d2, a hinge about a world axis) gets a body with the curve's exact
//! frame there (a hinge's body: d2 along the axis), or constrains the joint's
//! body already there; so does a dead couple inside a rod (a body with free
//! rotations).

use super::nodes::Mesh;
use super::{BuildError, JointKind, Network, RodPoint, RotationBc};
use crate::structure::{Body, FrameSource, JointInfo, SupportInfo};
use nalgebra::{Matrix3, Vector3};

/// The bodies and where the rods meet them.
pub(super) struct Bodies {
    pub bodies: Vec<Body>,
    /// Initial frame of each body.
    pub frames: Vec<Matrix3<f64>>,
    /// Per rod, per node: the body side the rod meets there.
    pub attach_at: Vec<Vec<Option<FrameSource>>>,
    pub joints: Vec<JointInfo>,
}

/// The supports' prescribed coordinates and their reaction records.
pub(super) struct Supports {
    /// Per full position DOF: its prescribed displacement at the end of its ramp and the
    /// stage that ramps it, if fixed.
    pub prescribed_mask: Vec<Option<(f64, usize)>>,
    pub info: Vec<SupportInfo>,
    /// The torsion-locked ends (`RotationBc::TorsionLocked`): the end edge keeps
    /// its initial reference frame, and a half cell of twist joins it to the
    /// end node's frame, whose twist is held (`structure::twist_lock`).
    pub twist_locked: Vec<TwistLockSpec>,
}

/// A torsion-locked rod end: its end edge and its rod.
#[derive(Clone, Debug)]
pub(super) struct TwistLockSpec {
    pub end_edge: usize,
    pub rod: usize,
    /// The rod's last end (else its first).
    pub at_end: bool,
}

/// Phase 4a: the joints' bodies. A pin's body has its d2 along the pin's
/// axis: the first member's frame when its d2 lies along the axis (then the
/// first member is attached with the identity), else the axis frame of
/// [`hinge_frame`]; each later member turns about it by a pin angle of its
/// own (the second member's is the body's fourth variable, the others' those
/// of bodies that hold only a pin angle). A weld's body has the first
/// member's frame; a ball gives every member a body of its own.
pub(super) fn joint_bodies(net: &Network, mesh: &Mesh) -> Result<Bodies, BuildError> {
    let out_rods = &mesh.rods;
    let node_frame = |r: usize, k: usize| mesh.node_frame(&net.rods, r, k);
    let mut bodies: Vec<Body> = Vec::new();
    let mut body_frames: Vec<Matrix3<f64>> = Vec::new();
    let mut joint_info: Vec<JointInfo> = Vec::new();
    // per rod, per node: the body side the rod meets there
    let mut attach_at: Vec<Vec<Option<FrameSource>>> = out_rods
        .iter()
        .map(|r| vec![None; r.points.len()])
        .collect();
    let body = |point: usize| Body {
        point,
        rotation_free: [true; 3],
        pin_free: false,
        rotate: Vector3::zeros(),
        stage: 0,
    };
    for (j, nodes) in net.joints.iter().zip(&mesh.joint_nodes) {
        let frames: Vec<Matrix3<f64>> = j
            .rods
            .iter()
            .zip(nodes)
            .map(|(&r, &k)| node_frame(r, k))
            .collect();
        let point = out_rods[j.rods[0]].points[nodes[0]];
        let b = bodies.len();
        let basis = match j.kind {
            JointKind::Pin => {
                let axis = pin_axis(j.axis, &frames);
                let d2: Vector3<f64> = frames[0].column(1).into();
                if d2.dot(&axis).abs() > 1.0 - 1e-9 {
                    frames[0]
                } else {
                    hinge_frame(&frames[0], &axis)
                }
            }
            _ => frames[0],
        };
        let mut member_bodies = Vec::new();
        for (m, ((&r, &k), f)) in j.rods.iter().zip(nodes).zip(&frames).enumerate() {
            let side = match j.kind {
                JointKind::Ball => {
                    let own = bodies.len();
                    bodies.push(body(point));
                    body_frames.push(*f);
                    member_bodies.push(own);
                    FrameSource::Body {
                        body: own,
                        attach: Matrix3::identity(),
                        pinned: false,
                        pin_of: own,
                    }
                }
                kind => {
                    if m == 0 {
                        bodies.push(Body {
                            pin_free: kind == JointKind::Pin && j.rods.len() > 1,
                            ..body(point)
                        });
                        body_frames.push(basis);
                    }
                    // a pin's third and later members: a body holding only their angle
                    let pin_of = if kind == JointKind::Pin && m >= 2 {
                        bodies.push(Body {
                            rotation_free: [false; 3],
                            pin_free: true,
                            ..body(point)
                        });
                        body_frames.push(basis);
                        bodies.len() - 1
                    } else {
                        b
                    };
                    member_bodies.push(b);
                    FrameSource::Body {
                        body: b,
                        attach: if m == 0 && basis == frames[0] {
                            Matrix3::identity()
                        } else {
                            basis.transpose() * f
                        },
                        pinned: kind == JointKind::Pin && m >= 1,
                        pin_of,
                    }
                }
            };
            attach_at[r][k] = Some(side);
        }
        joint_info.push(JointInfo {
            rods: j.rods.clone(),
            s: j.s.clone(),
            point,
            bodies: member_bodies,
        });
    }
    Ok(Bodies {
        bodies,
        frames: body_frames,
        attach_at,
        joints: joint_info,
    })
}

/// A pin's axis: the given one, else the unit normal of the first two members'
/// tangents, or the first member's d2 where they are parallel.
fn pin_axis(given: Option<Vector3<f64>>, frames: &[Matrix3<f64>]) -> Vector3<f64> {
    if let Some(v) = given {
        return v.normalize();
    }
    let t = |i: usize| -> Vector3<f64> { frames[i].column(2).into() };
    let n = t(0).cross(&t(1));
    if n.norm() > 1e-6 {
        n.normalize()
    } else {
        frames[0].column(1).into()
    }
}

/// Phase 4b: the supports: prescribed coordinates, and bodies at the ends
/// whose rotation they constrain (recorded as the rods' start and end bodies).
pub(super) fn support_bodies(
    net: &Network,
    mesh: &mut Mesh,
    b: &mut Bodies,
) -> Result<Supports, BuildError> {
    let n_points = mesh.x.len();
    let Bodies {
        bodies,
        frames: body_frames,
        attach_at,
        ..
    } = b;
    let out_rods = &mesh.rods;
    let node_frame = |r: usize, k: usize| mesh.node_frame(&net.rods, r, k);
    let mut prescribed_mask = vec![None::<(f64, usize)>; 3 * n_points];
    let mut support_info: Vec<SupportInfo> = Vec::new();
    let mut end_bodies = Vec::new();
    let mut twist_locked = Vec::new();
    for (i, sp) in net.supports.iter().enumerate() {
        let what = format!("support {i}");
        let rod = &out_rods[sp.rod];
        let k_end = match sp.s {
            Some(s) => super::nodes::node_on(rod, s, &what)?,
            None if sp.at_end => rod.points.len() - 1,
            None => 0,
        };
        let point = out_rods[sp.rod].points[k_end];
        for k in 0..3 {
            if sp.fixed[k] {
                prescribed_mask[3 * point + k] = Some((sp.moves[k], sp.stage));
            }
        }
        if sp.rotation == RotationBc::TorsionLocked {
            if attach_at[sp.rod][k_end].is_some() || sp.s.is_some() {
                return Err(BuildError::IllPosed(format!(
                    "{what}: torsion_locked holds a free rod end; this node of rod {:?} is {}",
                    rod.name,
                    if sp.s.is_some() {
                        "inside the rod"
                    } else {
                        "at a joint"
                    }
                )));
            }
            let at_end = k_end != 0;
            twist_locked.push(TwistLockSpec {
                end_edge: if at_end {
                    *rod.edges.last().unwrap()
                } else {
                    rod.edges[0]
                },
                rod: sp.rod,
                at_end,
            });
        }
        let body = match &attach_at[sp.rod][k_end] {
            // a node that is also a joint: the condition acts on the joint's body
            Some(FrameSource::Body {
                body,
                pinned,
                pin_of,
                ..
            }) => {
                let (b, pin_of) = (*body, *pin_of);
                let allowed = match sp.rotation {
                    RotationBc::About(v) => {
                        let f = body_frames[b];
                        let Some(k) = (0..3).find(|&k| f.column(k).dot(&v).abs() > 1.0 - 1e-9)
                        else {
                            return Err(BuildError::IllPosed(format!(
                                "{what}: a hinge at a joint turns about one of the joint's axes (the body's d1, d2, d3 there: {:?}, {:?}, {:?}); the axis {:?} is none of them",
                                f.column(0).as_slice(),
                                f.column(1).as_slice(),
                                f.column(2).as_slice(),
                                v.as_slice()
                            )));
                        };
                        std::array::from_fn(|j| j == k)
                    }
                    r => allowed_rotations(r),
                };
                for k in 0..3 {
                    bodies[b].rotation_free[k] &= allowed[k];
                }
                if sp.rotation == RotationBc::Clamped && *pinned {
                    bodies[pin_of].pin_free = false;
                }
                if sp.rotate.norm() > 0.0 {
                    bodies[b].rotate = sp.rotate;
                    bodies[b].stage = sp.stage;
                }
                Some(b)
            }
            _ if !matches!(sp.rotation, RotationBc::Free | RotationBc::TorsionLocked) => {
                let b = bodies.len();
                let f = node_frame(sp.rod, k_end);
                // a hinge's body has its d2 along the axis; the rod keeps its frame
                let basis = match sp.rotation {
                    RotationBc::About(v) => hinge_frame(&f, &v),
                    _ => f,
                };
                bodies.push(Body {
                    point,
                    rotation_free: allowed_rotations(sp.rotation),
                    pin_free: false,
                    rotate: sp.rotate,
                    stage: sp.stage,
                });
                body_frames.push(basis);
                attach_at[sp.rod][k_end] = Some(FrameSource::Body {
                    body: b,
                    attach: basis.transpose() * f,
                    pinned: false,
                    pin_of: b,
                });
                Some(b)
            }
            _ => None,
        };
        if let (Some(b), None) = (body, sp.s) {
            end_bodies.push((sp.rod, sp.at_end, b));
        }
        // one reaction per point: a linked end shared by two rods reports once
        if !support_info.iter().any(|i| i.point == point) {
            support_info.push(SupportInfo {
                rod: sp.rod,
                at_end: sp.at_end,
                s: sp.s,
                point,
                body,
                moves: sp.moves,
            });
        }
    }

    for (r, at_end, b) in end_bodies {
        if at_end {
            mesh.rods[r].end_body = Some(b);
        } else {
            mesh.rods[r].start_body = Some(b);
        }
    }
    Ok(Supports {
        prescribed_mask,
        info: support_info,
        twist_locked,
    })
}

/// Which rotation components (about the body's own axes) a condition leaves free: none
/// (clamped), the second (about_d2, and a hinge, whose body has its d2 along the axis), all.
fn allowed_rotations(r: RotationBc) -> [bool; 3] {
    match r {
        RotationBc::Clamped => [false; 3],
        RotationBc::AboutD2 | RotationBc::About(_) => [false, true, false],
        RotationBc::Free | RotationBc::TorsionLocked => [true; 3],
    }
}

/// A hinge body's frame at a node of frame f: d2 along the unit axis v, d3 the rod's
/// tangent made normal to v (or its d1, if the tangent lies along v), d1 = d2 x d3.
fn hinge_frame(f: &Matrix3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
    let t: Vector3<f64> = f.column(2).into();
    let u = if t.cross(v).norm() > 1e-6 {
        t
    } else {
        f.column(0).into()
    };
    let d3 = (u - v * v.dot(&u)).normalize();
    Matrix3::from_columns(&[v.cross(&d3), *v, d3])
}

/// A dead couple's frame, with the couple (world axes) and its stage.
pub(super) type CoupleAt = (FrameSource, (Vector3<f64>, usize));

/// Phase 4c: the frame each dead couple acts on (with the couple and its stage): the rod's side of the body at
/// its node (a joint or a support with a rotation condition), else at a free
/// end the end edge's material frame, else (inside the rod) a new body with
/// free rotations, which splits the rod there into two half-cells.
pub(super) fn couple_frames(
    net: &Network,
    mesh: &Mesh,
    b: &mut Bodies,
) -> Result<Vec<CoupleAt>, BuildError> {
    let mut out = Vec::new();
    for (i, l) in net.loads.iter().enumerate() {
        if l.moment == Vector3::zeros() {
            continue;
        }
        let rod = &mesh.rods[l.rod];
        let k = super::nodes::node_of(rod, l.at, &format!("load {i}"))?;
        let frame = match (&b.attach_at[l.rod][k], l.at) {
            (Some(side), _) => side.clone(),
            (None, RodPoint::Start) => FrameSource::Edge(rod.edges[0]),
            (None, RodPoint::End) => FrameSource::Edge(*rod.edges.last().unwrap()),
            (None, RodPoint::At(_)) => {
                let body = b.bodies.len();
                b.bodies.push(Body {
                    point: rod.points[k],
                    rotation_free: [true; 3],
                    pin_free: false,
                    rotate: Vector3::zeros(),
                    stage: 0,
                });
                b.frames.push(mesh.node_frame(&net.rods, l.rod, k));
                let side = FrameSource::Body {
                    body,
                    attach: Matrix3::identity(),
                    pinned: false,
                    pin_of: body,
                };
                b.attach_at[l.rod][k] = Some(side.clone());
                side
            }
        };
        out.push((frame, (l.moment, l.stage)));
    }
    Ok(out)
}
