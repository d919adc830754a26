//! The paper's tubular assembly (Sect. 2.1, Eq. 1 and 6): p pairs of helices
//! of opposite chirality, R_i with theta1 = 2 pi i/p (right-handed) and L_i with
//! theta2 = -2 pi i/p (left-handed), all of length L and n turns at height h0:
//! radius a = sqrt(L^2 - h0^2)/(2 pi n), rise b = h0/(2 pi n) per radian, and
//! directors d3 tangent, d2 = -e_r. R_i and L_j cross at s = k L/(2 p n) when
//! j = i + k (mod p), the same s on both rods: a pin joint sits at every interior
//! crossing; the pair ends (k = 0 and, when 2n is an integer, k = 2pn) are tied by
//! `end_link`. The end conditions (Sect. 2.5) act at both ends of every rod; the
//! e3 coordinate of the ends is prescribed (0 at the bottom, the height at the
//! top). In Case 3 the free x, y translations are removed by fixing the mean x
//! and y of the supported points (reaction zero by symmetry).

use super::error::SceneError;
use super::format::*;
use crate::geometry::curves::Curve;
use crate::structure::build::{
    build_network, JointKind as BuildJoint, JointSpec, Network, RodSpec, RotationBc, SupportSpec,
};
use crate::structure::{State, Structure};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// A support's rotation condition as the build's.
pub fn rotation_bc(r: RotationDef) -> RotationBc {
    match r {
        RotationDef::Clamped => RotationBc::Clamped,
        RotationDef::AboutD2 => RotationBc::AboutD2,
        RotationDef::Free => RotationBc::Free,
        RotationDef::TorsionLocked => RotationBc::TorsionLocked,
        RotationDef::About(v) => RotationBc::About(Vector3::from(v).normalize()),
    }
}

/// (xy fixed, rotation condition) of a boundary block.
pub fn end_conditions(b: &Boundary) -> (bool, RotationDef) {
    match b {
        Boundary::Case { case: 1 } => (true, RotationDef::Clamped),
        Boundary::Case { case: 2 } => (true, RotationDef::AboutD2),
        Boundary::Case { case: 3 } => (false, RotationDef::AboutD2),
        Boundary::Case { .. } => (true, RotationDef::Free),
        Boundary::Explicit { xy, rotation } => (*xy == TranslationName::Fixed, *rotation),
    }
}

/// The height an assembly's continuation prescribes at `lambda`: linear from
/// h0 at lambda = 0 to h1 at lambda = 1 ([`target_height`]).
pub fn height_at(h0: f64, h1: f64, lambda: f64) -> f64 {
    h0 + lambda * (h1 - h0)
}

/// Final height of the continuation.
pub fn target_height(a: &Assembly, c: &Continuation) -> f64 {
    match (c.to_height, c.to_strain) {
        (Some(h), _) => h,
        (None, Some(e)) => a.height * (1.0 + e),
        (None, None) => a.height,
    }
}

/// The rods of the assembly: names and curves (before `only`).
pub fn helices(a: &Assembly) -> Vec<(String, Curve)> {
    let p = a.pairs;
    let n = a.turns;
    let l = a.length;
    let radius = (l * l - a.height * a.height).sqrt() / (2.0 * PI * n);
    let b = a.height / (2.0 * PI * n);
    let mut out = Vec::new();
    for i in 0..p {
        let th = 2.0 * PI * i as f64 / p as f64;
        for (name, phase, chi) in [(format!("R{i}"), th, 1.0), (format!("L{i}"), -th, -1.0)] {
            out.push((
                name,
                Curve::Helix {
                    a: radius,
                    b,
                    phase,
                    chi,
                    length: l,
                    base: Vector3::zeros(),
                },
            ));
        }
    }
    out
}

/// The discrete structure of the assembly `a` of a validated `scene` (it panics without a
/// `boundary`) and its initial state: the rods kept by `only`, 2 p n m edges each
/// (m = `mesh.edges_between_joints`), pin joints at the crossings, the pair ends tied by
/// `end_link`, and at both ends of every rod the supports of `boundary`, the top ends'
/// e3 coordinate moved by lambda (h1 - h0). An ill-posed structure is reported at
/// `assembly`.
pub fn structure(scene: &Scene, a: &Assembly) -> Result<(Structure, State), SceneError> {
    let all = helices(a);
    let keep: Vec<usize> = (0..all.len())
        .filter(|&i| a.only.as_ref().is_none_or(|o| o.contains(&all[i].0)))
        .collect();
    let index_of = |name: &str| keep.iter().position(|&i| all[i].0 == name);
    let m = scene.mesh.edges_between_joints.unwrap_or(1);
    let p = a.pairs;
    let rods: Vec<RodSpec> = keep
        .iter()
        .map(|&i| {
            RodSpec::new(
                all[i].0.clone(),
                all[i].1.clone(),
                (m as f64 * 2.0 * p as f64 * a.turns).round().max(1.0) as usize,
            )
        })
        .collect();
    let ds = a.length / (2.0 * p as f64 * a.turns);
    let kmax = (a.length / ds + 1e-9).floor() as usize;
    let mut joints = Vec::new();
    for k in 0..=kmax {
        let s = k as f64 * ds;
        let end = k == 0 || (s - a.length).abs() <= 1e-9 * a.length;
        let kind = if end {
            match a.end_link {
                EndLink::Pin => Some(BuildJoint::Pin),
                EndLink::Ball => Some(BuildJoint::Ball),
                EndLink::None => None,
            }
        } else {
            Some(BuildJoint::Pin)
        };
        let Some(kind) = kind else { continue };
        for i in 0..p {
            let j = (i + k) % p;
            if let (Some(ra), Some(rb)) = (index_of(&format!("R{i}")), index_of(&format!("L{j}"))) {
                joints.push(JointSpec {
                    rods: vec![ra, rb],
                    s: vec![s, s],
                    kind,
                    axis: None,
                });
            }
        }
    }
    let (xy_fixed, rotation) = end_conditions(scene.boundary.as_ref().expect("validated"));
    let h1 = target_height(a, &scene.continuation);
    let rot = rotation_bc(rotation);
    let mut supports = Vec::new();
    for r in 0..rods.len() {
        for at_end in [false, true] {
            supports.push(SupportSpec {
                rod: r,
                at_end,
                s: None,
                fixed: [xy_fixed, xy_fixed, true],
                rotation: rot,
                moves: if at_end {
                    Vector3::new(0.0, 0.0, h1 - a.height)
                } else {
                    Vector3::zeros()
                },
                rotate: Vector3::zeros(),
                stage: 0,
            });
        }
    }
    let m = super::material::default_material(scene);
    let (material, rest) = (m.material, m.rest);
    build_network(&Network {
        rods,
        joints,
        supports,
        loads: vec![],
        material,
        rest,
        remove_free_translations: !xy_fixed,
        strain_measure: scene.mesh.strain_measure.unwrap_or_default(),
    })
    .map_err(|e| SceneError::new("assembly", e.to_string()))
}
