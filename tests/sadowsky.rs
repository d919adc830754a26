//! Sadowsky ribbons (paper Sect. 3.4, Eq. 59-62): the Case 3 extension of the
//! assembly against the closed form, regularized (zeta = 0.2 B) and exact
//! (zeta = 0), the zeta -> 0 limit, the internal moments of Eq. 62, and the
//! other end cases (complete or a clear stop).

mod common;
use common::*;
use rodnet::analytic::helix;
use rodnet::results::Results;
use std::f64::consts::FRAC_1_SQRT_2;

/// The paper's Fig. 11 set-up: Case 3, n = 1, h0 = 0.01 L, extension to `h1`.
fn scene(case: u32, zeta: f64, m: usize, h1: f64, steps: usize, saddle: &str) -> String {
    format!(
        r#"{{"assembly": {{"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.01}},
  "model": {{"kind": "sadowsky", "B": 1.0, "zeta": {zeta}}}, "boundary": {{"case": {case}}},
  "mesh": {{"edges_between_joints": {m}}},
  "continuation": {{"to_height": {h1}, "steps": {steps}}},
  "solver": {{"on_saddle": "{saddle}"}}}}"#
    )
}

/// The cylindrical state's F^ per ribbon (L = B = 1, n = 1): 4 pi^2 h^/(1 - h^2)^2 up to
/// h^ = 1/sqrt 2, 16 pi^2 h^ above.
fn closed_form(h: f64) -> f64 {
    helix::ribbon_force(1.0, h)
}

/// Eq. 62 with Eq. 63 (n = 1, L = B = 1): |M1|, |M3| of the cylindrical state.
fn eq62(h: f64, zeta: f64) -> (f64, f64) {
    let (m1, m3) = helix::ribbon_moments(1.0, zeta, h);
    (m1.abs(), m3.abs())
}

/// err = max |force_hat - F^| / max |F^| over the steps, with the constraint checks.
fn error(r: &Results) -> f64 {
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    for s in &r.steps {
        assert!(s.height.is_some() && s.force_hat.is_some());
        assert!(s.constraint_violation <= 1e-9, "{}", s.constraint_violation);
    }
    r.max_force_error(closed_form, None)
}

/// Relative errors of the internal moments along the rods of the final state
/// against Eq. 62, signs from the rod's own curvature and twist, relative to
/// |(M1, M3)|: (M1 and M3 over every cell, M2 over the full cells, M2 over the
/// half cells at joints and ends).
///
/// Eq. 62's M2 is zero. The half cells between a joint body (the frame at the
/// node) and an edge carry an O(h) kappa2: an edge frame of a discrete helix is
/// the smooth frame turned by O(h^2) about d2 (the chord is flatter than the
/// tangent), which a full cell cancels between its two edges but a half cell
/// divides by h/2; the two half cells at a joint get opposite kappa2, so the
/// joint body cannot absorb it.
fn moment_errors(r: &Results, zeta: f64) -> (f64, f64, f64) {
    let h = r.steps.last().unwrap().height.unwrap();
    let (m1, m3) = eq62(h, zeta);
    let (mut main, mut bulk2, mut half2) = (0.0f64, 0.0f64, 0.0f64);
    let joint_spacing = 1.0 / 8.0;
    for rod in &r.final_state.rods {
        let sign = |v: &[f64]| v.iter().sum::<f64>().signum();
        let (e1, e3) = (m1 * sign(&rod.kappa1), m3 * sign(&rod.omega));
        let norm = (e1 * e1 + e3 * e3).sqrt();
        for i in 0..rod.m1.len() {
            let d = (rod.m1[i] - e1).hypot(rod.m3[i] - e3);
            main = main.max(d / norm);
            let x = rod.s_curv[i] / joint_spacing;
            let m2 = rod.m2[i].abs() / norm;
            if (x - x.round()).abs() < 1e-9 {
                half2 = half2.max(m2);
            } else {
                bulk2 = bulk2.max(m2);
            }
        }
    }
    (main, bulk2, half2)
}

fn assert_orders(errs: &[f64], what: &str) {
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..=2.2).contains(&p), "{what}: order {p} from {errs:?}");
    }
}

#[test]
fn regularized_ribbon_follows_the_closed_form_through_the_kink() {
    let ms = [4, 8, 16, 32];
    let runs: Vec<Results> = ms
        .iter()
        .map(|&m| solve(&scene(3, 0.2, m, 0.99, 12, "stay")))
        .collect();
    let errs: Vec<f64> = runs.iter().map(error).collect();
    eprintln!("zeta = 0.2: errors {errs:?}");
    assert!(errs[1] <= 3e-3, "err at m = 8: {}", errs[1]);
    assert_orders(&errs, "force");
    // steps bracket the kink closely on both sides (bisection of the crossing step)
    let hs: Vec<f64> = runs[1].steps.iter().map(|s| s.height.unwrap()).collect();
    let below = hs
        .iter()
        .filter(|&&h| h < FRAC_1_SQRT_2)
        .fold(0.0f64, |a, &h| a.max(h));
    let above = hs
        .iter()
        .filter(|&&h| h > FRAC_1_SQRT_2)
        .fold(1.0f64, |a, &h| a.min(h));
    eprintln!("kink bracketed by h = {below} and {above}");
    assert!(
        above - below <= 0.99 / 12.0 / 8.0 + 1e-12,
        "{below} {above}"
    );
    for r in &runs {
        for s in &r.steps {
            assert_eq!(
                s.negative_eigenvalues, 0,
                "zeta = 0.2 is convex: h = {:?}",
                s.height
            );
        }
    }
    // internal moments: degenerate branch at h = 0.99, the other at h = 0.6
    let upper: Vec<(f64, f64, f64)> = runs.iter().map(|r| moment_errors(r, 0.2)).collect();
    let lower: Vec<(f64, f64, f64)> = [4, 8, 16]
        .iter()
        .map(|&m| moment_errors(&solve(&scene(3, 0.2, m, 0.6, 6, "stay")), 0.2))
        .collect();
    eprintln!("moment errors (M1 and M3 in every cell, M2 in full cells, M2 in joint half cells) at h = 0.99: {upper:?}; at h = 0.6: {lower:?}");
    for errs in [&upper[..3], &lower[..]] {
        let main: Vec<f64> = errs.iter().map(|e| e.0).collect();
        assert!(main[1] <= 3e-3, "{main:?}");
        assert_orders(&main, "moments M1, M3");
        // M2 (zero in Eq. 62) is small in the full cells and falls with the mesh
        for w in errs.windows(2) {
            assert!(
                w[0].1 <= 1e-5 && w[1].1 < w[0].1,
                "M2 in the full cells: {errs:?}"
            );
        }
    }
}

#[test]
fn exact_ribbon_converges_at_every_step_and_stays_cylindrical() {
    let ms = [4, 8, 16];
    let mut errs = vec![];
    for &m in &ms {
        let r = solve(&scene(3, 0.0, m, 0.99, 12, "stay"));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let inertia: Vec<(f64, usize, usize)> = r
            .steps
            .iter()
            .map(|s| {
                (
                    s.height.unwrap(),
                    s.negative_eigenvalues,
                    s.zero_eigenvalues,
                )
            })
            .collect();
        eprintln!("zeta = 0, m = {m}: (h, negative, zero) {inertia:?}");
        // the state stays cylindrical: no fraying of the joints' curvatures
        for s in &r.steps {
            let jc = s.joint_curvatures.as_ref().expect("joint_curvatures");
            assert_eq!(jc.rod, "R0");
            assert_eq!(jc.s.len(), 8 - 1 + 2);
            let spread = |v: &[f64]| {
                let (lo, hi) = v
                    .iter()
                    .fold((f64::MAX, f64::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
                (hi - lo) / hi.abs().max(lo.abs())
            };
            assert!(spread(&jc.kappa1_hat) <= 1e-6, "{:?}", jc.kappa1_hat);
            assert!(spread(&jc.omega_hat) <= 1e-6, "{:?}", jc.omega_hat);
        }
        errs.push(error(&r));
    }
    eprintln!("zeta = 0: errors {errs:?}");
    assert!(errs[1] <= 3e-3, "err at m = 8: {}", errs[1]);
    assert_orders(&errs, "force");
}

#[test]
fn the_zeta_term_adds_no_force_in_the_limit() {
    let force = |zeta: f64, m: usize| {
        let r = solve(&scene(3, zeta, m, 0.9, 6, "stay"));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        r.steps.last().unwrap().force_hat.unwrap()
    };
    let mut spreads = vec![];
    for m in [8, 16] {
        let f: Vec<f64> = [0.2, 0.02, 0.002, 0.0]
            .iter()
            .map(|&z| force(z, m))
            .collect();
        let (lo, hi) = f
            .iter()
            .fold((f64::MAX, f64::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
        let spread = (hi - lo) / hi.abs();
        eprintln!("m = {m}: force_hat at h = 0.9 for zeta 0.2, 0.02, 0.002, 0: {f:?}, spread {spread:.3e}");
        spreads.push(spread);
    }
    // measured 6.2e-9 at m = 8 (7.8e-10 at m = 16)
    assert!(spreads[0] <= 1.9e-8, "{spreads:?}");
    assert!(spreads[1] < spreads[0], "{spreads:?}");
}

#[test]
fn ribbons_in_cases_1_2_4_complete_or_stop_with_a_message() {
    for case in [1, 2, 4] {
        for zeta in [0.2, 0.0] {
            let (code, res, _dir) = run_cli(&scene(case, zeta, 4, 0.99, 6, "stay"), &[]);
            let res = res.expect("results.json");
            let status = res["status"].as_str().unwrap();
            eprintln!(
                "case {case}, zeta {zeta}: exit {code:?}, {status}, {} steps, {}",
                res["steps"].as_array().unwrap().len(),
                res["failure"]
            );
            match code {
                Some(0) => assert_eq!(status, "complete"),
                Some(3) => {
                    assert_eq!(status, "incomplete");
                    assert!(!res["failure"].as_str().unwrap().is_empty());
                }
                other => panic!("case {case} zeta {zeta}: exit {other:?}"),
            }
            for s in res["steps"].as_array().unwrap() {
                for key in ["force_hat", "energy", "residual"] {
                    assert!(
                        s[key].as_f64().is_some_and(f64::is_finite),
                        "{key}: {}",
                        s[key]
                    );
                }
            }
        }
    }
}

/// The exact ribbon (zeta = 0) in Case 3 at m = 8: followed with `stay`, the
/// cylinder is a saddle (one negative eigenvalue) at the four steps between
/// h = 0.714 and 0.827 (measured); with `leave` the run leaves it at the first
/// of them and every state reached is stable. Where the cylinder is a saddle the
/// `leave` states are frayed: the joints' |kappa1^| spread, (max - min)/max,
/// measured 0.033, 0.116, 0.153, 0.144, and their energy is below the
/// cylinder's (by 2.0e-7 .. 6.9e-6 relative); where the cylinder is stable they are the
/// cylinder (the same energy, joint spread at round-off).
#[test]
fn exact_ribbon_with_leave_finds_the_frayed_states_and_they_are_stable() {
    let stay = solve(&scene(3, 0.0, 8, 0.99, 12, "stay"));
    let leave = solve(&scene(3, 0.0, 8, 0.99, 12, "leave"));
    assert_eq!(stay.status, "complete", "{:?}", stay.failure);
    assert_eq!(leave.status, "complete", "{:?}", leave.failure);
    let saddles: Vec<f64> = stay
        .steps
        .iter()
        .filter(|s| s.negative_eigenvalues > 0)
        .map(|s| s.height.unwrap())
        .collect();
    eprintln!("stay: saddle steps at h = {saddles:?}");
    assert_eq!(saddles.len(), 4, "{saddles:?}");
    assert!(saddles.iter().all(|&h| (0.71..0.83).contains(&h)));
    let spread = |v: &[f64]| {
        let a: Vec<f64> = v.iter().map(|x| x.abs()).collect();
        let hi = a.iter().copied().fold(0.0, f64::max);
        (hi - a.iter().copied().fold(f64::MAX, f64::min)) / hi
    };
    let (mut left, mut frayed) = (0, 0);
    for s in &leave.steps {
        let h = s.height.unwrap();
        // every state reached with `leave` is stable
        assert_eq!(s.negative_eigenvalues, 0, "h = {h}");
        if let Some(sad) = &s.left_saddle {
            left += 1;
            assert!(
                s.energy < sad.energy,
                "{} vs saddle {}",
                s.energy,
                sad.energy
            );
        }
        let joints = spread(&s.joint_curvatures.as_ref().unwrap().kappa1_hat);
        let Some(c) = stay
            .steps
            .iter()
            .find(|c| (c.height.unwrap() - h).abs() < 1e-12)
        else {
            continue;
        };
        eprintln!(
            "h = {h:.4}: cylindrical E = {:.9} F^ = {:.6} (negative {}), leave E = {:.9} F^ = {:.6}, joint |kappa1^| spread {joints:.4}",
            c.energy,
            c.force_hat.unwrap(),
            c.negative_eigenvalues,
            s.energy,
            s.force_hat.unwrap(),
        );
        if c.negative_eigenvalues > 0 {
            frayed += 1;
            assert!(joints >= 1e-2, "h = {h}: not frayed, spread {joints:e}");
            assert!(
                c.energy - s.energy >= 6e-8 * c.energy,
                "h = {h}: {} not below the cylinder's {}",
                s.energy,
                c.energy
            );
        } else {
            assert!(
                joints <= 1e-6,
                "h = {h}: frayed where the cylinder is stable"
            );
            assert!((s.energy - c.energy).abs() <= 1e-12 * c.energy, "h = {h}");
        }
    }
    eprintln!("leave: left {left} times, {frayed} frayed states");
    assert!(left >= 1);
    assert_eq!(frayed, saddles.len());
}
