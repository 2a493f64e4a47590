//! Numbers with units, as people write them: `140bar`, `22.5V`, `200um`, `200µm`,
//! `10ms`, `1.5kHz`. Every quantity inside phsv is SI; a unit suffix is converted once, where a
//! person's number is read (a `--set` value, a command-line option), and a unit of
//! another dimension is refused naming both.

use std::fmt;

/// The physical dimension of a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// Pa.
    Pressure,
    /// V.
    Voltage,
    /// m.
    Length,
    /// s.
    Time,
    /// Hz.
    Frequency,
    /// kg.
    Mass,
    /// N.
    Force,
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Dimension::Pressure => "a pressure (Pa, kPa, MPa, bar, mbar, psi)",
            Dimension::Voltage => "a voltage (V, mV, kV)",
            Dimension::Length => "a length (m, cm, mm, um or µm, nm)",
            Dimension::Time => "a time (s, ms, us or µs, min)",
            Dimension::Frequency => "a frequency (Hz, kHz)",
            Dimension::Mass => "a mass (kg, g, mg)",
            Dimension::Force => "a force (N, mN)",
        })
    }
}

/// Every unit a number may carry: `(suffix, factor to SI, dimension)`.
const UNITS: &[(&str, f64, Dimension)] = &[
    ("Pa", 1.0, Dimension::Pressure),
    ("kPa", 1e3, Dimension::Pressure),
    ("MPa", 1e6, Dimension::Pressure),
    ("GPa", 1e9, Dimension::Pressure),
    ("bar", 1e5, Dimension::Pressure),
    ("mbar", 1e2, Dimension::Pressure),
    ("psi", 6_894.757_293_168, Dimension::Pressure),
    ("V", 1.0, Dimension::Voltage),
    ("mV", 1e-3, Dimension::Voltage),
    ("kV", 1e3, Dimension::Voltage),
    ("m", 1.0, Dimension::Length),
    ("cm", 1e-2, Dimension::Length),
    ("mm", 1e-3, Dimension::Length),
    ("um", 1e-6, Dimension::Length),
    ("µm", 1e-6, Dimension::Length),
    ("μm", 1e-6, Dimension::Length),
    ("nm", 1e-9, Dimension::Length),
    ("s", 1.0, Dimension::Time),
    ("ms", 1e-3, Dimension::Time),
    ("us", 1e-6, Dimension::Time),
    ("µs", 1e-6, Dimension::Time),
    ("μs", 1e-6, Dimension::Time),
    ("min", 60.0, Dimension::Time),
    ("Hz", 1.0, Dimension::Frequency),
    ("kHz", 1e3, Dimension::Frequency),
    ("kg", 1.0, Dimension::Mass),
    ("g", 1e-3, Dimension::Mass),
    ("mg", 1e-6, Dimension::Mass),
    ("N", 1.0, Dimension::Force),
    ("mN", 1e-3, Dimension::Force),
];

/// A number that could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{text}`: {message}")]
pub struct UnitError {
    /// The text as given.
    pub text: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// The factor to SI and the dimension of `suffix`, if it is a unit.
pub fn unit(suffix: &str) -> Option<(f64, Dimension)> {
    UNITS
        .iter()
        .find(|(s, ..)| *s == suffix)
        .map(|&(_, f, d)| (f, d))
}

/// The unit of a parameter layer's unit note (`m^2, 0 = none` → `m^2`).
pub fn si_unit(note: &str) -> &str {
    note.split(',').next().unwrap_or("").trim()
}

/// The dimension of an SI unit as the parameter layer names it (`Pa`, `m`, `V`, `s`,
/// `Hz`, `kg`, `N`; the first word of a unit note such as `m^2, 0 = none` is not one).
pub fn si_dimension(si: &str) -> Option<Dimension> {
    let word = si_unit(si);
    const SI: [&str; 7] = ["Pa", "V", "m", "s", "Hz", "kg", "N"];
    SI.contains(&word)
        .then(|| unit(word))
        .flatten()
        .map(|(_, d)| d)
}

/// Split `140bar`, `22.5 V` or `-1e-3mm` into the number and its unit suffix (`None`
/// when the text is not a number followed by letters).
pub fn split(text: &str) -> Option<(f64, &str)> {
    let t = text.trim();
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits_from = i;
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
        i += 1;
    }
    if i == digits_from {
        return None;
    }
    // An exponent only when digits follow it (`1e-3`, not the `e` of a unit).
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            i = j;
        }
    }
    let value: f64 = t[..i].parse().ok()?;
    let suffix = t[i..].trim();
    (!suffix.is_empty()).then_some((value, suffix))
}

/// Read a person's number of dimension `dim`: a bare number is in `default` (a unit of
/// `dim`), a suffixed one in its own unit; the result is SI and finite.
pub fn parse(text: &str, dim: Dimension, default: &str) -> Result<f64, UnitError> {
    let err = |message: String| UnitError {
        text: text.to_string(),
        message,
    };
    let t = text.trim();
    let (value, factor) = if let Ok(v) = t.parse::<f64>() {
        let (f, d) = unit(default).ok_or_else(|| err(format!("unknown default unit {default}")))?;
        debug_assert_eq!(d, dim);
        (v, f)
    } else {
        let (v, suffix) = split(t).ok_or_else(|| {
            err(format!(
                "not a number: give {dim}, e.g. `1.5{default}` (a bare number is in {default})"
            ))
        })?;
        let (f, d) = unit(suffix)
            .ok_or_else(|| err(format!("unknown unit `{suffix}`; allowed for {dim}")))?;
        if d != dim {
            return Err(err(format!("`{suffix}` is {d}, but this is {dim}")));
        }
        (v, f)
    };
    let si = value * factor;
    if !si.is_finite() {
        return Err(err("is not a finite number".into()));
    }
    Ok(si)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(near(
            parse("140bar", Dimension::Pressure, "Pa").unwrap(),
            140e5
        ));
        assert!(near(
            parse("140", Dimension::Pressure, "bar").unwrap(),
            140e5
        ));
        assert!(near(parse("1e7", Dimension::Pressure, "Pa").unwrap(), 1e7));
        assert!(near(parse("22.5V", Dimension::Voltage, "V").unwrap(), 22.5));
        assert!(near(
            parse("200um", Dimension::Length, "m").unwrap(),
            200e-6
        ));
        assert!(near(
            parse("200 µm", Dimension::Length, "m").unwrap(),
            200e-6
        ));
        assert!(near(
            parse("-1.5e-1mm", Dimension::Length, "m").unwrap(),
            -1.5e-4
        ));
        assert!(near(parse("10ms", Dimension::Time, "s").unwrap(), 1e-2));
        assert!(near(
            parse("1.5kHz", Dimension::Frequency, "Hz").unwrap(),
            1.5e3
        ));
    }

    #[test]
    fn wrong_or_unknown_units_are_refused_naming_them() {
        let e = parse("140V", Dimension::Pressure, "bar")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`V` is a voltage") && e.contains("this is a pressure"),
            "{e}"
        );
        let e = parse("140bars", Dimension::Pressure, "bar")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown unit `bars`"), "{e}");
        let e = parse("fast", Dimension::Time, "s").unwrap_err().to_string();
        assert!(e.contains("not a number"), "{e}");
        assert!(parse("1e400bar", Dimension::Pressure, "bar").is_err());
    }

    #[test]
    fn si_units_of_the_parameter_layer() {
        assert_eq!(si_dimension("Pa"), Some(Dimension::Pressure));
        assert_eq!(si_dimension("m"), Some(Dimension::Length));
        assert_eq!(si_dimension("m^2, 0 = none"), None);
        assert_eq!(si_dimension("N s/m"), None);
        assert_eq!(split("1e-3mm"), Some((1e-3, "mm")));
        assert_eq!(split("2e"), Some((2.0, "e")));
        assert_eq!(split("12"), None);
    }
}
