//! From a checked scene to the discrete structure and its initial state.

use super::error::SceneError;
use super::format::*;
use crate::geometry::curves::Curve;
use crate::loads::distributed::EdgeLoad;
use crate::structure::build::{
    build_network, JointKind as BuildJoint, JointSpec, LoadSpec, Network, RodPoint, RodSpec,
    SupportSpec,
};
use crate::structure::{State, Structure};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// A distributed load to add: (rod, load per length, interval of arc length
/// (None: the whole rod), stage).
type Distributed = (usize, Vector3<f64>, Option<(f64, f64)>, usize);

/// The centre line of an explicit rod.
pub fn curve(r: &RodDef) -> Curve {
    match &r.shape {
        Shape::Helix(h) => {
            let b = h.pitch / (2.0 * PI);
            let c = (h.radius * h.radius + b * b).sqrt();
            Curve::Helix {
                a: h.radius,
                b,
                phase: h.phase,
                chi: if h.handedness == Handedness::Right {
                    1.0
                } else {
                    -1.0
                },
                length: 2.0 * PI * h.turns * c,
                base: h.base.as_ref().map(v3).unwrap_or_else(Vector3::zeros),
            }
        }
        Shape::Straight(s) => Curve::Straight {
            from: v3(&s.from),
            to: v3(&s.to),
        },
        Shape::Polyline(p) => {
            let mut points: Vec<Vector3<f64>> = p.iter().map(v3).collect();
            if r.closed {
                points.push(points[0]);
            }
            Curve::Polyline {
                points,
                d2: r.d2.as_ref().map(|d| d.iter().map(v3).collect()),
            }
        }
        Shape::Circle(c) => arc(c.center, c.radius, c.normal, c.start, 2.0 * PI),
        Shape::Arc(a) => arc(a.center, a.radius, a.normal, a.start, a.angle),
    }
}

/// A circular arc: its unit normal, and its start direction made normal to it (default
/// e1, or e2 when the normal is along e1).
fn arc(
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    start: Option<[f64; 3]>,
    angle: f64,
) -> Curve {
    let n = v3(&normal).normalize();
    let u = start.as_ref().map(v3).unwrap_or_else(|| {
        if n.x.abs() > 0.9 {
            Vector3::y()
        } else {
            Vector3::x()
        }
    });
    Curve::Arc {
        center: v3(&center),
        radius,
        normal: n,
        start: (u - n * n.dot(&u)).normalize(),
        angle,
    }
}

/// Build the structure of a scene.
pub fn structure(scene: &Scene) -> Result<(Structure, State), SceneError> {
    let (s, st) = structure_unchecked(scene)?;
    check_mesh_resolution(&s, &st)?;
    Ok((s, st))
}

/// Largest relative rotation of consecutive frames in the initial state (rad)
/// that a mesh may have: the strain measure (the rotation vector of the relative
/// rotation) needs it below pi, and a cell turning by more than about 2.5 rad
/// does not resolve the curve anyway.
pub const MAX_CELL_ROTATION: f64 = 2.5;

fn check_mesh_resolution(s: &Structure, st: &State) -> Result<(), SceneError> {
    for (i, x) in s.stencils.iter().enumerate() {
        let k = st.strains(s, i);
        let angle = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]).sqrt() * x.length;
        if angle.is_nan() || angle > MAX_CELL_ROTATION {
            return Err(SceneError::new(
                "mesh",
                format!(
                    "too coarse for rod {}: consecutive frames at s = {:.4} turn by {angle:.2} rad (at most {MAX_CELL_ROTATION}); use more edges",
                    s.rods[x.rod].name, x.s
                ),
            ));
        }
    }
    Ok(())
}

fn structure_unchecked(scene: &Scene) -> Result<(Structure, State), SceneError> {
    if let Some(a) = &scene.assembly {
        return super::assembly::structure(scene, a);
    }
    let Some(rods) = &scene.rods else {
        return Err(SceneError::new(
            "",
            "give exactly one of `assembly` and `rods`",
        ));
    };
    let index = |name: &str| rods.iter().position(|r| r.name == name).expect("validated");
    let n_edges = scene.mesh.edges.unwrap_or(1);
    let specs: Vec<RodSpec> = rods
        .iter()
        .map(|r| {
            let m = super::material::rod_material(scene, r);
            // the ends of the rod's distributed loads' intervals are nodes
            let nodes_at = scene
                .loads
                .iter()
                .filter(|l| l.distributed.is_some() && l.rod.as_deref() == Some(&r.name))
                .flat_map(|l| [l.from, l.to])
                .flatten()
                .collect();
            RodSpec {
                material: Some(m.material),
                rest: Some(m.rest),
                nodes_at,
                max_edge_length: scene.mesh.edge_length,
                closed: r.closed,
                twist: r.twist.map_or((0.0, 0), |t| t.parts()),
                ..RodSpec::new(r.name.clone(), curve(r), n_edges)
            }
        })
        .collect();
    let supports: Vec<SupportSpec> = scene
        .supports
        .iter()
        .map(|sp| SupportSpec {
            rod: index(&sp.rod),
            at_end: sp.end == Some(End::End),
            s: sp.s,
            fixed: sp.translation.fixed(),
            rotation: super::assembly::rotation_bc(sp.rotation),
            moves: sp.moves.as_ref().map(v3).unwrap_or_else(Vector3::zeros),
            rotate: sp.rotate.as_ref().map(v3).unwrap_or_else(Vector3::zeros),
            stage: sp.stage,
        })
        .collect();
    check_end_distances(&specs, &supports)?;
    let loads: Vec<LoadSpec> = scene
        .loads
        .iter()
        .filter_map(|l| {
            if l.force.is_none() && l.moment.is_none() {
                return None;
            }
            Some(LoadSpec {
                rod: index(l.rod.as_ref()?),
                at: match (l.end, l.s) {
                    (Some(End::End), _) => RodPoint::End,
                    (Some(End::Start), _) => RodPoint::Start,
                    (None, s) => RodPoint::At(s?),
                },
                force: l.force.as_ref().map(v3).unwrap_or_else(Vector3::zeros),
                moment: l.moment.as_ref().map(v3).unwrap_or_else(Vector3::zeros),
                stage: l.stage,
            })
        })
        .collect();
    let mut distributed: Vec<Distributed> = scene
        .loads
        .iter()
        .filter_map(|l| {
            let r = index(l.rod.as_ref()?);
            let q = v3(l.distributed.as_ref()?);
            let interval = (l.from.is_some() || l.to.is_some()).then(|| {
                (
                    l.from.unwrap_or(0.0),
                    l.to.unwrap_or_else(|| specs[r].curve.length()),
                )
            });
            Some((r, q, interval, l.stage))
        })
        .collect();
    // gravity: (mass per length) g on every rod with a mass
    for l in scene.loads.iter().filter(|l| l.gravity.is_some()) {
        let g = v3(l.gravity.as_ref().expect("filtered"));
        for (r, rod) in rods.iter().enumerate() {
            if let Some(m) = super::material::rod_material(scene, rod).mass_per_length {
                distributed.push((r, g * m, None, l.stage));
            }
        }
    }
    let joints: Vec<JointSpec> = scene
        .joints
        .iter()
        .map(|j| JointSpec {
            rods: j.rods.iter().map(|r| index(r)).collect(),
            s: j.s.clone(),
            kind: match j.kind {
                JointKind::Pin => BuildJoint::Pin,
                JointKind::Ball => BuildJoint::Ball,
                JointKind::Weld => BuildJoint::Weld,
            },
            axis: j.axis.as_ref().map(v3),
        })
        .collect();
    let default = super::material::default_material(scene);
    let (material, rest) = (default.material, default.rest);
    let at = if joints.is_empty() {
        "supports"
    } else {
        "joints"
    };
    let (mut s, st) = build_network(&Network {
        rods: specs,
        joints,
        supports,
        loads,
        material,
        rest,
        remove_free_translations: false,
        strain_measure: scene.mesh.strain_measure.unwrap_or_default(),
    })
    .map_err(|e| SceneError::new(at, e.to_string()))?;
    for (r, q, interval, stage) in distributed {
        s.stages = s.stages.max(stage + 1);
        for term in EdgeLoad::on_rod(&s, &st, r, q, interval, stage) {
            s.add_term(std::sync::Arc::new(term));
        }
    }
    Ok((s, st))
}

/// A rod whose two ends are both fixed in some components cannot have them
/// farther apart (in those components) than its length; at exactly its length
/// the rod is straight between them and the inextensibility constraints are
/// redundant with the supports (a singular system), so that is rejected too.
fn check_end_distances(rods: &[RodSpec], sup: &[SupportSpec]) -> Result<(), SceneError> {
    for (r, spec) in rods.iter().enumerate() {
        let len = spec.curve.length();
        // the rod's supports and their arc lengths
        let on: Vec<(usize, f64)> = sup
            .iter()
            .enumerate()
            .filter(|(_, s)| s.rod == r)
            .map(|(i, s)| (i, s.s.unwrap_or(if s.at_end { len } else { 0.0 })))
            .collect();
        for (x, &(i0, s0)) in on.iter().enumerate() {
            for &(i1, s1) in &on[x + 1..] {
                let (a, b) = (&sup[i0], &sup[i1]);
                let common: Vec<usize> = (0..3).filter(|&k| a.fixed[k] && b.fixed[k]).collect();
                if common.is_empty() {
                    continue;
                }
                let piece = (s1 - s0).abs();
                let ends = spec.curve.sample(&[s0, s1]);
                let (p0, p1) = (ends[0], *ends.last().unwrap());
                let dist = |lambda: f64| {
                    let d = (p1 + b.moves * lambda) - (p0 + a.moves * lambda);
                    common.iter().map(|&k| d[k] * d[k]).sum::<f64>().sqrt()
                };
                let d1 = dist(1.0);
                let mover = if b.moves.norm() > 0.0 { i1 } else { i0 };
                let between = if a.s.is_none() && b.s.is_none() {
                    "fixed ends".to_string()
                } else {
                    format!("its supports at s = {s0} and s = {s1}")
                };
                if d1 > piece * (1.0 + 1e-9) {
                    return Err(SceneError::new(
                        format!("supports[{mover}].move"),
                        format!(
                            "the final distance between rod {:?}'s {between}, {d1}, exceeds the length between them {piece}",
                            spec.name
                        ),
                    ));
                }
                if d1 >= piece * (1.0 - 1e-9) {
                    return Err(SceneError::new(
                        format!("supports[{mover}]"),
                        format!(
                            "rod {:?} would be straight between {between} at distance equal to its length {piece}: the supports and the inextensibility are redundant; leave the translation along the rod free at one of them",
                            spec.name
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
