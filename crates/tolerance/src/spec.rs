//! The tolerance specification (TOML): which parameters vary, how (normal, uniform or
//! truncated normal, in the key's SI unit, with a unit suffix, or in % of nominal), why,
//! and which figures of the valve each sample is measured by.
//!
//! ```toml
//! name = "mark1"
//! preset = "mark1"                  # the design the tolerances are about
//! source = "drawing tolerances of the Mark-1 prototypes"
//!
//! [[output]]                         # one figure measured on every sample
//! quantity = "bandwidth_3db_hz"      # any quantity of a measurements file
//! supply_pressure = "70bar"
//! amplitude = "22.5V"
//!
//! [[tolerance]]
//! key = "first_stage.jet_width"      # any numeric key of the parameter set
//! distribution = "normal"            # normal | uniform | truncated-normal
//! sigma = "1.67um"                   # or sigma_percent = 5
//! source = "machining, +-5 um at 3 sigma"
//! ```
//!
//! A uniform or truncated normal takes its ends as `half_width` (or `half_width_percent`)
//! about the nominal value, or as `low` and `high`. Every key, value and combination is
//! checked before a sample is drawn: an unknown key, a unit of another dimension, a
//! setting the distribution does not use, or a spread that would reach outside the
//! parameter's physical range (a normal's ±4σ, probability 6e-5 beyond) is an error
//! naming its line.

use crate::ToleranceError;
use crate::distribution::Distribution;
use phsv_calibrate::Quantity;
use phsv_params::{KeyRange, ValveParams, units};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use toml::{Spanned, Value};

/// Largest file read as a specification.
pub const MAX_SPEC_BYTES: usize = 1 << 20;
/// Most outputs of one study.
pub const MAX_OUTPUTS: usize = 32;
/// How many standard deviations of a normal must stay inside the physical range.
pub const NORMAL_REACH: f64 = 4.0;

/// One varying parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tolerance {
    /// Dotted parameter key.
    pub key: String,
    /// Its nominal value (the base parameter set's), SI.
    pub nominal: f64,
    /// Its distribution, SI.
    pub distribution: Distribution,
    /// SI unit of the key.
    pub unit: String,
    /// Why (drawing, datasheet, assembly practice).
    pub source: String,
    /// Line of its table in the specification.
    pub line: usize,
}

/// One figure measured on every sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Output {
    /// Identifier (given, or `QUANTITY@PRESSUREbar,AMPLITUDEV`).
    pub id: String,
    /// The quantity, as in a measurements file.
    pub quantity: Quantity,
    /// Supply pressure, Pa.
    pub supply_pressure_pa: f64,
    /// Demand amplitude, V.
    pub amplitude_v: f64,
    /// Loop frequency (hysteresis and stroke), Hz.
    pub frequency_hz: Option<f64>,
    /// Step record length (step figures), s.
    pub duration_s: Option<f64>,
}

impl Output {
    /// The default identifier of a quantity at a condition.
    pub fn default_id(q: Quantity, pressure: f64, amplitude: f64) -> String {
        format!("{}@{}bar,{}V", q.name(), pressure / 1e5, amplitude)
    }

    /// Whether two outputs are the same experiment and figure.
    pub fn same_as(&self, o: &Output) -> bool {
        self.quantity == o.quantity
            && self.supply_pressure_pa.to_bits() == o.supply_pressure_pa.to_bits()
            && self.amplitude_v.to_bits() == o.amplitude_v.to_bits()
            && self.frequency_hz.map(f64::to_bits) == o.frequency_hz.map(f64::to_bits)
            && self.duration_s.map(f64::to_bits) == o.duration_s.map(f64::to_bits)
    }
}

/// A validated tolerance specification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spec {
    /// Where it was read from.
    pub file: String,
    /// Its name.
    pub name: String,
    /// The preset it is about, if named.
    pub preset: Option<String>,
    /// Its source.
    pub source: Option<String>,
    /// The varying parameters, in file order.
    pub tolerances: Vec<Tolerance>,
    /// The figures measured on each sample, in file order.
    pub outputs: Vec<Output>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Option<String>,
    preset: Option<String>,
    source: Option<String>,
    description: Option<String>,
    #[serde(default)]
    output: Vec<Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>>,
    #[serde(default)]
    tolerance: Vec<Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>>,
}

fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// One table of the file with its lines.
struct Table<'a> {
    file: &'a str,
    text: &'a str,
    map: &'a BTreeMap<Spanned<String>, Spanned<Value>>,
    name: String,
    line: usize,
}

impl<'a> Table<'a> {
    fn err(&self, line: usize, key: &str, message: String) -> ToleranceError {
        ToleranceError::Spec {
            file: self.file.into(),
            line,
            key: format!("{}.{key}", self.name),
            message,
        }
    }

    fn get(&self, key: &str) -> Option<(&'a Value, usize)> {
        self.map
            .get(key)
            .map(|v| (v.get_ref(), line_of(self.text, v.span().start)))
    }

    fn check_keys(&self, allowed: &[&str]) -> Result<(), ToleranceError> {
        for k in self.map.keys() {
            if !allowed.contains(&k.get_ref().as_str()) {
                return Err(self.err(
                    line_of(self.text, k.span().start),
                    k.get_ref(),
                    format!("unknown key; allowed keys: {}", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    fn string(&self, key: &str) -> Result<Option<String>, ToleranceError> {
        match self.get(key) {
            None => Ok(None),
            Some((Value::String(s), _)) => Ok(Some(s.clone())),
            Some((v, line)) => {
                Err(self.err(line, key, format!("must be a string, got {}", v.type_str())))
            }
        }
    }

    /// A number in SI, or a string with a unit of `dim` (a bare number is SI).
    fn quantity(
        &self,
        key: &str,
        dim: Option<units::Dimension>,
        si: &str,
    ) -> Result<Option<(f64, usize)>, ToleranceError> {
        let Some((v, line)) = self.get(key) else {
            return Ok(None);
        };
        let x = match (v, dim) {
            (Value::Float(x), _) => *x,
            (Value::Integer(i), _) => *i as f64,
            (Value::String(s), Some(d)) => {
                units::parse(s, d, si).map_err(|e| self.err(line, key, e.to_string()))?
            }
            (Value::String(s), None) => {
                return Err(self.err(
                    line,
                    key,
                    format!("`{s}`: this value is in {si}, which takes no unit suffix; give a plain number"),
                ));
            }
            (other, _) => {
                return Err(self.err(
                    line,
                    key,
                    format!("must be a number, got {}", other.type_str()),
                ));
            }
        };
        if !x.is_finite() {
            return Err(self.err(line, key, format!("is {x}; must be finite")));
        }
        Ok(Some((x, line)))
    }
}

impl Spec {
    /// Read and validate a specification file against the parameter set `base` (its
    /// nominal values and the physical range of every key).
    pub fn read(path: &std::path::Path, base: &ValveParams) -> Result<Self, ToleranceError> {
        let file = path.display().to_string();
        let meta = std::fs::metadata(path).map_err(|e| ToleranceError::Syntax {
            file: file.clone(),
            message: format!("cannot read it: {e}"),
        })?;
        if meta.len() > MAX_SPEC_BYTES as u64 {
            return Err(ToleranceError::Syntax {
                file,
                message: format!(
                    "is {} bytes; a specification is at most {MAX_SPEC_BYTES} bytes",
                    meta.len()
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|e| ToleranceError::Syntax {
            file: file.clone(),
            message: format!("cannot read it as UTF-8 text: {e}"),
        })?;
        Self::parse(&text, &file, base)
    }

    /// The preset a specification names (to choose the base parameters before
    /// [`Spec::parse`] when none are given).
    pub fn preset_of(text: &str) -> Option<String> {
        toml::from_str::<toml::Table>(text)
            .ok()?
            .get("preset")?
            .as_str()
            .map(str::to_string)
    }

    /// Parse and validate a specification's text (`file` names it in errors).
    pub fn parse(text: &str, file: &str, base: &ValveParams) -> Result<Self, ToleranceError> {
        let raw: RawSpec = toml::from_str(text).map_err(|e| ToleranceError::Syntax {
            file: file.into(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let _ = raw.description;
        let ranges = base.ranges();
        let mut tolerances: Vec<Tolerance> = Vec::new();
        for (i, t) in raw.tolerance.iter().enumerate() {
            let table = Table {
                file,
                text,
                map: t.get_ref(),
                name: format!("tolerance[{i}]"),
                line: line_of(text, t.span().start),
            };
            let tol = tolerance(&table, base, &ranges)?;
            if let Some(prev) = tolerances.iter().find(|p| p.key == tol.key) {
                return Err(table.err(
                    tol.line,
                    "key",
                    format!(
                        "`{}` is already varied by the tolerance on line {}; give each key once",
                        tol.key, prev.line
                    ),
                ));
            }
            tolerances.push(tol);
        }
        // Exclusive keys (the compensation solves the body offset): every sample would
        // be refused.
        let line_of_key = |k: &str| tolerances.iter().find(|t| t.key == k).map(|t| t.line);
        if let (Some(_), Some(line)) = (
            line_of_key("losses.second_stage_offset"),
            line_of_key("losses.null_compensation"),
        ) {
            return Err(ToleranceError::Spec {
                file: file.into(),
                line,
                key: "tolerance".into(),
                message: "`losses.null_compensation` with `losses.second_stage_offset` also varied: the compensation solves the body offset, so every sample would be refused; vary one of them".into(),
            });
        }
        if tolerances.is_empty() {
            return Err(ToleranceError::Spec {
                file: file.into(),
                line: 1,
                key: "tolerance".into(),
                message: "no [[tolerance]] table: name at least one parameter that varies".into(),
            });
        }
        if tolerances.len() > crate::sobol::MAX_DIMENSIONS {
            return Err(ToleranceError::Spec {
                file: file.into(),
                line: tolerances[crate::sobol::MAX_DIMENSIONS].line,
                key: "tolerance".into(),
                message: format!(
                    "{} tolerances; a study varies at most {} parameters (the dimensions of the Sobol table)",
                    tolerances.len(),
                    crate::sobol::MAX_DIMENSIONS
                ),
            });
        }
        let mut outputs: Vec<Output> = Vec::new();
        for (i, o) in raw.output.iter().enumerate() {
            let table = Table {
                file,
                text,
                map: o.get_ref(),
                name: format!("output[{i}]"),
                line: line_of(text, o.span().start),
            };
            let out = output(&table)?;
            if let Some(prev) = outputs.iter().find(|p| p.id == out.id || p.same_as(&out)) {
                return Err(table.err(
                    table.line,
                    "id",
                    format!("`{}` repeats the output `{}`", out.id, prev.id),
                ));
            }
            outputs.push(out);
        }
        if outputs.len() > MAX_OUTPUTS {
            return Err(ToleranceError::Spec {
                file: file.into(),
                line: 1,
                key: "output".into(),
                message: format!(
                    "{} outputs; at most {MAX_OUTPUTS} (each is a simulation of every sample)",
                    outputs.len()
                ),
            });
        }
        Ok(Self {
            file: file.into(),
            name: raw.name.unwrap_or_else(|| "tolerances".into()),
            preset: raw.preset,
            source: raw.source,
            tolerances,
            outputs,
        })
    }
}

fn tolerance(
    t: &Table<'_>,
    base: &ValveParams,
    ranges: &[KeyRange],
) -> Result<Tolerance, ToleranceError> {
    t.check_keys(&[
        "key",
        "distribution",
        "sigma",
        "sigma_percent",
        "half_width",
        "half_width_percent",
        "low",
        "high",
        "source",
    ])?;
    let key = t.string("key")?.ok_or_else(|| {
        t.err(
            t.line,
            "key",
            "is missing (the dotted parameter key)".into(),
        )
    })?;
    let key_line = t.get("key").map(|(_, l)| l).unwrap_or(t.line);
    let nominal = phsv_calibrate::keys::get(base, &key)
        .map_err(|m| t.err(key_line, "key", format!("`{key}` {m}")))?;
    let range = ranges.iter().find(|r| r.key == key).ok_or_else(|| {
        t.err(
            key_line,
            "key",
            format!("`{key}` has no physical range in the parameter set (it is a setting, not a dimension); it cannot vary"),
        )
    })?;
    let si = units::si_unit(&range.unit).to_string();
    let dim = units::si_dimension(&range.unit);
    let kind = t.string("distribution")?.ok_or_else(|| {
        t.err(
            t.line,
            "distribution",
            "is missing: normal, uniform or truncated-normal".into(),
        )
    })?;
    let dist_line = t.get("distribution").map(|(_, l)| l).unwrap_or(t.line);
    let percent = |k: &str| -> Result<Option<(f64, usize)>, ToleranceError> {
        let Some((p, line)) = t.quantity(k, None, "%")? else {
            return Ok(None);
        };
        if nominal == 0.0 {
            return Err(t.err(
                line,
                k,
                format!(
                    "`{key}` is 0 at nominal, so a percentage of it is 0; give the spread in {si}"
                ),
            ));
        }
        Ok(Some((p / 100.0 * nominal.abs(), line)))
    };
    let either = |a: &str, b: &str| -> Result<Option<(f64, usize)>, ToleranceError> {
        match (t.quantity(a, dim, &si)?, percent(b)?) {
            (Some(_), Some((_, line))) => {
                Err(t.err(line, b, format!("give `{a}` or `{b}`, not both")))
            }
            (x, y) => Ok(x.or(y)),
        }
    };
    let sigma = either("sigma", "sigma_percent")?;
    let half = either("half_width", "half_width_percent")?;
    let low = t.quantity("low", dim, &si)?;
    let high = t.quantity("high", dim, &si)?;
    let positive = |name: &str, v: Option<(f64, usize)>| -> Result<Option<f64>, ToleranceError> {
        match v {
            Some((x, line)) if x <= 0.0 => {
                Err(t.err(line, name, format!("is {x} {si}; a spread must be > 0")))
            }
            Some((x, _)) => Ok(Some(x)),
            None => Ok(None),
        }
    };
    let unused = |name: &str, v: Option<(f64, usize)>, why: &str| match v {
        Some((_, line)) => Err(t.err(line, name, format!("has no effect: {why}"))),
        None => Ok(()),
    };
    let ends = |half: Option<f64>| -> Result<(f64, f64), ToleranceError> {
        match (half, low, high) {
            (Some(h), None, None) => Ok((nominal - h, nominal + h)),
            (None, Some((lo, _)), Some((hi, line))) => {
                if lo < hi {
                    Ok((lo, hi))
                } else {
                    Err(t.err(
                        line,
                        "high",
                        format!("{hi} {si} must be above low = {lo} {si}"),
                    ))
                }
            }
            (Some(_), Some((_, line)), _) | (Some(_), _, Some((_, line))) => Err(t.err(
                line,
                "low",
                "give `half_width` (about the nominal value) or `low` and `high`, not both".into(),
            )),
            _ => Err(t.err(
                t.line,
                "half_width",
                "is missing: give `half_width` (or `half_width_percent`) or both `low` and `high`"
                    .into(),
            )),
        }
    };
    let distribution = match kind.as_str() {
        "normal" => {
            let sigma = positive("sigma", sigma)?
                .ok_or_else(|| t.err(t.line, "sigma", "is missing (or sigma_percent)".into()))?;
            unused(
                "half_width",
                half,
                "a normal is not truncated; use truncated-normal",
            )?;
            unused(
                "low",
                low,
                "a normal is not truncated; use truncated-normal",
            )?;
            unused(
                "high",
                high,
                "a normal is not truncated; use truncated-normal",
            )?;
            Distribution::Normal {
                mean: nominal,
                sigma,
            }
        }
        "uniform" => {
            unused("sigma", sigma, "a uniform distribution has no sigma")?;
            let (low, high) = ends(positive("half_width", half)?)?;
            Distribution::Uniform { low, high }
        }
        "truncated-normal" => {
            let sigma = positive("sigma", sigma)?
                .ok_or_else(|| t.err(t.line, "sigma", "is missing (or sigma_percent)".into()))?;
            let (low, high) = ends(positive("half_width", half)?)?;
            if !(low < nominal && nominal < high) {
                return Err(t.err(
                    t.line,
                    "low",
                    format!(
                        "the truncation [{low}, {high}] {si} must contain the nominal value {nominal} {si}"
                    ),
                ));
            }
            Distribution::TruncatedNormal {
                mean: nominal,
                sigma,
                low,
                high,
            }
        }
        other => {
            return Err(t.err(
                dist_line,
                "distribution",
                format!("`{other}`: allowed: normal, uniform, truncated-normal"),
            ));
        }
    };
    // The spread stays inside the parameter's physical range.
    let (lo, hi) = match distribution {
        Distribution::Normal { mean, sigma } => {
            (mean - NORMAL_REACH * sigma, mean + NORMAL_REACH * sigma)
        }
        d => d.support(),
    };
    let inside_low = if range.lower_inclusive {
        lo >= range.lower
    } else {
        lo > range.lower
    };
    if !(inside_low && hi <= range.upper) {
        let what = match distribution {
            Distribution::Normal { .. } => {
                format!("nominal ± {NORMAL_REACH} sigma = [{lo:e}, {hi:e}] {si}")
            }
            _ => format!("the range [{lo:e}, {hi:e}] {si}"),
        };
        return Err(t.err(
            t.line,
            "distribution",
            format!(
                "{what} reaches outside the physical range of `{key}`, {}{:e}, {:e}] {si}: a smaller spread, or a truncated-normal within the range",
                if range.lower_inclusive { "[" } else { "(" },
                range.lower,
                range.upper
            ),
        ));
    }
    Ok(Tolerance {
        key,
        nominal,
        distribution,
        unit: si,
        source: t.string("source")?.unwrap_or_default(),
        line: t.line,
    })
}

fn output(t: &Table<'_>) -> Result<Output, ToleranceError> {
    t.check_keys(&[
        "id",
        "quantity",
        "supply_pressure",
        "amplitude",
        "frequency",
        "duration",
    ])?;
    let q = t
        .string("quantity")?
        .ok_or_else(|| t.err(t.line, "quantity", "is missing".into()))?;
    let names: Vec<&str> = Quantity::ALL.iter().map(|q| q.name()).collect();
    let quantity = Quantity::ALL
        .into_iter()
        .find(|x| x.name() == q)
        .ok_or_else(|| {
            t.err(
                t.get("quantity").map(|(_, l)| l).unwrap_or(t.line),
                "quantity",
                format!("`{q}`: allowed: {}", names.join(", ")),
            )
        })?;
    let (pressure, pline) = t
        .quantity("supply_pressure", Some(units::Dimension::Pressure), "Pa")?
        .ok_or_else(|| {
            t.err(
                t.line,
                "supply_pressure",
                "is missing (e.g. \"70bar\")".into(),
            )
        })?;
    if !(pressure > 0.0 && pressure <= phsv_params::MAX_PRESSURE) {
        return Err(t.err(
            pline,
            "supply_pressure",
            format!(
                "{pressure} Pa: must be in (0, {:e}] Pa",
                phsv_params::MAX_PRESSURE
            ),
        ));
    }
    let amplitude = t.quantity("amplitude", Some(units::Dimension::Voltage), "V")?;
    let amplitude = match (quantity, amplitude) {
        (Quantity::NullBias, None) => 0.0,
        (Quantity::NullBias, Some((_, line))) => {
            return Err(t.err(
                line,
                "amplitude",
                format!("has no effect on {q} (the spool at rest at zero demand)"),
            ));
        }
        (_, None) => {
            return Err(t.err(t.line, "amplitude", "is missing (e.g. \"22.5V\")".into()));
        }
        (_, Some((0.0, line))) => {
            return Err(t.err(line, "amplitude", "is 0 V: nothing moves".into()));
        }
        (_, Some((a, _))) => a,
    };
    let frequency = t.quantity("frequency", Some(units::Dimension::Frequency), "Hz")?;
    let duration = t.quantity("duration", Some(units::Dimension::Time), "s")?;
    let loop_figure = matches!(quantity, Quantity::Hysteresis | Quantity::Stroke);
    let step_figure = matches!(quantity, Quantity::StepSteadyState | Quantity::TimeConstant);
    if let (Some((_, line)), false) = (frequency, loop_figure) {
        return Err(t.err(
            line,
            "frequency",
            format!("has no effect on {q} (loop figures only)"),
        ));
    }
    if let (Some((_, line)), false) = (duration, step_figure) {
        return Err(t.err(
            line,
            "duration",
            format!("has no effect on {q} (step figures only)"),
        ));
    }
    for (name, v) in [("frequency", frequency), ("duration", duration)] {
        if let Some((x, line)) = v
            && x <= 0.0
        {
            return Err(t.err(line, name, format!("is {x}; must be > 0")));
        }
    }
    Ok(Output {
        id: t
            .string("id")?
            .unwrap_or_else(|| Output::default_id(quantity, pressure, amplitude)),
        quantity,
        supply_pressure_pa: pressure,
        amplitude_v: amplitude,
        frequency_hz: frequency.map(|f| f.0),
        duration_s: duration.map(|d| d.0),
    })
}
