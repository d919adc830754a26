//! Hostile input: mutated scenes never panic; a rejected scene gets a message
//! that locates the problem (a JSON path, or line and column), and the binary
//! exits 2 without writing anything. Files over 64 MiB are refused before parsing.

use proptest::prelude::*;
use std::process::Command;

const BASE: &str = r#"{"rods": [{"name": "A", "shape": {"helix": {"radius": 0.1, "pitch": 0.3, "turns": 1.0}}},
  {"name": "B", "shape": {"polyline": [[0,0,0],[0.1,0,0],[0.2,0.1,0]]}, "d2": [[0,0,1],[0,0,1]]}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "A", "end": "end", "translation": ["x", "y"], "rotation": "about_d2", "move": [0, 0, -0.05], "rotate": [0, 0, 0.1]},
              {"rod": "B", "end": "start", "translation": "fixed", "rotation": "clamped"}],
 "loads": [{"rod": "B", "end": "end", "force": [0, 0, -0.1]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 8}, "continuation": {"steps": 2}, "solver": {"tolerance": 1e-10}}"#;

/// Replacement values for a mutated token: other types, extremes, garbage.
const VALUES: &[&str] = &[
    "null", "true", "\"x\"", "[]", "{}", "-1", "0", "1e308", "-1e308", "1e-320", "1e999", "NaN", "\"NaN\"", "-0", "18446744073709551616",
    "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
];

fn tokens(s: &str) -> Vec<(usize, usize)> {
    // spans of numbers, strings and literals
    let b = s.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += 1;
            }
            i += 1;
            out.push((start, i));
        } else if c.is_ascii_digit() || c == b'-' || c.is_ascii_alphabetic() {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b".-+".contains(&b[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn check(bytes: &[u8]) {
    match rodnet::scene::parse(bytes) {
        Ok(scene) => {
            // a mutation may still be valid: building it must not panic either
            if scene.mesh.edges.unwrap_or(0) <= 1000 {
                let _ = rodnet::driver::problem(&scene);
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.is_empty());
            assert!(
                e.at.starts_with("line ") || !e.at.is_empty() || m.contains("exactly one"),
                "unlocated error: {m}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn replaced_tokens_never_panic(k in 0usize..1000, v in 0usize..VALUES.len()) {
        let t = tokens(BASE);
        let (a, b) = t[k % t.len()];
        let text = format!("{}{}{}", &BASE[..a], VALUES[v], &BASE[b..]);
        check(text.as_bytes());
    }

    #[test]
    fn dropped_tokens_and_truncations_never_panic(k in 0usize..1000, cut in 0usize..2000) {
        let t = tokens(BASE);
        let (a, b) = t[k % t.len()];
        let text = format!("{}{}", &BASE[..a], &BASE[b..]);
        check(text.as_bytes());
        check(&BASE.as_bytes()[..cut % BASE.len()]);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), at in 0usize..2000) {
        check(&bytes);
        // invalid UTF-8 inside a valid scene
        let mut b = BASE.as_bytes().to_vec();
        let i = at % b.len();
        b.splice(i..i, [0xff, 0xfe, 0xc3]);
        check(&b);
    }
}

#[test]
fn rejected_mutations_exit_2_and_write_nothing() {
    let t = tokens(BASE);
    let dir = tempfile::tempdir().unwrap();
    let mut rejected = 0;
    for (k, &(a, b)) in t.iter().enumerate().step_by(7) {
        let text = format!("{}{}{}", &BASE[..a], VALUES[k % VALUES.len()], &BASE[b..]);
        let scene = dir.path().join(format!("m{k}.json"));
        std::fs::write(&scene, &text).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
            .args(["validate", scene.to_str().unwrap()])
            .output()
            .unwrap();
        if o.status.code() == Some(2) {
            rejected += 1;
            let msg = String::from_utf8_lossy(&o.stderr);
            assert!(
                msg.contains(&format!("m{k}.json")) && !msg.contains("panicked"),
                "{msg}"
            );
            let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
                .args([
                    "run",
                    scene.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                    "--quiet",
                ])
                .output()
                .unwrap();
            assert_eq!(o.status.code(), Some(2));
            assert!(!out.exists());
        }
    }
    assert!(rejected >= 5);
}

#[test]
fn huge_files_are_refused_before_parsing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("huge.json");
    let f = std::fs::File::create(&scene).unwrap();
    f.set_len(65 * 1024 * 1024).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(["validate", scene.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("68157440") && msg.contains("64 MiB"), "{msg}");
}
