//! The drive amplifier and the constitutive laws chosen by the file: the deflector flow
//! force (section 3.4.1.1, linear or tabulated) and the bimorph hysteresis (section
//! 3.4.1.2).

use serde::{Deserialize, Serialize};

/// Bimorph drive amplifier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Pure time delay of the amplifier, s (2 ms, section 3.5).
    pub delay: f64,
}

/// Which deflector flow-force law the valve uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlowForceModel {
    /// `F_f = K_ff x_d`, `K_ff = c P_s` (Eqs 61-62).
    Linear,
    /// `F_f(x_d, P_s)` interpolated from a table (e.g. exported from CFD).
    Table,
}

/// Interpolation between table nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Bilinear in (x_d, P_s).
    Bilinear,
    /// Monotone piecewise cubic (Fritsch–Carlson) along x_d, linear along P_s.
    #[default]
    MonotoneCubic,
}

/// What a table does outside its grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Extrapolation {
    /// Refuse the query with an error naming the axis, the value and the range.
    Error,
    /// Hold the value at the nearest edge.
    Clamp,
    /// Continue the edge interval's straight line (the default: a deflector swinging past
    /// a table's last node, as a 30 V sine near its resonance does past ±200 µm, keeps the
    /// table's edge slope; library, CLI and report read a table alike).
    #[default]
    Linear,
}

/// Deflector flow-force model (section 3.4.1.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowForce {
    /// `linear` or `table`.
    pub model: FlowForceModel,
    /// `c` in `K_ff = c P_s` with P_s in bar, N/m per bar (10.5, Eq 62).
    pub stiffness_per_bar: f64,
    /// Path of the force table (CSV or HDF5) when `model = "table"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<String>,
    /// Interpolation of the table.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Extrapolation policy of the table.
    #[serde(default)]
    pub extrapolation: Extrapolation,
}

/// Which hysteresis model the bimorph has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HysteresisModel {
    /// No hysteresis (linear bimorph).
    None,
    /// Bouc–Wen, Eq 64, entering the deflector as `-n / k2` (Eq 66).
    BoucWen,
}

/// Bimorph hysteresis (section 3.4.1.2). Table 3-5 of the thesis is empty: the values
/// come from `phsv fit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hysteresis {
    /// `none` or `bouc-wen`.
    pub model: HysteresisModel,
    /// `alpha` of Eq 64 (dimensionless).
    #[serde(default)]
    pub alpha: f64,
    /// `beta` of Eq 64, 1/V.
    #[serde(default)]
    pub beta: f64,
    /// `gamma` of Eq 64, 1/V.
    #[serde(default)]
    pub gamma: f64,
    /// `d_v`: displacement per volt of Eq 64, m/V. Unset: the free deflector
    /// displacement per volt `k1` (section 3.4.1.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_v: Option<f64>,
    /// The largest input magnitude of the data `alpha`, `beta`, `gamma` were fitted
    /// to, V (`phsv fit` writes it): a drive beyond it applies Eq 64 outside its fitted
    /// range, and the commands that drive the valve warn. Unset: not known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitted_max_input_v: Option<f64>,
}
