//! Line charts, alone or stacked (a Bode plot is magnitude over phase). plotters draws
//! the frame, grid, ticks and titles; the curves, references and the legend are the
//! sub-pixel [`Overlay`]. The legend goes to the first corner the data leave free, or to
//! the right of the plot when there is none.

use super::overlay::{Frame, Overlay, legend_size, place_legend};
use super::{
    Axes, CAPTION_PX, DESC_PX, FAMILY, LIGHT_LINES, Reference, S, Series, TICK_PX, err, finish,
    font, init_font, merge_coincident, px, range, tick_on,
};
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;

type Result<T> = std::result::Result<T, ReportError>;

/// Width and height of a single chart and of one stacked panel (display px).
const WIDTH: u32 = 820;
const HEIGHT: u32 = 520;
const PANEL: u32 = 400;

struct Ranges {
    x: (f64, f64),
    y: (f64, f64),
}

fn ranges(axes: &Axes, series: &[Series]) -> Ranges {
    let x = range(series, |p| p.0, axes.log_x);
    let y = axes.y_range.unwrap_or_else(|| {
        let mut all = series.to_vec();
        let refs: Vec<(f64, f64)> = axes
            .references
            .iter()
            .filter_map(|r| match r {
                Reference::Horizontal(y, _) => Some((f64::NAN, *y)),
                _ => None,
            })
            .collect();
        all.push(Series::line("", refs));
        range(&all, |p| p.1, false)
    });
    Ranges { x, y }
}

fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &'b Axes,
    right: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(px(10))
        .margin_right(px(22) + right)
        .caption(&axes.title, (FAMILY, font(CAPTION_PX)))
        .x_label_area_size(px(50))
        .y_label_area_size(px(80));
    b
}

/// Build the chart on `area`, draw the frame when `draw` (else only lay it out), and
/// return the plot area's map.
fn axes_on<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: &Axes,
    r: &Ranges,
    right: u32,
    draw: bool,
) -> Result<Frame> {
    let (x0, x1) = r.x;
    let (y0, y1) = r.y;
    let fx = tick_on(x0, x1);
    let fy = tick_on(y0, y1);
    macro_rules! mesh {
        ($chart:expr) => {{
            let chart = $chart;
            if draw {
                let mut chart = chart;
                chart
                    .configure_mesh()
                    .x_desc(&axes.x_label)
                    .y_desc(&axes.y_label)
                    .label_style((FAMILY, font(TICK_PX)))
                    .axis_desc_style((FAMILY, font(DESC_PX)))
                    .x_label_formatter(&fx)
                    .y_label_formatter(&fy)
                    .x_labels(9)
                    .y_labels(8)
                    .bold_line_style(BLACK.mix(0.16).stroke_width(S / 2))
                    .light_line_style(BLACK.mix(0.05).stroke_width(S / 4))
                    .max_light_lines(LIGHT_LINES)
                    .axis_style(BLACK.mix(0.8).stroke_width(S))
                    .set_all_tick_mark_size(px(4))
                    .draw()
                    .map_err(err)?;
                let (px, py) = chart.plotting_area().get_pixel_range();
                Frame::new(px, py, (x0, x1, axes.log_x), (y0, y1))
            } else {
                let (px, py) = chart.plotting_area().get_pixel_range();
                Frame::new(px, py, (x0, x1, axes.log_x), (y0, y1))
            }
        }};
    }
    let b = &mut builder(area, axes, right);
    Ok(if axes.log_x {
        mesh!(
            b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(err)?
        )
    } else {
        mesh!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?)
    })
}

/// One panel: frame by plotters, then the overlay (curves, references, legend).
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: &Axes,
    series: &[Series],
    overlay: &mut Overlay,
) -> Result<()> {
    let series = merge_coincident(series.to_vec());
    let r = ranges(axes, &series);
    // Lay out on a scratch canvas of the same size to find a free place for the legend.
    let mut probe = Overlay::default();
    let (entries, fits) = {
        let mut scratch = String::new();
        let root = SVGBackend::with_string(&mut scratch, area.dim_in_pixel()).into_drawing_area();
        let f = axes_on(&root, axes, &r, 0, false)?;
        let entries = probe.series(&f, &series);
        let (w, h) = legend_size(&entries);
        let fits = place_legend(f.rect(), &probe.occupied, w, h).is_some();
        (entries, fits)
    };
    let (w, h) = legend_size(&entries);
    // Beside the plot only while the plot keeps most of the width: a legend wider than
    // a third of the panel goes over the plot's top right instead.
    let beside = !fits && !entries.is_empty() && w <= area.dim_in_pixel().0 as f64 / 3.0;
    let right = if beside { w.ceil() as u32 + px(8) } else { 0 };
    let frame = axes_on(area, axes, &r, right, true)?;
    overlay.occupied.clear();
    overlay.references(&frame, &axes.references);
    let entries = overlay.series(&frame, &series);
    let rect = frame.rect();
    let outside = if beside {
        (rect.2 + px(8) as f64, rect.1)
    } else {
        ((rect.2 - w).max(rect.0), rect.1)
    };
    let at = place_legend(rect, &overlay.occupied, w, h).unwrap_or(outside);
    overlay.legend(&entries, at);
    Ok(())
}

/// One chart as an SVG document.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String> {
    init_font();
    let mut svg = String::new();
    let mut overlay = Overlay::default();
    {
        let root = SVGBackend::with_string(&mut svg, (px(WIDTH), px(HEIGHT))).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        panel(&root, axes, series, &mut overlay)?;
        root.present().map_err(err)?;
    }
    Ok(finish(svg, &overlay.svg))
}

/// Several charts stacked vertically in one SVG (e.g. a Bode plot: magnitude, phase).
pub fn stacked(panels: &[(Axes, Vec<Series>)]) -> Result<String> {
    init_font();
    let mut svg = String::new();
    let mut overlay = Overlay::default();
    {
        let h = px(PANEL) * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (px(WIDTH), h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, (axes, series)) in areas.iter().zip(panels) {
            panel(area, axes, series, &mut overlay)?;
        }
        root.present().map_err(err)?;
    }
    Ok(finish(svg, &overlay.svg))
}
