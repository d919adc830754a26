//! Figs. 9-11: force curves against the closed forms.

use super::*;
use crate::scene::format::Steps;

pub(super) fn fig9(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let mut series = vec![];
    let mut errors = vec![];
    let mut time = 0.0;
    for name in CASES {
        let r = get(runs, name)?;
        time += r.results.statistics.seconds;
        let case = case_of(&r.scene);
        let (_, h0) = n_h0(&r.scene);
        let h0 = h0 / r.results.length;
        series.push(Series::new(
            &format!("Case {case}"),
            force_curve(&r.results, |h| (h / h0 - 1.0).abs()),
            case_colour(case),
            case_style(case),
        ));
        if case == 3 {
            let (n, k) = (n_h0(&r.scene).0, k3(&r.scene));
            let exact = |h: f64| helix::stress_free_force(n, k, h0, h);
            errors.push(format!(
                "Case 3: {:.2e} (closed form)",
                r.results.max_force_error(exact, None)
            ));
            let pts = (0..=50)
                .map(|i| {
                    let e = 0.5 * i as f64 / 50.0;
                    (e, exact(h0 * (1.0 - e)))
                })
                .collect();
            series.push(Series::new(
                "Case 3 closed form (Eq. 49)",
                pts,
                plotters::style::BLACK,
                Style::Dashed,
            ));
        } else {
            errors.push(match richardson_error(&r.results) {
                Some(e) => format!("Case {case}: {e:.2e} (Richardson estimate)"),
                None => format!("Case {case}: -"),
            });
        }
    }
    let fig = Figure {
        panels: vec![Panel::Chart(Chart {
            title: "Force against compressive strain".into(),
            x_label: "|eps|".into(),
            y_label: "F^ = L^2 F/(R B1)".into(),
            series,
            ..Default::default()
        })],
        cols: 1,
        size: (900, 650),
    };
    let r3 = get(runs, CASES[2])?;
    Ok(FigureOut {
        number: "9".into(),
        caption: format!(
            "Per-helix force F^ against |eps|, Cases 1-4; dashed black: Eq. 49 (Case 3). {}; all four cases {time:.2} s.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig9")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: errors.join("; "),
    })
}

pub(super) fn fig10(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let a = get(runs, "fig10-naturally-straight-K3-0.769")?;
    let b = get(runs, "fig10-naturally-straight-K3-1.0")?;
    let (n, h0) = n_h0(&a.scene);
    let h0 = h0 / a.results.length;
    let strain = |h: f64| (h / h0 - 1.0).abs();
    let ka = k3(&a.scene);
    let exact_pts = a
        .results
        .steps
        .iter()
        .filter_map(|s| {
            let h = s.height? / a.results.length;
            Some((strain(h), helix::straight_force(n, ka, h)))
        })
        .collect();
    let initial = shifted(&a.initial, -0.45 * a.results.length);
    let deformed = shifted(&a.results.final_state, 0.45 * a.results.length);
    let fig = Figure {
        panels: vec![
            Panel::Chart(Chart {
                title: "Naturally straight rods, Case 3".into(),
                x_label: "|eps|".into(),
                y_label: "F^ = L^2 F/(R B1)".into(),
                series: vec![
                    Series::new(
                        &format!("K3 = {ka}"),
                        force_curve(&a.results, strain),
                        ORANGE,
                        Style::Line,
                    ),
                    Series::new("Eq. 57", exact_pts, BLUE_C, Style::Markers),
                    Series::new(
                        "K3 = 1 (zero stiffness)",
                        force_curve(&b.results, strain),
                        RED_C,
                        Style::Line,
                    ),
                ],
                ..Default::default()
            }),
            view(
                "initial (left) and eps = -0.8 (right), K3 = 0.769",
                &merged(&initial, &deformed),
            ),
        ],
        cols: 2,
        size: (1400, 620),
    };
    let ea = a
        .results
        .max_force_error(|h| helix::straight_force(n, ka, h), None);
    let eb = b
        .results
        .max_force_error(|_| 0.0, Some(4.0 * PI * PI * n * n));
    Ok(FigureOut {
        number: "10".into(),
        caption: format!(
            "Naturally straight rods in Case 3: K3 = {ka} (orange) against Eq. 57 (blue crosses), and K3 = 1 (red, the zero-stiffness plateau). {}.",
            mesh_text(a)
        ),
        file: save(fig, out, "fig10")?,
        scenes: vec![
            "fig10-naturally-straight-K3-0.769".into(),
            "fig10-naturally-straight-K3-1.0".into(),
        ],
        error: format!("K3 = {ka}: {ea:.2e}; K3 = 1: max |F^|/(4 pi^2 n^2) = {eb:.2e}"),
    })
}

pub(super) fn fig11(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let rod = get(runs, "fig11-rod-K3-1.538")?;
    let rib = get(runs, "fig11-ribbon-zeta-0.2")?;
    let (n, _) = n_h0(&rod.scene);
    let kr = k3(&rod.scene);
    let grid: Vec<f64> = (0..=98).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let er = rod
        .results
        .max_force_error(|h| helix::straight_force(n, kr, h), None);
    let eb = rib
        .results
        .max_force_error(|h| helix::ribbon_force(n, h), None);
    // shapes at equal force: the rod's final force, and the ribbon step closest to it
    let f_rod = rod
        .results
        .steps
        .last()
        .and_then(|s| s.force_hat)
        .unwrap_or(0.0);
    let rib_h = helix_height_at_force(&rib.results, f_rod);
    let rib_shape = ribbon_solved_at(rib, rib_h)?;
    let fig = Figure {
        panels: vec![
            Panel::Chart(Chart {
                title: "Rod (K3 = 1.538) against Sadowsky ribbon, Case 3".into(),
                x_label: "h^ = h/L".into(),
                y_label: "F^ = L^2 F/(R B)".into(),
                series: vec![
                    Series::new(&format!("rod, K3 = {kr}"), force_curve(&rod.results, |h| h), ORANGE, Style::Line),
                    Series::new("ribbon, zeta = 0.2 B", force_curve(&rib.results, |h| h), BLUE_C, Style::Line),
                    Series::new(
                        "closed forms",
                        grid.iter().map(|&h| (h, helix::straight_force(n, kr, h))).collect(),
                        plotters::style::BLACK,
                        Style::Dashed,
                    ),
                    Series::new(
                        "",
                        grid.iter().map(|&h| (h, helix::ribbon_force(n, h))).collect(),
                        plotters::style::BLACK,
                        Style::Dashed,
                    ),
                ],
                ..Default::default()
            }),
            view(
                &format!("rod at h^ = {:.2} (left), ribbon at h^ = {:.2} (right), both F^ = {f_rod:.1}; initial (centre)", rod.results.steps.last().and_then(|s| s.height).unwrap_or(0.0), rib_shape.1),
                &merged(
                    &merged(&shifted(&rod.results.final_state, -0.5), &rod.initial),
                    &shifted(&rib_shape.0, 0.5),
                ),
            ),
        ],
        cols: 2,
        size: (1400, 620),
    };
    Ok(FigureOut {
        number: "11".into(),
        caption: format!(
            "Extension from h0 = 0.01 L in Case 3: naturally straight rod with K3 = {kr} (orange) and Sadowsky ribbon, zeta = 0.2 B (blue); dashed black: Eq. 57 and the ribbon's closed form (kink at h^ = 1/sqrt 2). Rod: {}. Ribbon: {}.",
            mesh_text(rod),
            mesh_text(rib)
        ),
        file: save(fig, out, "fig11")?,
        scenes: vec!["fig11-rod-K3-1.538".into(), "fig11-ribbon-zeta-0.2".into()],
        error: format!("rod: {er:.2e}; ribbon: {eb:.2e}"),
    })
}

/// The height at which a force curve reaches `f` (linear interpolation).
fn helix_height_at_force(r: &Results, f: f64) -> f64 {
    let c = force_curve(r, |h| h);
    for w in c.windows(2) {
        if (w[0].1 - f) * (w[1].1 - f) <= 0.0 && w[1].1 != w[0].1 {
            return w[0].0 + (f - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0);
        }
    }
    c.last().map_or(0.5, |p| p.0)
}

/// The ribbon solved from its h0 to height h (the equal-force view): its final
/// configuration and the height reached.
fn ribbon_solved_at(rib: &Run, h: f64) -> Result<(FinalOut, f64), String> {
    let mut scene = rib.scene.clone();
    let l = rib.results.length;
    scene.continuation.to_height = Some(h * l);
    scene.continuation.to_strain = None;
    scene.continuation.steps = Steps::Count((rib.scene.continuation.steps.count() / 2).max(4));
    let r = crate::driver::solve(&scene, None, false, |_| {}).map_err(|e| e.to_string())?;
    let reached = r.steps.last().and_then(|s| s.height).unwrap_or(0.0) / l;
    Ok((r.final_state, reached))
}
