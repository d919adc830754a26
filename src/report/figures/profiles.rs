//! Figs. 6-8: radius and strain profiles at eps = -0.5, and the joint moments on R0.

use super::*;
use nalgebra::Vector3;

/// Radius r/h against z/h of rod R0's nodes.
fn radius_profile(f: &FinalOut, h: f64) -> Vec<(f64, f64)> {
    let Some(r) = f.rods.iter().find(|r| r.name == "R0") else {
        return vec![];
    };
    let mut v: Vec<(f64, f64)> = r
        .positions
        .iter()
        .map(|p| ((p[0] * p[0] + p[1] * p[1]).sqrt() / h, p[2] / h))
        .collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v
}

pub(super) fn fig6(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let mut series = vec![];
    let mut exact_r = 0.0;
    for name in CASES {
        let r = get(runs, name)?;
        let case = case_of(&r.scene);
        let h = r
            .results
            .steps
            .last()
            .and_then(|s| s.height)
            .ok_or("no step")?;
        let (n, _) = n_h0(&r.scene);
        exact_r = helix::radius(n, h / r.results.length) * r.results.length / h;
        series.push(Series::new(
            &format!("Case {case}"),
            radius_profile(&r.results.final_state, h),
            case_colour(case),
            case_style(case),
        ));
    }
    series.push(Series::new(
        "cylindrical (closed form)",
        vec![(exact_r, 0.0), (exact_r, 1.0)],
        plotters::style::BLACK,
        Style::Dashed,
    ));
    let inset = |title: &str, z: (f64, f64)| {
        let pts: Vec<f64> = series
            .iter()
            .flat_map(|s| {
                s.points
                    .iter()
                    .filter(|p| p.1 >= z.0 && p.1 <= z.1)
                    .map(|p| p.0)
            })
            .collect();
        let (lo, hi) = min_max(pts.iter().copied().chain([exact_r]));
        let pad = 0.1 * (hi - lo).max(1e-6);
        Chart {
            title: title.into(),
            series: series.clone(),
            x_range: Some((lo - pad, hi + pad)),
            y_range: Some(z),
            ..Default::default()
        }
    };
    let chart = Chart {
        title: "Radius profiles at eps = -0.5 (rod R0)".into(),
        x_label: "r/h".into(),
        y_label: "z/h".into(),
        x_range: None,
        y_range: Some((-0.02, 1.02)),
        insets: vec![
            (
                inset("edge, z/h < 0.1", (0.0, 0.1)),
                [0.62, 0.12, 0.97, 0.45],
            ),
            (
                inset("bulk, 0.4 < z/h < 0.6", (0.4, 0.6)),
                [0.62, 0.55, 0.97, 0.88],
            ),
        ],
        series,
        ..Default::default()
    };
    let fig = Figure {
        panels: vec![Panel::Chart(chart)],
        cols: 1,
        size: (900, 800),
    };
    let r3 = get(runs, CASES[2])?;
    let h = r3
        .results
        .steps
        .last()
        .and_then(|s| s.height)
        .unwrap_or(1.0);
    let radii: Vec<f64> = radius_profile(&r3.results.final_state, h)
        .iter()
        .map(|p| p.0)
        .collect();
    let spread = radii
        .iter()
        .fold(0.0f64, |a, &v| a.max((v / exact_r - 1.0).abs()));
    Ok(FigureOut {
        number: "6".into(),
        caption: format!(
            "Radius profiles r/h against z/h at eps = -0.5, Cases 1-4 (orange, green, blue, red dashed); dashed black: the cylindrical closed form r/h = {exact_r:.5}. Insets: edge and bulk. {}.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig6")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: format!("Case 3 radius vs closed form: {spread:.2e}"),
    })
}

pub(super) fn fig7(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let comps: [(&str, Component); 3] = [
        ("kappa1^ = L kappa1", |r| &r.kappa1),
        ("kappa2^ = L kappa2", |r| &r.kappa2),
        ("Omega^ = L Omega", |r| &r.omega),
    ];
    let r3 = get(runs, CASES[2])?;
    let (n, h0) = n_h0(&r3.scene);
    let (ks, os) = helix::strains(n, h0 / r3.results.length);
    let rest = [ks, 0.0, os];
    let mut panels = vec![];
    for (k, (label, f)) in comps.iter().enumerate() {
        let mut series = vec![];
        for name in CASES {
            let r = get(runs, name)?;
            let case = case_of(&r.scene);
            let l = r.results.length;
            let Some(rod) = r.results.final_state.rods.iter().find(|x| x.name == "R0") else {
                continue;
            };
            let pts = rod
                .s_curv
                .iter()
                .zip(f(rod))
                .map(|(s, v)| (s / l, v * l))
                .collect();
            series.push(Series::new(
                &format!("Case {case}"),
                pts,
                case_colour(case),
                case_style(case),
            ));
        }
        series.push(Series::new(
            "rest value",
            vec![(0.0, rest[k]), (1.0, rest[k])],
            plotters::style::BLACK,
            Style::Dashed,
        ));
        panels.push(Panel::Chart(Chart {
            title: format!("({}) {label}", ["a", "b", "c"][k]),
            x_label: "s^ = s/L".into(),
            y_label: label.split(' ').next().unwrap_or("").into(),
            series,
            ..Default::default()
        }));
    }
    let fig = Figure {
        panels,
        cols: 3,
        size: (1500, 520),
    };
    Ok(FigureOut {
        number: "7".into(),
        caption: format!(
            "Curvature and twist of rod R0 at eps = -0.5, Cases 1-4; dashed black: the rest values. {}.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig7")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: "- (profiles)".into(),
    })
}

pub(super) fn fig8(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, CASES[0])?;
    let f = &r.results.final_state;
    let rod = f.rods.iter().find(|x| x.name == "R0").ok_or("no rod R0")?;
    let l = r.results.length;
    let b1 = r.results.reference_stiffness;
    let mut own = [vec![], vec![]];
    let mut partners = [vec![], vec![]];
    for j in &f.joints {
        let names: Vec<&str> = j["rods"]
            .as_array()
            .map_or(vec![], |a| a.iter().filter_map(|x| x.as_str()).collect());
        let Some(k) = names.iter().position(|&x| x == "R0") else {
            continue;
        };
        let s = j["s"][k].as_f64().unwrap_or(0.0);
        // R0's frame at the joint: d3 the tangent from the neighbouring nodes,
        // d2 the inward radial direction made normal to d3 (Eq. 6), d1 = d2 x d3
        let i = rod
            .s
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - s).abs().total_cmp(&(b.1 - s).abs()))
            .map(|x| x.0)
            .unwrap_or(0);
        let (ia, ib) = (i.saturating_sub(1), (i + 1).min(rod.positions.len() - 1));
        let at = |k: usize| Vector3::from(rod.positions[k]);
        let d3 = (at(ib) - at(ia)).normalize();
        let p = at(i);
        let inward = Vector3::new(-p[0], -p[1], 0.0);
        let d2 = (inward - d3 * inward.dot(&d3)).normalize();
        let d1 = d2.cross(&d3);
        let m = |name: &str| -> Option<Vector3<f64>> {
            let v = j["moment_on"][name].as_array()?;
            Some(Vector3::new(v[0].as_f64()?, v[1].as_f64()?, v[2].as_f64()?))
        };
        if let Some(mo) = m("R0") {
            own[0].push((s / l, mo.dot(&d1) * l / b1));
            own[1].push((s / l, mo.dot(&d3) * l / b1));
        }
        for other in names.iter().filter(|&&x| x != "R0") {
            if let Some(mo) = m(other) {
                // drawn just right of R0's stem (the two are often equal and opposite)
                let x = s / l + 0.008;
                partners[0].push((x, mo.dot(&d1) * l / b1));
                partners[1].push((x, mo.dot(&d3) * l / b1));
            }
        }
    }
    let panels = (0..2)
        .map(|c| {
            Panel::Chart(Chart {
                title: format!(
                    "({}) joint moment along R0's {}",
                    ["a", "b"][c],
                    ["d1", "d3"][c]
                ),
                x_label: "s^ = s/L".into(),
                y_label: "M^ = L M/B1".into(),
                x_range: Some((-0.03, 1.03)),
                series: vec![
                    Series::new("on R0", own[c].clone(), BLUE_C, Style::Stems),
                    Series::new(
                        "on its left-handed partners",
                        partners[c].clone(),
                        RED_C,
                        Style::Stems,
                    ),
                ],
                ..Default::default()
            })
        })
        .collect();
    let fig = Figure {
        panels,
        cols: 2,
        size: (1300, 560),
    };
    Ok(FigureOut {
        number: "8".into(),
        caption: format!(
            "Moments exerted by the pin joints on R0 (blue) and on its partners (red), Case 1, eps = -0.5, components along R0's d1 and d3 (d3 from the nodes next to the joint, d2 the inward radial direction normal to d3). {}.",
            mesh_text(r)
        ),
        file: save(fig, out, "fig8")?,
        scenes: vec![CASES[0].into()],
        error: "- (reactions)".into(),
    })
}
