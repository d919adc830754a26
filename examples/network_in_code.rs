//! A rod and a small network built in code, without a scene file, solved by
//! continuation, with forces and shapes read from the converged states:
//! `cargo run --release --example network_in_code`.
//!
//! 1. A cantilever (B1 = B2 = 1, length 1, clamped at s = 0) under a small dead
//!    tip load P = 1e-3: the tip deflection against beam theory, P L^3/(3 B1).
//! 2. Two crossing rods pinned at their midpoints, all four ends clamped, one
//!    end of each moved in by 0.02: the reactions at the supports, the joint's
//!    force and moment on each rod, and the apex height.

use nalgebra::Vector3;
use rodnet::continuation::{self, ContinuationOptions};
use rodnet::energy::model::Material;
use rodnet::geometry::curves::Curve;
use rodnet::scene::format::{OnSaddleDef, SolverDef};
use rodnet::structure::build::{
    build_network, JointKind, JointSpec, LoadSpec, Network, Rest, RodPoint, RodSpec, RotationBc,
    SupportSpec,
};
use rodnet::System;

fn straight(name: &str, from: [f64; 3], to: [f64; 3], n_edges: usize) -> RodSpec {
    RodSpec::new(
        name,
        Curve::Straight {
            from: Vector3::from(from),
            to: Vector3::from(to),
        },
        n_edges,
    )
}

fn clamp(rod: usize, at_end: bool, moves: [f64; 3]) -> SupportSpec {
    SupportSpec {
        rod,
        at_end,
        s: None,
        fixed: [true; 3],
        rotation: RotationBc::Clamped,
        moves: Vector3::from(moves),
        rotate: Vector3::zeros(),
        stage: 0,
    }
}

/// The scene format's solver defaults, leaving saddles for a stable state.
fn options(steps: usize) -> ContinuationOptions {
    let leave = SolverDef {
        on_saddle: OnSaddleDef::Leave,
        ..Default::default()
    };
    rodnet::driver::solver_options(&leave, steps)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let material = Material::Kirchhoff {
        b1: 1.0,
        b2: 1.0,
        b3: 0.77,
    };

    // 1. the cantilever
    let p = 1e-3;
    let net = Network {
        rods: vec![straight("A", [0.0; 3], [1.0, 0.0, 0.0], 64)],
        joints: vec![],
        supports: vec![clamp(0, false, [0.0; 3])],
        loads: vec![LoadSpec {
            rod: 0,
            at: RodPoint::End,
            force: Vector3::new(0.0, 0.0, -p),
            moment: Vector3::zeros(),
            stage: 0,
        }],
        material: material.clone(),
        rest: Rest::Straight,
        remove_free_translations: false,
        strain_measure: Default::default(),
    };
    let (s, st) = build_network(&net)?;
    let mut sys = System::new(&s);
    let out = continuation::run(&mut sys, st, &options(2), |_, _, _| true);
    if let Some(f) = &out.failure {
        return Err(f.to_string().into());
    }
    let tip = out.state.x[*s.rods[0].points.last().unwrap()];
    let beam = p / 3.0;
    println!(
        "cantilever: tip deflection {:.6e}, beam theory P L^3/(3 B1) = {beam:.6e} (relative {:.1e})",
        -tip.z,
        (-tip.z - beam).abs() / beam
    );

    // 2. two crossing rods, pinned at their midpoints
    let net = Network {
        rods: vec![
            straight("X", [-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], 32),
            straight("Y", [0.0, -0.5, 0.0], [0.0, 0.5, 0.0], 32),
        ],
        joints: vec![JointSpec {
            rods: vec![0, 1],
            s: vec![0.5, 0.5],
            kind: JointKind::Pin,
            axis: None,
        }],
        supports: vec![
            clamp(0, false, [0.0; 3]),
            clamp(0, true, [-0.02, 0.0, 0.0]),
            clamp(1, false, [0.0; 3]),
            clamp(1, true, [0.0, -0.02, 0.0]),
        ],
        loads: vec![],
        material,
        rest: Rest::Straight,
        remove_free_translations: false,
        strain_measure: Default::default(),
    };
    let (s, st) = build_network(&net)?;
    let mut sys = System::new(&s);
    let out = continuation::run(&mut sys, st, &options(4), |st, rec, _| {
        println!(
            "  lambda {:.2}: energy {:.6e}, negative eigenvalues {}",
            st.lambda, rec.energy, rec.negative_eigenvalues
        );
        true
    });
    if let Some(f) = &out.failure {
        return Err(f.to_string().into());
    }
    let last = out.steps.last().expect("a step");
    let apex = out.state.x[s.joints[0].point];
    println!("crossing rods: apex at z = {:+.6}", apex.z);
    for r in &last.reactions {
        println!(
            "  support {} {}: force {:?}, moment {:?}",
            r.rod, r.end, r.force, r.moment
        );
    }
    for (j, sides) in s.joints.iter().zip(&last.joint_reactions) {
        for (k, fm) in sides.iter().enumerate() {
            println!(
                "  joint on {}: force {:?}, moment {:?}",
                s.rods[j.rods[k]].name,
                &fm[0..3],
                &fm[3..6]
            );
        }
    }
    Ok(())
}
