//! Hard cases: each converges (with the accuracy of the assembly tests where a
//! closed form applies) or stops with `status: incomplete` and a clear message,
//! in bounded time, with no NaN. Sizes are reduced here (16 pairs and 10 turns at
//! m = 2, 2000 edges on a single rod); the closing note has the full-size runs.

mod common;
use common::*;

#[allow(clippy::too_many_arguments)]
fn assembly(
    case: u32,
    pairs: usize,
    turns: f64,
    target: &str,
    steps: usize,
    b2: f64,
    b3: f64,
    m: usize,
    only: &str,
) -> String {
    format!(
        r#"{{"assembly": {{"pairs": {pairs}, "turns": {turns}, "length": 1.0, "height": 0.64{only}}},
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": {b2}, "B3": {b3}, "rest": "initial"}},
  "boundary": {{"case": {case}}}, "mesh": {{"edges_between_joints": {m}}},
  "continuation": {{{target}, "steps": {steps}}}}}"#
    )
}

fn finite(r: &rodnet::results::Results) {
    for s in &r.steps {
        assert!(s.force.unwrap().is_finite() && s.energy.is_finite() && s.residual.is_finite());
    }
}

fn err(r: &rodnet::results::Results, n: f64, k3: f64) -> f64 {
    err_from(r, n, k3, 0.64)
}

/// Error measure of the assembly tests against Eq. 49 stress-free at h0 (L = 1).
fn err_from(r: &rodnet::results::Results, n: f64, k3: f64, h0: f64) -> f64 {
    assert!(r
        .steps
        .iter()
        .all(|s| s.height.is_some() && s.force_hat.is_some()));
    r.max_force_error(
        |h| rodnet::analytic::helix::stress_free_force(n, k3, h0, h),
        None,
    )
}

fn report(name: &str, r: &rodnet::results::Results, e: Option<f64>) {
    let neg = r
        .steps
        .iter()
        .map(|s| s.negative_eigenvalues)
        .max()
        .unwrap_or(0);
    eprintln!(
        "{name}: {} ({:?}), {} steps, err {e:?}, max negative_eigenvalues {neg}",
        r.status,
        r.failure,
        r.steps.len()
    );
}

#[test]
fn near_the_flat_ring_all_cases_converge() {
    for case in [3, 1, 2, 4] {
        let r = solve(&assembly(
            case,
            4,
            1.0,
            r#""to_strain": -0.95"#,
            40,
            1.0,
            0.769,
            8,
            "",
        ));
        assert_eq!(r.status, "complete", "case {case}: {:?}", r.failure);
        finite(&r);
        let e = (case == 3).then(|| err(&r, 1.0, 0.769));
        report(&format!("eps -0.95 case {case}"), &r, e);
        if let Some(e) = e {
            assert!(e <= 5e-3, "Case 3 near the flat ring: err {e}");
        }
    }
}

#[test]
fn almost_straight_and_single_step() {
    // h^ = 0.999: kappa1 -> 0. The error is amplified by 1/(1 - h^2) = 500 near
    // the straight state but it falls at second order (measured 0.152, 0.0325,
    // 0.0078, 0.0035 at m = 8, 16, 32, 48) and reaches the assembly's accuracy
    // (5e-3) once the mesh resolves it
    let e: Vec<f64> = [8, 16, 48]
        .iter()
        .map(|&m| {
            let r = solve(&assembly(
                3,
                4,
                1.0,
                r#""to_height": 0.999"#,
                40,
                1.0,
                0.769,
                m,
                "",
            ));
            assert_eq!(r.status, "complete", "m = {m}: {:?}", r.failure);
            finite(&r);
            let e = err(&r, 1.0, 0.769);
            report(&format!("extension to 0.999, m = {m}"), &r, Some(e));
            e
        })
        .collect();
    assert!((e[0] / e[1]).log2() >= 1.8, "{e:?}");
    assert!(e[2] <= 5e-3, "{e:?}");
    // one step from eps = 0 to -0.5: the step control recovers by halving
    let r = solve(&assembly(
        3,
        4,
        1.0,
        r#""to_strain": -0.5"#,
        1,
        1.0,
        0.769,
        8,
        "",
    ));
    assert_eq!(r.status, "complete");
    let e = err(&r, 1.0, 0.769);
    report("single step", &r, Some(e));
    assert!(e <= 5e-3, "{e}");
    // Case 1 in one step: the tangent predictor is not enough, the step control
    // halves, and the equilibrium reached is the one of the 25-step path
    let one = solve(&assembly(
        1,
        4,
        1.0,
        r#""to_strain": -0.5"#,
        1,
        1.0,
        0.769,
        8,
        "",
    ));
    let many = solve(&assembly(
        1,
        4,
        1.0,
        r#""to_strain": -0.5"#,
        25,
        1.0,
        0.769,
        8,
        "",
    ));
    assert_eq!(one.status, "complete", "{:?}", one.failure);
    finite(&one);
    report("single step, Case 1", &one, None);
    assert!(
        one.steps.len() > 1,
        "no halving needed: the test no longer tests the step control"
    );
    let (f1, f25) = (
        one.steps.last().unwrap().force.unwrap(),
        many.steps.last().unwrap().force.unwrap(),
    );
    assert!((f1 - f25).abs() <= 1e-8 * f25.abs(), "{f1} vs {f25}");
}

#[test]
fn extreme_stiffness_ratios_converge_or_say_why() {
    // `leave`: where the cylindrical state is unstable (B2/B1 = 1e-3, K3 = 1e3 in
    // Case 3) the run must reach a stable, reported state instead
    for (b2, b3) in [(1e6, 0.769), (1e-3, 0.769), (1.0, 1e-3), (1.0, 1e3)] {
        let t = std::time::Instant::now();
        let text = assembly(3, 4, 1.0, r#""to_strain": -0.5"#, 25, b2, b3, 8, "");
        let text = format!(
            "{}, \"solver\": {{\"on_saddle\": \"leave\"}}}}",
            text.strip_suffix('}').unwrap()
        );
        let r = solve(&text);
        finite(&r);
        let e = (r.status == "complete").then(|| err(&r, 1.0, b3));
        report(&format!("B2 {b2} B3 {b3}"), &r, e);
        match e {
            // either on the cylindrical branch with the assembly's accuracy, or
            // in a stable state that is not cylindrical
            Some(e) => assert!(
                e <= 5e-3 || r.steps.last().unwrap().negative_eigenvalues == 0,
                "B2 {b2} B3 {b3}: err {e}, unstable"
            ),
            None => assert!(
                r.failure.as_deref().is_some_and(|f| f.contains("failed")),
                "{:?}",
                r.failure
            ),
        }
        assert!(t.elapsed().as_secs() < 120);
    }
}

#[test]
fn large_structures() {
    let r = solve(&assembly(
        3,
        16,
        1.0,
        r#""to_strain": -0.5"#,
        5,
        1.0,
        0.769,
        2,
        "",
    ));
    assert_eq!(r.status, "complete");
    report("16 pairs, m = 2", &r, Some(err(&r, 1.0, 0.769)));
    let r = solve(&assembly(
        3,
        4,
        10.0,
        r#""to_strain": -0.5"#,
        5,
        1.0,
        0.769,
        2,
        "",
    ));
    assert_eq!(r.status, "complete");
    report("10 turns, m = 2", &r, Some(err(&r, 10.0, 0.769)));
    // a single helix in extension (stable; in compression it may slide into the
    // tilted stress-free state of errata.md, a legitimate equilibrium)
    let text = assembly(
        3,
        4,
        1.0,
        r#""to_strain": 1.0"#,
        5,
        1.0,
        0.769,
        250,
        r#", "only": ["R0"]"#,
    )
    .replace("\"height\": 0.64", "\"height\": 0.3");
    let r = solve(&text);
    assert_eq!(r.status, "complete");
    let e = err_from(&r, 1.0, 0.769, 0.3);
    report("2000 edges, single helix", &r, Some(e));
    assert!(e <= 1e-4, "err at 2000 edges {e}");
}

/// The full-size hard cases: 2000 edges per rod in the eight-rod assembly,
/// 16 pairs and 10 turns at m = 8 (about 20 s together), each against Eq. 49.
#[test]
fn full_size_structures() {
    for (name, text) in [
        (
            "2000 edges per rod",
            assembly(3, 4, 1.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 250, ""),
        ),
        (
            "16 pairs, m = 8",
            assembly(3, 16, 1.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 8, ""),
        ),
        (
            "10 turns, m = 8",
            assembly(3, 4, 10.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 8, ""),
        ),
    ] {
        let t = std::time::Instant::now();
        let r = solve(&text);
        finite(&r);
        let n = if name.starts_with("10") { 10.0 } else { 1.0 };
        report(
            name,
            &r,
            (r.status == "complete").then(|| err(&r, n, 0.769)),
        );
        eprintln!("{name}: {:.1} s", t.elapsed().as_secs_f64());
        assert_eq!(r.status, "complete", "{name}: {:?}", r.failure);
        let e = err(&r, n, 0.769);
        assert!(e <= 5e-3, "{name}: err {e}");
    }
}
