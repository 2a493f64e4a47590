//! Grouped bar charts (Table 3-2).

use super::overlay::{Frame, Overlay, legend_size, place_legend};
use super::{
    CAPTION_PX, DESC_PX, FAMILY, LIGHT_LINES, Mark, PALETTE, S, TICK_PX, err, finish, font,
    init_font, px, tick_on,
};
use crate::ReportError;
use plotters::prelude::*;

type Result<T> = std::result::Result<T, ReportError>;

/// Grouped bar chart: one group per label, one bar per named column. The legend goes to
/// a free corner, or to the right of the plot.
pub fn grouped_bars(
    title: &str,
    y_label: &str,
    groups: &[String],
    columns: &[(String, Vec<f64>)],
) -> Result<String> {
    init_font();
    let entries: Vec<_> = columns
        .iter()
        .enumerate()
        .map(|(c, (n, _))| (n.clone(), PALETTE[c % PALETTE.len()], Mark::Bar))
        .collect();
    let (w, h) = legend_size(&entries);
    let ymax = columns
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        * 1.15;
    let n = groups.len().max(1);
    let m = columns.len().max(1) as f64;
    let bw = 0.8 / m;
    let bars = |ov: &mut Overlay, f: &Frame| {
        for (c, (name, vals)) in columns.iter().enumerate() {
            for (g, v) in vals.iter().enumerate().filter(|(_, v)| v.is_finite()) {
                let x0 = g as f64 + 0.1 + c as f64 * bw;
                ov.bar(
                    f,
                    (x0, 0.0),
                    (x0 + bw * 0.95, *v),
                    PALETTE[c % PALETTE.len()],
                    name,
                );
            }
        }
    };
    let mut svg = String::new();
    let mut overlay = Overlay::default();
    let mut right = 0;
    for pass in 0..2 {
        let mut scratch = String::new();
        let target = if pass == 0 { &mut scratch } else { &mut svg };
        let root = SVGBackend::with_string(target, (px(820), px(480))).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(px(10))
            .margin_right(px(22) + right)
            .caption(title, (FAMILY, font(CAPTION_PX)))
            .x_label_area_size(px(44))
            .y_label_area_size(px(80))
            .build_cartesian_2d(0.0..n as f64, 0.0..ymax.max(1e-12))
            .map_err(err)?;
        let (px_r, py_r) = chart.plotting_area().get_pixel_range();
        let frame = Frame::new(px_r, py_r, (0.0, n as f64, false), (0.0, ymax.max(1e-12)));
        let mut ov = Overlay::default();
        bars(&mut ov, &frame);
        let at = place_legend(frame.rect(), &ov.occupied, w, h);
        if pass == 0 {
            if at.is_none() {
                right = w.ceil() as u32 + px(8);
            }
            continue;
        }
        let labels = groups.to_vec();
        let fy = tick_on(0.0, ymax);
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
            .y_label_formatter(&fy)
            .y_desc(y_label)
            .label_style((FAMILY, font(TICK_PX)))
            .axis_desc_style((FAMILY, font(DESC_PX)))
            .bold_line_style(BLACK.mix(0.16).stroke_width(S / 2))
            .light_line_style(BLACK.mix(0.05).stroke_width(S / 4))
            .max_light_lines(LIGHT_LINES)
            .axis_style(BLACK.mix(0.8).stroke_width(S))
            .set_all_tick_mark_size(px(4))
            .draw()
            .map_err(err)?;
        let r = frame.rect();
        ov.legend(&entries, at.unwrap_or((r.2 + px(8) as f64, r.1)));
        overlay = ov;
        root.present().map_err(err)?;
    }
    Ok(finish(svg, &overlay.svg))
}
