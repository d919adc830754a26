//! The values in the .vtp files written by `rodnet run --states`: per point the
//! position, kappa1, kappa2, omega (the mean of the rod's strain samples at that
//! node; an end node without a sample takes its neighbour's) and the rod index.
//!
//! Scene: rod T (straight, along e3, length 1) clamped at its foot and turned by
//! phi = 3 lambda at its top (free to slide along e3): pure twist, omega = phi/L
//! at every node, exactly in the discrete model, no curvature. A stub S is
//! welded to T's middle, so T has two samples (the half cells of the joint) at
//! s = 1/2; S is unloaded and stays straight and untwisted. Rod H, a
//! stress-free helix clamped at its start and free at its end, keeps its shape:
//! kappa1 = -a/c^2, kappa2 = 0, omega = b/c^2 up to the O(h^2) of the mesh.

mod common;
use common::run_cli;
use std::collections::HashMap;

const EDGES: usize = 32;
const STEPS: usize = 3;
const RADIUS: f64 = 0.1;
const PITCH: f64 = 0.3;

fn scene() -> String {
    format!(
        r#"{{"rods": [
   {{"name": "T", "shape": {{"straight": {{"from": [0, 0, 0], "to": [0, 0, 1]}}}}}},
   {{"name": "S", "shape": {{"straight": {{"from": [0, 0, 0.5], "to": [0.3, 0, 0.5]}}}}}},
   {{"name": "H", "shape": {{"helix": {{"radius": {RADIUS}, "pitch": {PITCH}, "turns": 1, "base": [1, 0, 0]}}}}}}],
 "joints": [{{"rods": ["T", "S"], "s": [0.5, 0], "kind": "weld"}}],
 "supports": [
   {{"rod": "T", "end": "start", "translation": "fixed", "rotation": "clamped"}},
   {{"rod": "T", "end": "end", "translation": ["x", "y"], "rotation": "clamped", "rotate": [0, 0, 3.0]}},
   {{"rod": "H", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
 "mesh": {{"edges": {EDGES}}}, "continuation": {{"steps": {STEPS}}}}}"#
    )
}

/// A .vtp file read with an XML parser: the points and the named point arrays.
struct Vtp {
    points: Vec<[f64; 3]>,
    arrays: HashMap<String, Vec<f64>>,
}

fn read_vtp(text: &str) -> Vtp {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let (mut in_points, mut in_point_data) = (false, false);
    let mut name: Option<String> = None;
    let mut points = vec![];
    let mut arrays = HashMap::new();
    let numbers = |s: &str| -> Vec<f64> {
        s.split_whitespace()
            .map(|w| w.parse::<f64>().expect("a number"))
            .collect()
    };
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => match e.name().as_ref() {
                "Points" => in_points = true,
                "PointData" => in_point_data = true,
                "DataArray" if in_point_data => {
                    let a = e.try_get_attribute("Name").unwrap().expect("a Name");
                    name = Some(a.value.to_string());
                }
                _ => {}
            },
            Event::End(e) => match e.name().as_ref() {
                "Points" => in_points = false,
                "PointData" => in_point_data = false,
                "DataArray" => name = None,
                _ => {}
            },
            Event::Text(t) => {
                let s = t.into_inner().to_string();
                if in_points {
                    points = numbers(&s).chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
                } else if let Some(n) = &name {
                    arrays.insert(n.clone(), numbers(&s));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Vtp { points, arrays }
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn vtk_fields_carry_the_strains_and_rod_of_every_point() {
    let (code, v, dir) = run_cli(&scene(), &["--states"]);
    assert_eq!(code, Some(0));
    let v = v.unwrap();
    assert_eq!(v["steps"].as_array().unwrap().len(), STEPS);
    let n = EDGES + 1; // points per rod
    let b = PITCH / (2.0 * std::f64::consts::PI);
    let c2 = RADIUS * RADIUS + b * b;
    let helix = [-RADIUS / c2, 0.0, b / c2];
    let (mut twist_err, mut straight_err, mut helix_err) = (0.0f64, 0.0f64, [0.0f64; 3]);
    let mut last = None;
    for k in 1..=STEPS {
        let path = dir
            .path()
            .join("out/states")
            .join(format!("step_{k:04}.vtp"));
        let vtp = read_vtp(&std::fs::read_to_string(path).unwrap());
        assert_eq!(vtp.points.len(), 3 * n);
        let field = |name: &str| -> &Vec<f64> {
            let a = &vtp.arrays[name];
            assert_eq!(a.len(), 3 * n, "{name}");
            a
        };
        let (k1, k2, om, rod) = (
            field("kappa1"),
            field("kappa2"),
            field("omega"),
            field("rod"),
        );
        for (i, r) in rod.iter().enumerate() {
            assert_eq!(*r, (i / n) as f64, "rod index of point {i}");
        }
        let omega = 3.0 * k as f64 / STEPS as f64;
        for i in 0..n {
            // T: pure twist; S: no strain
            twist_err = twist_err.max((om[i] - omega).abs() / omega);
            for j in [i, n + i] {
                straight_err = straight_err.max(k1[j].abs().max(k2[j].abs()));
            }
            straight_err = straight_err.max(om[n + i].abs());
            // H, away from the clamped end's half cell (whose kappa2 is O(h))
            if i > 0 {
                for (e, (x, want)) in helix_err.iter_mut().zip([k1, k2, om].iter().zip(helix)) {
                    *e = e.max((x[2 * n + i] - want).abs() / helix[0].abs());
                }
            }
        }
        last = Some(vtp);
    }
    eprintln!(
        "twist {twist_err:e}, straight {straight_err:e}, helix (kappa1, kappa2, omega) {helix_err:?}"
    );
    // twist to round-off (measured 1.8e-13 relative), S and T unbent
    // (measured 7.5e-13), H to its mesh's O(h^2) (measured 1.0e-3, 2.6e-14
    // (kappa2), 1.25e-3 relative to a/c^2); each bound about 3x the measured value
    assert!(
        twist_err <= 5e-13,
        "omega of the twisted rod: {twist_err:e}"
    );
    assert!(
        straight_err <= 2.5e-12,
        "strain of the straight rods: {straight_err:e}"
    );
    assert!(helix_err[0] <= 3e-3, "kappa1 of the helix: {helix_err:?}");
    assert!(helix_err[1] <= 8e-14, "kappa2 of the helix: {helix_err:?}");
    assert!(helix_err[2] <= 4e-3, "omega of the helix: {helix_err:?}");

    // the last file holds the final state of results.json: the same positions,
    // and per node the mean of the rod's samples there, or at an end without a
    // sample its neighbour's value; both files print every f64 exactly, but
    // serde_json's parser (without `float_roundtrip`) may be 1 ulp off
    let same = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs();
    let vtp = last.unwrap();
    let rods = v["final"]["rods"].as_array().unwrap();
    assert_eq!(rods.len(), 3);
    let mut offset = 0;
    let mut two_sample_nodes = 0;
    for r in rods {
        let s_nodes = floats(&r["s"]);
        let s_curv = floats(&r["s_curv"]);
        let samples = [
            floats(&r["kappa1"]),
            floats(&r["kappa2"]),
            floats(&r["omega"]),
        ];
        let positions = r["positions"].as_array().unwrap();
        assert_eq!(s_nodes.len(), n);
        let mut expected: Vec<Option<[f64; 3]>> = s_nodes
            .iter()
            .map(|&s| {
                let at: Vec<usize> = (0..s_curv.len()).filter(|&j| s_curv[j] == s).collect();
                if at.len() == 2 {
                    two_sample_nodes += 1;
                }
                (!at.is_empty()).then(|| {
                    [0, 1, 2]
                        .map(|f| at.iter().map(|&j| samples[f][j]).sum::<f64>() / at.len() as f64)
                })
            })
            .collect();
        if expected[0].is_none() {
            expected[0] = expected[1];
        }
        if expected[n - 1].is_none() {
            expected[n - 1] = expected[n - 2];
        }
        for (i, e) in expected.iter().enumerate() {
            let e = e.expect("a node without a sample inside a rod");
            for (f, name) in ["kappa1", "kappa2", "omega"].iter().enumerate() {
                let got = vtp.arrays[*name][offset + i];
                assert!(
                    same(got, e[f]),
                    "{name} of rod {} at node {i}: {got} against {}",
                    r["name"],
                    e[f]
                );
            }
            for (x, p) in vtp.points[offset + i].iter().zip(floats(&positions[i])) {
                assert!(same(*x, p), "position of node {i}: {x} against {p}");
            }
        }
        offset += n;
    }
    // the joint's node on T (the mean of its two half cells)
    assert_eq!(two_sample_nodes, 1);
}
