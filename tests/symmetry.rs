//! The symmetry cell (`structure::symmetry`): which structures have a quarter or
//! half turn about e3, and that solving on the cell gives the whole structure's
//! equilibria, stability and reactions, and falls back to the whole structure
//! from a state that is not symmetric.

mod common;
use common::solve;

fn assembly(pairs: usize, case: u32, m: usize, extra: &str, solver: &str) -> String {
    format!(
        r#"{{"assembly": {{"pairs": {pairs}, "turns": 1.0, "length": 1.0, "height": 0.64{extra}}},
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}},
  "boundary": {{"case": {case}}}, "mesh": {{"edges_between_joints": {m}}},
  "continuation": {{"to_strain": -0.5, "steps": 10}}, "solver": {{{solver}}}}}"#
    )
}

fn structure(text: &str) -> rodnet::structure::Structure {
    let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
    rodnet::driver::problem(&scene).unwrap().structure
}

#[test]
fn assemblies_have_the_turns_of_their_pairs() {
    // (pairs, only, order of the detected turn or none)
    for (pairs, only, order) in [
        (4, "", Some(4)),
        (8, "", Some(4)),
        (6, "", Some(2)),
        (2, "", Some(2)),
        (3, "", None),
        (4, r#", "only": ["R0", "L0", "R1", "L1"]"#, None),
        (4, r#", "only": ["R0", "L0", "R2", "L2"]"#, Some(2)),
    ] {
        let s = structure(&assembly(pairs, 1, 2, only, ""));
        let found = s.symmetry.as_ref().map(|c| c.symmetry.order);
        assert_eq!(found, order, "{pairs} pairs{only}");
        if let Some(c) = &s.symmetry {
            let k = c.symmetry.order;
            assert_eq!(k * c.cell.dofs.n_unknowns(), s.dofs.n_unknowns());
            assert_eq!(k * c.cell.stencils.len(), s.stencils.len());
        }
    }
    // a fine mesh (1.3e5 unknowns at m = 512): the rest strains carry the
    // positions' round-off times 1/h^2 (2e-9 / L here) and are made exactly symmetric
    let s = structure(&assembly(4, 1, 512, "", ""));
    let c = s.symmetry.as_ref().expect("the quarter turn at m = 512");
    for (i, st) in s.stencils.iter().enumerate() {
        let rep = &s.stencils[c.stencil_orbit[i].0];
        assert_eq!(st.rest, rep.rest);
    }
    // Case 3: the two centring constraints (mean x and y of the supports) hold
    // on every symmetric state and are left out of the cell
    let s = structure(&assembly(4, 3, 2, "", ""));
    let c = s.symmetry.as_ref().unwrap();
    assert_eq!(4 * c.cell.constraints.len() + 2, s.constraints.len());
    // a rotation that is not a symmetry of the initial state: no cell
    let twisted = structure(
        r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [1, 0, 0], "to": [1, 0, 1]}}},
                     {"name": "B", "shape": {"straight": {"from": [-1, 0, 0], "to": [-1, 0, 1.1]}}}],
            "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
                         {"rod": "B", "end": "start", "translation": "fixed", "rotation": "clamped"}],
            "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
            "mesh": {"edges": 4}, "continuation": {"steps": 1}}"#,
    );
    assert!(twisted.symmetry.is_none());
    // prescribed end rotations are world vectors: the half turn maps (a, b, c) on
    // one helix to (-a, -b, c) on the other
    let text = |ra: &str, rb: &str, solver: &str| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"helix": {{"radius": 0.1, "pitch": 0.3, "turns": 1, "phase": 0}}}}}},
                     {{"name": "B", "shape": {{"helix": {{"radius": 0.1, "pitch": 0.3, "turns": 1, "phase": 3.141592653589793}}}}}}],
            "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
                         {{"rod": "B", "end": "start", "translation": "fixed", "rotation": "clamped"}},
                         {{"rod": "A", "end": "end", "translation": ["x", "y"], "rotation": "clamped", "rotate": {ra}}},
                         {{"rod": "B", "end": "end", "translation": ["x", "y"], "rotation": "clamped", "rotate": {rb}}}],
            "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
            "mesh": {{"edges": 8}}, "continuation": {{"steps": 2}}, "solver": {{{solver}}}}}"#
        )
    };
    let turned = |ra: &str, rb: &str| {
        structure(&text(ra, rb, ""))
            .symmetry
            .map(|c| c.symmetry.order)
    };
    assert_eq!(turned("[0.1, 0.2, 0.3]", "[-0.1, -0.2, 0.3]"), Some(2));
    assert_eq!(turned("[0.1, 0.2, 0.3]", "[0.1, 0.2, 0.3]"), None);
    // and the cell follows the turned prescribed rotations like the whole structure
    let (a, b) = ("[0.1, 0.2, 0.3]", "[-0.1, -0.2, 0.3]");
    let cell = solve(&text(a, b, ""));
    let full = solve(&text(a, b, r#""symmetry": "ignore""#));
    assert_eq!(cell.status, "complete");
    assert_eq!(full.status, "complete");
    for (x, y) in cell.steps.iter().zip(&full.steps) {
        assert!(
            (x.energy - y.energy).abs() <= 1e-9 * y.energy.abs(),
            "{} vs {}",
            x.energy,
            y.energy
        );
        assert_eq!(x.negative_eigenvalues, y.negative_eigenvalues);
    }
}

/// Cases 1-4 on the cell and on the whole structure: the same equilibria (both
/// converge to a scaled residual of about 1e-10, which moves the force by far less
/// than 1e-9 of itself), the same inertia at every step, and the whole
/// structure's factorization only for the inertia.
#[test]
fn the_cell_gives_the_whole_structures_equilibria() {
    for case in 1..=4 {
        let cell = solve(&assembly(4, case, 2, "", ""));
        let full = solve(&assembly(4, case, 2, "", r#""symmetry": "ignore""#));
        assert_eq!(cell.status, "complete");
        assert_eq!(full.status, "complete");
        assert_eq!(cell.steps.len(), full.steps.len());
        for (a, b) in cell.steps.iter().zip(&full.steps) {
            let (fa, fb) = (a.force.unwrap(), b.force.unwrap());
            assert!(
                (fa - fb).abs() <= 1e-9 * fb.abs(),
                "case {case}: {fa} vs {fb}"
            );
            assert!((a.energy - b.energy).abs() <= 1e-9 * b.energy.abs());
            assert_eq!(a.negative_eigenvalues, b.negative_eigenvalues);
            assert_eq!(a.zero_eigenvalues, b.zero_eigenvalues);
            // the full residual at the cell's state: at round-off like the full solve's
            assert!(a.residual <= 1e-9, "case {case}: residual {:e}", a.residual);
            for (ra, rb) in a.reactions.iter().zip(&b.reactions) {
                for k in 0..3 {
                    assert!((ra.force[k] - rb.force[k]).abs() <= 1e-8 * fb.abs());
                }
            }
        }
        eprintln!(
            "case {case}: factorizations {} with the cell, {} without",
            cell.statistics.numeric_factorizations, full.statistics.numeric_factorizations
        );
    }
}

/// From a state that is not symmetric, Newton solves the whole structure (the
/// cell would keep the asymmetry as a residual) and converges.
#[test]
fn an_asymmetric_state_is_solved_whole() {
    let text = assembly(4, 1, 2, "", "");
    let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let s = &pb.structure;
    let sc = s.symmetry.as_deref().unwrap();
    let mut st = pb.state.clone();
    st.set_lambda(s, 0.1);
    // one interior point of R0 moved sideways by 1e-4 L
    let p = s.rods[0].points[3];
    st.x[p][0] += 1e-4;
    assert!(!sc.symmetry.holds_at(s, &st));
    let opts = rodnet::driver::options(&scene);
    let mut sys = rodnet::evaluation::System::new(s);
    let (out, rep) = sys.solve(st, &opts.newton, rodnet::solver::newton::Mode::Equilibrium);
    assert!(rep.converged, "{:?}", rep.failure);
    assert_eq!(sys.cell.as_ref().unwrap().fact.numeric_count, 0);
    let ev = sys.evaluate(&out, rodnet::evaluation::Derivatives::Gradient);
    let r = sys.residual(&ev, &out.multipliers);
    // converged at the tolerance, or stopped at the round-off floor (the stopping rule)
    let rmax = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        rmax <= opts.newton.tolerance.max(rep.floor),
        "{rmax:e}, floor {:e}",
        rep.floor
    );
    // and it returns to the symmetric equilibrium
    assert!(sc.symmetry.holds_at(s, &out));
}

/// The whole structure's evaluation expanded from the cell's (`system::symmetric`)
/// is the direct one at a symmetric state, to round-off: energy, gradient on
/// every DOF (prescribed ones too: they give the reactions), the stencils' local
/// gradients (the rods' own gradients) and Hessians.
#[test]
fn the_expanded_evaluation_is_the_whole_structures() {
    use rodnet::evaluation::{evaluate, Derivatives, Layout, Pools};
    for case in [1, 3] {
        let text = assembly(4, case, 2, "", "");
        let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
        let pb = rodnet::driver::problem(&scene).unwrap();
        let s = &pb.structure;
        let sc = s.symmetry.as_deref().unwrap();
        let mut st = pb.state.clone();
        st.set_lambda(s, 0.4);
        let pools = Pools::default();
        let layout = Layout::new(s);
        let full = evaluate(s, &layout, &st, Derivatives::Hessian, &pools);
        let cst = sc.to_cell(st.clone());
        let cell = evaluate(
            &sc.cell,
            &Layout::new(&sc.cell),
            &cst,
            Derivatives::Hessian,
            &pools,
        );
        let ex = rodnet::evaluation::symmetric::expand(s, &layout, sc, &cell, &st, &pools);
        assert!((ex.energy - full.energy).abs() <= 1e-12 * full.energy.abs());
        let gmax = full.grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (i, (a, b)) in ex.grad.iter().zip(full.grad.iter()).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * gmax,
                "case {case}, DOF {i}: {a} vs {b}"
            );
        }
        for (i, (a, b)) in ex.hessians.iter().zip(full.hessians.iter()).enumerate() {
            let hmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..64 {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-12 * hmax,
                    "case {case}, stencil {i}"
                );
            }
        }
        for (i, (a, b)) in ex
            .stencil_grads
            .iter()
            .zip(full.stencil_grads.iter())
            .enumerate()
        {
            let m = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..8 {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-12 * m.max(gmax * 1e-3),
                    "case {case}, stencil {i}"
                );
            }
        }
        assert_eq!(ex.constraints.len(), full.constraints.len());
    }
}
