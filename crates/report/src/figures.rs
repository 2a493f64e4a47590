//! The figures of the report and of the individual commands (SVG documents). Data are SI;
//! the axes show display units (mm, µm, bar, mm/V).

use crate::ReportError;
use crate::plot::{self, Axes, Series};
use phsv_beam::compare::StiffnessComparison;
use phsv_params::BAR;
use phsv_params::thesis::DESIGN_POINTS;
use phsv_valve::response::{HysteresisLoop, StepResponse};

type Result<T> = std::result::Result<T, ReportError>;

fn axes(title: impl Into<String>, x: &str, y: &str, log_x: bool) -> Axes {
    Axes {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        log_x,
        ..Default::default()
    }
}

fn scaled(x: &[f64], y: &[f64], sx: f64, sy: f64) -> Vec<(f64, f64)> {
    x.iter().zip(y).map(|(a, b)| (a * sx, b * sy)).collect()
}

/// Most points a time series is drawn with: past it, [`envelope`] keeps each bucket's
/// first, lowest, highest and last sample.
const DRAWN_POINTS: usize = 4000;

/// A long time series (`x` increasing) for drawing: unchanged up to [`DRAWN_POINTS`],
/// else the first, lowest, highest and last point of each of `DRAWN_POINTS / 4`
/// consecutive buckets, in time order — every peak and the envelope are kept, and the
/// figure's size and drawing time stay bounded (2e6 samples drew for 419 s into a 744 MB
/// figure). The data files keep every sample.
fn envelope(x: &[f64], y: &[f64], sx: f64, sy: f64) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= DRAWN_POINTS {
        return scaled(x, y, sx, sy);
    }
    let buckets = DRAWN_POINTS / 4;
    let mut out = Vec::with_capacity(DRAWN_POINTS);
    for b in 0..buckets {
        let (lo, hi) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let (mut kmin, mut kmax) = (lo, lo);
        for k in lo..hi {
            if y[k] < y[kmin] {
                kmin = k;
            }
            if y[k] > y[kmax] {
                kmax = k;
            }
        }
        let mut keep = [lo, kmin, kmax, hi - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push((x[k] * sx, y[k] * sy));
                last = k;
            }
        }
    }
    out
}

/// What made a figure, for its title: the parameter set's name and its flow-force
/// model (`mark1, linear flow force`; `mine.toml, flow-force table map.h5`).
pub fn made_by(name: &str, p: &phsv_params::ValveParams) -> String {
    let force = match p.flow_force.model {
        phsv_params::FlowForceModel::Linear => "linear flow force".to_string(),
        phsv_params::FlowForceModel::Table => format!(
            "flow-force table {}",
            p.flow_force
                .table
                .as_deref()
                .and_then(|t| std::path::Path::new(t).file_name())
                .map_or_else(|| "?".into(), |f| f.to_string_lossy().into_owned())
        ),
    };
    format!("{name}, {force}")
}

/// Step response: spool and deflector displacement over time (Fig 3.20); `made_by`
/// ([`made_by`]) closes the title.
pub fn step(s: &StepResponse, made_by: &str) -> Result<String> {
    plot::line_chart(
        &axes(
            format!("Step response, {} V ({made_by})", s.amplitude),
            "t (ms)",
            "displacement (mm)",
            false,
        ),
        &[
            Series::line("spool x_s", scaled(&s.t, &s.x_s, 1e3, 1e3)),
            Series::line("deflector x_d", scaled(&s.t, &s.x_d, 1e3, 1e3)),
        ],
    )
}

/// Hysteresis loop: spool displacement against demand (Fig 3.21); `made_by`
/// ([`made_by`]) closes the title.
pub fn hysteresis_loop(l: &HysteresisLoop, made_by: &str) -> Result<String> {
    plot::line_chart(
        &axes(
            format!(
                "x_s vs demand, {} Hz, loop half-width ±{:.2} % of stroke ({made_by})",
                l.frequency_hz, l.hysteresis_percent
            ),
            "demand (V)",
            "x_s (mm)",
            false,
        ),
        &[Series::line("x_s", scaled(&l.voltage, &l.x_s, 1.0, 1e3))],
    )
}

pub use crate::figures_bode::{BodeOptions, BodeTrace, MeasuredBandwidth, bode};

/// Table 3-2 as grouped bars: analytic, FEM, thesis FEA (mm at 30 V, mm/N).
pub fn stiffness(s: &StiffnessComparison, made_by: &str) -> Result<String> {
    let r = s.rows();
    let scale = |name: &str| if name.ends_with('1') { 30.0e3 } else { 1e3 };
    let groups: Vec<String> = r
        .iter()
        .map(|(n, ..)| {
            if n.ends_with('1') {
                format!("{n}·30V")
            } else {
                n.to_string()
            }
        })
        .collect();
    let col = |k: usize| {
        r.iter()
            .map(|row| [row.1, row.2, row.3][k] * scale(row.0))
            .collect::<Vec<_>>()
    };
    plot::grouped_bars(
        &format!("Table 3-2: assembly compliances (mm at 30 V, mm/N) ({made_by})"),
        "displacement (mm or mm/N)",
        &groups,
        &[
            ("analytic (Eqs 32-45)".into(), col(0)),
            (format!("FEM ({} elements)", s.fem_elements()), col(1)),
            ("thesis FEA (ANSYS)".into(), col(2)),
        ],
    )
}

/// The `phsv jet` figure.
pub fn jet(c: &crate::jet::JetView, made_by: &str) -> Result<String> {
    let mut force = Vec::new();
    for ((ps, f), (_, l)) in c.active.iter().zip(&c.linear) {
        force.push(Series::line(
            format!("{} {:.0} bar", c.model, ps / BAR),
            scaled(&c.x, f, 1e6, 1.0),
        ));
        if c.model != "linear" {
            force.push(Series::dashed(
                format!("linear {:.0} bar", ps / BAR),
                scaled(&c.x, l, 1e6, 1.0),
            ));
        }
    }
    let mut rec: Vec<Series> = c
        .recovery
        .iter()
        .map(|(ps, r)| {
            Series::line(
                format!("orifice model {:.0} bar", ps / BAR),
                scaled(&c.x, r, 1e6, 100.0),
            )
        })
        .collect();
    for (ps, nodes) in &c.table_recovery {
        rec.push(Series::points(
            format!("table {:.0} bar", ps / BAR),
            nodes.iter().map(|(x, r)| (x * 1e6, 100.0 * r)).collect(),
        ));
    }
    plot::stacked(&[
        (
            axes(
                format!("Deflector flow force ({made_by})"),
                "x_d (µm)",
                "F_f (N)",
                false,
            ),
            force,
        ),
        (
            axes(
                "Flow recovery (looped receivers)",
                "x_d (µm)",
                "recovery (% of supply flow)",
                false,
            ),
            rec,
        ),
    ])
}

/// The report's flow-force and recovery figure.
pub fn flow_force(f: &crate::study::FlowForceCurves) -> Result<String> {
    let label = |s: f64| format!("{s:.0} bar", s = s / BAR);
    let force = f
        .supply_pressures
        .iter()
        .zip(&f.force)
        .map(|(s, v)| {
            Series::line(
                format!("{} {}", f.model, label(*s)),
                scaled(&f.x_d, v, 1e6, 1.0),
            )
        })
        .collect();
    let rec = f
        .supply_pressures
        .iter()
        .zip(&f.recovery)
        .map(|(s, v)| Series::line(label(*s), scaled(&f.x_d, v, 1e6, 100.0)))
        .collect();
    plot::stacked(&[
        (
            axes("Deflector flow force", "x_d (µm)", "F_f (N)", false),
            force,
        ),
        (
            axes(
                "Flow recovery, orifice model (Eqs 67-73), looped receivers",
                "x_d (µm)",
                "% of supply flow",
                false,
            ),
            rec,
        ),
    ])
}

/// Trade-off heat map (bandwidth, colour) with stroke iso-lines (mm) and the design and
/// the §5.4 points at this `L_dr` marked.
#[allow(clippy::too_many_arguments)]
pub fn tradeoff_map(
    title: &str,
    length_ratios: &[f64],
    stiffness_ratios: &[f64],
    guide_ratio: f64,
    bandwidth_hz: &[Vec<f64>],
    stroke_m: &[Vec<f64>],
    levels_mm: &[f64],
    current: (f64, f64),
    thesis_points: bool,
) -> Result<String> {
    let mm: Vec<Vec<f64>> = stroke_m
        .iter()
        .map(|r| r.iter().map(|s| s * 1e3).collect())
        .collect();
    let mut markers = vec![(current.0, current.1, "this design".to_string())];
    if thesis_points {
        for d in DESIGN_POINTS {
            if (d.guide_ratio - guide_ratio).abs() < 1e-6 {
                markers.push((d.length_ratio, d.stiffness_ratio, d.label.to_string()));
            }
        }
    }
    let (x_label, y_label) = if thesis_points {
        (
            "length ratio L_r = L_b / L_f",
            "stiffness ratio k_r = E_b I_b / (E_f I_f)",
        )
    } else {
        ("L_r", "k_r")
    };
    plot::heatmap(
        &axes(title, x_label, y_label, false),
        "bandwidth (Hz)",
        length_ratios,
        stiffness_ratios,
        bandwidth_hz,
        Some((&mm, levels_mm, "mm")),
        &markers,
    )
}

/// A measured loop and the model's output against the input.
pub fn fitted_loop(
    input: &[f64],
    measured: &[f64],
    fitted: &[f64],
    title: &str,
    x_label: &str,
    y_label: &str,
) -> Result<String> {
    plot::line_chart(
        &axes(title, x_label, y_label, false),
        &[
            Series::line("measured", scaled(input, measured, 1.0, 1.0)),
            Series::dashed("fitted", scaled(input, fitted, 1.0, 1.0)),
        ],
    )
}

/// `phsv simulate`: displacements and control-port pressures over time (long records
/// drawn by their [`envelope`]).
#[allow(clippy::too_many_arguments)]
pub fn simulation(
    t: &[f64],
    x_s: &[f64],
    x_d: &[f64],
    p_a: &[f64],
    p_b: &[f64],
    made_by: &str,
) -> Result<String> {
    plot::stacked(&[
        (
            axes(
                format!("Spool and deflector displacement ({made_by})"),
                "t (s)",
                "mm",
                false,
            ),
            vec![
                Series::line("x_s", envelope(t, x_s, 1.0, 1e3)),
                Series::line("x_d", envelope(t, x_d, 1.0, 1e3)),
            ],
        ),
        (
            axes("Control-port pressures", "t (s)", "bar", false),
            vec![
                Series::line("P_pa", envelope(t, p_a, 1.0, 1.0 / BAR)),
                Series::line("P_pb", envelope(t, p_b, 1.0, 1.0 / BAR)),
            ],
        ),
    ])
}

/// `phsv optimize`: the Pareto front of bandwidth against stroke, the §5.4 designs and
/// the optimum (`(stroke m, bandwidth Hz)` pairs).
pub fn pareto(
    title: &str,
    front: &[(f64, f64)],
    thesis: &[(f64, f64)],
    optimum: (f64, f64),
) -> Result<String> {
    let mm = |v: &[(f64, f64)]| v.iter().map(|(s, b)| (s * 1e3, *b)).collect::<Vec<_>>();
    plot::line_chart(
        &axes(title, "stroke (mm)", "bandwidth (Hz)", false),
        &[
            Series::line("Pareto front (max bandwidth at stroke)", mm(front)),
            Series::points("section 5.4 designs", mm(thesis)),
            Series::points("optimum", mm(&[optimum])),
        ],
    )
}

/// `phsv vortex compare`: both characteristics and the rotary valve's outlet study
/// (`(chamber angle deg, [(outlet difference bar, engine flow l/min)])`).
pub fn vortex_compare(
    conventional: &[(f64, f64)],
    rotary: &[(f64, f64)],
    outlet: &[(f64, Vec<(f64, f64)>)],
    made_by: &str,
) -> Result<String> {
    let lpm = |c: &[(f64, f64)], x: f64| -> Vec<(f64, f64)> {
        c.iter().map(|p| (p.0 * x, p.1 / VORTEX_LPM)).collect()
    };
    plot::stacked(&[
        (
            axes(
                format!("Conventional vortex valve: engine flow vs control flow ({made_by})"),
                "control flow (l/min)",
                "engine flow (l/min)",
                false,
            ),
            vec![Series::line(
                "conventional",
                lpm(conventional, 1.0 / VORTEX_LPM),
            )],
        ),
        (
            axes(
                "Rotary vortex valve: engine flow vs chamber angle",
                "chamber angle (deg)",
                "engine flow (l/min)",
                false,
            ),
            vec![Series::line("rotary", lpm(rotary, 1.0))],
        ),
        (
            axes(
                "Rotary valve: outlet pressure difference (engine - return)",
                "outlet difference (bar)",
                "engine flow (l/min)",
                false,
            ),
            outlet
                .iter()
                .map(|(a, pts)| {
                    Series::line(format!("{a:.0} deg"), lpm(pts, 1.0 / phsv_params::BAR))
                })
                .collect(),
        ),
    ])
}

/// One litre per minute in m³/s (the vortex figures' display unit).
const VORTEX_LPM: f64 = 1e-3 / 60.0;

/// `phsv vortex characteristic`: one concept's characteristic (SI: control flow m³/s or
/// chamber angle degrees, engine flow m³/s; drawn in l/min).
pub fn vortex_characteristic(
    name: &str,
    rotary: bool,
    c: &[(f64, f64)],
    made_by: &str,
) -> Result<String> {
    let (x_label, x_scale) = if rotary {
        ("chamber angle (deg)", 1.0)
    } else {
        ("control flow (l/min)", 1.0 / VORTEX_LPM)
    };
    plot::line_chart(
        &axes(
            format!("{name} vortex valve ({made_by})"),
            x_label,
            "engine flow (l/min)",
            false,
        ),
        &[Series::line(
            name,
            c.iter()
                .map(|p| (p.0 * x_scale, p.1 / VORTEX_LPM))
                .collect(),
        )],
    )
}

#[cfg(test)]
mod tests {
    use super::envelope;

    /// A long record is drawn with at most 4000 points, in time order, with its extremes.
    #[test]
    fn envelope_bounds_the_points_and_keeps_the_peaks() {
        let n = 2_000_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-5).collect();
        let mut y: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * 50.0 * t).sin())
            .collect();
        y[1_234_567] = 7.0;
        let e = envelope(&t, &y, 1.0, 1.0);
        assert!(e.len() <= 4000, "{}", e.len());
        assert!(e.windows(2).all(|w| w[0].0 < w[1].0));
        let top = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(top.to_bits(), 7.0f64.to_bits());
        let short = envelope(&t[..100], &y[..100], 2.0, 3.0);
        assert_eq!(short.len(), 100);
        assert!(short[10] == (2.0 * t[10], 3.0 * y[10]));
    }
}
