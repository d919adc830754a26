//! Figures as data (charts, 3D views, colour maps), drawn with plotters into
//! PNG and SVG. The font is embedded (DejaVu Sans, registered once for the
//! ab_glyph backend): no system font lookup, so figures render on any machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;

/// The paper's case colours: Case 1 orange, Case 2 green, Case 3 blue, Case 4 red.
pub const ORANGE: RGBColor = RGBColor(230, 130, 20);
/// Case 2's colour (green).
pub const GREEN_C: RGBColor = RGBColor(40, 160, 60);
/// Case 3's colour (blue).
pub const BLUE_C: RGBColor = RGBColor(30, 90, 200);
/// Case 4's colour (red).
pub const RED_C: RGBColor = RGBColor(210, 40, 40);
/// The colour of the joint dots in 3D views.
pub const JOINT: RGBColor = RGBColor(20, 170, 70);

/// The colour of boundary case 1-4 (see [`ORANGE`]); any other case is red.
pub fn case_colour(case: u32) -> RGBColor {
    match case {
        1 => ORANGE,
        2 => GREEN_C,
        3 => BLUE_C,
        _ => RED_C,
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A solid line through the points, in order.
    Line,
    /// A dashed line through the points (the closed forms).
    Dashed,
    /// A cross at each point, unconnected.
    Markers,
    /// Vertical stems from y = 0 with a dot at the value.
    Stems,
}

/// One data series of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend entry; empty for none (insets draw no legend).
    pub label: String,
    /// The (x, y) points in chart coordinates, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Line, marker or stem colour.
    pub colour: RGBColor,
    /// How the points are drawn.
    pub style: Style,
}

impl Series {
    /// A series from its label, points, colour and style.
    pub fn new(label: &str, points: Vec<(f64, f64)>, colour: RGBColor, style: Style) -> Self {
        Series {
            label: label.into(),
            points,
            colour,
            style,
        }
    }
}

/// A scalar field on a rectangle, drawn as a colour map under the series.
#[derive(Clone, Debug)]
pub struct Heat {
    /// values[i][j] at x_i, y_j (cell centres on a uniform grid over the chart ranges).
    pub values: Vec<Vec<f64>>,
}

/// A 2D chart: series over optional colour map, with insets.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    /// The caption above the chart.
    pub title: String,
    /// The label of the horizontal axis.
    pub x_label: String,
    /// The label of the vertical axis.
    pub y_label: String,
    /// The data series, drawn in order over the colour map.
    pub series: Vec<Series>,
    /// The horizontal range (min, max); None for the finite data's range plus 5%.
    pub x_range: Option<(f64, f64)>,
    /// The vertical range (min, max); None for the finite data's range plus 5%
    /// (widened to include 0 when a series is drawn as stems).
    pub y_range: Option<(f64, f64)>,
    /// A scalar field drawn as a colour map under the series (Fig. 12's landscape).
    pub heat: Option<Heat>,
    /// Insets: a chart in the fraction (x0, y0, x1, y1) of the panel (0,0 top left).
    pub insets: Vec<(Chart, [f64; 4])>,
}

/// A 3D view of rods: oblique orthographic projection, segments drawn far to
/// near, farther ones paler (depth cue); joints as dots.
#[derive(Clone, Debug, Default)]
pub struct View3d {
    /// The caption at the top left of the panel.
    pub title: String,
    /// Each rod's centre line (node positions, global coordinates) and its colour.
    pub rods: Vec<(Vec<[f64; 3]>, RGBColor)>,
    /// The joint positions, drawn as dots in [`JOINT`].
    pub joints: Vec<[f64; 3]>,
    /// Extra points that set the scale (not drawn): views drawn to the same scale.
    pub frame: Vec<[f64; 3]>,
}

/// One panel of a figure.
#[derive(Clone, Debug)]
pub enum Panel {
    /// A 2D chart.
    Chart(Chart),
    /// A 3D view of rods.
    View(View3d),
}

/// A figure: panels on an even grid, saved as PNG and SVG.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (at least 1 is used); rows follow from the panel count.
    pub cols: usize,
    /// Width and height of the whole figure in pixels.
    pub size: (u32, u32),
}

type R = Result<(), String>;

fn e<T: std::fmt::Debug>(x: T) -> String {
    format!("{x:?}")
}

/// Register the embedded DejaVu Sans as "sans-serif" (once per process; called
/// by [`Figure::save`]).
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

impl Figure {
    /// Write `stem`.png and `stem`.svg.
    pub fn save(&self, stem: &Path) -> R {
        register_fonts();
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        self.draw(&BitMapBackend::new(&png, self.size).into_drawing_area())?;
        let area = SVGBackend::new(&svg, self.size).into_drawing_area();
        self.draw(&area)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> R {
        root.fill(&WHITE).map_err(e)?;
        let cols = self.cols.max(1);
        let rows = self.panels.len().div_ceil(cols);
        let areas = root.split_evenly((rows, cols));
        for (p, a) in self.panels.iter().zip(areas.iter()) {
            match p {
                Panel::Chart(c) => draw_chart(a, c)?,
                Panel::View(v) => draw_view(a, v)?,
            }
        }
        root.present().map_err(e)
    }
}

/// (min, max) of the values; (f64::MAX, f64::MIN) when there are none.
pub fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::MAX, f64::MIN), |a, v| (a.0.min(v), a.1.max(v)))
}

fn range_of(series: &[Series], f: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (lo, hi) = min_max(
        series
            .iter()
            .flat_map(|s| s.points.iter().map(&f))
            .filter(|v| v.is_finite()),
    );
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// Colour map from blue (low) through green to yellow (high), t in [0, 1].
fn colour_map(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let m = |p: f64, q: f64| (p + f * (q - p)) as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> R {
    draw_chart_in(area, c, true)
}

fn draw_chart_in<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart, main: bool) -> R {
    let x = c.x_range.unwrap_or_else(|| range_of(&c.series, |p| p.0));
    let mut y = c.y_range.unwrap_or_else(|| range_of(&c.series, |p| p.1));
    if c.series.iter().any(|s| s.style == Style::Stems) {
        y = (y.0.min(0.0), y.1.max(0.0));
    }
    let small = !main;
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", if small { 12 } else { 18 }))
        .margin(if small { 4 } else { 10 })
        .x_label_area_size(if small { 20 } else { 40 })
        .y_label_area_size(if small { 34 } else { 60 })
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(e)?;
    if small {
        chart.plotting_area().fill(&WHITE).map_err(e)?;
    }
    if let Some(h) = &c.heat {
        let (nx, ny) = (h.values.len(), h.values.first().map_or(0, |v| v.len()));
        let (lo, hi) = min_max(h.values.iter().flatten().copied());
        let (dx, dy) = ((x.1 - x.0) / nx as f64, (y.1 - y.0) / ny as f64);
        chart
            .draw_series(
                (0..nx)
                    .flat_map(|i| (0..ny).map(move |j| (i, j)))
                    .map(|(i, j)| {
                        let t = (h.values[i][j] - lo) / (hi - lo).max(1e-300);
                        let (x0, y0) = (x.0 + i as f64 * dx, y.0 + j as f64 * dy);
                        Rectangle::new([(x0, y0), (x0 + dx, y0 + dy)], colour_map(t).filled())
                    }),
            )
            .map_err(e)?;
    }
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", if small { 10 } else { 14 }))
        .x_labels(if small { 4 } else { 8 })
        .y_labels(if small { 4 } else { 8 })
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    let mut legend = false;
    for s in &c.series {
        let col = s.colour;
        let pts = s.points.clone();
        let anno = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, col.stroke_width(2)))
                .map_err(e)?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, col.stroke_width(2)))
                .map_err(e)?,
            Style::Markers => chart
                .draw_series(
                    pts.into_iter()
                        .map(|p| Cross::new(p, 5, col.stroke_width(2))),
                )
                .map_err(e)?,
            Style::Stems => {
                chart
                    .draw_series(pts.iter().map(|&(px, py)| {
                        PathElement::new(vec![(px, 0.0), (px, py)], col.stroke_width(2))
                    }))
                    .map_err(e)?;
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, col.filled())))
                    .map_err(e)?
            }
        };
        if !s.label.is_empty() && !small {
            legend = true;
            anno.label(s.label.clone()).legend(move |(lx, ly)| {
                PathElement::new(vec![(lx, ly), (lx + 20, ly)], col.stroke_width(2))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(e)?;
    }
    let (w, h) = area.dim_in_pixel();
    for (inset, [x0, y0, x1, y1]) in &c.insets {
        let sub = area.clone().shrink(
            ((x0 * w as f64) as u32, (y0 * h as f64) as u32),
            (((x1 - x0) * w as f64) as u32, ((y1 - y0) * h as f64) as u32),
        );
        sub.fill(&WHITE).map_err(e)?;
        sub.draw(&Rectangle::new(
            [
                (0, 0),
                (
                    sub.dim_in_pixel().0 as i32 - 1,
                    sub.dim_in_pixel().1 as i32 - 1,
                ),
            ],
            BLACK.stroke_width(1),
        ))
        .map_err(e)?;
        draw_chart_in(&sub, inset, false)?;
    }
    Ok(())
}

/// Azimuth and elevation of the oblique view (radians).
const VIEW: (f64, f64) = (0.6, 0.35);

/// The horizontal direction that points to the right on the screen.
pub fn screen_right() -> [f64; 3] {
    [-VIEW.0.sin(), VIEW.0.cos(), 0.0]
}

/// Screen axes of the oblique view: right, up, towards the viewer.
fn project(p: &[f64; 3]) -> (f64, f64, f64) {
    let (a, el) = VIEW;
    let (ca, sa, ce, se) = (a.cos(), a.sin(), el.cos(), el.sin());
    let r = -sa * p[0] + ca * p[1];
    let u = -ca * se * p[0] - sa * se * p[1] + ce * p[2];
    let w = ca * ce * p[0] + sa * ce * p[1] + se * p[2];
    (r, u, w)
}

fn draw_view<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, v: &View3d) -> R {
    let (w, h) = area.dim_in_pixel();
    let title_h = 26;
    area.draw(&Text::new(
        v.title.clone(),
        (10, 6),
        ("sans-serif", 16).into_font(),
    ))
    .map_err(e)?;
    let pts: Vec<(f64, f64, f64)> = v
        .rods
        .iter()
        .flat_map(|r| r.0.iter())
        .chain(v.frame.iter())
        .map(project)
        .collect();
    if pts.is_empty() {
        return Ok(());
    }
    let fold = |f: fn(&(f64, f64, f64)) -> f64| min_max(pts.iter().map(f));
    let ((r0, r1), (u0, u1), (w0, w1)) = (fold(|p| p.0), fold(|p| p.1), fold(|p| p.2));
    let scale = ((w as f64 - 20.0) / (r1 - r0).max(1e-12))
        .min((h as f64 - title_h as f64 - 20.0) / (u1 - u0).max(1e-12));
    let cx = w as f64 / 2.0 - scale * (r0 + r1) / 2.0;
    let cy = (h as f64 + title_h as f64) / 2.0 + scale * (u0 + u1) / 2.0;
    let px = |q: (f64, f64, f64)| ((cx + scale * q.0) as i32, (cy - scale * q.1) as i32);
    let depth = |q: f64| ((q - w0) / (w1 - w0).max(1e-12)).clamp(0.0, 1.0);
    // (depth, element): segments and joints, drawn far to near
    enum Item {
        Seg((i32, i32), (i32, i32), RGBColor),
        Dot((i32, i32)),
    }
    let mut items: Vec<(f64, Item)> = vec![];
    for (rod, col) in &v.rods {
        for s in rod.windows(2) {
            let (a, b) = (project(&s[0]), project(&s[1]));
            let d = depth(0.5 * (a.2 + b.2));
            let pale = 0.55 * (1.0 - d);
            let mix = |c: u8| (c as f64 + pale * (255.0 - c as f64)) as u8;
            items.push((
                d,
                Item::Seg(px(a), px(b), RGBColor(mix(col.0), mix(col.1), mix(col.2))),
            ));
        }
    }
    for j in &v.joints {
        let q = project(j);
        items.push((depth(q.2) + 1e-6, Item::Dot(px(q))));
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, it) in items {
        match it {
            Item::Seg(a, b, c) => area.draw(&PathElement::new(vec![a, b], c.stroke_width(3))),
            Item::Dot(p) => area.draw(&Circle::new(p, 4, JOINT.filled())),
        }
        .map_err(e)?;
    }
    Ok(())
}
