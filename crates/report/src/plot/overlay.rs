//! The sub-pixel part of a figure: curves, markers, bars, reference lines and the legend,
//! written as SVG elements in internal pixels with two decimals, clipped to the plot
//! area. Elements carry a class (`series`, `series-point`, `bar`, `ref`, `legend`) so the
//! CI visual check (`.ci/visual.py`) can find them.

pub use super::legend::{legend_size, place_legend};
use super::{Mark, PALETTE, S, Series};
use plotters::style::RGBColor;
use std::fmt::Write;

/// A line segment in data coordinates.
pub type Segment = ((f64, f64), (f64, f64));

/// An axis map from data to internal pixels.
#[derive(Debug, Clone, Copy)]
pub struct Map {
    /// Data range.
    pub lo: f64,
    /// Data range.
    pub hi: f64,
    /// Pixel of `lo`.
    pub p_lo: f64,
    /// Pixel of `hi`.
    pub p_hi: f64,
    /// Logarithmic.
    pub log: bool,
}

impl Map {
    /// Pixel of `v` (NaN for a non-positive value on a log axis).
    pub fn at(&self, v: f64) -> f64 {
        let t = if self.log {
            if v <= 0.0 {
                return f64::NAN;
            }
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        self.p_lo + t * (self.p_hi - self.p_lo)
    }
}

/// The plot area of one panel: both maps and the pixel rectangle `(x0, y0, x1, y1)`.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// x map.
    pub x: Map,
    /// y map.
    pub y: Map,
}

impl Frame {
    /// From plotters' pixel ranges (it maps to `start..=end-1`; y grows downwards).
    pub fn new(
        px: std::ops::Range<i32>,
        py: std::ops::Range<i32>,
        x: (f64, f64, bool),
        y: (f64, f64),
    ) -> Self {
        Self {
            x: Map {
                lo: x.0,
                hi: x.1,
                p_lo: px.start as f64,
                p_hi: (px.end - 1) as f64,
                log: x.2,
            },
            y: Map {
                lo: y.0,
                hi: y.1,
                p_lo: (py.end - 1) as f64,
                p_hi: py.start as f64,
                log: false,
            },
        }
    }
    /// Pixel rectangle.
    pub fn rect(&self) -> (f64, f64, f64, f64) {
        (self.x.p_lo, self.y.p_hi, self.x.p_hi, self.y.p_lo)
    }
    pub(crate) fn pt(&self, p: (f64, f64)) -> (f64, f64) {
        (self.x.at(p.0), self.y.at(p.1))
    }
}

pub(crate) fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Clip the segment `a`–`b` to `r` (Liang–Barsky).
fn clip(a: (f64, f64), b: (f64, f64), r: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r.0),
        (dx, r.2 - a.0),
        (-dy, a.1 - r.1),
        (dy, r.3 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Pixel polylines of a curve: mapped, split at non-finite points, clipped.
pub fn runs(frame: &Frame, pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let r = frame.rect();
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for &p in pts {
        let q = frame.pt(p);
        if !(q.0.is_finite() && q.1.is_finite()) {
            prev = None;
            continue;
        }
        if let Some(a) = prev {
            match clip(a, q, r) {
                Some((c, d)) => {
                    if cur.last() != Some(&c) {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                        cur.push(c);
                    }
                    cur.push(d);
                    if d != q {
                        out.push(std::mem::take(&mut cur));
                    }
                }
                None => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            }
        } else if q.0 >= r.0 && q.0 <= r.2 && q.1 >= r.1 && q.1 <= r.3 {
            cur.clear();
            cur.push(q);
        }
        prev = Some(q);
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out.into_iter().map(|v| simplify(&v, 0.25)).collect()
}

/// Ramer–Douglas–Peucker simplification to `tol` internal pixels.
fn simplify(p: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if p.len() < 3 {
        return p.to_vec();
    }
    let mut keep = vec![false; p.len()];
    keep[0] = true;
    keep[p.len() - 1] = true;
    let mut stack = vec![(0, p.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        let (a, b) = (p[i], p[j]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        let mut best = (0.0, i);
        for (k, q) in p.iter().enumerate().take(j).skip(i + 1) {
            let d = if len > 0.0 {
                ((q.0 - a.0) * dy - (q.1 - a.1) * dx).abs() / len
            } else {
                ((q.0 - a.0).powi(2) + (q.1 - a.1).powi(2)).sqrt()
            };
            if d > best.0 {
                best = (d, k);
            }
        }
        if best.0 > tol {
            keep[best.1] = true;
            stack.push((i, best.1));
            stack.push((best.1, j));
        }
    }
    p.iter()
        .zip(keep)
        .filter_map(|(q, k)| k.then_some(*q))
        .collect()
}

fn points_attr(p: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(p.len() * 16);
    for (k, (x, y)) in p.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.2},{y:.2}");
    }
    s
}

/// An accumulating overlay: SVG text plus the pixel boxes the data occupy (for the
/// legend placement).
#[derive(Debug, Default)]
pub struct Overlay {
    /// SVG elements.
    pub svg: String,
    /// Occupied boxes `(x0, y0, x1, y1)` of the current panel.
    pub occupied: Vec<(f64, f64, f64, f64)>,
}

/// Line width of a curve (internal px).
pub(crate) const LINE_W: f64 = 2.0 * S as f64;

impl Overlay {
    /// Draw the series of one panel; returns the legend entries.
    pub fn series(&mut self, frame: &Frame, series: &[Series]) -> Vec<(String, RGBColor, Mark)> {
        let mut entries = Vec::new();
        for (k, s) in series.iter().enumerate() {
            let colour = PALETTE[s.colour.unwrap_or(k) % PALETTE.len()];
            let c = hex(colour);
            let label = esc(&s.label);
            match s.mark {
                Mark::Line | Mark::Dashed => {
                    let dash = if s.mark == Mark::Dashed {
                        format!(" stroke-dasharray=\"{} {}\"", 6 * S, 4 * S)
                    } else {
                        String::new()
                    };
                    let finite: Vec<&(f64, f64)> = s
                        .points
                        .iter()
                        .filter(|p| p.0.is_finite() && p.1.is_finite())
                        .collect();
                    if let [only] = finite[..] {
                        // A curve of one point has no length to draw: a square (solid
                        // line) or a hollow diamond (dashed) at the point instead.
                        self.lone_point(frame, *only, &label, &c, s.mark == Mark::Dashed);
                    }
                    for run in runs(frame, &s.points) {
                        self.sample(&run);
                        let _ = writeln!(
                            self.svg,
                            "<polyline class=\"series\" data-label=\"{label}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"{LINE_W}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"{dash} points=\"{}\"/>",
                            points_attr(&run)
                        );
                    }
                }
                Mark::Points | Mark::Bar => {
                    let r = frame.rect();
                    let rad = 4.0 * S as f64;
                    for p in &s.points {
                        let (x, y) = frame.pt(*p);
                        if x.is_finite()
                            && y.is_finite()
                            && x >= r.0
                            && x <= r.2
                            && y >= r.1
                            && y <= r.3
                        {
                            self.occupied.push((x - rad, y - rad, x + rad, y + rad));
                            let _ = writeln!(
                                self.svg,
                                "<circle class=\"series-point\" data-label=\"{label}\" cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{rad}\" fill=\"{c}\" stroke=\"#ffffff\" stroke-width=\"{}\"/>",
                                S
                            );
                        }
                    }
                }
            }
            if !s.label.is_empty() {
                entries.push((s.label.clone(), colour, s.mark));
            }
        }
        entries
    }

    /// The marker of a one-point curve at `p` (inside the frame only).
    fn lone_point(&mut self, frame: &Frame, p: (f64, f64), label: &str, c: &str, dashed: bool) {
        let r = frame.rect();
        let (x, y) = frame.pt(p);
        if !(x.is_finite() && y.is_finite() && x >= r.0 && x <= r.2 && y >= r.1 && y <= r.3) {
            return;
        }
        let d = 5.0 * S as f64;
        self.occupied.push((x - d, y - d, x + d, y + d));
        let _ = if dashed {
            writeln!(
                self.svg,
                "<polygon class=\"series-point\" data-label=\"{label}\" points=\"{:.2},{:.2} {:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"{LINE_W}\"/>",
                x,
                y - d,
                x + d,
                y,
                x,
                y + d,
                x - d,
                y
            )
        } else {
            let h = 0.8 * d;
            writeln!(
                self.svg,
                "<rect class=\"series-point\" data-label=\"{label}\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{c}\" stroke=\"#ffffff\" stroke-width=\"{}\"/>",
                x - h,
                y - h,
                2.0 * h,
                2.0 * h,
                S
            )
        };
    }

    /// Mark the pixels of a polyline as occupied (sampled every 2 display px).
    fn sample(&mut self, run: &[(f64, f64)]) {
        let w = LINE_W;
        for seg in run.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let n = (len / (2.0 * S as f64)).ceil().max(1.0) as usize;
            for i in 0..=n {
                let t = i as f64 / n as f64;
                let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                self.occupied.push((x - w, y - w, x + w, y + w));
            }
        }
    }

    /// A filled bar (data coordinates).
    pub fn bar(
        &mut self,
        frame: &Frame,
        a: (f64, f64),
        b: (f64, f64),
        colour: RGBColor,
        label: &str,
    ) {
        let (p, q) = (frame.pt(a), frame.pt(b));
        let (x0, x1) = (p.0.min(q.0), p.0.max(q.0));
        let (y0, y1) = (p.1.min(q.1), p.1.max(q.1));
        self.occupied.push((x0, y0, x1, y1));
        let _ = writeln!(
            self.svg,
            "<rect class=\"bar\" data-label=\"{}\" x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
            esc(label),
            x1 - x0,
            y1 - y0,
            hex(colour)
        );
    }

    /// A heat-map cell (data coordinates), drawn edge to edge without seams.
    pub fn cell(&mut self, frame: &Frame, a: (f64, f64), b: (f64, f64), colour: RGBColor) {
        let (p, q) = (frame.pt(a), frame.pt(b));
        let (x0, x1) = (p.0.min(q.0), p.0.max(q.0));
        let (y0, y1) = (p.1.min(q.1), p.1.max(q.1));
        let _ = writeln!(
            self.svg,
            "<rect class=\"cell\" x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\" shape-rendering=\"crispEdges\"/>",
            x1 - x0 + 0.5,
            y1 - y0 + 0.5,
            hex(colour)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame::new(0..101, 0..101, (0.0, 1.0, false), (0.0, 1.0))
    }

    #[test]
    fn curves_keep_sub_pixel_coordinates_and_are_clipped() {
        let f = frame();
        let pts: Vec<(f64, f64)> = (0..=10)
            .map(|k| (k as f64 * 0.1, 0.3333 + 0.02 * (k as f64).sin()))
            .collect();
        let r = runs(&f, &pts);
        assert_eq!(r.len(), 1);
        assert!(r[0].iter().any(|p| p.1.fract() != 0.0));
        // A curve leaving the area is cut at its edge.
        let r = runs(&f, &[(0.5, 0.5), (0.5, 2.0)]);
        assert_eq!(r[0][1], (50.0, 0.0));
    }

    #[test]
    fn a_straight_line_is_two_points() {
        let f = frame();
        let pts: Vec<(f64, f64)> = (0..=100)
            .map(|k| (k as f64 * 0.01, k as f64 * 0.005))
            .collect();
        assert_eq!(runs(&f, &pts)[0].len(), 2);
    }
}
