//! Fig. 12: Sadowsky's energy landscape and the joints' trajectories.

use super::*;

pub(super) fn fig12(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, "fig12-ribbon-zeta-0")?;
    let (n, _) = n_h0(&r.scene);
    let top = 2.0 * PI * n * 1.1;
    // W(kappa1, Omega) / B of Sadowsky's energy (zeta = 0), on |kappa1^|, |Omega^|
    let grid = 80;
    let w = |k: f64, o: f64| {
        if k.abs() < o.abs() {
            2.0 * o * o
        } else if k == 0.0 {
            0.0
        } else {
            0.5 * (k * k + o * o).powi(2) / (k * k)
        }
    };
    let values = (0..grid)
        .map(|i| {
            (0..grid)
                .map(|j| {
                    let (k, o) = (
                        (i as f64 + 0.5) / grid as f64 * top,
                        (j as f64 + 0.5) / grid as f64 * top,
                    );
                    w(k, o).min(2.0 * top * top).sqrt()
                })
                .collect()
        })
        .collect();
    // trajectories at the joints of R0
    let mut traj: Vec<Vec<(f64, f64)>> = vec![];
    for s in &r.results.steps {
        if let Some(jc) = &s.joint_curvatures {
            if traj.is_empty() {
                traj = vec![vec![]; jc.s.len()];
            }
            for (k, t) in traj.iter_mut().enumerate() {
                if let (Some(a), Some(b)) = (jc.kappa1_hat.get(k), jc.omega_hat.get(k)) {
                    t.push((a.abs(), b.abs()));
                }
            }
        }
    }
    let mut series: Vec<Series> = traj
        .iter()
        .enumerate()
        .map(|(k, t)| {
            Series::new(
                if k == 0 { "joints of R0" } else { "" },
                t.clone(),
                plotters::style::WHITE,
                Style::Line,
            )
        })
        .collect();
    // the regime boundary of the density, in the main chart and the inset
    let kink = |label: &str| Series::new(label, vec![(0.0, 0.0), (top, top)], RED_C, Style::Dashed);
    series.push(kink("|kappa1| = |Omega|"));
    series.push(Series::new(
        "cylindrical (Eq. 63)",
        (0..=50)
            .map(|i| {
                let h = i as f64 / 50.0;
                let (k, o) = helix::strains(n, h);
                (k.abs(), o.abs())
            })
            .collect(),
        plotters::style::BLACK,
        Style::Dashed,
    ));
    // zoom on the fraying: the degenerate region of the joints' trajectories
    let frayed: Vec<(f64, f64)> = traj
        .iter()
        .flatten()
        .copied()
        .filter(|p| p.0 < p.1)
        .collect();
    let zoom = if frayed.is_empty() {
        ((0.0, top), (0.0, top))
    } else {
        let f = |g: fn(&(f64, f64)) -> f64| min_max(frayed.iter().map(g));
        let ((k0, k1), (o0, o1)) = (f(|p| p.0), f(|p| p.1));
        let pk = 0.1 * (k1 - k0).max(0.05);
        let po = 0.1 * (o1 - o0).max(0.05);
        ((k0 - pk, k1 + pk), (o0 - po, o1 + po))
    };
    let mut inset_series: Vec<Series> = traj
        .iter()
        .map(|t| Series::new("", t.clone(), BLUE_C, Style::Line))
        .collect();
    inset_series.push(kink(""));
    let chart = Chart {
        title: "Sadowsky energy sqrt(W/B) (zeta = 0) and the joints' trajectories".into(),
        x_label: "|kappa1^|".into(),
        y_label: "|Omega^|".into(),
        x_range: Some((0.0, top)),
        y_range: Some((0.0, top)),
        heat: Some(Heat { values }),
        insets: vec![(
            Chart {
                title: "fraying (|kappa1| < |Omega|)".into(),
                series: inset_series,
                x_range: Some(zoom.0),
                y_range: Some(zoom.1),
                ..Default::default()
            },
            [0.2, 0.5, 0.62, 0.9],
        )],
        series,
    };
    let fig = Figure {
        panels: vec![Panel::Chart(chart)],
        cols: 1,
        size: (900, 850),
    };
    let left = r
        .results
        .steps
        .iter()
        .filter(|s| s.left_saddle.is_some())
        .count();
    let e = r
        .results
        .max_force_error(|h| helix::ribbon_force(n, h), None);
    Ok(FigureOut {
        number: "12".into(),
        caption: format!(
            "Sadowsky's energy landscape (zeta = 0) with (|kappa1^|, |Omega^|) at the joints of R0 along the extension from h0 = 0.01 L, `on_saddle: leave` ({left} {} left). {}.",
            if left == 1 { "saddle" } else { "saddles" },
            mesh_text(r)
        ),
        file: save(fig, out, "fig12")?,
        scenes: vec!["fig12-ribbon-zeta-0".into()],
        error: format!("force vs closed form: {e:.2e}"),
    })
}
