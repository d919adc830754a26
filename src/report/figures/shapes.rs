//! Figs. 2-5: 3D views of the initial and deformed assemblies and single helices.

use super::*;

pub(super) fn fig2(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, "fig2-initial")?;
    let fig = Figure {
        panels: vec![view(
            "Initial assembly (right-handed blue, left-handed red, joints green)",
            &r.initial,
        )],
        cols: 1,
        size: (700, 700),
    };
    Ok(FigureOut {
        number: "2".into(),
        caption: format!(
            "Initial configuration of the 8-helix assembly ({}).",
            mesh_text(r)
        ),
        file: save(fig, out, "fig2")?,
        scenes: vec!["fig2-initial".into()],
        error: "- (geometry)".into(),
    })
}

fn two_views(
    runs: &Runs,
    out: &Path,
    number: &str,
    a: (&str, &str),
    b: (&str, &str),
    what: &str,
) -> Result<FigureOut, String> {
    let (ra, rb) = (get(runs, a.0)?, get(runs, b.0)?);
    let fig = Figure {
        panels: {
            let frame = [&ra.results.final_state, &rb.results.final_state];
            vec![
                view_framed(a.1, &ra.results.final_state, &frame),
                view_framed(b.1, &rb.results.final_state, &frame),
            ]
        },
        cols: 2,
        size: (1200, 650),
    };
    let last = |r: &Run| {
        r.results
            .steps
            .last()
            .map(|s| {
                format!(
                    "eps = {:.3}, {} negative eigenvalues",
                    s.strain.unwrap_or(0.0),
                    s.negative_eigenvalues
                )
            })
            .unwrap_or_default()
    };
    Ok(FigureOut {
        number: number.into(),
        caption: format!(
            "{what}. (a) {}: {}; {}. (b) {}: {}; {}.",
            a.0,
            last(ra),
            mesh_text(ra),
            b.0,
            last(rb),
            mesh_text(rb)
        ),
        file: save(fig, out, &format!("fig{number}"))?,
        scenes: vec![a.0.into(), b.0.into()],
        error: "- (shapes)".into(),
    })
}

pub(super) fn fig3(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "3",
        (
            "fig3-helix-case1",
            "(a) single right-handed helix, Case 1, eps = -0.5",
        ),
        (
            "fig3-assembly-case1",
            "(b) 8-helix assembly, Case 1, eps = -0.5",
        ),
        "Compression, h0 = 0.64 L",
    )
}

pub(super) fn fig4(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "4",
        (
            "fig4-helix-extension-case1",
            "(a) single right-handed helix, eps = 32.009",
        ),
        (
            "fig4-5-extension-case1",
            "(b) 8-helix assembly, eps = 32.009",
        ),
        "Extension from h0 = 0.01 L, Case 1",
    )
}

pub(super) fn fig5(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "5",
        (
            "fig4-5-extension-case1",
            "(a) extension, h0 = 0.01 L, eps = 32.009",
        ),
        (
            "fig6-9-case1-compression",
            "(b) compression, h0 = 0.64 L, eps = -0.5",
        ),
        "The 8-helix assembly, Case 1",
    )
}
