//! Loads at any arc length: a point force at `s`, a distributed load on an
//! interval `from`..`to`, the mesh's `edge_length`, and the total potential
//! of every step; their bad input.

mod common;
use common::*;

/// A cantilever of length 1 along e1 (B1 = B2 = 1), clamped at s = 0, with
/// the given loads, meshed by `edge_length` h.
fn cantilever(loads: &str, h: f64, steps: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{loads}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "mesh": {{"edge_length": {h}}}, "continuation": {{"steps": {steps}}}}}"#
    )
}

/// A point force P at s = 0.3 and a uniform q on s in [0.25, 0.75] (both
/// along -e3, P L^2/B = q L^3/B = 1e-3): beam theory superposes the point
/// loads P s^2 (3L - s)/(6B) (deflection) and P s^2/(2B) (rotation) over the
/// load. The point force is exact on a mesh with a node under it; the lumped
/// interval load errs by O(h^2), so the three meshes h = 1/20, 1/40, 1/80
/// (not multiples of the cut positions' spacing) converge at order 2.
#[test]
fn interior_point_force_and_interval_load_follow_beam_theory_at_order_two() {
    let (p, q, a, lo, hi): (f64, f64, f64, f64, f64) = (1e-3, 1e-3, 0.3, 0.25, 0.75);
    let loads = format!(
        r#"{{"rod": "A", "s": {a}, "force": [0, 0, -{p}]}},
           {{"rod": "A", "distributed": [0, 0, -{q}], "from": {lo}, "to": {hi}}}"#
    );
    let defl = p * a * a * (3.0 - a) / 6.0
        + q / 6.0 * ((hi.powi(3) - hi.powi(4) / 4.0) - (lo.powi(3) - lo.powi(4) / 4.0));
    let rot = p * a * a / 2.0 + q * (hi.powi(3) - lo.powi(3)) / 6.0;
    let mut errs = vec![];
    for h in [1.0 / 20.0, 1.0 / 40.0, 1.0 / 80.0] {
        let (d, t) = tip(&cantilever(&loads, h, 2));
        errs.push(((d - defl).abs() / defl, (t - rot).abs() / rot));
    }
    eprintln!("relative errors (deflection, rotation) at h = 1/20, 1/40, 1/80: {errs:?}");
    for w in errs.windows(2) {
        for (e0, e1) in [(w[0].0, w[1].0), (w[0].1, w[1].1)] {
            let o = order(e0, e1);
            assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
        }
    }
    assert!(errs[2].0 <= 1e-3 && errs[2].1 <= 1e-3, "{errs:?}");
}

/// The point force alone at s = 3/8, meshed by h = 1/16, 1/32, 1/64 (the
/// pieces get 6 + 10, 12 + 20, 24 + 40 edges: nested meshes; `edges: 10`
/// would have no node there): the tip converges to beam theory at order 2 (a
/// load moved to the nearest node would err by O(h), order 1). With a cut
/// that is not a multiple of h, ceil(piece/h) does not halve exactly and the
/// observed order wobbles (s = 0.37 at h = 0.1, 0.05, 0.025: 2.00, then 1.81).
#[test]
fn an_interior_point_force_places_its_node() {
    let (p, a): (f64, f64) = (1e-3, 0.375);
    let loads = format!(r#"{{"rod": "A", "s": {a}, "force": [0, 0, -{p}]}}"#);
    let defl = p * a * a * (3.0 - a) / 6.0;
    let errs: Vec<f64> = [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0]
        .iter()
        .map(|&h| (tip(&cantilever(&loads, h, 1)).0 - defl).abs() / defl)
        .collect();
    eprintln!("point force at s = 3/8, relative tip errors at h = 1/16, 1/32, 1/64: {errs:?}");
    for w in errs.windows(2) {
        let o = order(w[0], w[1]);
        assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
    }
}

/// steps[].potential is the energy minus the work of the dead load:
/// E - lambda P . x_tip, exactly; for a small deflection it is -E (Clapeyron).
#[test]
fn potential_is_energy_minus_the_work_of_the_loads() {
    let p = 1e-3;
    let r = solve(&cantilever(
        &format!(r#"{{"rod": "A", "end": "end", "force": [0, 0, -{p}]}}"#),
        0.05,
        2,
    ));
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let s = r.steps.last().unwrap();
    let tip = *r.final_state.rods[0].positions.last().unwrap();
    let work = p * (-tip[2]);
    assert!((s.potential - (s.energy - work)).abs() <= 1e-12 * s.energy.abs().max(work));
    assert!(
        (s.potential + s.energy).abs() <= 1e-3 * s.energy,
        "{} {}",
        s.potential,
        s.energy
    );
}

/// The potential is the loads' work on the displacement, not on the position:
/// the same cantilever (a tip force along e1 and e3, an interval load, a
/// couple at s = 0.6) built at the origin and moved by (3, -2, 5) has the
/// same energy and potential at every step (to round-off, 1e-12 relative);
/// a potential -lambda F . x would differ by lambda F . (3, -2, 5) and the
/// interval load's share.
#[test]
fn the_potential_does_not_depend_on_the_origin() {
    let scene = |o: [f64; 3]| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [{}, {}, {}], "to": [{}, {}, {}]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{{"rod": "A", "end": "end", "force": [-0.2, 0, -0.5]}},
            {{"rod": "A", "distributed": [0, 0.3, -0.4], "from": 0.2, "to": 0.7}},
            {{"rod": "A", "s": 0.6, "moment": [0.1, 0.2, 0]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "mesh": {{"edge_length": 0.05}}, "continuation": {{"steps": 3}}}}"#,
            o[0],
            o[1],
            o[2],
            o[0] + 1.0,
            o[1],
            o[2]
        )
    };
    let (a, b) = (solve(&scene([0.0; 3])), solve(&scene([3.0, -2.0, 5.0])));
    assert_eq!(a.status, "complete", "{:?}", a.failure);
    assert_eq!(b.status, "complete", "{:?}", b.failure);
    for (x, y) in a.steps.iter().zip(&b.steps) {
        let scale = x.energy.abs().max(x.potential.abs());
        assert!(
            (x.energy - y.energy).abs() <= 1e-12 * scale,
            "{} {}",
            x.energy,
            y.energy
        );
        assert!(
            (x.potential - y.potential).abs() <= 1e-12 * scale,
            "lambda {}: {} vs {}",
            x.lambda,
            x.potential,
            y.potential
        );
        // the loads do positive work on the way to equilibrium: potential < 0 < energy
        assert!(x.potential < 0.0 && x.energy > 0.0);
    }
}

/// Bad input for the new keys names its JSON path.
#[test]
fn bad_loads_at_arc_lengths_are_rejected_with_their_path() {
    let good = cantilever(
        r#"{"rod": "A", "s": 0.3, "force": [0, 0, -1]},
           {"rod": "A", "distributed": [0, 0, -1], "from": 0.25, "to": 0.75}"#,
        0.1,
        1,
    );
    let cases = [
        (good.replace(r#""s": 0.3"#, r#""s": 1.3"#), "loads[0].s"),
        (
            good.replace(r#""s": 0.3"#, r#""s": 0.3, "end": "end""#),
            "loads[0].s",
        ),
        (good.replace(r#""s": 0.3, "#, ""), "loads[0].end"),
        (
            good.replace(r#""s": 0.3"#, r#""s": 0.3, "from": 0.1"#),
            "loads[0].from",
        ),
        (
            good.replace(r#""from": 0.25"#, r#""from": 0.8"#),
            "loads[1].to",
        ),
        (
            good.replace(r#""to": 0.75"#, r#""to": -0.75"#),
            "loads[1].to",
        ),
        (
            good.replace(r#""from": 0.25"#, r#""s": 0.25"#),
            "loads[1].s",
        ),
        (
            good.replace(r#""edge_length": 0.1"#, r#""edge_length": 0.1, "edges": 8"#),
            "mesh.edge_length",
        ),
        (
            good.replace(r#""edge_length": 0.1"#, r#""edge_length": -0.1"#),
            "mesh.edge_length",
        ),
        (
            good.replace(r#""edge_length": 0.1"#, r#""edge_length": 1e-9"#),
            "mesh.edge_length",
        ),
    ];
    rejected_at(&good, &cases);
    // a polyline keeps its points: a load between them is refused
    let poly = r#"{"rods": [{"name": "P", "shape": {"polyline": [[0,0,0], [0.5,0,0], [1,0,0]]}}],
      "supports": [{"rod": "P", "end": "start", "translation": "fixed", "rotation": "clamped"}],
      "loads": [{"rod": "P", "s": 0.4, "force": [0, 0, -1]}],
      "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
      "mesh": {"edges": 2}}"#;
    let e = rodnet::parse(poly.as_bytes()).unwrap_err();
    assert_eq!(e.at, "loads[0].s", "{e}");
    assert!(rodnet::parse(poly.replace("0.4", "0.5").as_bytes()).is_ok());
}

/// final.rods[].n and .m on a cantilever under a tip force P (large
/// deflection, |P| L^2/B = 2) and a uniform load q on [0.5, 1]: the discrete
/// statics give n exactly (per edge, P plus the lumped load on the nodes
/// beyond it; at a sample, the mean of its two edges), to the residual; m = M_i d_i equals the moment of the loads beyond about the
/// sample's point to O(h^2), and n_material.d3 is the axial force.
#[test]
fn internal_forces_and_moments_balance_the_loads_beyond() {
    let (p, q) = ([0.0, 0.5, -2.0], [0.0, 0.0, -1.0]);
    let loads = format!(
        r#"{{"rod": "A", "end": "end", "force": [{}, {}, {}]}},
           {{"rod": "A", "distributed": [{}, {}, {}], "from": 0.5}}"#,
        p[0], p[1], p[2], q[0], q[1], q[2]
    );
    let mut moment_errs = vec![];
    for h in [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0] {
        let r = solve(&cantilever(&loads, h, 10));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let rod = &r.final_state.rods[0];
        let x = &rod.positions;
        let tip = *x.last().unwrap();
        let mut worst_m: f64 = 0.0;
        for (k, &sk) in rod.s_curv.iter().enumerate() {
            // the node of this sample (interior samples: node k + 1)
            let j = rod.s.iter().position(|&v| (v - sk).abs() < 1e-12).unwrap();
            // the discrete force in edge e: P and the lumped load on the nodes beyond
            // it (the loaded edges beyond, and half of e itself if loaded)
            let loaded = |e: usize| 0.5 * (rod.s[e] + rod.s[e + 1]) > 0.5;
            let len = |e: usize| rod.s[e + 1] - rod.s[e];
            let edge_force = |e: usize| -> f64 {
                let beyond: f64 = (e + 1..rod.s.len() - 1)
                    .filter(|&f| loaded(f))
                    .map(len)
                    .sum();
                beyond + if loaded(e) { 0.5 * len(e) } else { 0.0 }
            };
            // the clamp's sample has one edge (its other side is the support's body)
            let w = if j == 0 {
                edge_force(0)
            } else {
                0.5 * (edge_force(j - 1) + edge_force(j))
            };
            let n: Vec<f64> = (0..3).map(|i| p[i] + q[i] * w).collect();
            for i in 0..3 {
                assert!(
                    (rod.n[k][i] - n[i]).abs() <= 1e-8,
                    "sample {k}: n {:?} vs {n:?}",
                    rod.n[k]
                );
            }
            // the moment of the loads beyond the node about it: the tip force and
            // the lumped distributed load at the nodes beyond
            let cross = |a: [f64; 3], b: [f64; 3]| {
                [
                    a[1] * b[2] - a[2] * b[1],
                    a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0],
                ]
            };
            let arm = |y: [f64; 3]| [y[0] - x[j][0], y[1] - x[j][1], y[2] - x[j][2]];
            let mut m = cross(arm(tip), p);
            for jj in j + 1..x.len() {
                // lumped share of node jj: half of each loaded edge at it
                let mut w = 0.0;
                for (a, b) in [(jj - 1, jj), (jj, jj + 1)] {
                    if b < x.len() && 0.5 * (rod.s[a] + rod.s[b]) > 0.5 {
                        w += 0.5 * (rod.s[b] - rod.s[a]);
                    }
                }
                let c = cross(arm(x[jj]), [q[0] * w, q[1] * w, q[2] * w]);
                for (a, b) in m.iter_mut().zip(c) {
                    *a += b;
                }
            }
            for (a, b) in rod.m[k].iter().zip(&m) {
                worst_m = worst_m.max((a - b).abs());
            }
            // the axial force: n along the tangent of the sample's side A, edge j - 1
            if j > 0 {
                let t: Vec<f64> = (0..3).map(|i| x[j][i] - x[j - 1][i]).collect();
                let tn = t.iter().map(|v| v * v).sum::<f64>().sqrt();
                let axial = (0..3).map(|i| rod.n[k][i] * t[i] / tn).sum::<f64>();
                assert!((rod.n_material[k][2] - axial).abs() <= 1e-9, "{axial}");
            }
        }
        moment_errs.push(worst_m);
    }
    eprintln!("largest moment error at h = 1/16, 1/32, 1/64: {moment_errs:?}");
    // the residual tolerance 1e-10 in units of B/L (|m| ~ 2 B/L here)
    assert!(moment_errs.iter().all(|&e| e <= 1e-9), "{moment_errs:?}");
}
