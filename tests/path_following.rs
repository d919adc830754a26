//! Path following, part 1: critical points located and classified on Euler
//! columns (natural continuation and arc length), arc length through the two
//! folds of a clamped arc under a point load (against a shooting solution of
//! the planar elastica), natural continuation stopping at the first fold, and
//! the bad input of the new keys.

use rodnet::analytic::arc_fold::ArcFold;
use rodnet::driver::{self, RunError};
use rodnet::evaluation::{Derivatives, System};
use rodnet::results::Results;
use rodnet::scene::load::parse;
use rodnet::solver::{EquilibriumProblem, Mode, NewtonOptions};
use std::f64::consts::PI;

/// The load at lambda = 1 over the column's critical load.
const OVERLOAD: f64 = 1.2;

/// A column of length 1 along e1 under a dead compressive end load P:
/// `sliding` clamps the far end's rotation and fixes its translation across
/// the column (critical load 4 pi^2 B1), else the far end is free (pi^2 B1/4).
fn column(edges: usize, b2: f64, sliding: bool, extra: &str) -> String {
    let p_cr = if sliding {
        4.0 * PI * PI
    } else {
        PI * PI / 4.0
    };
    let far = if sliding {
        r#", {"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped"}"#
    } else {
        ""
    };
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}{far}],
 "loads": [{{"rod": "A", "end": "end", "force": [{}, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": {b2}, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}},
 "continuation": {{"steps": 12{extra}}},
 "solver": {{"on_saddle": "stay"}}}}"#,
        -OVERLOAD * p_cr
    )
}

fn solve(text: &str) -> Results {
    let scene = parse(text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    driver::solve(&scene, None, false, |_| {}).unwrap()
}

/// The discrete critical lambda: bisection (to 1e-13) on the sign of the
/// smallest eigenvalue of the unshifted reduced Hessian at the exact straight
/// state (Newton at lambda from the straight initial state finds the axial
/// force: the state stays straight), by the inertia of the KKT matrix.
fn discrete_critical(text: &str) -> f64 {
    let scene = parse(text.as_bytes()).unwrap();
    let pb = driver::problem(&scene).unwrap();
    let s = &pb.structure;
    let mut sys = System::new(s);
    let opts = NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 20,
        reuse_factorization: false,
        phase: vec![],
    };
    let mut unstable = |lambda: f64| -> bool {
        let mut st = pb.state.clone();
        st.set_lambda(s, lambda);
        let (sol, rep) = sys.solve(st, &opts, Mode::Equilibrium);
        assert!(rep.converged, "the straight state at lambda {lambda}");
        let ev = sys.evaluate(&sol, Derivatives::Hessian);
        sys.count_below(&ev, &sol.multipliers, 0.0).unwrap() > 0
    };
    let (mut lo, mut hi) = (0.5, 1.0);
    assert!(!unstable(lo) && unstable(hi));
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Euler columns: the critical point located to 1e-8 of the discrete one, a
/// bifurcation of multiplicity 2 (B2 = B1) or 1 (B2 = 1.5 B1), in at most 15
/// factorizations, converging at order 2 to pi^2 B/(4 L^2) and 4 pi^2 B/L^2;
/// arc length locates the same point.
#[test]
fn euler_columns_critical_loads_located_and_classified() {
    for sliding in [false, true] {
        let exact = 1.0 / OVERLOAD;
        for (b2, multiplicity) in [(1.0, 2), (1.5, 1)] {
            let mut errors = vec![];
            for edges in [16, 32, 64] {
                let text = column(edges, b2, sliding, "");
                let r = solve(&text);
                assert_eq!(r.status, "complete");
                assert_eq!(r.critical_points.len(), 1, "{:?}", r.critical_points);
                let c = &r.critical_points[0];
                // natural continuation reports the bracket by default
                assert!(c.lambda.is_none() && c.kind.is_none());
                assert!(c.lambda_before < exact && exact < c.lambda_after + 1e-3);
                let r = solve(&column(
                    edges,
                    b2,
                    sliding,
                    r#", "critical_points": "locate""#,
                ));
                let c = &r.critical_points[0];
                let lambda = c.lambda.expect("located");
                let discrete = discrete_critical(&text);
                assert!(
                    (lambda - discrete).abs() <= 1e-8 * discrete,
                    "sliding {sliding} B2 {b2} edges {edges}: located {lambda} vs discrete {discrete}"
                );
                assert_eq!(
                    c.kind,
                    Some(rodnet::continuation::CriticalKind::Bifurcation)
                );
                assert_eq!(c.multiplicity, Some(multiplicity), "B2 = {b2}");
                assert_eq!(
                    (c.negative_eigenvalues_before, c.negative_eigenvalues_after),
                    (0, multiplicity)
                );
                let f = c.factorizations.unwrap();
                assert!(f <= 15, "{f} factorizations to locate");
                println!(
                    "sliding {sliding} B2 {b2} edges {edges}: lambda {lambda:.12} discrete {discrete:.12} factorizations {f}"
                );
                errors.push((lambda - exact).abs() / exact);
                if edges == 32 {
                    let arc = solve(&column(
                        edges,
                        b2,
                        sliding,
                        r#", "method": "arclength", "max_step": 0.2"#,
                    ));
                    let ca = &arc.critical_points[0];
                    assert!((ca.lambda.unwrap() - discrete).abs() <= 1e-8 * discrete);
                    assert_eq!(ca.multiplicity, Some(multiplicity));
                }
            }
            for w in errors.windows(2) {
                let order = (w[0] / w[1]).log2();
                assert!((order - 2.0).abs() < 0.1, "order {order}: {errors:?}");
            }
        }
    }
}

/// The clamped arc of `scene::workloads::clamped_arc_scene`.
fn arc(edges: usize, method: &str, measure: &str) -> String {
    rodnet::scene::workloads::clamped_arc_scene(edges, method, measure)
}

/// The arc traced by arc length at 32, 64 and 128 edges in the strain measure
/// `measure`: each path passes both limit points and returns to stable states
/// (count 0 -> 1 -> 0), both located as simple folds. Returns the relative
/// errors of the first and second limit loads against the shooting ones, per
/// mesh, and the results.
fn arc_limit_loads(measure: &str, p_max: f64, p_min: f64) -> (Vec<[f64; 2]>, Vec<Results>) {
    let mut errors = vec![];
    let mut solved = vec![];
    for edges in [32, 64, 128] {
        let r = solve(&arc(edges, "arclength", measure));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let counts: Vec<usize> = r.steps.iter().map(|s| s.negative_eigenvalues).collect();
        let mut runs = counts.clone();
        runs.dedup();
        assert_eq!(runs, vec![0, 1, 0], "{counts:?}");
        // lambda rises, falls past the first fold, rises again past the second
        assert!(r.steps.windows(2).any(|w| w[1].lambda < w[0].lambda));
        // the load point moves down monotonically along the path
        assert!(r.steps.windows(2).all(|w| w[1].measure < w[0].measure));
        assert_eq!(r.critical_points.len(), 2);
        let folds: Vec<f64> = r
            .critical_points
            .iter()
            .map(|c| {
                assert_eq!(c.kind, Some(rodnet::continuation::CriticalKind::Fold));
                assert_eq!(c.multiplicity, Some(1));
                40.0 * c.lambda.unwrap()
            })
            .collect();
        let e_max = (folds[0] - p_max).abs() / p_max;
        let e_min = (folds[1] - p_min).abs() / p_min;
        println!(
            "{measure}, {edges} edges: limit loads {:.8} {:.8} (shooting {p_max:.8} {p_min:.8}), errors {e_max:.3e} {e_min:.3e}",
            folds[0], folds[1]
        );
        errors.push([e_max, e_min]);
        solved.push(r);
    }
    (errors, solved)
}

/// The observed orders of the errors of limit load k on the meshes of
/// [`arc_limit_loads`] (each refinement halves h).
fn orders(errors: &[[f64; 2]], k: usize) -> Vec<f64> {
    errors
        .windows(2)
        .map(|w| (w[0][k] / w[1][k]).log2())
        .collect()
}

/// Arc length passes both limit points of the arc and returns to stable
/// states, locating both as folds, in both strain measures; the first limit
/// load converges at order >= 1.7 to the shooting solution, and at 64 edges
/// Bergou's measure (the DER of Bergou et al.) is within 1e-3 of it; Richardson
/// extrapolation of the located loads; natural continuation stops at the first
/// fold.
#[test]
fn arc_length_traces_the_snap_through_of_a_clamped_arc() {
    let shooting = ArcFold::new(1.0, 1.0, 1.0, 0.3).limit_loads();
    let (p_max, p_min) = (shooting[0], shooting[1]);
    // Bergou's measure: measured 9.14e-4 at 64 edges (3.11e-3 for the second
    // limit load, which this measure approximates less well)
    let (bergou, bergou_solved) = arc_limit_loads("bergou", p_max, p_min);
    assert!(bergou[1][0] < 1e-3, "{bergou:?}");
    // the rotation vector (the default): measured 1.66e-3 at 64 edges (the
    // 1e-3 is reached at 128 edges: 4.1e-4), 1.83e-3 for the second load
    let (errors, solved) = arc_limit_loads("rotation", p_max, p_min);
    assert!(errors[1][0] < 2e-3, "{errors:?}");
    for (name, e) in [("bergou", &bergou), ("rotation", &errors)] {
        for k in 0..2 {
            let o = orders(e, k);
            println!("{name}: orders of limit load {k}: {o:.3?}");
            assert!(
                o.iter().all(|&o| o >= 1.7),
                "{name} load {k}: orders {o:?}: {e:?}"
            );
        }
    }
    // the cost of locating: the 12 folds (2 per path, 3 meshes, 2 measures)
    // took 237 factorizations in all, 14 to 29 each (311 and 20 to 35 when
    // every trial point started from the blend of the two steps instead of
    // the bracket's current ends)
    let factorizations: usize = solved
        .iter()
        .chain(&bergou_solved)
        .flat_map(|r| &r.critical_points)
        .map(|c| c.factorizations.unwrap())
        .sum();
    println!("factorizations to locate the 12 folds: {factorizations}");
    assert!(factorizations <= 260, "{factorizations}");
    // --richardson on the critical points: from 32 and 64 edges the first
    // limit load is within 1.6e-4 of the shooting one (measured 1.59e-4), from
    // 64 and 128 within 1e-6 (measured 7.9e-7); the error estimate of the
    // coarse mesh's load is its true error to 5% (the O(h^4) remainder)
    for (i, bound) in [(0, 1.6e-4), (1, 1e-6)] {
        let (coarse, fine) = (&solved[i], &solved[i + 1]);
        let mut c = coarse.clone();
        driver::add_richardson(&mut c, fine);
        for (k, p) in [p_max, p_min].into_iter().enumerate() {
            let cp = &c.critical_points[k];
            let ext = 40.0 * cp.lambda_extrapolated.unwrap();
            let est = 40.0 * cp.lambda_error_estimate.unwrap();
            let true_error = (40.0 * cp.lambda.unwrap() - p).abs();
            println!("richardson {i}: point {k} {ext:.8} error {:.2e}, estimate {est:.3e} true {true_error:.3e}", (ext - p).abs() / p);
            if k == 0 {
                assert!((ext - p).abs() / p < bound, "{ext} against {p}");
            }
            assert!(
                (est - true_error).abs() < 0.05 * true_error,
                "{est} {true_error}"
            );
        }
    }
    let r = solve(&arc(64, "natural", "rotation"));
    assert_eq!(r.status, "incomplete");
    assert!(r.failure.as_deref().unwrap().contains("failed"));
    let last = 40.0 * r.steps.last().unwrap().lambda;
    assert!(last < p_max && last > 0.99 * p_max, "{last}");
}

/// The new keys' bad input: the message names the path.
#[test]
fn bad_path_following_input_names_the_field() {
    let good = column(8, 1.0, true, r#", "method": "arclength""#);
    assert!(parse(good.as_bytes()).is_ok());
    let cases = [
        (
            good.replace(r#""on_saddle": "stay""#, r#""on_saddle": "leave""#),
            "solver.on_saddle",
        ),
        (
            good.replace(r#""steps": 12,"#, r#""steps": 12, "min_step": 0,"#),
            "continuation.min_step",
        ),
        (
            good.replace(
                r#""steps": 12,"#,
                r#""steps": 12, "min_step": 0.5, "max_step": 0.1,"#,
            ),
            "continuation.min_step",
        ),
        (
            good.replace(
                r#""steps": 12,"#,
                r#""steps": 12, "lambda_min": 0, "lambda_max": -0.2,"#,
            ),
            "continuation.lambda_min",
        ),
        (
            good.replace(
                r#""steps": 12,"#,
                r#""steps": 12, "critical_tolerance": 0,"#,
            ),
            "continuation.critical_tolerance",
        ),
        (
            good.replace(r#""steps": 12,"#, r#""steps": 12, "max_steps": 0,"#),
            "continuation.max_steps",
        ),
        (
            good.replace(r#", "method": "arclength""#, r#", "max_step": 0.2"#),
            "continuation.max_step",
        ),
        (
            good.replace(
                r#""steps": 12,"#,
                r#""steps": 12, "critical_points": "sometimes","#,
            ),
            "continuation.critical_points",
        ),
    ];
    for (text, path) in cases {
        let e = parse(text.as_bytes()).expect_err(path);
        assert!(e.to_string().contains(path), "{e} should name {path}");
    }
    // the measure's rod and arc length are checked on the structure
    for (measure, path) in [
        (
            r#"{"rod": "A", "s": 2.0, "component": "y"}"#,
            "continuation.measure.s",
        ),
        (
            r#"{"rod": "B", "s": 0.5, "component": "y"}"#,
            "continuation.measure.rod",
        ),
    ] {
        let text = good.replace(
            r#""steps": 12,"#,
            &format!(r#""steps": 12, "measure": {measure},"#),
        );
        let scene = parse(text.as_bytes()).unwrap();
        match driver::solve(&scene, None, false, |_| {}) {
            Err(RunError::Invalid(e)) => assert!(e.to_string().contains(path), "{e}"),
            other => panic!(
                "expected an invalid scene, got {:?}",
                other.map(|r| r.status)
            ),
        }
    }
}

/// Arc length on an assembly ends when the height it prescribes leaves
/// (0, L): a single helix (Case 1, m = 4, h = 0.1 (1 + lambda)) traced from
/// h0 = 0.1 towards smaller lambda (its tangent oriented along -lambda) is
/// compressed through the flat state; the path stops at the first step past
/// h = 0, with lambda still inside [lambda_min, lambda_max] = [-3, 1], and
/// records no step at h <= 0.
#[test]
fn arc_length_on_an_assembly_stops_when_the_height_leaves_0_l() {
    let text = r#"{"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.1, "only": ["R0"]},
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
 "boundary": {"case": 1}, "mesh": {"edges_between_joints": 4},
 "continuation": {"to_strain": 1.0, "steps": 20, "method": "arclength", "lambda_min": -3.0,
                  "max_step": 0.05, "critical_points": "off"},
 "solver": {"on_saddle": "stay"}}"#;
    let scene = parse(text.as_bytes()).unwrap();
    let pb = driver::problem(&scene).unwrap();
    let mut sys = System::new(&pb.structure);
    let opts = driver::options(&scene);
    let arc = opts.arclength.clone().unwrap();
    assert!(arc.height.is_some());
    let dim = sys.n_unknowns() + sys.n_constraints();
    let mut backwards = rodnet::solver::arclength::Tangent::along_lambda(dim);
    backwards.lambda = -backwards.lambda;
    let (tangent, _) =
        rodnet::solver::arclength::tangent(&mut sys, &pb.state, &backwards, &[]).unwrap();
    assert!(tangent.lambda < 0.0);
    let start = rodnet::continuation::PathStart {
        state: pb.state.clone(),
        tangent,
        ds: 0.05,
        zero: rodnet::continuation::zero_modes::ZeroModes::new(&sys, vec![]),
        count: Some(0),
        arclength: 0.0,
        closes: false,
        ends_at: vec![],
    };
    let h = |lambda: f64| 0.1 * (1.0 + lambda);
    let out = rodnet::continuation::arclength::trace(&mut sys, start, &opts, &arc, |_, _, _| true);
    let failure = out
        .failure
        .as_ref()
        .map(|f| f.to_string())
        .unwrap_or_default();
    assert!(failure.contains("the height left (0, L)"), "{failure}");
    assert!(!out.steps.is_empty());
    assert!(out.steps.iter().all(|s| h(s.lambda) > 0.0));
    let last = out.steps.last().unwrap().lambda;
    assert!(last > -3.0 && h(last) < 0.05, "{last}");
}
