//! Malformed scenes: exit 2, a message naming the file and the JSON path (or
//! line:column), no panic, nothing written.

use std::process::Command;

const GOOD: &str = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1,0,0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.1, 0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 8}, "continuation": {"steps": 2}}"#;

fn run(name: &str, text: &str) -> (i32, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join(format!("{name}.json"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    let msg = String::from_utf8_lossy(&o.stderr).to_string();
    (o.status.code().unwrap_or(-1), msg, out.exists())
}

#[test]
fn the_good_scene_runs() {
    let (code, msg, written) = run("good", GOOD);
    assert_eq!(code, 0, "{msg}");
    assert!(written);
}

#[test]
fn malformed_scenes_are_rejected_with_their_path() {
    let cases: Vec<(&str, String, &str)> = vec![
        ("not-json", "this is not json".into(), "line 1, column"),
        ("truncated", GOOD[..GOOD.len() - 10].into(), "line"),
        ("unknown-key", GOOD.replace("\"mesh\"", "\"colour\": 1, \"mesh\""), "colour"),
        ("unknown-nested-key", GOOD.replace("\"B3\": 0.77", "\"B3\": 0.77, \"B4\": 2"), "model"),
        ("negative-stiffness", GOOD.replace("\"B1\": 1.0", "\"B1\": -1.0"), "model.B1"),
        ("zero-stiffness", GOOD.replace("\"B3\": 0.77", "\"B3\": 0"), "model.B3"),
        ("zero-edges", GOOD.replace("\"edges\": 8", "\"edges\": 0"), "mesh.edges"),
        ("nan", GOOD.replace("-0.1, 0, 0", "NaN, 0, 0"), "line 3"),
        ("overflow", GOOD.replace("-0.1, 0, 0", "-1e999, 0, 0"), "line 3"),
        ("missing-field", GOOD.replacen(", \"rotation\": \"clamped\"}", "}", 1), "supports[0]"),
        ("wrong-type", GOOD.replace("\"edges\": 8", "\"edges\": \"eight\""), "mesh.edges"),
        ("bad-strain-measure", GOOD.replace("\"edges\": 8", "\"edges\": 8, \"strain_measure\": \"tangent\""), "mesh.strain_measure"),
        ("stretching-move", GOOD.replace("-0.1, 0, 0", "0.5, 0, 0"), "supports[1].move"),
        ("redundant-supports", GOOD.replace(", \"move\": [-0.1, 0, 0]", ""), "redundant"),
        ("unknown-rod", GOOD.replace("{\"rod\": \"A\", \"end\": \"end\"", "{\"rod\": \"B\", \"end\": \"end\""), "supports[1].rod"),
        ("duplicate-name", GOOD.replace("}}}],", "}}}, {\"name\": \"A\", \"shape\": {\"straight\": {\"from\": [0,1,0], \"to\": [1,1,0]}}}],"), "rods[1].name"),
        ("bad-enum", GOOD.replace("\"rotation\": \"clamped\"}", "\"rotation\": \"wobbly\"}"), "supports[0].rotation"),
        ("bad-translation", GOOD.replace("\"translation\": \"fixed\", \"rotation\": \"clamped\"}", "\"translation\": [\"w\"], \"rotation\": \"clamped\"}"), "supports[0].translation"),
        ("free-floating", GOOD.replace("\"translation\": \"fixed\"", "\"translation\": \"free\"").replace("\"rotation\": \"clamped\"", "\"rotation\": \"free\""), "rigidly"),
        ("both-assembly-and-rods", GOOD.replace("\"mesh\"", "\"assembly\": {\"pairs\": 1, \"turns\": 1, \"length\": 1, \"height\": 0.5}, \"mesh\""), "exactly one"),
        ("target-height-for-rods", GOOD.replace("\"steps\": 2", "\"steps\": 2, \"to_height\": 0.5"), "continuation.to_height"),
        ("negative-tolerance", GOOD.replace("\"mesh\"", "\"solver\": {\"tolerance\": -1}, \"mesh\""), "solver.tolerance"),
        ("bad-symmetry", GOOD.replace("\"mesh\"", "\"solver\": {\"symmetry\": \"always\"}, \"mesh\""), "solver.symmetry"),
        ("zero-length-rod", GOOD.replace("\"to\": [1,0,0]", "\"to\": [0,0,0]"), "rods[0].shape.straight"),
        ("empty-file", String::new(), "line 1"),
        ("joint-unknown-rod", GOOD.replace("\"mesh\"", "\"joints\": [{\"rods\": [\"A\", \"Z\"], \"s\": [0.5, 0.5]}], \"mesh\""), "joints[0].rods[1]"),
        ("joint-same-rod-same-s", GOOD.replace("\"mesh\"", "\"joints\": [{\"rods\": [\"A\", \"A\"], \"s\": [0.5, 0.5]}], \"mesh\""), "joints[0].s[1]"),
        ("joint-same-rod-apart", GOOD.replace("\"mesh\"", "\"joints\": [{\"rods\": [\"A\", \"A\"], \"s\": [0.2, 0.5]}], \"mesh\""), "apart"),
        ("joint-s-outside", GOOD.replace("\"mesh\"", "\"rods2\": 0, \"mesh\"").replace("\"rods2\": 0, ", "\"joints\": [{\"rods\": [\"A\", \"B\"], \"s\": [1.5, 0.5]}], ").replace("}}}],", "}}}, {\"name\": \"B\", \"shape\": {\"straight\": {\"from\": [0.5,-0.5,0], \"to\": [0.5,0.5,0]}}}],"), "joints[0].s[0]"),
        ("joint-points-apart", GOOD.replace("\"mesh\"", "\"joints\": [{\"rods\": [\"A\", \"B\"], \"s\": [0.5, 0.2]}], \"mesh\"").replace("}}}],", "}}}, {\"name\": \"B\", \"shape\": {\"straight\": {\"from\": [0.5,-0.5,0], \"to\": [0.5,0.5,0]}}}],"), "apart"),
        ("joint-bad-kind", GOOD.replace("\"mesh\"", "\"joints\": [{\"rods\": [\"A\", \"B\"], \"s\": [0.5, 0.5], \"kind\": \"glue\"}], \"mesh\"").replace("}}}],", "}}}, {\"name\": \"B\", \"shape\": {\"straight\": {\"from\": [0.5,-0.5,0], \"to\": [0.5,0.5,0]}}}],"), "joints[0].kind"),
        ("d2-on-straight", GOOD.replace("}}}],", "}}, \"d2\": [[0,0,1]]}],"), "rods[0].d2"),
        ("mesh-too-coarse", GOOD.replace("{\"straight\": {\"from\": [0,0,0], \"to\": [1,0,0]}}", "{\"helix\": {\"radius\": 0.1, \"pitch\": 0.3, \"turns\": 3.5}}"), "too coarse"),
        ("helix-base-overflow", GOOD.replace("{\"straight\": {\"from\": [0,0,0], \"to\": [1,0,0]}}", "{\"helix\": {\"radius\": 1e308, \"pitch\": 1, \"turns\": 1}}"), "rods[0].shape"),
    ];
    assert_rejected(&cases);
}

const ASSEMBLY: &str = r#"{"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64},
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
 "boundary": {"case": 3}, "mesh": {"edges_between_joints": 2},
 "continuation": {"to_strain": -0.1, "steps": 1}}"#;

const RIBBON_FROM: &str =
    r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}"#;

#[test]
fn malformed_assemblies_are_rejected_with_their_path() {
    let ribbon = ASSEMBLY.replace(
        RIBBON_FROM,
        r#"{"kind": "sadowsky", "B": 1.0, "zeta": 0.0}"#,
    );
    assert_ne!(ribbon, ASSEMBLY);
    let (code, msg, _) = run("ribbon-good", &ribbon);
    assert_eq!(code, 0, "{msg}");
    let (code, msg, _) = run("assembly-good", ASSEMBLY);
    assert_eq!(code, 0, "{msg}");
    let cases: Vec<(&str, String, &str)> = vec![
        ("h0-too-high", ASSEMBLY.replace("\"height\": 0.64", "\"height\": 1.0"), "assembly.height"),
        ("turns-zero", ASSEMBLY.replace("\"turns\": 1.0", "\"turns\": 0"), "assembly.turns"),
        ("half-integer-2n", ASSEMBLY.replace("\"turns\": 1.0", "\"turns\": 1.3"), "assembly.turns"),
        ("no-pairs", ASSEMBLY.replace("\"pairs\": 4", "\"pairs\": 0"), "assembly.pairs"),
        ("unknown-only", ASSEMBLY.replace("\"height\": 0.64", "\"height\": 0.64, \"only\": [\"R9\"]"), "assembly.only[0]"),
        ("m-zero", ASSEMBLY.replace("\"edges_between_joints\": 2", "\"edges_between_joints\": 0"), "mesh.edges_between_joints"),
        ("case-seven", ASSEMBLY.replace("\"case\": 3", "\"case\": 7"), "boundary.case"),
        ("strain-below-minus-one", ASSEMBLY.replace("-0.1", "-1.5"), "continuation.to_strain"),
        ("supports-in-assembly", ASSEMBLY.replace("\"boundary\"", "\"supports\": [{\"rod\": \"R0\", \"end\": \"start\", \"translation\": \"fixed\", \"rotation\": \"free\"}], \"boundary\""), "supports"),
        ("ribbon-negative-zeta", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 1.0, \"zeta\": -0.1}"), "model.zeta"),
        ("ribbon-zero-b", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 0.0, \"zeta\": 0.1}"), "model.B"),
        ("ribbon-negative-b2", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 1.0, \"B2\": -5}"), "model.B2"),
        ("ribbon-infinite-zeta", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 1.0, \"zeta\": 1e999}"), "line 2"),
        ("ribbon-rest-initial", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 1.0, \"rest\": \"initial\"}"), "model.rest"),
        ("ribbon-unknown-key", ASSEMBLY.replace(RIBBON_FROM, "{\"kind\": \"sadowsky\", \"B\": 1.0, \"B3\": 1.0}"), "model"),
        ("boundary-unknown-key", ASSEMBLY.replace("\"case\": 3}", "\"case\": 3, \"typo\": 1}"), "boundary"),
        ("loads-in-assembly", ASSEMBLY.replace("\"boundary\"", "\"loads\": [{\"rod\": \"R0\", \"end\": \"end\", \"force\": [0, 0, 1]}], \"boundary\""), "loads"),
    ];
    assert_rejected(&cases);
}

/// Each scene exits 2 with a message naming its file and containing the
/// needle (the JSON path or line:column), without a panic, writing nothing.
fn assert_rejected(cases: &[(&str, String, &str)]) {
    for (name, text, needle) in cases {
        let (code, msg, written) = run(name, text);
        assert_eq!(code, 2, "{name}: exit {code}, message {msg}");
        assert!(
            msg.contains(&format!("{name}.json")),
            "{name}: message without the file name: {msg}"
        );
        assert!(
            msg.contains(needle),
            "{name}: message without {needle:?}: {msg}"
        );
        assert!(!msg.contains("panicked"), "{name}: {msg}");
        assert!(!written, "{name}: output written");
    }
}

#[test]
fn validate_and_schema_work() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("good.json");
    std::fs::write(&scene, GOOD).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .arg("validate")
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .arg("schema")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let schema: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(schema["properties"]["rods"].is_object());
    // the network vocabulary is in it: materials and sections, loads anywhere
    // (couples, intervals, gravity), supports anywhere (hinges, torsion_locked),
    // the mesh by edge length; closed rods, circles, arcs, twists, stages, pin
    // axes, thickness
    let text = String::from_utf8_lossy(&o.stdout);
    for key in [
        "\"materials\"",
        "\"section\"",
        "\"rectangle\"",
        "\"density\"",
        "\"moment\"",
        "\"distributed\"",
        "\"from\"",
        "\"gravity\"",
        "\"about\"",
        "\"torsion_locked\"",
        "\"edge_length\"",
        "\"closed\"",
        "\"circle\"",
        "\"arc\"",
        "\"twist\"",
        "\"stage\"",
        "\"axis\"",
        "\"thickness\"",
    ] {
        assert!(text.contains(key), "the schema has no {key}");
    }
}

/// Couples, hinges and interior rotation supports: bad input exits 2 and
/// names its path (or, for a set-up that is ill-posed only once meshed, says
/// why): a couple that is not finite or has no place, a couple on a
/// distributed load, a hinge axis of zero length or at a joint along none of
/// its axes, torsion_locked inside a rod, a straight piece between two
/// interior supports that fix it along its chord (redundant with the
/// inextensibility).
#[test]
fn malformed_couples_and_hinges_are_rejected() {
    let good = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1,0,0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "A", "s": 0.5, "translation": ["z"], "rotation": {"about": [0, 1, 0]}}],
 "loads": [{"rod": "A", "s": 0.75, "moment": [0, 0.01, 0]}, {"rod": "A", "end": "end", "force": [0, 0, -0.01], "moment": [0.001, 0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 8}, "continuation": {"steps": 1}}"#;
    let (code, msg, _) = run("couples-good", good);
    assert_eq!(code, 0, "{msg}");
    let joint = good
        .replace(
            "}}}],",
            "}}}, {\"name\": \"B\", \"shape\": {\"straight\": {\"from\": [0.5,-0.5,0], \"to\": [0.5,0.5,0]}}}],",
        )
        .replace(
            "\"mesh\"",
            "\"joints\": [{\"rods\": [\"A\", \"B\"], \"s\": [0.5, 0.5], \"kind\": \"weld\"}], \"mesh\"",
        );
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "couple-overflow",
            good.replace("[0, 0.01, 0]", "[0, 1e999, 0]"),
            "line 4",
        ),
        (
            "couple-wrong-length",
            good.replace("[0, 0.01, 0]", "[0, 0.01]"),
            "loads[0].moment",
        ),
        (
            "couple-no-place",
            good.replace("\"s\": 0.75, ", ""),
            "loads[0].end",
        ),
        (
            "couple-outside",
            good.replace("\"s\": 0.75", "\"s\": 1.75"),
            "loads[0].s",
        ),
        (
            "couple-on-distributed",
            good.replace(
                "\"s\": 0.75, \"moment\"",
                "\"distributed\": [0, 0, -1], \"moment\"",
            ),
            "loads[0].distributed",
        ),
        (
            "hinge-zero-axis",
            good.replace("[0, 1, 0]}", "[0, 0, 0]}"),
            "supports[1].rotation.about",
        ),
        (
            "hinge-not-finite",
            good.replace("[0, 1, 0]}", "[0, 1e999, 0]}"),
            "line 3",
        ),
        (
            "hinge-at-joint-off-axis",
            joint.replace("[0, 1, 0]}", "[0, 1, 1]}"),
            "none of them",
        ),
        (
            "torsion-locked-inside",
            good.replace("{\"about\": [0, 1, 0]}", "\"torsion_locked\""),
            "supports[1].rotation",
        ),
        (
            "interior-supports-redundant",
            good.replace("\"translation\": [\"z\"]", "\"translation\": \"fixed\""),
            "redundant",
        ),
    ];
    let (code, msg, _) = run("hinge-at-joint-good", &joint);
    assert_eq!(code, 0, "a hinge along the joint's d2: {msg}");
    assert_rejected(&cases);
}
