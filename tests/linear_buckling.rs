//! Linear buckling analysis (`rodnet run --buckling K`, issue "Path
//! following, part 1", item 4): the lowest load factors of the linearized
//! problem at the initial equilibrium.

mod common;
use common::*;
use std::f64::consts::PI;

/// A clamped-free column (L = 1, B1 = 1, B2 = 10 B1) under a unit dead load
/// at its free end, `edges` edges.
fn column(edges: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1,0,0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [-1, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 10.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 2}}}}"#
    )
}

/// The first two load factors of the clamped-free column with B2 = 10 B1,
/// both in the B1 plane, against pi^2/4 and 9 pi^2/4 at order 2 over 16, 32
/// and 64 edges (measured relative errors 8.0e-4, 2.0e-4, 5.0e-5 and 7.2e-3,
/// 1.8e-3, 4.5e-4: orders 2.00); the third is the B2 plane's first, 10 pi^2/4.
#[test]
fn the_clamped_free_column_has_its_euler_factors_at_order_two() {
    let exact = [PI * PI / 4.0, 9.0 * PI * PI / 4.0, 10.0 * PI * PI / 4.0];
    let mut errs: Vec<[f64; 3]> = vec![];
    for n in [16, 32, 64] {
        let scene = rodnet::scene::parse(column(n).as_bytes()).unwrap();
        let f = rodnet::driver::linear_buckling(&scene, 3).unwrap();
        assert_eq!(f.len(), 3);
        assert_eq!(f.iter().map(|b| b.mode).collect::<Vec<_>>(), [1, 2, 3]);
        errs.push(std::array::from_fn(|k| {
            (f[k].factor - exact[k]).abs() / exact[k]
        }));
    }
    eprintln!("linear buckling: relative errors at 16, 32, 64 edges {errs:?}");
    for k in 0..3 {
        for w in errs.windows(2) {
            let o = order(w[0][k], w[1][k]);
            assert!(
                (1.9..=2.1).contains(&o),
                "factor {}: order {o}, {errs:?}",
                k + 1
            );
        }
    }
}

/// `rodnet run --buckling 2` writes the factors to results.json beside the
/// continuation; a count of 0 is refused (exit 2); where prescribed moves
/// shorten straight inextensible rods there is no linear load factor and the
/// run says so, writing none.
#[test]
fn the_command_line_writes_the_factors() {
    let (code, results, _dir) = run_cli(&column(16), &["--buckling", "2"]);
    assert_eq!(code, Some(0));
    let b = results.unwrap()["buckling"].clone();
    assert_eq!(b.as_array().unwrap().len(), 2, "{b}");
    assert!(
        (b[0]["factor"].as_f64().unwrap() - PI * PI / 4.0).abs() < 3e-3,
        "{b}"
    );
    assert_eq!(b[1]["mode"], 2);
    let (code, _, _dir) = run_cli(&column(16), &["--buckling", "0"]);
    assert_eq!(code, Some(2));
    let shortened = straight_rod(
        [1.0, 0.0, 0.0],
        r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
           {"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.1, 0, 0]}"#,
        "",
        16,
        2,
    );
    let scene = rodnet::scene::parse(shortened.as_bytes()).unwrap();
    let e = rodnet::driver::linear_buckling(&scene, 2).unwrap_err();
    assert!(e.contains("no linear load factor"), "{e}");
    let (code, results, _dir) = run_cli(&shortened, &["--buckling", "2"]);
    assert_eq!(code, Some(0));
    assert!(results.unwrap().get("buckling").is_none());
}
