//! One `[[curve]]` table: a measured frequency response or step record, read from its
//! CSV file beside the measurements file.

use super::*;

/// Lowest frequency of a measured frequency response, Hz (as a hysteresis loop's lowest).
const MIN_CURVE_FREQUENCY: f64 = 0.01;

pub(super) fn curve(r: &TableReader<'_>, dir: &Path) -> Result<Curve, CalibrateError> {
    r.check_keys(CURVE_KEYS)?;
    let id = r.required_string("id", "a unique name")?;
    let kind_name = r.required_string("kind", "\"frequency-response\" or \"step\"")?;
    let kind = match kind_name.as_str() {
        "frequency-response" => CurveKind::FrequencyResponse,
        "step" => CurveKind::Step,
        other => {
            let line = r.get("kind").map_or(r.line, |(_, l)| l);
            return Err(r.err(
                line,
                "kind",
                format!("unknown kind `{other}`; allowed: frequency-response, step"),
            ));
        }
    };
    let file = r.required_string("file", "the CSV file, relative to the measurement file")?;
    let path = dir.join(&file);
    let p = r.required_positive("supply_pressure_pa", "supply pressure, Pa")?;
    let v = r.required_positive("amplitude_v", "demand amplitude, V")?;
    if v < super::MIN_AMPLITUDE {
        let line = r.get("amplitude_v").map_or(r.line, |(_, l)| l);
        return Err(r.err(
            line,
            "amplitude_v",
            format!("is {v:e} V; must be at least {} V", super::MIN_AMPLITUDE),
        ));
    }
    let normalised = match r.get("normalised") {
        None => false,
        Some((Value::Boolean(b), _)) => *b,
        Some((other, line)) => {
            return Err(r.err(
                line,
                "normalised",
                format!("must be true or false, got {}", other.type_str()),
            ));
        }
    };
    if normalised && kind == CurveKind::Step {
        let line = r.get("normalised").map_or(r.line, |(_, l)| l);
        return Err(r.err(
            line,
            "normalised",
            "applies to frequency responses only".into(),
        ));
    }
    let uncertainty = r.positive("uncertainty", "dB for a frequency response, m for a step")?;
    let phase_unc = r
        .positive("phase_uncertainty_deg", "degrees")?
        .unwrap_or(5.0);
    let cols = phsv_io::csv_table::read(&path).map_err(|e| CalibrateError::Curve {
        id: id.clone(),
        source: e,
    })?;
    let file_name = path.display().to_string();
    let col = |name: &str| {
        cols.get(name, &file_name)
            .map(<[f64]>::to_vec)
            .map_err(|e| CalibrateError::Curve {
                id: id.clone(),
                source: e,
            })
    };
    let curve_err = |message: String| CalibrateError::Curve {
        id: id.clone(),
        source: phsv_io::IoError::Csv {
            path: file_name.clone(),
            message,
        },
    };
    let (x, y, phase) = match kind {
        CurveKind::FrequencyResponse => {
            let phase = cols
                .names
                .iter()
                .any(|n| n == "phase_deg")
                .then(|| col("phase_deg"))
                .transpose()?;
            (col("frequency_hz")?, col("magnitude")?, phase)
        }
        CurveKind::Step => (col("time_s")?, col("displacement_m")?, None),
    };
    if x.len() < 2 || x.len() > MAX_CURVE_ROWS {
        return Err(curve_err(format!(
            "has {} rows; between 2 and {MAX_CURVE_ROWS} are allowed",
            x.len()
        )));
    }
    let xname = if kind == CurveKind::Step {
        "time_s"
    } else {
        "frequency_hz"
    };
    for k in 0..x.len() {
        // Row k + 2: the header is line 1.
        let ok = if kind == CurveKind::Step {
            x[k] >= 0.0
        } else {
            x[k] > 0.0
        };
        if !ok {
            return Err(curve_err(format!(
                "line {}: `{xname}` = {}; must be {}",
                k + 2,
                x[k],
                if kind == CurveKind::Step {
                    ">= 0"
                } else {
                    "> 0 (a negative or zero frequency)"
                }
            )));
        }
        if k > 0 && x[k] <= x[k - 1] {
            return Err(curve_err(format!(
                "line {}: `{xname}` = {} is not above the previous row's {}",
                k + 2,
                x[k],
                x[k - 1]
            )));
        }
        if kind == CurveKind::FrequencyResponse && x[k] < MIN_CURVE_FREQUENCY {
            return Err(curve_err(format!(
                "line {}: `frequency_hz` = {:e}; must be at least {MIN_CURVE_FREQUENCY} Hz (each point is a simulation of several periods: 1e-6 Hz would be days of simulated time)",
                k + 2,
                x[k]
            )));
        }
        if kind == CurveKind::Step && !(y[k].is_finite() && y[k].abs() <= super::MAX_DISPLACEMENT) {
            return Err(curve_err(format!(
                "line {}: `displacement_m` = {:e}; must be within ±{} m (a spool displacement)",
                k + 2,
                y[k],
                super::MAX_DISPLACEMENT
            )));
        }
        if kind == CurveKind::FrequencyResponse && y[k] <= 0.0 {
            return Err(curve_err(format!(
                "line {}: `magnitude` = {}; must be > 0",
                k + 2,
                y[k]
            )));
        }
    }
    if kind == CurveKind::FrequencyResponse && x[x.len() - 1] > 1e4 {
        return Err(curve_err(format!(
            "`frequency_hz` reaches {} Hz; at most 10 kHz",
            x[x.len() - 1]
        )));
    }
    if kind == CurveKind::Step && y.iter().all(|d| d.to_bits() == y[0].to_bits()) {
        return Err(curve_err(format!(
            "`displacement_m` is {:e} m on every row: a step that does not move has no response to fit",
            y[0]
        )));
    }
    if kind == CurveKind::Step && x[x.len() - 1] > 10.0 {
        return Err(curve_err(format!(
            "`time_s` reaches {} s; at most 10 s",
            x[x.len() - 1]
        )));
    }
    Ok(Curve {
        id,
        kind,
        file: path,
        supply_pressure_pa: p,
        amplitude_v: v,
        normalised,
        x,
        y,
        phase_deg: phase,
        uncertainty,
        phase_uncertainty_deg: phase_unc,
        source: r.string("source", "where the record comes from")?,
        line: r.line,
    })
}
