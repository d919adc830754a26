//! Networks, part 2: closed rods (circles, closed polylines, the seam's
//! twist), arcs, joints of any valence, and their bad input.

mod common;
use common::*;
use std::f64::consts::PI;

/// A ring of radius 1 in the x-z plane (normal e2, s = 0 at the bottom),
/// B1 = B2 = 1, clamped at the bottom, a dead force P = 1e-4 down at the top.
fn pinched_ring(edges: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "ring", "closed": true, "shape": {{"circle": {{"center": [0,0,0], "radius": 1.0, "normal": [0,1,0], "start": [0,0,-1]}}}}}}],
 "supports": [{{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "ring", "s": {PI}, "force": [0, 0, -1e-4]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
 "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 1}}}}"#
    )
}

/// The pinched ring: the top point moves down by (pi/4 - 2/pi) P R^3/B1
/// (inextensible ring, bending alone). Order 2 over 16, 32, 64 edges (the
/// circle's nodes are at equal arc length; the top is a node of each).
#[test]
fn a_pinched_ring_closes_by_the_classical_amount_at_order_two() {
    let exact = (PI / 4.0 - 2.0 / PI) * 1e-4;
    let mut errs = vec![];
    for n in [16, 32, 64] {
        let r = solve(&pinched_ring(n));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let rod = &r.final_state.rods[0];
        // a closed rod lists its first node again at s = L
        assert_eq!(rod.positions.len(), n + 1);
        assert_eq!(rod.positions[0], rod.positions[n]);
        let top = rod.positions[n / 2];
        errs.push(((1.0 - top[2]) - exact).abs() / exact);
        let s = r.steps.last().unwrap();
        assert_eq!((s.negative_eigenvalues, s.zero_eigenvalues), (0, 0));
        assert!((s.reactions[0].force[2] - 1e-4).abs() <= 1e-12);
        // each side of the ring carries half the load: the internal force at
        // s = pi R/2 (local in the cells on either side of an edge, so a
        // closed rod's is found like an open one's)
        let side = rod
            .s_curv
            .iter()
            .position(|&x| (x - PI / 2.0).abs() <= 1e-9)
            .expect("a sample at pi/2");
        let nz = rod.n[side][2];
        assert!((nz.abs() - 0.5e-4).abs() <= 1e-3 * 0.5e-4, "{nz:e}");
    }
    eprintln!("pinched ring: relative errors at 16, 32, 64 edges: {errs:?}");
    for w in errs.windows(2) {
        let o = order(w[0], w[1]);
        assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
    }
}

/// A ring pulled open: clamped at the bottom, the top point (translation
/// fixed) moved up by 0.1 R. A closed polyline through the 64 nodes of the
/// circle, with d2 = -e_r at its edges' midpoints, is the same discrete rod as
/// the `circle` shape: the same state and reactions to round-off (1e-12).
#[test]
fn a_closed_polyline_on_a_circle_is_the_circle() {
    let n = 64;
    let rest = r#"
 "supports": [{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"},
              {"rod": "ring", "s": SHALF, "translation": "fixed", "rotation": "free", "move": [0, 0, 0.1]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.5, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 64}, "continuation": {"steps": 4}}"#;
    // counterclockwise about e2 from the bottom: towards -e1 first
    let point = |phi: f64| [-phi.sin(), 0.0, -phi.cos()];
    let pts: Vec<String> = (0..n)
        .map(|k| {
            let p = point(2.0 * PI * k as f64 / n as f64);
            format!("[{:e}, {:e}, {:e}]", p[0], p[1], p[2])
        })
        .collect();
    let d2: Vec<String> = (0..n)
        .map(|k| {
            let p = point(2.0 * PI * (k as f64 + 0.5) / n as f64);
            format!("[{:e}, {:e}, {:e}]", -p[0], -p[1], -p[2])
        })
        .collect();
    let chord = 2.0 * (PI / n as f64).sin();
    let circle = format!(
        r#"{{"rods": [{{"name": "ring", "closed": true, "shape": {{"circle": {{"center": [0,0,0], "radius": 1.0, "normal": [0,1,0], "start": [0,0,-1]}}}}}}],{}"#,
        rest.replace("SHALF", &PI.to_string())
    );
    let polyline = format!(
        r#"{{"rods": [{{"name": "ring", "closed": true, "shape": {{"polyline": [{}]}}, "d2": [{}]}}],{}"#,
        pts.join(", "),
        d2.join(", "),
        rest.replace("SHALF", &(chord * (n / 2) as f64).to_string())
    );
    let (a, b) = (solve(&circle), solve(&polyline));
    assert_eq!(a.status, "complete", "{:?}", a.failure);
    assert_eq!(b.status, "complete", "{:?}", b.failure);
    let (ra, rb) = (&a.final_state.rods[0], &b.final_state.rods[0]);
    let mut worst = 0.0f64;
    for (p, q) in ra.positions.iter().zip(&rb.positions) {
        for k in 0..3 {
            worst = worst.max((p[k] - q[k]).abs());
        }
    }
    let (fa, fb) = (a.steps.last().unwrap(), b.steps.last().unwrap());
    let dr = (0..3)
        .map(|k| (fa.reactions[1].force[k] - fb.reactions[1].force[k]).abs())
        .fold(0.0, f64::max);
    eprintln!("closed polyline against circle: positions {worst:e}, top reaction {dr:e}");
    assert!(worst <= 1e-12, "{worst:e}");
    assert!(dr <= 1e-12 * fa.reactions[1].force[2].abs(), "{dr:e}");
    // the ring opened: the top point rose by the move
    assert!((ra.positions[n / 2][2] - 1.1).abs() <= 1e-12);
}

/// Four straight arms of length 1 along +-e1, +-e2, meeting at the origin,
/// each clamped at its outer end (rotation held, free to slide along its own
/// axis: clamped outer ends fixed in all directions would lock the
/// inextensible cross), a dead load P = 1e-4 at the centre along -e3.
fn star(kind: &str, edges: usize) -> String {
    let arms = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let rods: Vec<String> = arms
        .iter()
        .enumerate()
        .map(|(i, (c, s))| {
            format!(r#"{{"name": "A{i}", "shape": {{"straight": {{"from": [{c}, {s}, 0], "to": [0, 0, 0]}}}}}}"#)
        })
        .collect();
    let supports: Vec<String> = arms
        .iter()
        .enumerate()
        .map(|(i, (c, _))| {
            let across = if *c != 0 { r#"["y", "z"]"# } else { r#"["x", "z"]"# };
            format!(r#"{{"rod": "A{i}", "end": "start", "translation": {across}, "rotation": "clamped"}}"#)
        })
        .collect();
    let axis = if kind == "pin" {
        r#", "axis": [0, 0, 3]"#
    } else {
        ""
    };
    format!(
        r#"{{"rods": [{}], "supports": [{}],
 "joints": [{{"rods": ["A0", "A1", "A2", "A3"], "s": [1, 1, 1, 1], "kind": "{kind}"{axis}}}],
 "loads": [{{"rod": "A0", "end": "end", "force": [0, 0, -1e-4]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 1}}}}"#,
        rods.join(", "),
        supports.join(", ")
    )
}

/// The valence-4 weld: by symmetry each arm is clamped at both ends with its
/// centre end free to move across, under P/4: deflection P L^3/(48 B1), order
/// 2 over 8, 16, 32 edges; the four members' forces sum to the load and their
/// moments to zero (1e-8 of P and P L). The valence-4 pin about e3 gives the
/// same deflection (the arms' rotations about the axis are not loaded), and
/// its moments on the members about the axis vanish.
#[test]
fn joints_of_valence_four_carry_a_central_load() {
    let (p, exact) = (1e-4, 1e-4 / 48.0);
    for kind in ["weld", "pin"] {
        let mut errs = vec![];
        for n in [8, 16, 32] {
            let r = solve(&star(kind, n));
            assert_eq!(r.status, "complete", "{kind}: {:?}", r.failure);
            let s = r.steps.last().unwrap();
            assert_eq!(
                (s.negative_eigenvalues, s.zero_eigenvalues),
                (0, 0),
                "{kind}"
            );
            let centre = *r.final_state.rods[0].positions.last().unwrap();
            errs.push((-centre[2] - exact).abs() / exact);
            let j = &r.final_state.joints[0];
            let sum = |key: &str, k: usize| -> f64 {
                j[key]
                    .as_object()
                    .unwrap()
                    .values()
                    .map(|v| v[k].as_f64().unwrap())
                    .sum()
            };
            assert_eq!(j["force_on"].as_object().unwrap().len(), 4);
            for k in 0..3 {
                let load = if k == 2 { -p } else { 0.0 };
                assert!((sum("force_on", k) - load).abs() <= 1e-8 * p, "{kind}");
                assert!(sum("moment_on", k).abs() <= 1e-8 * p, "{kind}");
            }
            if kind == "pin" {
                for v in j["moment_on"].as_object().unwrap().values() {
                    assert!(v[2].as_f64().unwrap().abs() <= 1e-12 * p, "{v}");
                }
            }
        }
        eprintln!("valence-4 {kind}: relative errors at 8, 16, 32 edges: {errs:?}");
        for w in errs.windows(2) {
            let o = order(w[0], w[1]);
            assert!((1.9..=2.1).contains(&o), "{kind}: order {o}: {errs:?}");
        }
    }
}

/// Two polylines of 32 edges along e1 and e2 crossing at their midpoints,
/// each with a bump (1 - cos)/2 of amplitude 0.01 L; the second one's d2 are
/// tilted by 0.01 rad about its axis (so the d2 differ at the joint), ends
/// clamped and moved in by 0.05 L, pinned at the crossing (axis: the normal of
/// the tangents). It solves, is stable, and its energy is within 2% of twice a
/// single clamped rod's under the same shortening (the dome: both rods buckle
/// up together, the pin carries nothing; measured 0.015%) and of twice the
/// clamped elastica's (the work of 16 K(k)^2 B/L^2 over the shortening).
#[test]
fn a_pinned_x_of_bumped_polylines_with_misaligned_d2_buckles_into_a_dome() {
    let n = 32;
    let rod = |name: &str, axis: usize, tilt: f64| {
        let pts: Vec<String> = (0..=n)
            .map(|k| {
                let s = k as f64 / n as f64;
                let mut p = [0.0, 0.0, 0.005 * (1.0 - (2.0 * PI * s).cos())];
                p[axis] = s - 0.5;
                format!("[{}, {}, {}]", p[0], p[1], p[2])
            })
            .collect();
        let mut d2 = [0.0, 0.0, tilt.cos()];
        d2[1 - axis] = tilt.sin();
        let d2s = vec![format!("[{}, {}, {}]", d2[0], d2[1], d2[2]); n];
        format!(
            r#"{{"name": "{name}", "shape": {{"polyline": [{}]}}, "d2": [{}]}}"#,
            pts.join(", "),
            d2s.join(", ")
        )
    };
    let supports = |name: &str, axis: usize| {
        let mut mv = [0.0; 3];
        mv[axis] = -0.05;
        format!(
            r#"{{"rod": "{name}", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "{name}", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [{}, {}, {}]}}"#,
            mv[0], mv[1], mv[2]
        )
    };
    let scene = |rods: &[String], sup: &[String], joints: &str| {
        format!(
            r#"{{"rods": [{}], "supports": [{}], "joints": [{joints}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {n}}}, "continuation": {{"steps": 10}}}}"#,
            rods.join(", "),
            sup.join(", ")
        )
    };
    let (x, y) = (rod("X", 0, 0.0), rod("Y", 1, 0.01));
    let (sx, sy) = (supports("X", 0), supports("Y", 1));
    let pinned = solve(&scene(
        &[x.clone(), y],
        &[sx.clone(), sy],
        r#"{"rods": ["X", "Y"], "s": [0.5, 0.5], "kind": "pin"}"#,
    ));
    let single = solve(&scene(&[x], &[sx], ""));
    assert_eq!(pinned.status, "complete", "{:?}", pinned.failure);
    assert_eq!(single.status, "complete", "{:?}", single.failure);
    let (a, b) = (pinned.steps.last().unwrap(), single.steps.last().unwrap());
    assert_eq!(a.negative_eigenvalues, 0);
    let rel = (a.energy - 2.0 * b.energy).abs() / (2.0 * b.energy);
    // the clamped elastica's energy at Delta = 0.05 L: the work of its end
    // force, the integral of P(delta) over the shortening (Simpson, 200 panels)
    let n_simpson = 200;
    let p = |d: f64| rodnet::analytic::elastica::force_for_shortening(d);
    let dd = 0.05 / n_simpson as f64;
    let elastica = (0..n_simpson)
        .map(|i| {
            let (x0, x1) = (i as f64 * dd, (i + 1) as f64 * dd);
            let p0 = if i == 0 { 4.0 * PI * PI } else { p(x0) };
            dd / 6.0 * (p0 + 4.0 * p(0.5 * (x0 + x1)) + p(x1))
        })
        .sum::<f64>();
    let rel_elastica = (a.energy - 2.0 * elastica).abs() / (2.0 * elastica);
    eprintln!(
        "pinned X: energy {} against twice the single rod's {} (relative {rel:e}) and twice the clamped elastica's {} ({rel_elastica:e})",
        a.energy,
        2.0 * b.energy,
        2.0 * elastica
    );
    assert!(rel <= 0.02, "{rel}");
    assert!(rel_elastica <= 0.02, "{rel_elastica}");
    // the dome: the crossing rose
    let mid = pinned.final_state.rods[0].positions[n / 2];
    assert!(mid[2] > 0.05, "{mid:?}");
}

/// A naturally straight rod closed into a ring (Michell's ring, B1 = B2 = 1,
/// B3 = 0.77, R = 1), clamped at s = pi R, with a twist of 1 rad across its
/// seam: the ring stays planar and the twist spreads uniformly, Omega L = 1,
/// with the energy pi B1/R + B3 alpha^2/(2 L) (bending plus twist). All three
/// converge at order 2 over 16, 32, 64 edges (the discrete ring leaves its
/// plane by 2.4e-3, 5.9e-4, 1.5e-4 R; Omega L errs by 6.6e-3, 1.6e-3, 4.0e-4). (With `rest: initial` the ring
/// is naturally curved and a twist turns its curvature in the material
/// frame: not Michell's problem.)
#[test]
fn a_twist_across_the_seam_spreads_uniformly_round_a_ring() {
    let scene = |n: usize| {
        format!(
            r#"{{"rods": [{{"name": "ring", "closed": true, "twist": {{"angle": 1.0, "stage": 0}}, "shape": {{"circle": {{"center": [0,0,0], "radius": 1.0, "normal": [0,0,1]}}}}}}],
 "supports": [{{"rod": "ring", "s": {PI}, "translation": "fixed", "rotation": "clamped"}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {n}}}, "continuation": {{"steps": 2}}}}"#
        )
    };
    let l = 2.0 * PI;
    let energy = PI + 0.77 / (2.0 * l);
    let (mut errs, mut heights) = (vec![], vec![]);
    for n in [16, 32, 64] {
        let r = solve(&scene(n));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let s = r.steps.last().unwrap();
        assert_eq!(s.negative_eigenvalues, 0);
        let rod = &r.final_state.rods[0];
        let twist = rod
            .omega
            .iter()
            .map(|o| (o * l - 1.0).abs())
            .fold(0.0, f64::max);
        let planar = rod.positions.iter().map(|p| p[2].abs()).fold(0.0, f64::max);
        heights.push(planar);
        errs.push((twist, (s.energy - energy).abs() / energy));
    }
    eprintln!("twisted ring: (max |Omega L - 1|, energy error) at 16, 32, 64 edges: {errs:?}, largest height out of the plane {heights:?}");
    for (w, h) in errs.windows(2).zip(heights.windows(2)) {
        for (a, b) in [(w[0].0, w[1].0), (w[0].1, w[1].1), (h[0], h[1])] {
            let o = order(a, b);
            assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
        }
    }
}

/// Bad input for closed rods, circles, arcs and joints of any valence: exit 2
/// with the JSON path.
#[test]
fn bad_networks_are_rejected_with_their_path() {
    let good = r#"{"rods": [{"name": "ring", "closed": true, "shape": {"circle": {"center": [0,0,0], "radius": 1.0, "normal": [0,0,1]}}},
          {"name": "arch", "shape": {"arc": {"center": [0,0,0], "radius": 1.0, "normal": [0,1,0], "start": [1,0,0], "angle": 3.0}}},
          {"name": "B", "shape": {"straight": {"from": [1,0,0], "to": [2,0,0]}}}],
 "supports": [{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"},
              {"rod": "arch", "end": "end", "translation": "fixed", "rotation": "clamped"},
              {"rod": "B", "end": "end", "translation": "fixed", "rotation": "clamped"}],
 "joints": [{"rods": ["ring", "arch", "B"], "s": [0.0, 0.0, 0.0], "kind": "pin", "axis": [0, 0, 1]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 24}, "continuation": {"steps": 1}}"#;
    let r = solve(good);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let seven = r#"["ring", "ring", "ring", "ring", "ring", "ring", "ring"]"#;
    let cases = [
        (
            good.replace(
                r#""s": 0.0, "translation": "fixed", "rotation": "clamped"}"#,
                r#""end": "start", "translation": "fixed", "rotation": "clamped"}"#,
            ),
            "supports[0].end",
        ),
        (
            good.replace(r#""angle": 3.0"#, r#""angle": 0.0"#),
            "rods[1].shape.arc.angle",
        ),
        (
            good.replace(r#""angle": 3.0"#, r#""angle": 6.3"#),
            "rods[1].shape.arc.angle",
        ),
        (
            good.replace(
                r#""radius": 1.0, "normal": [0,0,1]"#,
                r#""radius": -1.0, "normal": [0,0,1]"#,
            ),
            "rods[0].shape.circle.radius",
        ),
        (
            good.replace(r#""normal": [0,0,1]}"#, r#""normal": [0,0,0]}"#),
            "rods[0].shape.circle.normal",
        ),
        (
            good.replace(r#""start": [1,0,0]"#, r#""start": [0,2,0]"#),
            "rods[1].shape.arc.start",
        ),
        (
            good.replace(
                r#""closed": true, "shape": {"circle""#,
                r#""shape": {"circle""#,
            ),
            "rods[0].closed",
        ),
        (
            good.replace(
                r#""name": "B", "shape""#,
                r#""name": "B", "closed": true, "shape""#,
            ),
            "rods[2].closed",
        ),
        (
            good.replace(
                r#""name": "B", "shape""#,
                r#""name": "B", "twist": 1.0, "shape""#,
            ),
            "rods[2].twist",
        ),
        (
            good.replace(
                r#"["ring", "arch", "B"], "s": [0.0, 0.0, 0.0]"#,
                r#"["ring"], "s": [0.0]"#,
            ),
            "joints[0].rods",
        ),
        (
            good.replace(
                r#"["ring", "arch", "B"], "s": [0.0, 0.0, 0.0]"#,
                &format!(r#"{seven}, "s": [0, 1, 2, 3, 4, 5, 6]"#),
            ),
            "joints[0].rods",
        ),
        (
            good.replace(r#""s": [0.0, 0.0, 0.0]"#, r#""s": [0.0, 0.0]"#),
            "joints[0].s",
        ),
        (
            good.replace(
                r#"["ring", "arch", "B"], "s": [0.0, 0.0, 0.0]"#,
                r#"["ring", "ring", "B"], "s": [0.0, 6.283185307179586, 0.0]"#,
            ),
            "joints[0].s[1]",
        ),
        (
            good.replace(r#""axis": [0, 0, 1]"#, r#""axis": [0, 0, 0]"#),
            "joints[0].axis",
        ),
        (
            good.replace(r#""kind": "pin", "axis""#, r#""kind": "weld", "axis""#),
            "joints[0].axis",
        ),
    ];
    rejected_at(good, &cases);
}

/// Symmetry detection and the new vocabulary: a ring about e3 (closed, with a
/// seam twist; naturally curved: a naturally straight isotropic ring clamped
/// at one point is a mechanism, free to turn about the clamp's tangent while
/// its material frames counter-rotate, with a zero eigenvalue), a valence-3
/// pin (arms clamped at their outer ends, two of them free to slide there in
/// the plane: three arms fixed at both ends would lock the inextensible
/// tripod) and load stages are not in the cell's check, so
/// `symmetry: use` solves them whole (one symbolic analysis) and agrees with
/// `ignore` exactly.
#[test]
fn closed_rods_joints_of_any_valence_and_stages_are_solved_whole() {
    let ring = r#"{"rods": [{"name": "ring", "closed": true, "twist": 0.5, "shape": {"circle": {"center": [0,0,0], "radius": 1.0, "normal": [0,0,1]}}}],
 "supports": [{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"}],
 "loads": [{"rod": "ring", "s": 3.141592653589793, "force": [0, 0, -1e-3], "stage": 1}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 16}, "continuation": {"steps": [2, 2]}, "solver": {"symmetry": "SYM"}}"#;
    let tripod = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [1,0,0], "to": [0,0,0]}}},
          {"name": "B", "shape": {"straight": {"from": [-0.5,0.8660254037844386,0], "to": [0,0,0]}}},
          {"name": "C", "shape": {"straight": {"from": [-0.5,-0.8660254037844386,0], "to": [0,0,0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "B", "end": "start", "translation": ["z"], "rotation": "clamped"},
              {"rod": "C", "end": "start", "translation": ["z"], "rotation": "clamped"}],
 "joints": [{"rods": ["A", "B", "C"], "s": [1, 1, 1], "kind": "pin", "axis": [0, 0, 1]}],
 "loads": [{"rod": "A", "end": "end", "force": [0, 0, -1e-3], "moment": [0, 0, 1e-3]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 8}, "continuation": {"steps": 2}, "solver": {"symmetry": "SYM"}}"#;
    for scene in [ring, tripod] {
        let used = solve(&scene.replace("SYM", "use"));
        let whole = solve(&scene.replace("SYM", "ignore"));
        assert_eq!(used.status, "complete", "{:?}", used.failure);
        assert_eq!(whole.status, "complete", "{:?}", whole.failure);
        assert_eq!(used.statistics.symbolic_factorizations, 1);
        for (ra, rb) in used.final_state.rods.iter().zip(&whole.final_state.rods) {
            assert_eq!(ra.positions, rb.positions);
        }
    }
    // the tripod's pin has two free angles: B and C turn freely about the
    // axis, so the couple about it on A is carried by A alone (to 1e-8 of the
    // couple: the axis has turned with the body, by about 1e-4 rad, and the
    // components are in world axes; measured 1.7e-12)
    let r = solve(&tripod.replace("SYM", "ignore"));
    let m = &r.final_state.joints[0]["moment_on"];
    let about = |rod: &str| m[rod][2].as_f64().unwrap();
    assert!(
        about("B").abs() <= 1e-11 && about("C").abs() <= 1e-11,
        "{m}"
    );
    assert!((about("A") - 1e-3).abs() <= 1e-9, "{m}");
}

/// Arcs and the symmetry cell: four open arcs (radius 1, opening 1 rad, in
/// vertical planes through e3, a quarter turn apart), each clamped at its
/// lower end with a tip load, are one structure under the quarter turn about
/// e3: `symmetry: use` solves the cell (two symbolic analyses) and agrees with
/// `ignore` to 1e-10.
#[test]
fn arcs_enter_the_symmetry_cell() {
    let scene = |sym: &str| {
        let rods: Vec<String> = (0..4)
            .map(|i| {
                let a = std::f64::consts::FRAC_PI_2 * i as f64;
                let (c, s) = (a.cos(), a.sin());
                // the plane through e3 and (c, s, 0): normal (-s, c, 0); start at -e3 from a centre above
                format!(
                    r#"{{"name": "A{i}", "shape": {{"arc": {{"center": [{}, {}, 1], "radius": 1.0, "normal": [{}, {}, 0], "start": [0, 0, -1], "angle": 1.0}}}}}}"#,
                    2.0 * c,
                    2.0 * s,
                    -s,
                    c
                )
            })
            .collect();
        let sup: Vec<String> = (0..4)
            .map(|i| format!(r#"{{"rod": "A{i}", "end": "start", "translation": "fixed", "rotation": "clamped"}}"#))
            .collect();
        let loads: Vec<String> = (0..4)
            .map(|i| format!(r#"{{"rod": "A{i}", "end": "end", "force": [0, 0, -0.01]}}"#))
            .collect();
        format!(
            r#"{{"rods": [{}], "supports": [{}], "loads": [{}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 2.0, "B3": 0.77, "rest": "initial"}},
 "mesh": {{"edges": 12}}, "continuation": {{"steps": 2}}, "solver": {{"symmetry": "{sym}"}}}}"#,
            rods.join(", "),
            sup.join(", "),
            loads.join(", ")
        )
    };
    let (used, whole) = (solve(&scene("use")), solve(&scene("ignore")));
    assert_eq!(used.status, "complete", "{:?}", used.failure);
    assert_eq!(whole.status, "complete", "{:?}", whole.failure);
    assert_eq!(used.statistics.symbolic_factorizations, 2);
    for (ra, rb) in used.final_state.rods.iter().zip(&whole.final_state.rods) {
        for (p, q) in ra.positions.iter().zip(&rb.positions) {
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() <= 1e-10, "{p:?} {q:?}");
            }
        }
    }
    // the tips sank
    assert!(whole.final_state.rods[0].positions.last().unwrap()[2] < 1.0 - (1.0f64).cos() - 1e-4);
}
