//! SVG figures: line charts (linear or log axes), Bode plots, grouped bars and heat maps.
//! The bundled DejaVu Sans font (`assets/`, Bitstream Vera licence) is registered once so
//! that no system font is needed.
//!
//! Figures are drawn at [`S`] times their display size and emitted with a `viewBox`, so
//! the frame, ticks and text sit on a quarter-pixel grid; the curves, bars, legends and
//! reference lines are written by [`overlay`] with sub-pixel (0.01 internal px)
//! coordinates, clipped to the plot area. Text is at least 12 px at the display size.

mod bars;
mod chart;
mod heatmap;
mod legend;
mod marks;
pub mod overlay;

pub use bars::grouped_bars;
pub use chart::{line_chart, stacked};
pub use heatmap::{Contours, heatmap, marching_squares};

use crate::ReportError;
use plotters::prelude::*;
use std::sync::Once;

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
pub(crate) const FAMILY: &str = "sans-serif";

/// Internal resolution: figures are drawn at `S` times their display size.
pub const S: u32 = 4;

/// Light grid lines between two labelled ones: one, at the half step (plotters' default
/// of ten drew nine tenths of every figure's lines, at 5 % opacity, and as much of its
/// drawing time).
pub(crate) const LIGHT_LINES: usize = 1;

/// Display sizes of the text (px at 100 % zoom).
pub(crate) const TICK_PX: f64 = 13.0;
pub(crate) const DESC_PX: f64 = 14.0;
pub(crate) const CAPTION_PX: f64 = 16.0;
pub(crate) const LEGEND_PX: f64 = 13.0;

/// The plotters font size that renders as `display_px` at the display size (the SVG
/// backend writes `font-size = size / 1.24`).
pub(crate) fn font(display_px: f64) -> f64 {
    display_px * 1.24 * S as f64
}

/// A display length in internal pixels.
pub(crate) const fn px(display: u32) -> u32 {
    display * S
}

pub(crate) fn init_font() {
    FONT.call_once(|| {
        // The bundled font is a valid TTF; a failure would only mean text is not drawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

/// Colours of successive series: the Okabe–Ito colour-blind-safe palette (blue,
/// vermillion, bluish green, reddish purple, orange, sky blue, black, yellow).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Markers only.
    Points,
    /// Filled bars (a square swatch in the legend).
    Bar,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub mark: Mark,
    /// Palette index (default: the series' position).
    pub colour: Option<usize>,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            mark: Mark::Line,
            colour: None,
        }
    }
    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            mark: Mark::Dashed,
            ..Self::line(label, points)
        }
    }
    /// Markers.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            mark: Mark::Points,
            ..Self::line(label, points)
        }
    }
    /// The same series in palette colour `k`.
    pub fn coloured(mut self, k: usize) -> Self {
        self.colour = Some(k);
        self
    }
}

/// A labelled reference line (e.g. −3 dB) or a labelled point (a crossing).
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// Horizontal line at y.
    Horizontal(f64, String),
    /// Vertical line at x.
    Vertical(f64, String),
    /// A marked point with a label.
    Point(f64, f64, String),
}

/// Axis settings of a chart.
#[derive(Debug, Clone, Default)]
pub struct Axes {
    /// Caption.
    pub title: String,
    /// x label.
    pub x_label: String,
    /// y label.
    pub y_label: String,
    /// Logarithmic x.
    pub log_x: bool,
    /// Fixed y range (the data outside are clipped); `None`: from the data.
    pub y_range: Option<(f64, f64)>,
    /// Reference lines and labelled points.
    pub references: Vec<Reference>,
}

/// A compact tick label: `0.25`, `40`, `1e-5` (no trailing zeros).
pub fn tick(v: &f64) -> String {
    let v = *v;
    let a = v.abs();
    if a == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            v.to_string()
        };
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// A tick formatter for an axis spanning `lo..hi`: values within 1e-9 of the span of 0
/// print as `0` (a tick at `-5.6e-17` is the zero tick).
pub fn tick_on(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let eps = 1e-9 * (hi - lo).abs();
    move |v: &f64| if v.abs() <= eps { "0".into() } else { tick(v) }
}

pub(crate) fn err<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Plot {
        message: e.to_string(),
    }
}

pub(crate) fn range(series: &[Series], pick: impl Fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
    let vals = series
        .iter()
        .flat_map(|s| s.points.iter().map(&pick))
        .filter(|v| v.is_finite() && (!log || *v > 0.0));
    let (mut lo, mut hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        return (lo, hi.max(lo * 1.0001));
    }
    if (hi - lo).abs() <= 1e-9 * hi.abs().max(lo.abs()).max(1e-300) {
        let d = 0.5 * hi.abs().max(lo.abs());
        let d = if d > 0.0 { d } else { 1.0 };
        lo -= d;
        hi += d;
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Merge line series whose points coincide (to 1e-6 of the y span) into one entry whose
/// label lists them all, e.g. `70 bar = 100 bar = 140 bar (coincide)`.
pub fn merge_coincident(series: Vec<Series>) -> Vec<Series> {
    let (y0, y1) = range(&series, |p| p.1, false);
    let tol = 1e-6 * (y1 - y0).abs().max(1e-300);
    let same = |a: &Series, b: &Series| {
        a.mark == b.mark
            && a.points.len() == b.points.len()
            && a.points.iter().zip(&b.points).all(|(p, q)| {
                (p.0 - q.0).abs() <= 1e-12 * p.0.abs().max(1e-300) && (p.1 - q.1).abs() <= tol
            })
    };
    let mut out: Vec<(Series, Vec<String>)> = Vec::new();
    for s in series {
        if let Some((_, labels)) = out.iter_mut().find(|(o, _)| same(o, &s)) {
            labels.push(s.label);
        } else {
            let l = s.label.clone();
            out.push((s, vec![l]));
        }
    }
    out.into_iter()
        .map(|(mut s, labels)| {
            if labels.len() > 1 {
                s.label = coincide_label(&labels);
            }
            s
        })
        .collect()
}

/// One legend label for curves that coincide: the words every label shares at its start
/// and end said once ("orifice model 70 = 140 = 280 bar (coincide)"), so the legend stays
/// narrow enough to leave the plot its width.
fn coincide_label(labels: &[String]) -> String {
    let words: Vec<Vec<&str>> = labels.iter().map(|l| l.split(' ').collect()).collect();
    let shortest = words.iter().map(Vec::len).min().unwrap_or(0);
    let pre = (0..shortest)
        .take_while(|&k| words.iter().all(|w| w[k] == words[0][k]))
        .count();
    let back = |w: &Vec<&str>, k: usize| w[w.len() - 1 - k] == words[0][words[0].len() - 1 - k];
    let post = (0..shortest - pre)
        .take_while(|&k| words.iter().all(|w| back(w, k)))
        .count();
    let middles: Vec<String> = words
        .iter()
        .map(|w| w[pre..w.len() - post].join(" "))
        .collect();
    if middles.iter().any(String::is_empty) {
        return format!("{} (coincide)", labels.join(" = "));
    }
    let w0 = &words[0];
    let parts: Vec<String> = [
        w0[..pre].join(" "),
        middles.join(" = "),
        w0[w0.len() - post..].join(" "),
    ]
    .into_iter()
    .filter(|p| !p.is_empty())
    .collect();
    format!("{} (coincide)", parts.join(" "))
}

/// Rewrite the plotters document to its display size (`width`/`height` divided by `S`,
/// the `viewBox` kept) and append the overlay before the closing tag.
pub(crate) fn finish(svg: String, overlay: &str) -> String {
    let mut out = svg;
    if let Some(start) = out.find("<svg") {
        let end = out[start..]
            .find('>')
            .map(|e| start + e)
            .unwrap_or(out.len());
        let head = &out[start..end];
        let mut new = head.to_string();
        for attr in ["width", "height"] {
            let key = format!(" {attr}=\"");
            if let Some(k) = head.find(&key) {
                let v0 = k + key.len();
                if let Some(len) = head[v0..].find('"')
                    && let Ok(v) = head[v0..v0 + len].parse::<u32>()
                {
                    new = new.replacen(
                        &format!("{key}{}\"", &head[v0..v0 + len]),
                        &format!("{key}{}\"", v / S),
                        1,
                    );
                }
            }
        }
        out.replace_range(start..end, &new);
    }
    if let Some(k) = out.rfind("</svg>") {
        out.insert_str(k, overlay);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_print_zero_and_round_numbers() {
        let t = tick_on(-1.0, 1.0);
        assert_eq!(t(&-5.6e-17), "0");
        assert_eq!(t(&0.30000000000000004), "0.3");
        assert_eq!(tick(&60.0), "60");
        assert_eq!(tick(&2.0e5), "2e5");
        assert_eq!(tick(&1.5e-5), "1.5e-5");
        assert_eq!(tick(&-0.00001), "-1e-5");
    }

    #[test]
    fn coincident_curves_share_one_legend_entry() {
        let a = Series::line("70 bar", vec![(0.0, 1.0), (1.0, 2.0)]);
        let b = Series::line("140 bar", vec![(0.0, 1.0), (1.0, 2.0)]);
        let c = Series::line("other", vec![(0.0, 1.0), (1.0, 3.0)]);
        let m = merge_coincident(vec![a, b, c]);
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].label, "70 = 140 bar (coincide)");
        assert_eq!(m[1].label, "other");
    }

    #[test]
    fn the_document_is_resized_to_its_display_size() {
        let svg = "<svg width=\"3280\" height=\"2080\" viewBox=\"0 0 3280 2080\">x</svg>\n";
        let out = finish(svg.into(), "<g/>");
        assert!(out.starts_with("<svg width=\"820\" height=\"520\" viewBox=\"0 0 3280 2080\">"));
        assert!(out.ends_with("x<g/></svg>\n"));
    }
}

#[cfg(test)]
mod coincide_tests {
    use super::coincide_label;

    #[test]
    fn coinciding_labels_share_their_common_words() {
        let l = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(
            coincide_label(&l(&[
                "orifice model 70 bar",
                "orifice model 140 bar",
                "orifice model 280 bar"
            ])),
            "orifice model 70 = 140 = 280 bar (coincide)"
        );
        assert_eq!(
            coincide_label(&l(&["linear", "table"])),
            "linear = table (coincide)"
        );
        // One label inside another: nothing to factor out.
        assert_eq!(
            coincide_label(&l(&["model", "model 2"])),
            "model = model 2 (coincide)"
        );
    }
}
