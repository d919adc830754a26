//! Continuation along a path with a zero mode of the reduced Hessian: no drift.

use std::f64::consts::PI;

/// The twisted ring scene: a naturally straight closed circle in the x-y
/// plane (R = 1), clamped at s = pi R (the point (-1, 0, 0), tangent along e2),
/// twisted across its seam by `angle` in `steps` equal steps.
fn ring(edges: usize, angle: f64, steps: usize, solver: &str) -> String {
    format!(
        r#"{{"rods": [{{"name": "ring", "closed": true, "twist": {{"angle": {angle}, "stage": 0}}, "shape": {{"circle": {{"center": [0,0,0], "radius": 1.0, "normal": [0,0,1]}}}}}}],
 "supports": [{{"rod": "ring", "s": {PI}, "translation": "fixed", "rotation": "clamped"}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}}, "continuation": {{"steps": {steps}}}, "solver": {solver}}}"#
    )
}

/// The rotation of the ring about its clamp tangent (the line through
/// (-1, 0, 0) along e2): the least-squares angle of z = alpha (x + 1) over the
/// nodes. The planar twisted ring and its discrete out-of-plane correction are
/// symmetric under the half-turn about e1 (z(x, -y) = -z(x, y)), for which this
/// sum vanishes: what remains is the drift along the zero mode.
fn clamp_rotation(x: &[nalgebra::Vector3<f64>]) -> f64 {
    let (num, den) = x.iter().fold((0.0, 0.0), |(n, d), p| {
        (n + p[2] * (p[0] + 1.0), d + (p[0] + 1.0).powi(2))
    });
    num / den
}

/// The states of a continuation of `ring(128, angle, steps)` under
/// `on_saddle: stay`: per accepted step (twist, negative eigenvalues,
/// rotation about the clamp tangent), and whether it completed.
fn follow(angle: f64, steps: usize) -> (Vec<(f64, usize, f64)>, bool) {
    let text = ring(128, angle, steps, r#"{"on_saddle": "stay"}"#);
    let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let mut sys = rodnet::evaluation::System::new(&pb.structure);
    let opts = rodnet::driver::options(&scene);
    let mut rows = vec![];
    let out = rodnet::continuation::run(&mut sys, pb.state.clone(), &opts, |st, rec, _| {
        rows.push((
            rec.lambda * angle,
            rec.negative_eigenvalues,
            clamp_rotation(&st.x),
        ));
        true
    });
    (rows, out.failure.is_none())
}

/// Michell's ring (a naturally straight closed ring, B1 = B2 = 1, B3 = 0.77,
/// clamped at one point, twisted across its seam) has a zero mode on its whole
/// planar branch: the turn about the clamp tangent. With its removal from the
/// predictor and the phase condition in the corrector, continuation to 14.5 rad
/// in steps of 0.02, 0.05 and 0.1 rad converges at every step, does not turn
/// (below 1e-8 rad; measured about 1e-11, against 0.1 to 0.5 rad without), and
/// the count of negative eigenvalues changes 0 -> 2 in the step that holds the
/// discrete critical twist, found separately by bisection on the inertia of the
/// planar ring at fixed twist. That twist is within 3e-4 relative of Michell's
/// 2 pi sqrt(3) B1/B3 (the O(h^2) error of 128 edges: measured in the note).
#[test]
fn a_twisted_ring_does_not_turn_about_its_clamp() {
    let michell = 2.0 * PI * 3f64.sqrt() / 0.77;
    // the planar ring at a fixed twist, reached in steps of at most 0.5 rad:
    // unstable or not, None when Newton cannot land there (within about 2e-4
    // rad of the bifurcation the double near-zero eigenvalue leaves it no basin)
    let unstable = |phi: f64| {
        let (rows, complete) = follow(phi, (phi / 0.5).ceil() as usize);
        complete.then(|| rows.last().unwrap().1 > 0)
    };
    let (mut lo, mut hi) = (13.5, 14.5);
    assert_eq!((unstable(lo), unstable(hi)), (Some(false), Some(true)));
    while hi - lo > 1e-5 * hi {
        let mid = 0.5 * (lo + hi);
        match unstable(mid) {
            Some(true) => hi = mid,
            Some(false) => lo = mid,
            None => break,
        }
    }
    // the critical twist lies in [lo, hi]: both ends within 3e-4 of Michell's
    let rel = |phi: f64| (phi - michell).abs() / michell;
    eprintln!(
        "discrete critical twist at 128 edges in [{lo:.7}, {hi:.7}] against Michell {michell:.7}: relative {:.2e}, {:.2e}",
        rel(lo),
        rel(hi)
    );
    assert!(
        rel(lo) <= 3e-4 && rel(hi) <= 3e-4,
        "[{lo}, {hi}] against {michell}"
    );
    for step in [0.02, 0.05, 0.1] {
        let n = (14.5_f64 / step).round() as usize;
        let (rows, complete) = follow(14.5, n);
        assert!(complete, "steps of {step}");
        assert_eq!(rows.len(), n, "steps of {step} were halved");
        let k = rows.iter().position(|r| r.1 > 0).expect("the ring buckles");
        assert_eq!(rows[k].1, 2, "steps of {step}: {:?}", rows[k]);
        let before = if k == 0 { 0.0 } else { rows[k - 1].0 };
        assert!(
            before <= lo && hi <= rows[k].0,
            "steps of {step}: the count changes in ({before}, {}], the critical twist is in [{lo}, {hi}]",
            rows[k].0
        );
        let turn = rows[..k].iter().map(|r| r.2.abs()).fold(0.0, f64::max);
        eprintln!(
            "steps of {step}: largest turn about the clamp tangent before the onset {turn:.2e} rad"
        );
        assert!(turn < 1e-8, "steps of {step}: turned by {turn}");
    }
}

/// The zero mode is found numerically (nothing in the code knows the ring's
/// symmetry): at the untwisted ring (32 edges) the reduced Hessian has one
/// zero eigenvalue, and its mode is the turn about the clamp tangent (nodal
/// displacements (0, 0, alpha (x + 1)) to 1e-6 of the largest). A predicted
/// state moved along it and along another field is moved back along the mode
/// alone until the phase row (the mode's D-weighted nodal displacements) no
/// longer sees its increment (to round-off: positions and angles of the
/// increment are linear).
#[test]
fn the_zero_mode_is_found_and_removed_from_a_prediction() {
    use rodnet::continuation::zero_modes::ZeroModes;
    let text = ring(32, 1.0, 2, r#"{"on_saddle": "stay"}"#);
    let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let s = &pb.structure;
    let mut sys = rodnet::evaluation::System::new(s);
    let opts = rodnet::driver::options(&scene);
    let (st, rep) = sys.solve(
        pb.state.clone(),
        &opts.newton,
        rodnet::solver::Mode::Equilibrium,
    );
    assert!(rep.converged);
    let zm = ZeroModes::at(&mut sys, &st);
    assert_eq!(zm.modes().len(), 1);
    let t = zm.modes()[0].clone();
    // its nodal displacements against the turn about the clamp tangent
    let moved = st.apply(s, &sys.to_full(&t));
    let du: Vec<_> = moved.x.iter().zip(&st.x).map(|(a, b)| a - b).collect();
    let alpha = clamp_rotation(&moved.x) - clamp_rotation(&st.x);
    let largest = du.iter().map(|d| d.norm()).fold(0.0, f64::max);
    let off = du
        .iter()
        .zip(&st.x)
        .map(|(d, p)| (d - nalgebra::Vector3::new(0.0, 0.0, alpha * (p[0] + 1.0))).norm())
        .fold(0.0, f64::max);
    assert!(largest > 0.0 && off <= 1e-6 * largest, "{off} of {largest}");
    // a prediction along it and along a field of its own
    let other: Vec<f64> = (0..t.len())
        .map(|i| 1e-3 * (0.37 * i as f64).sin())
        .collect();
    let dy: Vec<f64> = t.iter().zip(&other).map(|(a, b)| 1e-2 * a + b).collect();
    let trial = st.apply(s, &sys.to_full(&dy));
    let before = zm.components(&sys, &st, &trial)[0];
    let out = zm.remove_from(&sys, &st, trial.clone());
    let after = zm.components(&sys, &st, &out)[0];
    eprintln!("the phase row's measure of the prediction: {before:e} before, {after:e} after");
    assert!(
        before.abs() > 1e-5 && after.abs() <= 1e-12 * before.abs(),
        "{before} -> {after}"
    );
    // and it moved along the mode only: out - trial is a multiple of its displacements
    let shift: Vec<_> = out.x.iter().zip(&trial.x).map(|(a, b)| a - b).collect();
    let a = shift.iter().zip(&du).map(|(s, d)| s.dot(d)).sum::<f64>()
        / du.iter().map(|d| d.norm_squared()).sum::<f64>();
    let across = shift
        .iter()
        .zip(&du)
        .map(|(s, d)| (s - a * d).norm())
        .fold(0.0, f64::max);
    assert!(
        a.abs() > 0.0 && across <= 1e-9 * a.abs() * largest,
        "{across}"
    );
}

/// Locating where the count changes on the twisted ring (64 edges, natural
/// continuation to 16 rad in 40 steps): the count goes 0 -> 2 between 14.0
/// and 14.4 rad, across Michell's 14.13. There the trial points converge,
/// either side of lambda = 0.8828085 (to 1e-10), to two different states
/// (nearest eigenvalues +0.015 with count 0 and -0.024 with count 2; a
/// Kirchhoff energy has no kink, so this is not a nonsmooth point but two
/// solutions). The point is reported unlocated, with its bracket, rather than
/// as a nonsmooth point at the boundary between Newton's basins.
#[test]
fn a_jump_between_solutions_is_not_located_as_a_point() {
    let text = ring(64, 16.0, 40, r#"{"on_saddle": "stay"}"#).replace(
        "\"steps\": 40}",
        "\"steps\": 40, \"critical_points\": \"locate\"}",
    );
    assert!(text.contains("locate"));
    let scene = rodnet::scene::parse(text.as_bytes()).unwrap();
    let r = rodnet::driver::solve(&scene, None, false, |_| {}).unwrap();
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert_eq!(r.critical_points.len(), 1, "{:?}", r.critical_points);
    let c = &r.critical_points[0];
    assert_eq!(
        (c.negative_eigenvalues_before, c.negative_eigenvalues_after),
        (0, 2)
    );
    assert!((c.lambda_before - 0.875).abs() < 1e-12 && (c.lambda_after - 0.9).abs() < 1e-12);
    assert!(c.lambda.is_none() && c.kind.is_none(), "{c:?}");
}
