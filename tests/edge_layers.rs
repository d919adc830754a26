//! The edge-layer study's numbers at their own size, from single solves: the report
//! (`rodnet reproduce`, section "Edge layers") quotes them from the full sweep
//! (scenes/studies/edge-layers.json, meshes m = 8 and 16).

use rodnet::report::edge_layers::{measure, Measured};

fn solve(case: u32, n: f64, h0: f64, m: usize) -> Measured {
    let text = format!(
        r#"{{"assembly": {{"pairs": 4, "turns": {n}, "length": 1.0, "height": {h0}}},
            "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}},
            "boundary": {{"case": {case}}}, "mesh": {{"edges_between_joints": {m}}},
            "continuation": {{"to_strain": -0.5, "steps": 25}}}}"#
    );
    let scene = rodnet::parse(text.as_bytes()).unwrap();
    let r = rodnet::solve(&scene, None, false, |_| {}).unwrap();
    measure(&serde_json::to_value(&r).unwrap()).expect("complete")
}

/// n = 1, h0 = 0.64 L, Case 1 at eps = -0.5: no bulk; the middle is 5.69% off the
/// cylinder on both meshes (they differ by less than 0.01%).
#[test]
fn case1_n1_has_no_bulk_and_its_middle_is_off_by_5_7_percent() {
    let (a, b) = (solve(1, 1.0, 0.64, 8), solve(1, 1.0, 0.64, 16));
    for m in [&a, &b] {
        assert!(m.stable);
        assert!(!m.layer.bulk);
        assert_eq!(m.layer.length, 0.5 * m.height);
    }
    let mid = |m: &Measured| m.layer.envelope.last().unwrap().1;
    assert!((mid(&a) - mid(&b)).abs() < 1e-4, "{} {}", mid(&a), mid(&b));
    assert!((mid(&b) - 0.0569).abs() < 5e-5, "{}", mid(&b));
}

/// h0 = 0.3 L, n = 3, Case 2: a bulk, l/H = 0.104 +- 0.013 (the report's value and
/// error bar, from m = 8 and 16).
#[test]
fn case2_n3_low_has_a_bulk_behind_an_edge_layer_of_a_tenth_of_the_height() {
    let (a, b) = (solve(2, 3.0, 0.3, 8), solve(2, 3.0, 0.3, 16));
    for m in [&a, &b] {
        assert!(m.stable && m.layer.bulk);
    }
    let l = |m: &Measured| m.layer.length / m.height;
    assert!((l(&b) - 0.104).abs() < 5e-4, "{}", l(&b));
    assert!(
        ((l(&b) - l(&a)).abs() - 0.013).abs() < 5e-4,
        "{} {}",
        l(&a),
        l(&b)
    );
}

/// Cases 2 and 4 at n = 1, h0 = 0.64 L: no bulk either; the middle is 5.18% and 4.50%
/// off (the report's and README's numbers, m = 16).
#[test]
fn cases_2_and_4_at_n1_have_no_bulk_either() {
    for (case, mid) in [(2, 0.0518), (4, 0.0450)] {
        let m = solve(case, 1.0, 0.64, 16);
        assert!(m.stable && !m.layer.bulk, "Case {case}");
        let got = m.layer.envelope.last().unwrap().1;
        assert!((got - mid).abs() < 5e-5, "Case {case}: {got}");
    }
}
