//! The proximity warning: rods closer than their materials' thickness are
//! reported (no contact is modelled), and rods that meet by design at joints
//! are not.

mod common;
use common::*;

/// A ring (R = 1, thickness 0.1) clamped at the bottom, its top point pushed
/// down by 1.95 R: at the last step the top comes within 0.05 of the bottom,
/// half a turn away along the ring, and the warning names the ring twice, the
/// arc lengths 0 and pi R and the distance 0.05 (the two points are nodes, on
/// the axis); the steps before are farther apart than the thickness. The CLI's
/// summary line says so.
#[test]
fn a_ring_squashed_through_itself_is_reported() {
    let scene = r#"{"materials": {"wire": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial", "thickness": 0.1}},
 "rods": [{"name": "ring", "material": "wire", "closed": true, "shape": {"circle": {"center": [0,0,0], "radius": 1.0, "normal": [0,1,0], "start": [0,0,-1]}}}],
 "supports": [{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"},
              {"rod": "ring", "s": 3.141592653589793, "translation": "fixed", "rotation": "free", "move": [0, 0, -1.95]}],
 "mesh": {"edges": 64}, "continuation": {"steps": 20}}"#;
    let r = solve(scene);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    let w = &r.warnings[0];
    assert_eq!(w.step, 20);
    assert_eq!(w.rods, ["ring".to_string(), "ring".to_string()]);
    assert!(
        w.s[0].abs() <= 1e-12 && (w.s[1] - std::f64::consts::PI).abs() <= 1e-12,
        "{w:?}"
    );
    assert!((w.distance - 0.05).abs() <= 1e-9, "{w:?}");
    // without a thickness there is no check
    let r = solve(&scene.replace(r#", "thickness": 0.1"#, ""));
    assert!(r.warnings.is_empty());
    // the run's summary line says so
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ring.json");
    std::fs::write(&path, scene).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: rods closer than their thickness at 1 step(s), first at step 20 (ring and ring"),
        "{err}"
    );
}

/// The paper's assemblies compressed to half their height (Fig. 3, three
/// turns, and Case 1 of Figs. 6-9, one turn), with a thickness of 0.01 L:
/// the helices cross at every joint, at angles down to about 37 degrees, and
/// stay close near it, but they meet there by design: no warning. (Fig. 4's
/// initial state, h0 = 0.01 L, is a genuinely crowded flat spiral: with this
/// thickness it is reported, rightly.)
#[test]
fn the_paper_assemblies_raise_no_warning_at_their_joints() {
    for name in ["fig3-assembly-case1", "fig6-9-case1-compression"] {
        let text = std::fs::read_to_string(format!("scenes/{name}.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["model"]["thickness"] = serde_json::json!(0.01);
        v["continuation"]["steps"] = serde_json::json!(8);
        let r = solve(&v.to_string());
        assert_eq!(r.status, "complete", "{name}: {:?}", r.failure);
        assert!(r.warnings.is_empty(), "{name}: {:?}", &r.warnings[..1]);
    }
}
