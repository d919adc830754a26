//! A constraint defined outside rodnet (`structure::constraints::ConstraintTerm`,
//! `Structure::add_constraint`): a propped cantilever whose prop is a plug-in.

use nalgebra::Vector3;
use rodnet::continuation;
use rodnet::energy::model::Material;
use rodnet::geometry::curves::Curve;
use rodnet::loads::distributed::EdgeLoad;
use rodnet::structure::build::{build_network, Network, Rest, RodSpec, RotationBc, SupportSpec};
use rodnet::structure::constraints::ConstraintTerm;
use rodnet::System;
use std::sync::Arc;

/// c = z of one point: the point rolls on the plane z = 0.
#[derive(Debug)]
struct OnPlane {
    dof: [usize; 1],
}

impl ConstraintTerm for OnPlane {
    fn dofs(&self) -> &[usize] {
        &self.dof
    }
    fn evaluate(&self, q: &[f64], grad: &mut [f64], _hess: Option<&mut [f64]>) -> f64 {
        grad[0] = 1.0;
        q[0]
    }
}

/// The prop's reaction (its multiplier) of a cantilever (length 1, clamped at
/// s = 0, B1 = 1) under a uniform load q along -e3, its tip held on z = 0 by the
/// plug-in constraint, and the tip's slope.
fn propped(q: f64, edges: usize) -> (f64, f64) {
    let net = Network {
        rods: vec![RodSpec::new(
            "A",
            Curve::Straight {
                from: Vector3::zeros(),
                to: Vector3::new(1.0, 0.0, 0.0),
            },
            edges,
        )],
        joints: vec![],
        supports: vec![SupportSpec {
            rod: 0,
            at_end: false,
            s: None,
            fixed: [true; 3],
            rotation: RotationBc::Clamped,
            moves: Vector3::zeros(),
            rotate: Vector3::zeros(),
            stage: 0,
        }],
        loads: vec![],
        material: Material::Kirchhoff {
            b1: 1.0,
            b2: 1.0,
            b3: 0.77,
        },
        rest: Rest::Straight,
        remove_free_translations: false,
        strain_measure: Default::default(),
    };
    let (mut s, mut st) = build_network(&net).unwrap();
    for t in EdgeLoad::on_rod(&s, &st, 0, Vector3::new(0.0, 0.0, -q), None, 0) {
        s.add_term(Arc::new(t));
    }
    let tip = *s.rods[0].points.last().unwrap();
    s.add_constraint(
        Arc::new(OnPlane {
            dof: [s.dofs.pos(tip, 2)],
        }),
        &mut st,
    );
    let mut sys = System::new(&s);
    let opts = rodnet::driver::solver_options(&Default::default(), 2);
    let out = continuation::run(&mut sys, st, &opts, |_, _, _| true);
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let last = out.steps.last().unwrap();
    assert_eq!(last.negative_eigenvalues, 0);
    assert!(out.state.x[tip].z.abs() <= 1e-12, "the tip left the plane");
    // the constraint acts on the structure with -mu dc/dq (as an edge's
    // multiplier is its tension): the prop's upward reaction is -mu
    let m = -*out.state.multipliers.last().unwrap();
    let e = *s.rods[0].edges.last().unwrap();
    let ed = &s.edges[e];
    let slope = (out.state.x[ed.head].z - out.state.x[ed.tail].z) / ed.rest_length;
    (m, slope)
}

/// Beam theory for the propped cantilever under q: the prop carries 3 q L/8, and
/// the tip turns by q L^3/(48 B1). Small deflection (q L^3/B1 = 1e-3): the
/// nonlinearity is O(1e-6) relative; the discretization (lumped load, chord
/// slope of the last edge) is O(h^2), measured below.
#[test]
fn a_plugin_prop_carries_three_eighths_of_the_load() {
    let q = 1e-3;
    let (reaction, slope) = (3.0 * q / 8.0, q / 48.0);
    let errs: Vec<(f64, f64)> = [16, 32, 64]
        .iter()
        .map(|&n| {
            let (m, s) = propped(q, n);
            ((m - reaction).abs() / reaction, (s - slope).abs() / slope)
        })
        .collect();
    eprintln!("prop reaction and tip slope relative errors at 16, 32, 64 edges: {errs:?}");
    // measured 1.95e-3, 4.88e-4, 1.22e-4 (reaction) and 1.92e-3, 4.86e-4, 1.22e-4 (slope)
    assert!(errs[2].0 <= 3.7e-4 && errs[2].1 <= 3.7e-4, "{errs:?}");
    for k in 0..2 {
        let e: Vec<f64> = errs
            .iter()
            .map(|x| if k == 0 { x.0 } else { x.1 })
            .collect();
        for w in e.windows(2) {
            let p = (w[0] / w[1]).log2();
            assert!((1.8..=2.2).contains(&p), "order {p}: {e:?}");
        }
    }
}
