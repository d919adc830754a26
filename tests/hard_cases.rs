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

/// Strong compression to eps = -0.95 (near the flat ring). Case 3 follows Eq. 49.
/// Cases 1, 2, 4 (no closed form): the inertia along the path and the force
/// against the Richardson extrapolation F_16 + (F_16 - F_8)/3.
///
/// Measured (40 steps of 0.02375 in eps, m = 8 and 16 alike): one negative
/// eigenvalue at steps 30..=33 (eps -0.7125 .. -0.7838) in Cases 1 and 2, at
/// steps 31..=34 (eps -0.7363 .. -0.8075) in Case 4, stable everywhere else;
/// max_k |F_8 - F_ext| / max_k |F_ext| = 1.25e-2, 1.49e-2, 9.3e-3.
#[test]
fn near_the_flat_ring_all_cases_converge() {
    let scene = |case: u32, m: usize| {
        assembly(case, 4, 1.0, r#""to_strain": -0.95"#, 40, 1.0, 0.769, m, "")
    };
    let r = solve(&scene(3, 8));
    assert_eq!(r.status, "complete", "case 3: {:?}", r.failure);
    finite(&r);
    let e = err(&r, 1.0, 0.769);
    report("eps -0.95 case 3", &r, Some(e));
    // measured 6.8e-4
    assert!(e <= 2e-3, "Case 3 near the flat ring: err {e}");
    assert!(r.steps.iter().all(|s| s.negative_eigenvalues == 0));
    for (case, unstable, richardson) in [
        (1, 30..=33, 3.75e-2),
        (2, 30..=33, 4.5e-2),
        (4, 31..=34, 2.8e-2),
    ] {
        let runs: Vec<_> = [8, 16].iter().map(|&m| solve(&scene(case, m))).collect();
        for (r, m) in runs.iter().zip([8, 16]) {
            assert_eq!(r.status, "complete", "case {case}: {:?}", r.failure);
            assert_eq!(r.steps.len(), 40);
            finite(r);
            report(&format!("eps -0.95 case {case}, m = {m}"), r, None);
            let negative: Vec<usize> = r.steps.iter().map(|s| s.negative_eigenvalues).collect();
            for (k, &n) in negative.iter().enumerate() {
                let expect = usize::from(unstable.contains(&(k + 1)));
                assert_eq!(
                    n, expect,
                    "case {case}, m = {m}: negative eigenvalues along the path {negative:?}"
                );
            }
        }
        let (mut dev, mut scale) = (0.0f64, 0.0f64);
        for (a, b) in runs[0].steps.iter().zip(&runs[1].steps) {
            let (f8, f16) = (a.force.unwrap(), b.force.unwrap());
            let extrapolated = f16 + (f16 - f8) / 3.0;
            dev = dev.max((f8 - extrapolated).abs());
            scale = scale.max(extrapolated.abs());
        }
        eprintln!(
            "case {case}: m = 8 force against Richardson: {:e}",
            dev / scale
        );
        // 3x the measured deviation (the m = 8 mesh error of the force)
        assert!(dev <= richardson * scale, "case {case}: {:e}", dev / scale);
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

/// Largest max/min - 1 over the rods of the nodes' distances to the axis
/// (zero on the cylindrical state).
fn radius_spread(r: &rodnet::results::Results) -> f64 {
    let mut out = 0.0f64;
    for rod in &r.final_state.rods {
        let d: Vec<f64> = rod.positions.iter().map(|p| p[0].hypot(p[1])).collect();
        let lo = d.iter().copied().fold(f64::MAX, f64::min);
        let hi = d.iter().copied().fold(0.0, f64::max);
        out = out.max(hi / lo - 1.0);
    }
    out
}

/// Extreme stiffness ratios in Case 3 with `leave`. Where the cylinder is stable
/// (B2/B1 = 1e6, K3 = 1e-3) the path is Eq. 49 with the assembly's accuracy
/// (measured 8.3e-4 and 1.3e-3 at m = 8). Where it is not (B2/B1 = 1e-3: one
/// negative eigenvalue at the first step; K3 = 1e3: 131) the first step leaves
/// the saddle and the run ends stable and far from the cylinder, with a force
/// far below the cylinder's (Eq. 49: F^ = -12.10 and -12635): measured F^ =
/// -2.596 and -27.89 at m = 8 (m = 16: -2.682 and -27.73), so the bands are 3x
/// the m = 8 to m = 16 difference. Which stable state K3 = 1e3 reaches depends
/// on the escape rule (`continuation::saddle`): the rule before the line search
/// along the mode reached another one, F^ = -99.40 (m = 16: -99.29), and so
/// does m = 4 today (-99.67, where the first step is stable without an escape).
#[test]
fn extreme_stiffness_ratios_converge_or_say_why() {
    for (b2, b3, expect) in [
        (1e6, 0.769, None),
        (1e-3, 0.769, Some((-2.596, 0.26))),
        (1.0, 1e-3, None),
        (1.0, 1e3, Some((-27.89, 0.49))),
    ] {
        let text = assembly(3, 4, 1.0, r#""to_strain": -0.5"#, 25, b2, b3, 8, "");
        let text = format!(
            "{}, \"solver\": {{\"on_saddle\": \"leave\"}}}}",
            text.strip_suffix('}').unwrap()
        );
        let r = solve(&text);
        assert_eq!(r.status, "complete", "B2 {b2} B3 {b3}: {:?}", r.failure);
        finite(&r);
        let e = err(&r, 1.0, b3);
        let last = r.steps.last().unwrap();
        let spread = radius_spread(&r);
        report(&format!("B2 {b2} B3 {b3}"), &r, Some(e));
        eprintln!("  final F^ {:?}, radius spread {spread:e}", last.force_hat);
        assert_eq!(last.negative_eigenvalues, 0, "B2 {b2} B3 {b3}");
        match expect {
            None => {
                assert!(e <= 4e-3, "B2 {b2} B3 {b3}: err {e}");
                assert!(r.steps.iter().all(|s| s.left_saddle.is_none()));
                // the cylinder to the discretization's spread (measured 7.6e-8, 6.9e-7)
                assert!(spread <= 2.5e-6, "B2 {b2} B3 {b3}: spread {spread:e}");
            }
            Some((force, band)) => {
                assert!(
                    r.steps[0].left_saddle.is_some(),
                    "B2 {b2} B3 {b3}: the first step did not leave the cylinder"
                );
                // non-cylindrical: measured spreads 21.5 and 0.99
                assert!(spread >= 0.5, "B2 {b2} B3 {b3}: spread {spread:e}");
                let f = last.force_hat.unwrap();
                assert!(
                    (f - force).abs() <= band,
                    "B2 {b2} B3 {b3}: F^ {f} outside {force} +- {band}"
                );
            }
        }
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
    let e = err(&r, 1.0, 0.769);
    report("16 pairs, m = 2", &r, Some(e));
    // measured 6.06e-4
    assert!(e <= 1.8e-3, "16 pairs, m = 2: err {e}");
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
    let e = err(&r, 10.0, 0.769);
    report("10 turns, m = 2", &r, Some(e));
    // measured 9.71e-3 (m = 2: two edges between joints)
    assert!(e <= 2.9e-2, "10 turns, m = 2: err {e}");
    // a single helix in extension (stable; in compression it may slide into a
    // tilted stress-free helix, a legitimate equilibrium: the rigid tilt by beta
    // about the e_r line through its bottom end has d2E/dbeta2 = F h < 0)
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
    // measured 2.81e-6
    assert!(e <= 8.5e-6, "err at 2000 edges {e}");
}

/// The full-size hard cases: 2000 edges per rod in the eight-rod assembly,
/// 16 pairs and 10 turns at m = 8 (a few seconds together), each against Eq. 49.
#[test]
fn full_size_structures() {
    // each bound is 3x the measured error (8.72e-7, 4.83e-5, 7.72e-4)
    for (name, text, bound) in [
        (
            "2000 edges per rod",
            assembly(3, 4, 1.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 250, ""),
            2.6e-6,
        ),
        (
            "16 pairs, m = 8",
            assembly(3, 16, 1.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 8, ""),
            1.5e-4,
        ),
        (
            "10 turns, m = 8",
            assembly(3, 4, 10.0, r#""to_strain": -0.5"#, 10, 1.0, 0.769, 8, ""),
            2.3e-3,
        ),
    ] {
        let r = solve(&text);
        finite(&r);
        let n = if name.starts_with("10") { 10.0 } else { 1.0 };
        report(
            name,
            &r,
            (r.status == "complete").then(|| err(&r, n, 0.769)),
        );
        assert_eq!(r.status, "complete", "{name}: {:?}", r.failure);
        let e = err(&r, n, 0.769);
        assert!(e <= bound, "{name}: err {e}");
    }
}
