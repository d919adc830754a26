//! A polyline rod with explicit per-edge d2, solved: a cantilever along e1
//! (clamped at the origin, dead tip load -P e2 with P L^2/B1 = 1) given as the
//! 33 points of a straight segment, with d2 = e2 on every edge (written with an
//! axial component, which is projected out). Its d1 = d2 x d3 = -e3, so bending
//! in the e1-e2 plane is about d1 and takes B1; the same rod as a `straight`
//! shape has d2 = e3 and bends in that plane about d2, with B2. With B1 = 1,
//! B2 = 4 the polyline must give the `straight` rod with B1 and B2 swapped (to
//! round-off; kappa1 of the one is -kappa2 of the other) and the elastica
//! P L^2/B = 1, while the `straight` rod with the same B1, B2 bends 4 times less.

mod common;
use common::solve;
use rodnet::results::Results;

const EDGES: usize = 32;

fn cantilever(shape: &str, d2: &str, b1: f64, b2: f64) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {shape}{d2}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [0, -1.0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": {b1}, "B2": {b2}, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {EDGES}}}, "continuation": {{"steps": 4}}}}"#
    )
}

fn polyline(b1: f64, b2: f64) -> Results {
    let points: Vec<String> = (0..=EDGES)
        .map(|k| format!("[{}, 0, 0]", k as f64 / EDGES as f64))
        .collect();
    let d2 = vec!["[0.3, 2.0, 0]"; EDGES].join(", ");
    solve(&cantilever(
        &format!(r#"{{"polyline": [{}]}}"#, points.join(", ")),
        &format!(r#", "d2": [{d2}]"#),
        b1,
        b2,
    ))
}

fn straight(b1: f64, b2: f64) -> Results {
    solve(&cantilever(
        r#"{"straight": {"from": [0, 0, 0], "to": [1, 0, 0]}}"#,
        "",
        b1,
        b2,
    ))
}

#[test]
fn polyline_with_explicit_d2_bends_with_the_stiffness_its_frame_gives() {
    let p = polyline(1.0, 4.0);
    let s = straight(4.0, 1.0);
    let stiff = straight(1.0, 4.0);
    for r in [&p, &s, &stiff] {
        assert_eq!(r.status, "complete", "{:?}", r.failure);
    }
    // the same equilibria at every step, to round-off: measured 1.9e-15 in the
    // energies (relative), 2.2e-16 in positions (1 ulp of the tip's x; bound a
    // few ulps), 1.5e-13 in the strains (differences of frames over edges of
    // length 1/32); bounds about 3x above
    assert_eq!(p.steps.len(), s.steps.len());
    let de = p
        .steps
        .iter()
        .zip(&s.steps)
        .map(|(a, b)| (a.energy - b.energy).abs() / b.energy)
        .fold(0.0f64, f64::max);
    let (rp, rs) = (&p.final_state.rods[0], &s.final_state.rods[0]);
    let dx = rp
        .positions
        .iter()
        .zip(&rs.positions)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0f64, f64::max);
    let mut dk = 0.0f64;
    for j in 0..rp.kappa1.len() {
        dk = dk
            .max((rp.kappa1[j] + rs.kappa2[j]).abs())
            .max((rp.kappa2[j] - rs.kappa1[j]).abs())
            .max((rp.omega[j] - rs.omega[j]).abs());
    }
    // the elastica's tip (shooting solution), to the mesh's O(h^2)
    let (xe, ye) = rodnet::analytic::cantilever::tip(1.0);
    let tip = |r: &Results| *r.final_state.rods[0].positions.last().unwrap();
    let (tp, ts) = (tip(&p), tip(&stiff));
    let err = (tp[0] - xe).hypot(tp[1] - ye);
    let gap = (tp[0] - ts[0]).hypot(tp[1] - ts[1]);
    eprintln!(
        "polyline against straight (B swapped): energies {de:e}, positions {dx:e}, strains {dk:e}; tip error {err:e}; tip moves {gap:e} with B1, B2 unswapped"
    );
    assert!(de <= 6e-15, "energies differ by {de:e}");
    assert!(dx <= 1e-15, "positions differ by {dx:e}");
    assert!(dk <= 5e-13, "strains differ by {dk:e}");
    assert!(tp[2].abs() <= 1e-15, "out of plane: {}", tp[2]);
    // measured 1.4e-4 at 32 edges (as README's cantilever errors)
    assert!(err <= 4.5e-4, "tip error {err:e}");
    // the assignment of B1 and B2 matters: the stiffer rod's tip is far away
    assert!(gap >= 100.0 * err, "tip gap {gap:e}");
}
