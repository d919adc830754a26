//! The clamped-clamped Euler elastica against its closed form
//! P L^2/B = 16 K(k)^2, Delta/L = 2 (1 - E(k)/K(k)) (K, E by the AGM).

mod common;
use common::*;
use rodnet::analytic::elastica::force_for_shortening;

fn elastica(edges: usize, shortening: f64, steps: usize, solver: &str) -> String {
    straight_rod(
        [1.0, 0.0, 0.0],
        &format!(
            r#"{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [{}, 0, 0]}}"#,
            -shortening
        ),
        &format!(r#""solver": {solver},"#),
        edges,
        steps,
    )
}

/// Relative force errors at Delta/L = 0.01, 0.1, 0.3 (steps 1, 10, 30 of 30).
fn errors(edges: usize) -> [f64; 3] {
    let r = solve(&elastica(edges, 0.3, 30, "{}"));
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    [0usize, 9, 29].map(|k| {
        let s = &r.steps[k];
        let delta = 0.3 * s.lambda;
        let exact = force_for_shortening(delta);
        // on the branch: stable, with the one zero mode of the turning bending plane (B1 = B2)
        assert_eq!(
            (s.negative_eigenvalues, s.zero_eigenvalues),
            (0, 1),
            "step {k} at {edges} edges"
        );
        assert!(s.constraint_violation <= 1e-9);
        (s.force.unwrap() - exact).abs() / exact
    })
}

#[test]
fn force_is_second_order_accurate() {
    let e32 = errors(32);
    let e64 = errors(64);
    let e128 = errors(128);
    eprintln!("errors at 32: {e32:?}\nerrors at 64: {e64:?}\nerrors at 128: {e128:?}");
    for e in e64 {
        assert!(e < 5e-3, "error at 64 edges: {e}");
    }
    let m = |e: [f64; 3]| e.iter().fold(0.0f64, |a, b| a.max(*b));
    let (p1, p2) = (order(m(e32), m(e64)), order(m(e64), m(e128)));
    eprintln!("orders {p1:.3} {p2:.3}");
    for p in [p1, p2] {
        assert!((1.8..=2.2).contains(&p), "observed order {p}");
    }
}

#[test]
fn newton_converges_quadratically_in_few_iterations() {
    let r = solve(&elastica(64, 0.1, 10, "{}"));
    assert_eq!(r.status, "complete");
    for s in &r.steps {
        assert!(
            s.iterations <= 8,
            "step at lambda {} took {} iterations",
            s.lambda,
            s.iterations
        );
    }
    assert_eq!(r.statistics.symbolic_factorizations, 1);
    // one step without the predictor and with a fresh factorization at every
    // iterate (no chord steps): the residual history shows quadratic convergence
    let scene =
        rodnet::scene::parse(elastica(64, 0.1, 10, r#"{"predictor": "none"}"#).as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let run = |reuse: bool| {
        let mut sys = rodnet::evaluation::System::new(&pb.structure);
        let mut opts = rodnet::driver::options(&scene);
        opts.steps = 10;
        opts.newton.reuse_factorization = reuse;
        let out = rodnet::continuation::run(&mut sys, pb.state.clone(), &opts, |_, rec, _| {
            rec.lambda < 0.55
        });
        (out, sys.fact.numeric_count)
    };
    let (newton, newton_factorizations) = run(false);
    let h = &newton.steps.last().unwrap().residual_history;
    eprintln!("residual history {h:?}");
    let big: Vec<f64> = h.iter().copied().filter(|&r| r > 1e-13).collect();
    assert!(big.len() >= 3, "too few iterates to judge: {h:?}");
    let (a, b) = (big[big.len() - 2], big[big.len() - 1]);
    assert!(b <= 10.0 * a * a, "not quadratic: {a:e} -> {b:e}");
    assert_eq!(newton.symbolic_factorizations, 1);
    // the default takes chord steps once Newton contracts fast: the same
    // equilibria (forces to the tolerance 1e-10 on the scaled residual, which
    // bounds the force error far below 1e-8) with fewer factorizations
    let (chord, chord_factorizations) = run(true);
    eprintln!(
        "factorizations: Newton {newton_factorizations}, with chord steps {chord_factorizations}"
    );
    assert!(chord_factorizations < newton_factorizations);
    assert_eq!(chord.steps.len(), newton.steps.len());
    for (c, n) in chord.steps.iter().zip(&newton.steps) {
        let (fc, fn_) = (c.force.unwrap(), n.force.unwrap());
        assert!((fc - fn_).abs() <= 1e-8 * fn_.abs(), "{fc} against {fn_}");
        assert!(
            c.residual <= 1e-10,
            "chord steps stopped at {:e}",
            c.residual
        );
    }
}

/// L-BFGS on the augmented Lagrangian reaches the same equilibria as Newton, to
/// the precision of minimization by function values: its scaled residual stops
/// at the documented floor (`residual_floor`; at 64 edges measured 5.2e-5 at
/// Delta/L = 0.01 rising to 1.2e-4 at 0.1, as stated in the README and
/// src/solver/lbfgs.rs). At Delta/L = 0.1 the force is within 2.1e-7 (relative)
/// of Newton's (measured; the acceptance target is 1e-6), and 1.5e-9 to 1.2e-6
/// at the steps before. Every bound below is about 3x the measured value (the
/// run is deterministic: the same numbers on every run and thread count).
#[test]
fn lbfgs_reaches_newtons_equilibrium() {
    let newton = solve(&elastica(64, 0.1, 10, "{}"));
    let lbfgs = solve(&elastica(64, 0.1, 10, r#"{"method": "lbfgs"}"#));
    assert_eq!(lbfgs.status, "complete", "{:?}", lbfgs.failure);
    assert_eq!(lbfgs.steps.len(), newton.steps.len());
    let rel = |a: &rodnet::results::StepOut, b: &rodnet::results::StepOut| {
        (a.force.unwrap() - b.force.unwrap()).abs() / a.force.unwrap()
    };
    let mut worst = 0.0f64;
    for (a, b) in newton.steps.iter().zip(&lbfgs.steps) {
        eprintln!(
            "lambda {:.2}: relative force difference {:e}, residual {:e}, floor {:?}, edge lengths {:e}",
            a.lambda,
            rel(a, b),
            b.residual,
            b.residual_floor,
            b.constraint_violation
        );
        worst = worst.max(rel(a, b));
        assert!(b.residual <= b.residual_floor.unwrap_or(0.0).max(1e-10));
    }
    let (a, b) = (newton.steps.last().unwrap(), lbfgs.steps.last().unwrap());
    let last = rel(a, b);
    eprintln!(
        "force Newton {} L-BFGS {} relative difference {last:e}; time ratio L-BFGS/Newton {:.1}",
        a.force.unwrap(),
        b.force.unwrap(),
        lbfgs.statistics.seconds / newton.statistics.seconds,
    );
    assert!(
        last <= 6e-7,
        "relative force difference {last:e} (measured 2.1e-7)"
    );
    assert!(
        worst <= 3.5e-6,
        "relative force difference {worst:e} (measured 1.2e-6)"
    );
    // the floor stated in the docs, within a factor 3 either way
    let floor = |k: usize| lbfgs.steps[k].residual_floor.expect("stopped on the floor");
    let (first, at_end) = (floor(0), floor(lbfgs.steps.len() - 1));
    assert!(
        (5.2e-5 / 3.0..=5.2e-5 * 3.0).contains(&first),
        "floor {first:e}"
    );
    assert!(
        (1.2e-4 / 3.0..=1.2e-4 * 3.0).contains(&at_end),
        "floor {at_end:e}"
    );
    assert_eq!(b.negative_eigenvalues, 0);
}
