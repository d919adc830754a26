//! `rodnet reproduce --quick`: every figure of the paper (Figs. 2-12) is written
//! as a PNG of its stated size that is not blank, with an SVG beside it, and
//! REPORT.md names every figure with its measured error.

use std::process::Command;

/// Decode a PNG: (width, height, variance of the grey level).
fn decode(path: &std::path::Path) -> (u32, u32, f64) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px: Vec<f64> = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|p| p.iter().take(3).map(|&v| v as f64).sum::<f64>() / 3.0)
        .collect();
    let mean = px.iter().sum::<f64>() / px.len() as f64;
    let var = px.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / px.len() as f64;
    (info.width, info.height, var)
}

#[test]
fn quick_report_has_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let status = Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(["reproduce", "--quick", "--out", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0), "reproduce --quick failed");
    let md = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let sizes = [
        (2, (700, 700)),
        (3, (1200, 650)),
        (4, (1200, 650)),
        (5, (1200, 650)),
        (6, (900, 800)),
        (7, (1500, 520)),
        (8, (1300, 560)),
        (9, (900, 650)),
        (10, (1400, 620)),
        (11, (1400, 620)),
        (12, (900, 850)),
    ];
    // the edge-layer study (its quick form): the section, its numbers and figures
    assert!(
        md.contains("# Edge layers"),
        "REPORT.md misses the edge layers"
    );
    assert!(
        md.contains("Case 1: 5.69%"),
        "the n = 1 mid-height deviation"
    );
    for stem in ["edge-layers-length", "edge-layers-profiles"] {
        let (_, _, var) = decode(&out.join(format!("{stem}.png")));
        assert!(var > 50.0, "{stem}.png looks blank");
    }
    for (n, size) in sizes {
        let png = out.join(format!("fig{n}.png"));
        let (w, h, var) = decode(&png);
        assert_eq!((w, h), size, "fig{n}.png size");
        assert!(
            var > 50.0,
            "fig{n}.png looks blank (grey-level variance {var})"
        );
        let svg = std::fs::read_to_string(out.join(format!("fig{n}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(
            md.contains(&format!("## Fig. {n}\n")),
            "REPORT.md misses Fig. {n}"
        );
        assert!(md.contains(&format!("![Fig. {n}](fig{n}.png)")));
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| Fig. {n} |")))
            .unwrap_or_else(|| panic!("no summary row for Fig. {n}"));
        assert!(!row.ends_with("not drawn |"), "{row}");
    }
    // the figures with a closed form or a Richardson estimate state their error
    for needle in [
        "Case 3: ",
        "(Richardson estimate)",
        "K3 = 1: ",
        "ribbon: ",
        "force vs closed form: ",
    ] {
        assert!(md.contains(needle), "REPORT.md misses {needle:?}");
    }
    assert!(md.contains("Total: "));
}
