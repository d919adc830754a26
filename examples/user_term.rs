//! An energy term defined outside the crate: a Winkler foundation (springs of
//! stiffness k per unit length pulling every node back to its initial height),
//! added to a rod built in code, under a point load.
//! `cargo run --release --example user_term`.
//!
//! The check: an infinite beam on an elastic foundation under a point load P
//! deflects by w(0) = P beta/(2 k) under the load, beta = (k/(4 B))^(1/4)
//! (Hetenyi). By symmetry half of it is solved: s in [0, 1.5] with the load
//! P/2 at s = 0, where the slope is zero (rotation clamped, free to move
//! vertically and along the beam), and the far end clamped (beta * 1.5 = 10.6: its effect is
//! e^-10.6 ~ 2.5e-5 of the deflection). Measured: 1.7e-3, 4.3e-4, 1.1e-4
//! relative at 128, 256, 512 edges (order 2: the springs are lumped at the nodes).

use nalgebra::Vector3;
use rodnet::continuation;
use rodnet::energy::model::Material;
use rodnet::energy::term::{EnergyTerm, TermInput, TermKind};
use rodnet::geometry::curves::Curve;
use rodnet::structure::build::{
    build_network, LoadSpec, Network, Rest, RodPoint, RodSpec, RotationBc, SupportSpec,
};
use rodnet::System;
use std::sync::Arc;

/// E = (k w/2) (z - z0)^2 at one node, w its share of rod length.
#[derive(Debug)]
struct Spring {
    dof: [usize; 1],
    stiffness: f64,
    z0: f64,
}

impl EnergyTerm for Spring {
    fn dofs(&self) -> &[usize] {
        &self.dof
    }

    fn kind(&self) -> TermKind {
        TermKind::Elastic
    }

    fn evaluate(
        &self,
        input: &TermInput,
        grad: Option<&mut [f64]>,
        hess: Option<&mut [f64]>,
    ) -> f64 {
        let dz = input.q[0] - self.z0;
        if let Some(g) = grad {
            g[0] = self.stiffness * dz;
        }
        if let Some(h) = hess {
            h[0] = self.stiffness;
        }
        0.5 * self.stiffness * dz * dz
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (b, k, p, half) = (1.0, 1e4, 1e-1, 1.5);
    let support = |at_end: bool, fixed: [bool; 3]| SupportSpec {
        rod: 0,
        at_end,
        s: None,
        fixed,
        rotation: RotationBc::Clamped,
        moves: Vector3::zeros(),
        rotate: Vector3::zeros(),
        stage: 0,
    };
    let net = Network {
        rods: vec![RodSpec::new(
            "half-beam",
            Curve::Straight {
                from: Vector3::zeros(),
                to: Vector3::new(half, 0.0, 0.0),
            },
            512,
        )],
        joints: vec![],
        // the loaded end slides freely along and across the beam: only y is fixed there
        supports: vec![
            support(false, [false, true, false]),
            support(true, [true; 3]),
        ],
        loads: vec![LoadSpec {
            rod: 0,
            at: RodPoint::Start,
            force: Vector3::new(0.0, 0.0, -p / 2.0),
            moment: Vector3::zeros(),
            stage: 0,
        }],
        material: Material::Kirchhoff {
            b1: b,
            b2: b,
            b3: 0.77,
        },
        rest: Rest::Straight,
        remove_free_translations: false,
        strain_measure: Default::default(),
    };
    let (mut s, st) = build_network(&net)?;
    // the foundation: one spring per node, weighted by the node's share of length
    let mut share = vec![0.0; s.n_points];
    for e in &s.edges {
        share[e.tail] += 0.5 * e.rest_length;
        share[e.head] += 0.5 * e.rest_length;
    }
    for (point, w) in share.iter().enumerate() {
        let term = Spring {
            dof: [s.dofs.pos(point, 2)],
            stiffness: k * w,
            z0: st.x[point].z,
        };
        s.add_term(Arc::new(term));
    }
    let mut sys = System::new(&s);
    let opts = rodnet::driver::solver_options(&Default::default(), 1);
    let out = continuation::run(&mut sys, st, &opts, |_, _, _| true);
    if let Some(f) = &out.failure {
        return Err(f.to_string().into());
    }
    let w0 = -out.state.x[s.rods[0].points[0]].z;
    let beta = (k / (4.0 * b)).powf(0.25);
    let exact = p * beta / (2.0 * k);
    let rel = (w0 - exact).abs() / exact;
    println!("beam on a Winkler foundation: w(0) = {w0:.6e}, Hetenyi P beta/(2k) = {exact:.6e}, relative {rel:.1e}");
    if rel > 1e-3 {
        return Err(format!("w(0) off the closed form by {rel:.1e}").into());
    }
    Ok(())
}
