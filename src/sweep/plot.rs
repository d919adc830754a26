//! `rodnet sweep --plot DIR --x PATH --y COLUMN [--group PATH,...]`: a column of the
//! collected table against a varied value, one line per combination of the values
//! of the `--group` paths,
//! drawn as DIR/plot-<y>-vs-<x>.png and .svg. Points whose cells are not numbers
//! (unfinished, or no force) are left out.

use super::collect::{self, Row};
use super::index::Index;
use crate::report::plot::{Chart, Figure, Panel, Series, Style, BLUE_C, GREEN_C, ORANGE, RED_C};
use plotters::style::RGBColor;
use serde_json::Value;
use std::path::{Path, PathBuf};

const COLOURS: [RGBColor; 8] = [
    BLUE_C,
    ORANGE,
    GREEN_C,
    RED_C,
    RGBColor(120, 60, 170),
    RGBColor(120, 80, 40),
    RGBColor(220, 90, 170),
    RGBColor(90, 90, 90),
];

/// The (x, y) points of one line of the plot.
type Line = Vec<(f64, f64)>;

fn number(row: &Row, name: &str) -> Option<f64> {
    row.iter().find(|(n, _)| n == name)?.1.as_f64()
}

/// Draw the plot; returns the files' stem (DIR/plot-<y>-vs-<x>).
pub fn plot(dir: &Path, x: &str, y: &str, group: &[String]) -> Result<PathBuf, String> {
    let index = Index::read(dir)?;
    let known = |name: &str| index.column(name).is_some() || collect::COLUMNS.contains(&name);
    if index.column(x).is_none() {
        return Err(format!(
            "--x {x}: not a varied path (the sweep varies {})",
            index.paths.join(", ")
        ));
    }
    if !known(y) {
        return Err(format!("--y {y}: not a varied path or a column"));
    }
    if let Some(g) = group.iter().find(|g| index.column(g).is_none()) {
        return Err(format!("--group {g}: not a varied path"));
    }
    let statuses = super::status::read_all(dir, index.points.iter().map(|p| p.id.as_str()));
    let rows = collect::rows(dir, &index, &statuses);
    let mut groups: Vec<(Vec<Value>, Line)> = vec![];
    for r in &rows {
        let (Some(xv), Some(yv)) = (number(r, x), number(r, y)) else {
            continue;
        };
        let key: Vec<Value> = group
            .iter()
            .map(|g| {
                r.iter()
                    .find(|(n, _)| n == g)
                    .map_or(Value::Null, |(_, v)| v.clone())
            })
            .collect();
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, pts)) => pts.push((xv, yv)),
            None => groups.push((key, vec![(xv, yv)])),
        }
    }
    if groups.is_empty() {
        return Err(format!("no point has numbers for both {x} and {y}"));
    }
    let series = groups
        .into_iter()
        .enumerate()
        .map(|(k, (key, mut pts))| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = if group.is_empty() {
                y.to_string()
            } else {
                group
                    .iter()
                    .zip(&key)
                    .map(|(g, v)| format!("{g} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            Series::new(&label, pts, COLOURS[k % COLOURS.len()], Style::Line)
        })
        .collect();
    let fig = Figure {
        panels: vec![Panel::Chart(Chart {
            title: format!("{y} against {x}"),
            x_label: x.into(),
            y_label: y.into(),
            series,
            ..Default::default()
        })],
        cols: 1,
        size: (800, 600),
    };
    let safe = |s: &str| s.replace(|c: char| !c.is_ascii_alphanumeric() && c != '_', "_");
    let stem = dir.join(format!("plot-{}-vs-{}", safe(y), safe(x)));
    fig.save(&stem)?;
    Ok(stem)
}
