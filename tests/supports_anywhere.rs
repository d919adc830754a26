//! Supports anywhere: interior supports (translations and rotations at an arc
//! length), hinges about a world axis, and `torsion_locked` ends (bending
//! free, twist held by a swing-twist split).

mod common;
use common::*;

/// Two equal spans L_s = 1/2 under a uniform load q (q L_s^3/B1 = 1.25e-5):
/// the left end pinned (translation fixed, `torsion_locked`: the twist about
/// the beam's axis is its only rotation the others leave free), the middle and
/// the right supports rollers (translation fixed across the beam, free along
/// it). Beam theory: the middle reaction 5 q L_s/4, the end reactions
/// 3 q L_s/8. Meshed by `edge_length` h = 1/16, 1/32, 1/64 (nested: the
/// middle support is a node of each), the reactions converge at order 2.
#[test]
fn continuous_beam_on_three_supports_gives_its_reactions_at_order_two() {
    let q = 1e-4;
    let beam = |h: f64| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "torsion_locked"}},
              {{"rod": "A", "s": 0.5, "translation": ["y", "z"], "rotation": "free"}},
              {{"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "free"}}],
 "loads": [{{"rod": "A", "distributed": [0, 0, -{q}]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edge_length": {h}}}, "continuation": {{"steps": 1}}}}"#
        )
    };
    let ls = 0.5;
    let (mid, end) = (5.0 * q * ls / 4.0, 3.0 * q * ls / 8.0);
    let mut errs = vec![];
    for h in [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0] {
        let r = solve(&beam(h));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let s = r.steps.last().unwrap();
        // stable, and no free twist about the axis (torsion_locked holds it)
        assert_eq!(s.negative_eigenvalues, 0);
        assert_eq!(s.zero_eigenvalues, 0);
        let z: Vec<f64> = s.reactions.iter().map(|x| x.force[2]).collect();
        assert_eq!(s.reactions[1].end, "interior");
        assert_eq!(s.reactions[1].s, Some(0.5));
        // equilibrium: the reactions carry the whole load q L, to the residual
        assert!((z.iter().sum::<f64>() - q).abs() <= 1e-12, "{z:?}");
        errs.push([
            (z[0] - end).abs() / end,
            (z[1] - mid).abs() / mid,
            (z[2] - end).abs() / end,
        ]);
    }
    eprintln!(
        "relative errors of the reactions (start, middle, end) at h = 1/16, 1/32, 1/64: {errs:?}"
    );
    for w in errs.windows(2) {
        for (a, b) in w[0].iter().zip(&w[1]) {
            let o = order(*a, *b);
            assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
        }
    }
    assert!(errs[2].iter().all(|&e| e <= 1e-3), "{errs:?}");
}

/// An interior support where no uniform mesh has a node (s = 0.37 on a rod of
/// `edges: 8`): the mesh places one, and the supported point keeps its
/// held coordinates while the rest of the rod moves (a propped cantilever).
#[test]
fn an_interior_support_places_its_node_and_holds_it() {
    let text = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1, 0, 0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "A", "s": 0.37, "translation": ["z"], "rotation": "free"}],
 "loads": [{"rod": "A", "end": "end", "force": [0, 0, -1e-3]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 8}, "continuation": {"steps": 1}}"#;
    let r = solve(text);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let rod = &r.final_state.rods[0];
    let k = rod
        .s
        .iter()
        .position(|&v| (v - 0.37).abs() < 1e-12)
        .expect("a node at s = 0.37");
    assert!(rod.positions[k][2].abs() <= 1e-12, "{:?}", rod.positions[k]);
    assert!(rod.positions.last().unwrap()[2] < -1e-5);
}

/// A torsion-locked end leaves bending free: a cantilever clamped at s = 0
/// whose free end is `torsion_locked` (translation free) bends under a tip
/// force in 3D exactly as the free cantilever (a straight rod under a tip
/// force does not twist), to round-off; on a quarter-circle arc in the x-y
/// plane, whose tip force twists it, the locked end carries a reaction twist:
/// the twist rate in its last cell differs from the free end's (measured
/// -9.8e-2 against -4.2e-4).
#[test]
fn torsion_locked_ends_bend_freely_and_hold_the_twist() {
    let scene = |rotation: &str, shape: &str| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {shape}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": [], "rotation": "{rotation}"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [0.1, 0.3, -0.5]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
 "mesh": {{"edges": 32}}, "continuation": {{"steps": 4}}}}"#
        )
    };
    let straight = r#"{"straight": {"from": [0,0,0], "to": [1, 0, 0]}}"#;
    let free = solve(&scene("free", straight));
    let locked = solve(&scene("torsion_locked", straight));
    assert_eq!(free.status, "complete", "{:?}", free.failure);
    assert_eq!(locked.status, "complete", "{:?}", locked.failure);
    let tip = |r: &rodnet::Results| *r.final_state.rods[0].positions.last().unwrap();
    let (a, b) = (tip(&free), tip(&locked));
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() <= 1e-9, "{a:?} vs {b:?}");
    }
    assert!(a[2] < -0.05, "the tip force bends the rod: {a:?}");
    // a quarter circle of radius 2/pi in the x-y plane (a polyline of 33 points)
    let pts: Vec<String> = (0..=32)
        .map(|i| {
            let t = std::f64::consts::FRAC_PI_2 * i as f64 / 32.0;
            let r = 2.0 / std::f64::consts::PI;
            format!("[{}, {}, 0]", r * t.sin(), r * (1.0 - t.cos()))
        })
        .collect();
    let arc = format!(r#"{{"polyline": [{}]}}"#, pts.join(", "));
    let omega_end = |r: &rodnet::Results| *r.final_state.rods[0].omega.last().unwrap();
    let free = solve(&scene("free", &arc));
    let locked = solve(&scene("torsion_locked", &arc));
    assert_eq!(free.status, "complete", "{:?}", free.failure);
    assert_eq!(locked.status, "complete", "{:?}", locked.failure);
    // the twisting moment reaches the free end only through the last cell; a
    // locked end carries a reaction twist, so the two differ there
    let (wf, wl) = (omega_end(&free), omega_end(&locked));
    eprintln!("end twist rate: free {wf:.3e}, torsion_locked {wl:.3e}");
    assert!((wf - wl).abs() > 1e-3 * wf.abs().max(1e-6), "{wf} vs {wl}");
}

/// An interior clamp at s = 1/2 of a free-free rod, a tip force P along -e3
/// (P L^2/B = 1e-4): the outer half is a cantilever of length a = 1/2 (tip
/// deflection P a^3/(3B)), the inner half carries nothing and does not move.
/// The clamp is a body at the node the rod meets through two half-cells; its
/// reaction is the force P e3 and the moment -P a e2 (on the rod, world
/// axes: it balances the load's moment about the clamp). Tip deflection at 8, 16, 32 edges: order 2.
#[test]
fn an_interior_clamp_holds_the_rod_like_a_wall() {
    let p = 1e-4;
    let rod = |n: usize| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "s": 0.5, "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [0, 0, -{p}]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {n}}}, "continuation": {{"steps": 1}}}}"#
        )
    };
    let exact = p * 0.125 / 3.0;
    let mut errs = vec![];
    for n in [8, 16, 32] {
        let r = solve(&rod(n));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let x = &r.final_state.rods[0].positions;
        // the unloaded half: the initial positions (s = k/n along e1)
        for (k, q) in x.iter().enumerate().take(n / 2 + 1) {
            let d = (q[0] - k as f64 / n as f64).abs() + q[1].abs() + q[2].abs();
            assert!(d <= 1e-14, "node {k} moved by {d:e}");
        }
        let s = r.steps.last().unwrap();
        assert_eq!(s.reactions.len(), 1);
        let re = &s.reactions[0];
        assert!((re.force[2] - p).abs() <= 1e-12 && re.force[0].abs() <= 1e-12);
        let m = re.moment;
        // it balances the load's moment about the clamp, (a e1) x (-P e3) = P a e2
        assert!((m[1] + p * 0.5).abs() <= 1e-9 * p, "{m:?}");
        errs.push((-x[n][2] - exact).abs() / exact);
    }
    eprintln!("interior clamp: relative tip errors at 8, 16, 32 edges: {errs:?}");
    for w in errs.windows(2) {
        let o = order(w[0], w[1]);
        assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
    }
}

/// A hinge about e3 at the start of a rod along e1 (translation fixed), and
/// at the end a roller that holds only y. Loads at s = 1/2: V along -e3 and
/// H along e2 (V L^2/B = H L^2/B = 1e-4). In the vertical plane the hinge
/// holds the rotation (a cantilever: tip deflection V a^2 (3L - a)/(6B),
/// a = 1/2); in the horizontal plane it turns freely (simply supported:
/// midspan deflection H L^3/(48B)); the twist about e1 is held (no free
/// rigid motion). Order 2 in both over 16, 32, 64 edges. A clamp would hold
/// the horizontal rotation too, a free end would leave the twist free.
#[test]
fn a_hinge_turns_about_its_world_axis_only() {
    let (v, h) = (1e-4, 1e-4);
    let rod = |n: usize| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": {{"about": [0, 0, 2]}}}},
              {{"rod": "A", "end": "end", "translation": ["y"], "rotation": "free"}}],
 "loads": [{{"rod": "A", "s": 0.5, "force": [0, {h}, -{v}]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {n}}}, "continuation": {{"steps": 1}}}}"#
        )
    };
    let vertical = v * 0.25 * 2.5 / 6.0;
    let horizontal = h / 48.0;
    let mut errs = vec![];
    for n in [16, 32, 64] {
        let r = solve(&rod(n));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let s = r.steps.last().unwrap();
        assert_eq!((s.negative_eigenvalues, s.zero_eigenvalues), (0, 0));
        let x = &r.final_state.rods[0].positions;
        errs.push((
            (-x[n][2] - vertical).abs() / vertical,
            (x[n / 2][1] - horizontal).abs() / horizontal,
        ));
        // the hinge's reaction moment has no component along its axis
        let m = s.reactions[0].moment;
        assert!(m[2].abs() <= 1e-12 && m[1].abs() > 1e-6, "{m:?}");
    }
    eprintln!(
        "hinge: relative errors (vertical tip, horizontal midspan) at 16, 32, 64 edges: {errs:?}"
    );
    for w in errs.windows(2) {
        for (a, b) in [(w[0].0, w[1].0), (w[0].1, w[1].1)] {
            let o = order(a, b);
            assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
        }
    }
}

/// Bad input for interior supports, hinges and torsion_locked names its JSON path.
#[test]
fn bad_supports_anywhere_are_rejected_with_their_path() {
    let good = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1, 0, 0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "torsion_locked"},
              {"rod": "A", "s": 0.5, "translation": ["y", "z"], "rotation": "free"},
              {"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "free"}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 8}, "continuation": {"steps": 1}}"#;
    assert!(rodnet::parse(good.as_bytes()).is_ok());
    // the interior support with another rotation condition (and `rotate`)
    let interior = |rotation: &str| {
        good.replace(
            r#""s": 0.5, "translation": ["y", "z"], "rotation": "free""#,
            &format!(r#""s": 0.5, "translation": ["y", "z"], {rotation}"#),
        )
    };
    let cases = [
        (good.replace(r#""s": 0.5"#, r#""s": 1.5"#), "supports[1].s"),
        (good.replace(r#""s": 0.5"#, r#""s": 0.0"#), "supports[1].s"),
        (
            good.replace(r#""s": 0.5"#, r#""s": 0.5, "end": "end""#),
            "supports[1].s",
        ),
        (good.replace(r#""s": 0.5, "#, ""), "supports[1].end"),
        (
            interior(r#""rotation": "torsion_locked""#),
            "supports[1].rotation",
        ),
        (
            interior(r#""rotation": {"about": [0, 0, 0]}"#),
            "supports[1].rotation.about",
        ),
        (
            interior(r#""rotation": {"about": [0, 1]}"#),
            "supports[1].rotation.about",
        ),
        (
            interior(r#""rotation": "free", "rotate": [0, 1, 0]"#),
            "supports[1].rotate",
        ),
        (
            good.replace(
                r#""rotation": "torsion_locked"}"#,
                r#""rotation": "torsion_locked", "rotate": [1, 0, 0]}"#,
            ),
            "supports[0].rotate",
        ),
    ];
    rejected_at(good, &cases);
}
