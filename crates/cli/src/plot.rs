//! SVG figures: line charts (linear or log axes), Bode plots, grouped bars and heat maps.
//! The bundled DejaVu Sans font (`assets/`, Bitstream Vera licence) is registered once so
//! that no system font is needed.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn init_font() {
    FONT.call_once(|| {
        // The bundled font is a valid TTF; a failure would only mean text is not drawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

/// Colours of successive series.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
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
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            mark: Mark::Line,
        }
    }
    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            mark: Mark::Dashed,
        }
    }
    /// Markers.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            mark: Mark::Points,
        }
    }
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
}

/// A compact tick label: `0.25`, `40`, `1e-5` (no trailing zeros).
pub fn tick(v: &f64) -> String {
    let v = *v;
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing figure: {e}")
}

fn range(series: &[Series], pick: impl Fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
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
    if (hi - lo).abs() <= f64::EPSILON * hi.abs().max(1.0) {
        lo -= 0.5 * lo.abs().max(1.0);
        hi += 0.5 * hi.abs().max(1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_series_on<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    series: &[Series],
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (k, s) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        match s.mark {
            Mark::Line => {
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            Mark::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))
                    .map_err(err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(1))
                    });
            }
            Mark::Points => {
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                    .map_err(err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

fn chart_on<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: &Axes,
    series: &[Series],
) -> Result<()> {
    let (x0, x1) = range(series, |p| p.0, axes.log_x);
    let (y0, y1) = range(series, |p| p.1, false);
    let mut b = ChartBuilder::on(area);
    b.margin(12)
        .caption(&axes.title, (FAMILY, 18))
        .x_label_area_size(42)
        .y_label_area_size(70);
    if axes.log_x {
        let mut chart = b
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&axes.x_label)
            .y_desc(&axes.y_label)
            .label_style((FAMILY, 12))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .draw()
            .map_err(err)?;
        draw_series_on(&mut chart, series)
    } else {
        let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&axes.x_label)
            .y_desc(&axes.y_label)
            .label_style((FAMILY, 12))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .draw()
            .map_err(err)?;
        draw_series_on(&mut chart, series)
    }
}

/// One chart as an SVG document.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String> {
    init_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (820, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        chart_on(&root, axes, series)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Several charts stacked vertically in one SVG (e.g. a Bode plot: magnitude, phase).
pub fn stacked(panels: &[(Axes, Vec<Series>)]) -> Result<String> {
    init_font();
    let mut svg = String::new();
    {
        let h = 380 * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (820, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, (axes, series)) in areas.iter().zip(panels) {
            chart_on(area, axes, series)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Grouped bar chart: one group per label, one bar per named column.
pub fn grouped_bars(
    title: &str,
    y_label: &str,
    groups: &[String],
    columns: &[(String, Vec<f64>)],
) -> Result<String> {
    init_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (820, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let ymax = columns
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max)
            * 1.15;
        let n = groups.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .margin(12)
            .caption(title, (FAMILY, 18))
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n as f64, 0.0..ymax.max(1e-12))
            .map_err(err)?;
        let labels = groups.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n * 2 + 1)
            .x_label_formatter(&|x| {
                let k = x.floor() as usize;
                if (x - k as f64 - 0.5).abs() < 0.26 {
                    labels.get(k).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(y_label)
            .label_style((FAMILY, 12))
            .draw()
            .map_err(err)?;
        let m = columns.len().max(1) as f64;
        let w = 0.8 / m;
        for (c, (name, vals)) in columns.iter().enumerate() {
            let color = PALETTE[c % PALETTE.len()];
            chart
                .draw_series(vals.iter().enumerate().filter(|(_, v)| v.is_finite()).map(
                    |(g, v)| {
                        let x0 = g as f64 + 0.1 + c as f64 * w;
                        Rectangle::new([(x0, 0.0), (x0 + w * 0.95, *v)], color.filled())
                    },
                ))
                .map_err(err)?
                .label(name.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FAMILY, 13))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Iso-lines drawn over a heat map: the field, its levels, and the unit of the labels.
pub type Contours<'a> = (&'a [Vec<f64>], &'a [f64], &'a str);

/// Colour of `t` in [0, 1] on a blue-to-yellow map.
fn colormap(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let f = x - k as f64;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(
        (a.0 + f * (b.0 - a.0)) as u8,
        (a.1 + f * (b.1 - a.1)) as u8,
        (a.2 + f * (b.2 - a.2)) as u8,
    )
}

/// A heat map of `z[iy][ix]` over the grid `xs × ys`, with iso-lines of a second field
/// `w` (marching squares) at `levels`, and optional labelled markers.
#[allow(clippy::too_many_arguments)]
pub fn heatmap(
    axes: &Axes,
    z_label: &str,
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    contours: Option<Contours<'_>>,
    markers: &[(f64, f64, String)],
) -> Result<String> {
    init_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (main, bar) = root.split_horizontally(800);
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let (y0, y1) = (ys[0], ys[ys.len() - 1]);
        let zf = z.iter().flatten().copied().filter(|v| v.is_finite());
        let (zmin, zmax) = zf.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let span = (zmax - zmin).max(1e-300);
        let mut chart = ChartBuilder::on(&main)
            .margin(12)
            .caption(&axes.title, (FAMILY, 18))
            .x_label_area_size(42)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&axes.x_label)
            .y_desc(&axes.y_label)
            .label_style((FAMILY, 12))
            .draw()
            .map_err(err)?;
        let cell = |v: &[f64], i: usize| -> (f64, f64) {
            let lo = if i == 0 {
                v[0]
            } else {
                0.5 * (v[i - 1] + v[i])
            };
            let hi = if i + 1 == v.len() {
                v[i]
            } else {
                0.5 * (v[i] + v[i + 1])
            };
            (lo, hi)
        };
        let mut rects = Vec::with_capacity(xs.len() * ys.len());
        for (iy, row) in z.iter().enumerate() {
            for (ix, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let (xa, xb) = cell(xs, ix);
                let (ya, yb) = cell(ys, iy);
                rects.push(Rectangle::new(
                    [(xa, ya), (xb, yb)],
                    colormap((v - zmin) / span).filled(),
                ));
            }
        }
        chart.draw_series(rects).map_err(err)?;
        if let Some((w, levels, unit)) = contours {
            for (k, &level) in levels.iter().enumerate() {
                let segs = marching_squares(xs, ys, w, level);
                let style = WHITE.stroke_width(if k % 2 == 0 { 2 } else { 1 });
                chart
                    .draw_series(
                        segs.into_iter()
                            .map(|(a, b)| PathElement::new(vec![a, b], style)),
                    )
                    .map_err(err)?;
                // Label the level at the first point of its line.
                if let Some((a, _)) = marching_squares(xs, ys, w, level).first() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("{level} {unit}"),
                            *a,
                            (FAMILY, 12).into_font().color(&WHITE),
                        )))
                        .map_err(err)?;
                }
            }
        }
        for (mx, my, label) in markers {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((*mx, *my))
                        + Circle::new((0, 0), 6, RED.filled())
                        + Text::new(
                            label.clone(),
                            (8, -14),
                            (FAMILY, 13).into_font().color(&RED),
                        ),
                ))
                .map_err(err)?;
        }
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(54)
            .margin_right(40)
            .y_label_area_size(0)
            .right_y_label_area_size(45)
            .build_cartesian_2d(0.0..1.0, zmin..zmax.max(zmin + span))
            .map_err(err)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(z_label)
            .label_style((FAMILY, 11))
            .draw()
            .map_err(err)?;
        let n = 64;
        cb.draw_series((0..n).map(|k| {
            let a = zmin + span * k as f64 / n as f64;
            let b = zmin + span * (k + 1) as f64 / n as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                colormap((k as f64 + 0.5) / n as f64).filled(),
            )
        }))
        .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Iso-line segments of `w[iy][ix]` at `level` by marching squares.
pub fn marching_squares(
    xs: &[f64],
    ys: &[f64],
    w: &[Vec<f64>],
    level: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    for iy in 0..ys.len().saturating_sub(1) {
        for ix in 0..xs.len().saturating_sub(1) {
            let c = [
                (xs[ix], ys[iy], w[iy][ix]),
                (xs[ix + 1], ys[iy], w[iy][ix + 1]),
                (xs[ix + 1], ys[iy + 1], w[iy + 1][ix + 1]),
                (xs[ix], ys[iy + 1], w[iy + 1][ix]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (c[e], c[(e + 1) % 4]);
                if (a.2 - level) * (b.2 - level) < 0.0 {
                    let t = (level - a.2) / (b.2 - a.2);
                    pts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            if pts.len() == 2 {
                out.push((pts[0], pts[1]));
            } else if pts.len() == 4 {
                out.push((pts[0], pts[1]));
                out.push((pts[2], pts[3]));
            }
        }
    }
    out
}
