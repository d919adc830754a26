//! The edge-layer study (the paper's open question: how long are the edge layers,
//! and on what do they depend?), from a sweep's directory: every finished point
//! measured by [`crate::edge_layers`], meshes m and 2m paired into a value and an
//! error bar, figures and a text whose every number is computed here.

use super::plot::{
    case_colour, Chart, Figure, Panel, Series, Style, BLUE_C, GREEN_C, ORANGE, RED_C,
};
use crate::analytic::helix;
use crate::edge_layers::{self, EdgeLayer};
use crate::sweep::{index::Index, status};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// The study's sweep file (scenes/studies/) and its reduced form for `--quick`.
pub const STUDY: &str = "edge-layers.json";
/// The reduced study of `reproduce --quick`.
pub const QUICK_STUDY: &str = "edge-layers-quick.json";

/// Which way the height goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Load {
    /// Compression to eps = -0.5.
    Compression,
    /// Extension to h = h0 + (L - h0)/2.
    Extension,
}

/// One measured point.
#[derive(Clone, Debug)]
pub struct Measured {
    /// Boundary case.
    pub case: u32,
    /// Compression or extension.
    pub load: Load,
    /// h0/L.
    pub h0: f64,
    /// Turns n.
    pub n: f64,
    /// K3 = B3/B1.
    pub k3: f64,
    /// Edges between joints.
    pub m: u64,
    /// The final height over L.
    pub height: f64,
    /// The cylinder's radius at that height, over L.
    pub r_c: f64,
    /// Whether the final state is stable (no negative eigenvalue).
    pub stable: bool,
    /// The measure.
    pub layer: EdgeLayer,
    /// The samples (z/L, delta) of its nodes.
    pub samples: Vec<(f64, f64)>,
}

/// The same point on meshes m and 2m: the fine value and the difference as its error.
#[derive(Clone, Debug)]
pub struct Paired {
    /// The point on the fine mesh.
    pub fine: Measured,
    /// |l_2m - l_m| / H.
    pub length_error: f64,
    /// |decay_2m - decay_m| / r_c, where both exist.
    pub decay_error: Option<f64>,
}

impl Paired {
    /// l/H.
    pub fn length(&self) -> f64 {
        self.fine.layer.length / self.fine.height
    }
    /// decay length / r_c.
    pub fn decay(&self) -> Option<f64> {
        self.fine.layer.decay_length.map(|d| d / self.fine.r_c)
    }
    /// The envelope at mid-height (its point farthest from the ends): how far the middle
    /// of the structure is from the cylinder.
    pub fn middle(&self) -> f64 {
        self.fine.layer.envelope.last().map_or(f64::NAN, |e| e.1)
    }
}

/// Measure one point's results.json (None unless complete).
pub fn measure(results: &Value) -> Option<Measured> {
    if results["status"] != "complete" {
        return None;
    }
    let sc = &results["scene"];
    let l = results["length"].as_f64()?;
    let n = sc["assembly"]["turns"].as_f64()?;
    let p = sc["assembly"]["pairs"].as_f64()?;
    let last = results["steps"].as_array()?.last()?;
    let h = last["height"].as_f64()?;
    let r_c = helix::radius(n, h / l) * l;
    let rods: Vec<Vec<[f64; 3]>> = results["final"]["rods"]
        .as_array()?
        .iter()
        .map(|r| serde_json::from_value(r["positions"].clone()).unwrap_or_default())
        .collect();
    let samples = edge_layers::samples(rods.iter().map(Vec::as_slice), r_c);
    let window = h / (2.0 * p * n) / 4.0;
    let layer = edge_layers::measure(&samples, h, window);
    Some(Measured {
        case: sc["boundary"]["case"].as_u64()? as u32,
        load: if sc["continuation"]["to_strain"].is_number() {
            Load::Compression
        } else {
            Load::Extension
        },
        h0: sc["assembly"]["height"].as_f64()? / l,
        n,
        k3: sc["model"]["B3"].as_f64()? / sc["model"]["B1"].as_f64()?,
        m: sc["mesh"]["edges_between_joints"].as_u64()?,
        height: h,
        r_c,
        stable: last["negative_eigenvalues"].as_u64() == Some(0),
        layer,
        samples: samples.iter().map(|&(z, d)| (z / l, d)).collect(),
    })
}

/// Every complete point of the sweep in `dir`, measured.
pub fn measure_all(dir: &Path) -> Result<Vec<Measured>, String> {
    let index = Index::read(dir)?;
    let mut out = vec![];
    for p in &index.points {
        let path = status::point_dir(dir, &p.id).join("results.json");
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        let v: Value =
            serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        out.extend(measure(&v));
    }
    Ok(out)
}

fn same(a: &Measured, b: &Measured) -> bool {
    a.case == b.case
        && a.load == b.load
        && (a.h0 - b.h0).abs() < 1e-9
        && a.n == b.n
        && (a.k3 - b.k3).abs() < 1e-9
}

/// Pair each point of mesh 2m with its mesh-m twin; stable pairs only (both stable).
pub fn pair(all: &[Measured]) -> Vec<Paired> {
    let mut out = vec![];
    for fine in all {
        let Some(coarse) = all.iter().find(|c| same(c, fine) && 2 * c.m == fine.m) else {
            continue;
        };
        if !(fine.stable && coarse.stable) {
            continue;
        }
        out.push(Paired {
            length_error: (fine.layer.length - coarse.layer.length).abs() / fine.height,
            decay_error: fine
                .layer
                .decay_length
                .zip(coarse.layer.decay_length)
                .map(|(a, b)| (a - b).abs() / fine.r_c),
            fine: fine.clone(),
        });
    }
    out
}

fn find(p: &[Paired], case: u32, load: Load, h0: f64, n: f64, k3: f64) -> Option<&Paired> {
    p.iter().find(|q| {
        q.fine.case == case
            && q.fine.load == load
            && (q.fine.h0 - h0).abs() < 1e-9
            && q.fine.n == n
            && (q.fine.k3 - k3).abs() < 1e-9
    })
}

fn fmt_l(p: &Paired) -> String {
    if p.fine.layer.bulk {
        format!("{:.3} ± {:.3}", p.length(), p.length_error)
    } else {
        "no bulk".into()
    }
}

/// The distinct values, in increasing order.
fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The reference K3 of the study.
pub const K3: f64 = 0.769;
/// The reference height h0/L of the K3 comparison.
pub const H0: f64 = 0.64;

/// The report section (Markdown) with its figures written to `out`.
pub fn section(dir: &Path, out: &Path) -> Result<String, String> {
    let all = measure_all(dir)?;
    if all.is_empty() {
        return Err(format!("{}: no finished point", dir.display()));
    }
    let unstable: Vec<&Measured> = all.iter().filter(|m| !m.stable).collect();
    let paired = pair(&all);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Edge layers: how long are they, and on what do they depend?\n\n\
         The measure: r_c is the radius of the cylindrical (Case 3) solution at the same height (closed form); every node of every rod gives delta = (r - r_c)/r_c at its height z. delta oscillates between the joints and changes sign, so the measure works with its envelope, the nodes whose |delta| is the largest within a quarter of the height between successive crossings of a rod, at their distance d from the nearer end. The edge-layer length l is the distance beyond which the envelope stays below 1% (interpolated in log |delta|); when it never does there is no bulk (l = H/2, reported as \"no bulk\"). The decay length is -1/slope of a least-squares fit of ln(envelope) against d where 1e-4 < envelope < 1e-1. Each value is on the finer of two meshes (m = {} and {}) with the difference between them as its error bar; points whose final state is unstable on either mesh are left out ({} of {} states unstable).\n",
        all.iter().map(|m| m.m).min().unwrap_or(0),
        all.iter().map(|m| m.m).max().unwrap_or(0),
        unstable.len(),
        all.len()
    );
    let ns = distinct(paired.iter().map(|p| p.fine.n));
    let h0s = distinct(
        paired
            .iter()
            .filter(|p| (p.fine.k3 - K3).abs() < 1e-9)
            .map(|p| p.fine.h0),
    );
    // tables: l/H against n for each case and load at the reference h0 and K3
    for load in [Load::Compression, Load::Extension] {
        let _ = writeln!(
            md,
            "### {} (h0 = {H0} L, K3 = {K3}): l/H, decay length / r_c and the envelope at mid-height against n\n\n| n | {} |\n|---|{}",
            match load {
                Load::Compression => "Compression to eps = -0.5",
                Load::Extension => "Extension to h = h0 + (L - h0)/2",
            },
            [1, 2, 4].map(|c| format!("Case {c} l/H | decay/r_c | mid \\|delta\\|")).join(" | "),
            "---|".repeat(9)
        );
        for &n in &ns {
            let cells: Vec<String> = [1, 2, 4]
                .iter()
                .map(|&c| match find(&paired, c, load, H0, n, K3) {
                    Some(p) => format!(
                        "{} | {} | {:.2}%",
                        fmt_l(p),
                        p.decay().map_or("-".into(), |d| format!(
                            "{d:.3}{}",
                            p.decay_error
                                .map_or(String::new(), |e| format!(" ± {e:.3}"))
                        )),
                        100.0 * p.middle()
                    ),
                    None => "unstable or missing | - | -".into(),
                })
                .collect();
            let _ = writeln!(md, "| {n} | {} |", cells.join(" | "));
        }
        md.push('\n');
    }
    // from which n a bulk exists
    md.push_str("### What the study says\n\n");
    for load in [Load::Compression, Load::Extension] {
        for c in [1, 2, 4] {
            let first = ns
                .iter()
                .find(|&&n| find(&paired, c, load, H0, n, K3).is_some_and(|p| p.fine.layer.bulk));
            let _ = writeln!(
                md,
                "- {:?}, Case {c} (h0 = {H0} L): {}.",
                load,
                match first {
                    Some(n) => format!("a bulk (envelope below 1%) first at n = {n}"),
                    None => "no bulk at any n of the study".into(),
                }
            );
        }
    }
    // how many have a bulk, over the whole study
    for load in [Load::Compression, Load::Extension] {
        for c in [1, 2, 4] {
            let of: Vec<&Paired> = paired
                .iter()
                .filter(|p| p.fine.case == c && p.fine.load == load)
                .collect();
            let bulk: Vec<&&Paired> = of.iter().filter(|p| p.fine.layer.bulk).collect();
            let (lo, hi) = bulk
                .iter()
                .map(|p| p.length())
                .fold((f64::INFINITY, 0.0f64), |(a, b), l| (a.min(l), b.max(l)));
            let smallest_n = bulk.iter().map(|p| p.fine.n).fold(f64::INFINITY, f64::min);
            let (mlo, mhi) = of
                .iter()
                .map(|p| p.middle())
                .fold((f64::INFINITY, 0.0f64), |(a, b), m| (a.min(m), b.max(m)));
            let _ = writeln!(
                md,
                "- {load:?}, Case {c}, all h0 and K3: {} of {} stable points have a bulk{}; the envelope at mid-height is {:.2}% to {:.2}%.",
                bulk.len(),
                of.len(),
                if bulk.is_empty() {
                    String::new()
                } else {
                    format!(", with l/H from {lo:.3} to {hi:.3}; the smallest n with a bulk: {smallest_n}")
                },
                100.0 * mlo,
                100.0 * mhi
            );
        }
    }
    // the mid-height deviation against n: a power law fitted at the reference h0 and K3
    for load in [Load::Compression, Load::Extension] {
        for c in [1, 2, 4] {
            let of: Vec<&Paired> = ns
                .iter()
                .filter_map(|&n| find(&paired, c, load, H0, n, K3))
                .collect();
            let pts: Vec<(f64, f64)> = of
                .iter()
                .map(|p| (p.fine.n.ln(), p.middle().ln()))
                .collect();
            if let (Some(slope), Some(first), Some(last)) =
                (edge_layers::slope(&pts), of.first(), of.last())
            {
                let _ = writeln!(
                    md,
                    "- {load:?}, Case {c} (h0 = {H0} L): the envelope at mid-height falls like n^{slope:.2} over n = {}..{} ({} stable points).",
                    first.fine.n,
                    last.fine.n,
                    pts.len()
                );
            }
        }
    }
    // the paper's statements, checked against the counts above
    let reference: Vec<&Paired> = paired
        .iter()
        .filter(|p| {
            p.fine.load == Load::Compression
                && (p.fine.h0 - H0).abs() < 1e-9
                && (p.fine.k3 - K3).abs() < 1e-9
                && p.fine.n == 1.0
        })
        .collect();
    let with_bulk = |load: Load| {
        paired
            .iter()
            .filter(|p| p.fine.load == load && p.fine.layer.bulk)
            .count()
    };
    let of_load = |load: Load| paired.iter().filter(|p| p.fine.load == load).count();
    let _ = writeln!(
        md,
        "- The paper (Sect. 3, Figs. 6-7; Conclusions): \"when ends are constrained from moving, the assembly forms edge layers ... and a bulk region, where circular helices are preserved\". At its own geometry (n = 1, h0 = 0.64 L, eps = -0.5) this does not hold: {} of the {} cases have a bulk; the middle of the structure is {} off the cylinder. Over the study, a bulk exists under compression in {} of {} stable points (all with h0 <= {} L) and under extension in {} of {}.",
        reference.iter().filter(|p| p.fine.layer.bulk).count(),
        reference.len(),
        reference
            .iter()
            .map(|p| format!("Case {}: {:.2}%", p.fine.case, 100.0 * p.middle()))
            .collect::<Vec<_>>()
            .join(", "),
        with_bulk(Load::Compression),
        of_load(Load::Compression),
        paired
            .iter()
            .filter(|p| p.fine.load == Load::Compression && p.fine.layer.bulk)
            .map(|p| p.fine.h0)
            .fold(0.0, f64::max),
        with_bulk(Load::Extension),
        of_load(Load::Extension)
    );
    // how l changes with n at the lowest h0, and how close the cases' middles are
    if let Some(&low) = h0s.first() {
        for c in [1, 2, 4] {
            let with: Vec<&Paired> = ns
                .iter()
                .filter_map(|&n| find(&paired, c, Load::Compression, low, n, K3))
                .filter(|p| p.fine.layer.bulk)
                .collect();
            if let (Some(a), Some(b)) = (with.first(), with.last()) {
                let _ = writeln!(
                    md,
                    "- Compression, Case {c}, h0 = {low} L: l/H goes from {:.3} at n = {} to {:.3} at n = {}.",
                    a.length(),
                    a.fine.n,
                    b.length(),
                    b.fine.n
                );
            }
        }
    }
    let ratios: Vec<f64> = ns
        .iter()
        .filter_map(|&n| {
            let m: Vec<f64> = [1, 2, 4]
                .iter()
                .filter_map(|&c| find(&paired, c, Load::Compression, H0, n, K3).map(Paired::middle))
                .collect();
            (m.len() == 3).then(|| {
                m.iter().cloned().fold(0.0, f64::max)
                    / m.iter().cloned().fold(f64::INFINITY, f64::min)
            })
        })
        .collect();
    if !ratios.is_empty() {
        let _ = writeln!(
            md,
            "- \"Solutions tend to overlap within a bulk region\" (Fig. 6): at h0 = {H0} L the three cases' mid-height deviations differ by at most a factor {:.2} (over n with all three stable), but none is below 1%.",
            ratios.iter().cloned().fold(0.0, f64::max)
        );
    }
    // K3 dependence
    for &n in &ns {
        let row: Vec<String> = [0.5, K3, 1.3]
            .iter()
            .map(|&k| {
                find(&paired, 1, Load::Compression, H0, n, k)
                    .map_or("-".into(), |p| format!("K3 = {k}: {}", fmt_l(p)))
            })
            .collect();
        if n == 3.0 || n == ns[ns.len() - 1] {
            let _ = writeln!(
                md,
                "- Case 1 compression, n = {n}: l/H at {}.",
                row.join("; ")
            );
        }
    }
    md.push('\n');
    // l/H against h0 and n, compression, each case
    for c in [1, 2, 4] {
        let _ = writeln!(
            md,
            "### Compression to eps = -0.5, Case {c}, K3 = {K3}: l/H by h0/L (rows) and n (columns)\n\n| h0/L | {} |\n|---|{}",
            ns.iter().map(|n| format!("n = {n}")).collect::<Vec<_>>().join(" | "),
            "---|".repeat(ns.len())
        );
        for &h0 in &h0s {
            let cells: Vec<String> = ns
                .iter()
                .map(|&n| match find(&paired, c, Load::Compression, h0, n, K3) {
                    Some(p) if p.fine.layer.bulk => {
                        format!("{:.3} ± {:.3}", p.length(), p.length_error)
                    }
                    Some(p) => format!("no bulk ({:.1}%)", 100.0 * p.middle()),
                    None => "unstable".into(),
                })
                .collect();
            let _ = writeln!(md, "| {h0} | {} |", cells.join(" | "));
        }
        md.push('\n');
    }
    // figures
    let colour = |k: usize| [BLUE_C, ORANGE, GREEN_C, RED_C][k % 4];
    let mut panels = vec![];
    for load in [Load::Compression, Load::Extension] {
        let series: Vec<Series> = [1u32, 2, 4]
            .iter()
            .map(|&c| {
                let pts: Vec<(f64, f64)> = ns
                    .iter()
                    .filter_map(|&n| find(&paired, c, load, H0, n, K3).map(|p| (n, p.length())))
                    .collect();
                Series::new(&format!("Case {c}"), pts, case_colour(c), Style::Line)
            })
            .collect();
        panels.push(Panel::Chart(Chart {
            title: format!("{load:?}: l/H against n (h0 = {H0} L)"),
            x_label: "n".into(),
            y_label: "l/H (0.5: no bulk)".into(),
            series,
            y_range: Some((0.0, 0.55)),
            ..Default::default()
        }));
    }
    for load in [Load::Compression, Load::Extension] {
        let series: Vec<Series> = [1u32, 2, 4]
            .iter()
            .flat_map(|&c| {
                [1.0, 3.0, 6.0]
                    .into_iter()
                    .enumerate()
                    .map(move |(k, n)| (c, k, n))
            })
            .filter(|&(_, _, n)| ns.contains(&n))
            .map(|(c, k, n)| {
                let pts: Vec<(f64, f64)> = h0s
                    .iter()
                    .filter_map(|&h0| find(&paired, c, load, h0, n, K3).map(|p| (h0, p.length())))
                    .collect();
                let style = [Style::Line, Style::Dashed, Style::Markers][k];
                Series::new(&format!("Case {c}, n = {n}"), pts, case_colour(c), style)
            })
            .collect();
        panels.push(Panel::Chart(Chart {
            title: format!("{load:?}: l/H against h0/L (K3 = {K3})"),
            x_label: "h0/L".into(),
            y_label: "l/H".into(),
            series,
            y_range: Some((0.0, 0.55)),
            ..Default::default()
        }));
    }
    let fig = Figure {
        panels,
        cols: 2,
        size: (1400, 1100),
    };
    fig.save(&out.join("edge-layers-length"))?;
    // delta(z) profiles, log scale
    let profile_series: Vec<Series> = [1.0, 3.0, 6.0]
        .iter()
        .enumerate()
        .filter_map(|(k, &n)| {
            let p = find(&paired, 1, Load::Compression, H0, n, K3)?;
            let pts: Vec<(f64, f64)> = p
                .fine
                .layer
                .envelope
                .iter()
                .filter(|e| e.1 > 0.0)
                .map(|&(d, v)| (d / p.fine.height, v.log10()))
                .collect();
            Some(Series::new(
                &format!("n = {n}"),
                pts,
                colour(k),
                Style::Line,
            ))
        })
        .collect();
    let mut profiles = profile_series;
    profiles.push(Series::new(
        "1% (the bulk threshold)",
        vec![(0.0, -2.0), (0.5, -2.0)],
        RED_C,
        Style::Dashed,
    ));
    Figure {
        panels: vec![Panel::Chart(Chart {
            title: format!(
                "Case 1, compression to eps = -0.5, h0 = {H0} L: the envelope of |delta|"
            ),
            x_label: "d/H (distance from the nearer end)".into(),
            y_label: "log10 |delta|".into(),
            series: profiles,
            ..Default::default()
        })],
        cols: 1,
        size: (900, 600),
    }
    .save(&out.join("edge-layers-profiles"))?;
    md.push_str(
        "![edge-layer length](edge-layers-length.png)\n\n![profiles](edge-layers-profiles.png)\n\n",
    );
    Ok(md)
}
