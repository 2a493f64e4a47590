//! Bode figures as a servovalve datasheet draws them: the amplitude ratio in dB
//! normalised to the low-frequency gain (the first point, 1 Hz), the phase lag without
//! the amplifier's pure delay (optionally with it, the axis then clipped to −360°…0°),
//! −3 dB and −90° lines with each curve's crossing marked and given in its legend entry,
//! and measured −3 dB frequencies overlaid as points. Also the extra stepped-sine
//! frequencies that resolve a lightly damped resonance.

use crate::ReportError;
use crate::plot::{self, Axes, Reference, Series};
use phsv_valve::ValveModel;
use phsv_valve::response::bandwidth::crossing;
use phsv_valve::response::{BodePoint, MINUS_3DB, SteppedSine, stepped_sine};

type Result<T> = std::result::Result<T, ReportError>;

/// One curve of a Bode figure.
#[derive(Debug, Clone)]
pub struct BodeTrace {
    /// Legend text (the crossings are appended).
    pub label: String,
    /// Points, increasing frequency; phase with the delay (as the models return it).
    pub points: Vec<BodePoint>,
    /// The −3 dB frequency when known more precisely than the points give it (the
    /// stepped sine's refined crossing), Hz.
    pub bandwidth_3db_hz: Option<f64>,
    /// The −90° frequency with the delay when known more precisely (drawn with
    /// `include_delay`), Hz.
    pub phase_90_with_delay_hz: Option<f64>,
    /// Palette index; `None`: the trace's position.
    pub colour: Option<usize>,
    /// Dashed (a model of lower fidelity).
    pub dashed: bool,
}

impl BodeTrace {
    /// A solid curve with its crossings taken from its points.
    pub fn new(label: impl Into<String>, points: Vec<BodePoint>) -> Self {
        Self {
            label: label.into(),
            points,
            bandwidth_3db_hz: None,
            phase_90_with_delay_hz: None,
            colour: None,
            dashed: false,
        }
    }
}

/// Measured −3 dB frequencies drawn as points on the −3 dB line.
#[derive(Debug, Clone)]
pub struct MeasuredBandwidth {
    /// Legend text (names the prototypes and the source).
    pub label: String,
    /// Frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Palette index (that of the model curve at the same condition).
    pub colour: usize,
}

impl MeasuredBandwidth {
    /// The measured −3 dB frequencies among `refs` (the thesis's published figures of a
    /// prototype, `phsv_params::thesis`) at `pressure_bar` and `amplitude` V, labelled
    /// with the prototypes and the source; `None` when none is published.
    pub fn from_references(
        refs: &[phsv_params::thesis::Reference],
        pressure_bar: f64,
        amplitude: f64,
        colour: usize,
    ) -> Option<Self> {
        let r = refs.iter().find(|r| {
            r.kind == phsv_params::thesis::Kind::Bandwidth
                && (r.pressure_bar - pressure_bar).abs() < 1e-6
                && (r.amplitude - amplitude).abs() < 1e-9
                && !r.measured.is_empty()
        })?;
        let names: Vec<&str> = r.measured.iter().map(|m| m.0).collect();
        Some(Self {
            label: format!(
                "measured −3 dB, {pressure_bar:.0} bar: {} ({})",
                names.join(", "),
                r.source
            ),
            frequencies_hz: r.measured.iter().map(|m| m.1).collect(),
            colour,
        })
    }
}

/// Settings of a Bode figure.
#[derive(Debug, Clone, Default)]
pub struct BodeOptions {
    /// The amplifier's pure delay, s (removed from the phase unless `include_delay`).
    pub delay_s: f64,
    /// Draw the phase with the delay (axis clipped to −360°…0°).
    pub include_delay: bool,
    /// Measured points.
    pub measured: Vec<MeasuredBandwidth>,
}

/// Amplitude ratio in dB of each point, re the first point.
pub fn amplitude_ratio_db(p: &[BodePoint]) -> Vec<f64> {
    let g0 = p.first().map(|q| q.magnitude).unwrap_or(f64::NAN);
    p.iter()
        .map(|q| 20.0 * (q.magnitude / g0).log10())
        .collect()
}

pub use phsv_valve::response::phase_without_delay;

fn hz(v: f64) -> String {
    if v >= 100.0 {
        format!("{v:.0} Hz")
    } else {
        format!("{v:.1} Hz")
    }
}

/// The Bode figure of `traces` (magnitude over phase).
pub fn bode(title: &str, traces: &[BodeTrace], o: &BodeOptions) -> Result<String> {
    let mut mag = Vec::new();
    let mut ph = Vec::new();
    let mut mag_refs = vec![Reference::Horizontal(-3.0, "−3 dB".into())];
    let mut ph_refs = vec![Reference::Horizontal(-90.0, "−90°".into())];
    let delay_ms = plot::tick(&(o.delay_s * 1e3));
    // The −90° crossing named with or without the delay, as the figure draws it.
    let delay_words = match (o.include_delay, o.delay_s > 0.0) {
        (true, true) => format!("with the {delay_ms} ms delay"),
        (false, true) => format!("without the {delay_ms} ms delay"),
        _ => "(no delay)".to_string(),
    };
    for (k, t) in traces.iter().enumerate() {
        let colour = t.colour.unwrap_or(k);
        let f: Vec<f64> = t.points.iter().map(|q| q.frequency_hz).collect();
        let db = amplitude_ratio_db(&t.points);
        let phase = if o.include_delay {
            t.points.iter().map(|q| q.phase_deg).collect()
        } else {
            phase_without_delay(&t.points, o.delay_s)
        };
        let f3 = t.bandwidth_3db_hz.or_else(|| {
            let g0 = t.points.first().map_or(f64::NAN, |q| q.magnitude);
            let ratio: Vec<f64> = t.points.iter().map(|q| q.magnitude / g0).collect();
            crossing(&f, &ratio, MINUS_3DB)
        });
        let f90 = match (o.include_delay, t.phase_90_with_delay_hz) {
            (true, Some(v)) => Some(v),
            _ => crossing(&f, &phase, -90.0),
        };
        let mlabel = match f3 {
            Some(v) => format!("{}: −3 dB at {}", t.label, hz(v)),
            None => t.label.clone(),
        };
        let plabel = match f90 {
            Some(v) => format!("{}: −90° {} at {}", t.label, delay_words, hz(v)),
            None => t.label.clone(),
        };
        if let Some(v) = f3 {
            mag_refs.push(Reference::Point(v, -3.0, String::new()));
        }
        if let Some(v) = f90 {
            ph_refs.push(Reference::Point(v, -90.0, String::new()));
        }
        let mk = |l: String, pts: Vec<(f64, f64)>| {
            if t.dashed {
                Series::dashed(l, pts)
            } else {
                Series::line(l, pts)
            }
            .coloured(colour)
        };
        mag.push(mk(mlabel, f.iter().copied().zip(db).collect()));
        ph.push(mk(plabel, f.iter().copied().zip(phase).collect()));
    }
    for m in &o.measured {
        mag.push(
            Series::points(
                m.label.clone(),
                m.frequencies_hz.iter().map(|&f| (f, -3.0)).collect(),
            )
            .coloured(m.colour),
        );
    }
    let phase_title = if o.include_delay {
        format!("{title}: phase lag with the {delay_ms} ms amplifier delay (clipped)")
    } else if o.delay_s > 0.0 {
        format!("{title}: phase lag without the {delay_ms} ms amplifier delay")
    } else {
        format!("{title}: phase lag without the amplifier delay")
    };
    plot::stacked(&[
        (
            Axes {
                title: format!("{title}: amplitude ratio"),
                x_label: "frequency (Hz)".into(),
                y_label: "amplitude ratio (dB re 1 Hz)".into(),
                log_x: true,
                references: mag_refs,
                ..Default::default()
            },
            mag,
        ),
        (
            Axes {
                title: phase_title,
                x_label: "frequency (Hz)".into(),
                y_label: "phase (degrees)".into(),
                log_x: true,
                y_range: o.include_delay.then_some((-360.0, 10.0)),
                references: ph_refs,
            },
            ph,
        ),
    ])
}

/// Stepped-sine points that resolve the least damped resonance of `model`'s
/// linearisation (natural frequency f_n between 1 Hz and 1 kHz, damping below 0.5): 16
/// frequencies log-spaced over 0.6…1.5 f_n. Empty when there is no such resonance.
pub fn resonance_points(model: &ValveModel, amplitude: f64) -> Result<Vec<BodePoint>> {
    let an = phsv_valve::linear::analyse(model)?;
    let Some(fn_hz) = an.resonance_hz(1.0, 1000.0) else {
        return Ok(Vec::new());
    };
    let (lo, hi) = ((0.6 * fn_hz).max(1.0), (1.5 * fn_hz).min(1000.0));
    let f = phsv_valve::response::log_frequencies(lo, hi, 16);
    Ok(stepped_sine(
        model,
        &SteppedSine::new(amplitude),
        &f,
        &|| {},
    )?)
}

/// `base` and `extra` merged in increasing frequency (the figure's points; the numbers
/// of the base sweep are unchanged).
pub fn merged(base: &[BodePoint], extra: &[BodePoint]) -> Vec<BodePoint> {
    let mut v: Vec<BodePoint> = base.iter().chain(extra).cloned().collect();
    v.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    v.dedup_by(|a, b| (a.frequency_hz - b.frequency_hz).abs() <= 1e-9 * b.frequency_hz);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(f: f64, m: f64, ph: f64) -> BodePoint {
        BodePoint {
            frequency_hz: f,
            magnitude: m,
            phase_deg: ph,
        }
    }

    #[test]
    fn normalised_ratio_and_delay_free_phase() {
        let pts = [p(1.0, 2e-3, -0.72), p(10.0, 1e-3, -7.2)];
        let db = amplitude_ratio_db(&pts);
        assert!(db[0].abs() < 1e-15);
        assert!((db[1] + 6.0206).abs() < 1e-4);
        // A pure 2 ms delay is −0.72° at 1 Hz: removed, nothing is left.
        let ph = phase_without_delay(&pts, 2e-3);
        assert!(ph.iter().all(|v| v.abs() < 1e-12), "{ph:?}");
    }
}
