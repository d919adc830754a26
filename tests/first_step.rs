//! The first step of a network whose straight rods are shortened: the rule of
//! the whole structure (`continuation::onset`: the lowest modes of the linear
//! buckling pencil, amplitudes that meet each chain's shortening), and the
//! user's `imperfection` that replaces it.

mod common;
use common::{order, rejected_at, solve};
use rodnet::analytic::elastica::energy_for_shortening;

/// Two straight rods of length 1 crossing at their midpoints, pin-jointed there
/// about e3, all four ends clamped, one end of each moved in by 0.2 in 20 steps.
fn pinned_x(b2: f64) -> String {
    format!(
        r#"{{"rods": [{{"name": "X", "shape": {{"straight": {{"from": [-0.5,0,0], "to": [0.5,0,0]}}}}}},
          {{"name": "Y", "shape": {{"straight": {{"from": [0,-0.5,0], "to": [0,0.5,0]}}}}}}],
 "supports": [{{"rod": "X", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "X", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.2, 0, 0]}},
              {{"rod": "Y", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "Y", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, -0.2, 0]}}],
 "joints": [{{"rods": ["X", "Y"], "s": [0.5, 0.5], "kind": "pin", "axis": [0, 0, 1]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": {b2}, "B3": 0.77, "rest": "straight"}},
 "solver": {{"on_saddle": "leave"}},
 "mesh": {{"edges": 32}}, "continuation": {{"steps": 20}}}}"#
    )
}

/// The pin-jointed X (issue "Any rod network, part 3"): today's rule lands its
/// first step on a stable dome, both rods buckled upwards as one clamped
/// elastica each (the pin about e3 carries nothing by symmetry), so the energy
/// is 2 E_clamped(Delta) at every step; the per-rod sin^2 seed it replaces
/// landed on a state with 76 negative eigenvalues. The 1% is the issue's
/// bound; at 32 edges the measured error is -0.32% at every step (the
/// discretization error of the clamped elastica's energy at this mesh).
#[test]
fn pinned_x_buckles_as_one_dome() {
    for b2 in [1.0, 1.3] {
        let r = solve(&pinned_x(b2));
        assert_eq!(r.status, "complete", "B2 = {b2}: {:?}", r.failure);
        assert_eq!(r.steps.len(), 20, "B2 = {b2}: the first step was halved");
        for s in &r.steps {
            assert_eq!(s.negative_eigenvalues, 0, "B2 = {b2}, lambda {}", s.lambda);
            assert!(s.left_saddle.is_none(), "B2 = {b2}, lambda {}", s.lambda);
            if b2 == 1.0 {
                let exact = 2.0 * energy_for_shortening(0.2 * s.lambda);
                assert!(
                    (s.energy / exact - 1.0).abs() < 1e-2,
                    "lambda {}: {} against {exact}",
                    s.lambda,
                    s.energy
                );
            }
        }
        // upwards, by the sign rule (projection on e3 positive)
        let mid = r.final_state.rods[0].positions[16];
        assert!(mid[2] > 0.1, "B2 = {b2}: {mid:?}");
    }
}

/// The 5 x 5 gridshell of the issue: rods along x at y = -0.5 .. 0.5 and
/// along y at the same x, length 1.2, pin joints with axis e3 at the 25
/// crossings, all 20 ends translation-fixed and `torsion_locked`, moved
/// inwards along their rods by 0.1 in 20 steps, `leave`; `edges` per rod.
fn gridshell(edges: usize) -> String {
    let cs = [-0.5, -0.25, 0.0, 0.25, 0.5];
    let mut rods = Vec::new();
    let mut supports = Vec::new();
    let mut joints = Vec::new();
    for (i, c) in cs.iter().enumerate() {
        rods.push(format!(
            r#"{{"name": "X{i}", "shape": {{"straight": {{"from": [-0.6, {c}, 0], "to": [0.6, {c}, 0]}}}}}}"#
        ));
        rods.push(format!(
            r#"{{"name": "Y{i}", "shape": {{"straight": {{"from": [{c}, -0.6, 0], "to": [{c}, 0.6, 0]}}}}}}"#
        ));
        for (rod, end, mv) in [
            ("X", "start", "[0.1, 0, 0]"),
            ("X", "end", "[-0.1, 0, 0]"),
            ("Y", "start", "[0, 0.1, 0]"),
            ("Y", "end", "[0, -0.1, 0]"),
        ] {
            supports.push(format!(
                r#"{{"rod": "{rod}{i}", "end": "{end}", "translation": "fixed", "rotation": "torsion_locked", "move": {mv}}}"#
            ));
        }
    }
    for (i, cx) in cs.iter().enumerate() {
        for (j, cy) in cs.iter().enumerate() {
            joints.push(format!(
                r#"{{"rods": ["X{j}", "Y{i}"], "s": [{}, {}], "kind": "pin", "axis": [0, 0, 1]}}"#,
                cx + 0.6,
                cy + 0.6
            ));
        }
    }
    let scene = format!(
        r#"{{"rods": [{}], "supports": [{}], "joints": [{}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "solver": {{"on_saddle": "leave"}}, "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 20}}}}"#,
        rods.join(","),
        supports.join(","),
        joints.join(",")
    );
    scene
}

/// The 5 x 5 gridshell of the issue at 24 edges per rod (one node every 0.05,
/// the joints on nodes): 5 rods along x and 5 along y of length 1.2, pins about
/// e3 at all 25 crossings, all 20 ends fixed in translation and torsion-locked,
/// moved inwards along their rods by 0.1 in 20 steps. The first step combines
/// the pencil's modes so that each of the 10 chains gets its own shortening:
/// Newton converges from it in a few iterations, and the run is complete and
/// stable at every step, a dome symmetric under the square's quarter turn.
#[test]
fn gridshell_rises_as_a_symmetric_dome() {
    let scene = gridshell(24);
    let r = solve(&scene);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert_eq!(r.steps.len(), 20, "the first step was halved");
    assert!(r.steps[0].iterations <= 10, "{}", r.steps[0].iterations);
    for s in &r.steps {
        assert_eq!(s.negative_eigenvalues, 0, "lambda {}", s.lambda);
    }
    // rods X_j (y = cs[j]) and Y_i (x = cs[i]) alternate in the list
    let rod = |name: &str| {
        r.final_state
            .rods
            .iter()
            .find(|x| x.name == name)
            .unwrap()
            .positions
            .clone()
    };
    let apex = rod("X2")[12];
    assert!(apex[2] > 0.2, "{apex:?}");
    // the quarter turn (x, y) -> (-y, x) maps the point at s on X_i onto the
    // point at s on Y_(4-i)
    for i in 0..5 {
        let (x, y) = (rod(&format!("X{i}")), rod(&format!("Y{}", 4 - i)));
        for (k, (p, image)) in x.iter().zip(&y).enumerate() {
            let turned = [-p[1], p[0], p[2]];
            for c in 0..3 {
                assert!(
                    (turned[c] - image[c]).abs() < 1e-8,
                    "X{i}[{k}] turned {turned:?} against Y{}[{k}] {image:?}",
                    4 - i
                );
            }
        }
    }
}

/// The same gridshell's joints at every step: each joint is in equilibrium
/// (the forces and the moments its members receive sum to zero) and each pin
/// passes no moment about its current axis (the body's d2) to either member,
/// both to 1e-8 in the scaled units (forces B/L^2, moments B/L), against
/// reactions of order 10 to 100.
#[test]
fn gridshell_joints_are_in_equilibrium_and_pins_pass_no_moment_about_their_axes() {
    let scene = rodnet::scene::parse(gridshell(24).as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let s = &pb.structure;
    let mut sys = rodnet::evaluation::System::new(s);
    let opts = rodnet::driver::options(&scene);
    let (fs, ms) = (
        s.reference_stiffness / s.reference_length.powi(2),
        s.reference_stiffness / s.reference_length,
    );
    let mut worst = [0.0f64; 3];
    let mut largest: f64 = 0.0;
    let out = rodnet::continuation::run(&mut sys, pb.state.clone(), &opts, |st, rec, _| {
        for (j, per_member) in s.joints.iter().zip(&rec.joint_reactions) {
            let mut sum = [0.0; 6];
            for (&b, r) in j.bodies.iter().zip(per_member) {
                let axis = st.body_frames[b].column(1);
                let m = nalgebra::Vector3::new(r[3], r[4], r[5]);
                worst[2] = worst[2].max(m.dot(&axis).abs() / ms);
                for k in 0..6 {
                    sum[k] += r[k];
                }
                largest = largest.max(r.iter().map(|v| v.abs()).fold(0.0, f64::max));
            }
            worst[0] = worst[0].max(sum[..3].iter().map(|v| v.abs() / fs).fold(0.0, f64::max));
            worst[1] = worst[1].max(sum[3..].iter().map(|v| v.abs() / ms).fold(0.0, f64::max));
        }
        true
    });
    assert!(out.failure.is_none(), "{:?}", out.failure);
    eprintln!("gridshell joints: largest reaction {largest:.3e}; worst |sum F|, |sum M|, |M . axis| {worst:?}");
    assert!(largest > 1.0, "{largest}");
    for w in worst {
        assert!(w <= 1e-8, "{worst:?}");
    }
}

/// The gridshell's apex (the centre node, where X2 and Y2 cross) converges:
/// on 24, 48 and 96 edges per rod the observed order of its height is at
/// least 1.7 (measured 3.7: 0.2854400356, 0.2854855839, 0.2854891939; 192
/// edges give 0.2854889326, a change of 2.6e-7, about the Richardson estimate
/// 3.6e-6/(2^3.7 - 1) = 3.1e-7 at 96). The torsion-locked ends are what
/// decided it: holding the end edge's angle (at h/2 from the end) instead of
/// the end node's gave orders 0.4 and 0.8.
#[test]
fn gridshell_apex_converges_at_order_two() {
    let apex = |edges: usize| {
        let r = solve(&gridshell(edges));
        assert_eq!(r.status, "complete", "{edges}: {:?}", r.failure);
        let x2 = &r
            .final_state
            .rods
            .iter()
            .find(|x| x.name == "X2")
            .unwrap()
            .positions;
        x2[edges / 2][2]
    };
    let h: Vec<f64> = [24, 48, 96].into_iter().map(apex).collect();
    let o = order(h[1] - h[0], h[2] - h[1]);
    let richardson = (h[2] - h[1]) / (2f64.powf(o) - 1.0);
    eprintln!("gridshell apex {h:?}: observed order {o:.2}, Richardson error estimate at 96 edges {richardson:.1e}");
    assert!(o >= 1.7, "order {o}: {h:?}");
}

/// `imperfection` replaces the rule: mode 1 with a negative amplitude buckles
/// the clamped rod downwards, on the mirror image of the rule's branch (the
/// same forces to 1e-9 relative after the first step); bad values are refused
/// at their field.
#[test]
fn imperfection_chooses_the_side() {
    let rod = |extra: &str| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1,0,0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.1, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.3, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": 32}}, "continuation": {{"steps": 5}}{extra}}}"#
        )
    };
    let rule = solve(&rod(""));
    let down = solve(&rod(r#", "imperfection": {"mode": 1, "amplitude": -0.01}"#));
    assert_eq!(rule.status, "complete");
    assert_eq!(down.status, "complete");
    let (a, b) = (
        rule.final_state.rods[0].positions[16],
        down.final_state.rods[0].positions[16],
    );
    assert!(a[2] > 0.1 && b[2] < -0.1, "{a:?} {b:?}");
    assert!((a[2] + b[2]).abs() < 1e-8, "{a:?} {b:?}");
    for (s, t) in rule.steps.iter().zip(&down.steps).skip(1) {
        let (f, g) = (s.force.unwrap(), t.force.unwrap());
        assert!((f / g - 1.0).abs() < 1e-9, "lambda {}: {f} {g}", s.lambda);
    }
    let good = rod(r#", "imperfection": {"mode": 1, "amplitude": 0.01}"#);
    rejected_at(
        &good,
        &[
            (
                good.replace(r#""mode": 1"#, r#""mode": 0"#),
                "imperfection.mode",
            ),
            (
                good.replace(r#""amplitude": 0.01"#, r#""amplitude": 0"#),
                "imperfection.amplitude",
            ),
        ],
    );
}
