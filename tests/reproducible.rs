//! The same scene gives bit-identical results.json (apart from `seconds`) across
//! runs and across --threads 1 and 2: parallel assembly fills per-stencil slots
//! that are summed in a fixed order, and the factorization is sequential.

mod common;
use common::run_cli;

// 2500 edges: above the size where assembly runs in parallel
const SCENE: &str = r#"{"rods": [{"name": "H", "shape": {"helix": {"radius": 0.1, "pitch": 0.3, "turns": 20}}}],
 "supports": [{"rod": "H", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "H", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, 0, -0.1]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 2500}, "continuation": {"steps": 2}}"#;

fn strip_seconds(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("seconds");
            for x in m.values_mut() {
                strip_seconds(x);
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_seconds),
        _ => {}
    }
}

fn run(threads: &str) -> serde_json::Value {
    let (code, v, _dir) = run_cli(SCENE, &["--threads", threads]);
    assert_eq!(code, Some(0));
    let mut v = v.unwrap();
    strip_seconds(&mut v);
    v
}

#[test]
fn results_are_bit_identical_across_runs_and_threads() {
    let a = run("1");
    let b = run("2");
    let c = run("2");
    assert!(a == b, "--threads 1 and 2 differ");
    assert!(b == c, "two runs differ");
}

#[test]
fn states_write_one_vtk_file_per_step() {
    let (code, v, dir) = run_cli(
        &SCENE
            .replace("\"edges\": 2500", "\"edges\": 40")
            .replace("\"turns\": 20", "\"turns\": 2"),
        &["--states"],
    );
    assert_eq!(code, Some(0));
    let v = v.unwrap();
    let out = dir.path().join("out");
    let n = v["steps"].as_array().unwrap().len();
    for k in 1..=n {
        let text =
            std::fs::read_to_string(out.join("states").join(format!("step_{k:04}.vtp"))).unwrap();
        assert!(
            text.contains("NumberOfPoints=\"41\"")
                && text.contains("Name=\"kappa1\"")
                && text.contains("Name=\"omega\"")
        );
        assert!(text.trim_end().ends_with("</VTKFile>"));
        assert_eq!(parsed_point_count(&text), 41);
    }
}

/// Parse a .vtp file with a real XML parser: the Piece's NumberOfPoints, checked
/// against the number of coordinates in its Points array.
fn parsed_point_count(text: &str) -> usize {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let (mut declared, mut in_points, mut coords) = (0usize, false, None);
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) if e.name().as_ref() == "Piece" => {
                let a = e.try_get_attribute("NumberOfPoints").unwrap().unwrap();
                declared = a.value.parse().unwrap();
            }
            Event::Start(e) if e.name().as_ref() == "Points" => in_points = true,
            Event::End(e) if e.name().as_ref() == "Points" => in_points = false,
            Event::Text(t) if in_points => {
                let s = t.into_inner().to_string();
                coords = Some(
                    s.split_whitespace()
                        .filter(|w| w.parse::<f64>().is_ok())
                        .count(),
                );
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(
        coords,
        Some(3 * declared),
        "Points array does not hold NumberOfPoints points"
    );
    declared
}

/// results.json, assembled from steps serialized once each (`ResultsFile`), is
/// the same text as the pretty-printed JSON of the results, after every step
/// from none on, and as written by a run.
#[test]
fn results_file_is_the_json_of_the_results() {
    let scene = SCENE
        .replace("\"edges\": 2500", "\"edges\": 30")
        .replace("\"turns\": 20", "\"turns\": 2")
        .replace("\"steps\": 2", "\"steps\": 4");
    let scene = rodnet::scene::parse(scene.as_bytes()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let results = rodnet::driver::solve(&scene, Some(dir.path()), false, |_| {}).unwrap();
    assert_eq!(results.steps.len(), 4);
    let pretty = |r: &rodnet::results::Results| serde_json::to_string_pretty(r).unwrap() + "\n";
    let path = dir.path().join("results.json");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), pretty(&results));
    let mut file = rodnet::results::ResultsFile::new(path.clone());
    for k in 0..=results.steps.len() {
        let mut partial = results.clone();
        partial.steps.truncate(k);
        file.write(&mut partial).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            pretty(&partial),
            "after {k} steps"
        );
    }
}
