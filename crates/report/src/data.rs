//! The data behind a command's figure, written beside it: one tidy table (a column per
//! quantity, the unit in its name, SI) as `NAME.csv` and as `NAME.h5` (the same columns
//! in the group `data`, `kind = "table"`, each with its `units`), both atomically
//! (`phsv_io::atomic::write`) and under the figure's own name, so a command replaces only
//! what it writes itself.

use crate::ReportError;
use crate::figures_bode::{amplitude_ratio_db, phase_without_delay};
use phsv_valve::response::{BodePoint, HysteresisLoop, StepResponse};
use std::path::{Path, PathBuf};

/// One column: name (with its unit, `frequency_hz`), unit (`Hz`), values.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name, unit included.
    pub name: String,
    /// Unit (the `units` attribute).
    pub unit: String,
    /// Values.
    pub values: Vec<f64>,
}

/// A figure's data.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DataTable {
    /// What it is (the file's `content` attribute).
    pub title: String,
    /// Columns of equal length.
    pub columns: Vec<Column>,
    /// A first column of row names, if any: `(name, values)`.
    pub labels: Option<(String, Vec<String>)>,
    /// Where the numbers come from: `(attribute, text)` pairs written as root
    /// attributes of the HDF5 file (the parameter set, its force model, the resolved
    /// parameters as TOML).
    pub provenance: Vec<(String, String)>,
}

impl DataTable {
    /// An empty table.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            columns: vec![],
            labels: None,
            provenance: vec![],
        }
    }

    /// The parameter set that made the numbers: its name (`parameter_set`), its
    /// flow-force model (`flow_force_model`: linear, or table with its file) and every
    /// resolved parameter (`parameters_toml`), as root attributes of the HDF5 file.
    pub fn made_by(mut self, name: &str, p: &phsv_params::ValveParams) -> Self {
        self.provenance = provenance(name, p);
        self
    }

    /// Add a column.
    pub fn col(mut self, name: &str, unit: &str, values: Vec<f64>) -> Self {
        self.columns.push(Column {
            name: name.into(),
            unit: unit.into(),
            values,
        });
        self
    }

    /// Name the rows (a first, text column).
    pub fn labels(mut self, name: &str, values: Vec<String>) -> Self {
        self.labels = Some((name.into(), values));
        self
    }

    /// Append the rows of `other` (same columns, in order).
    fn extend(&mut self, other: DataTable) {
        if self.columns.is_empty() {
            self.columns = other.columns;
            return;
        }
        for (a, b) in self.columns.iter_mut().zip(other.columns) {
            a.values.extend(b.values);
        }
    }

    fn check(&self) -> Result<(), ReportError> {
        let n = self.columns.first().map_or(0, |c| c.values.len());
        if let Some((name, l)) = &self.labels
            && l.len() != n
        {
            return Err(ReportError::Missing {
                message: format!(
                    "data of `{}`: column {name} holds {} values, the first {n}",
                    self.title,
                    l.len()
                ),
            });
        }
        match self.columns.iter().find(|c| c.values.len() != n) {
            Some(c) => Err(ReportError::Missing {
                message: format!(
                    "data of `{}`: column {} holds {} values, the first {n}",
                    self.title,
                    c.name,
                    c.values.len()
                ),
            }),
            None => Ok(()),
        }
    }

    /// The CSV text (header of the column names).
    pub fn csv(&self) -> Result<String, ReportError> {
        self.check()?;
        let names: Vec<&str> = self.columns.iter().map(|c| c.name.as_str()).collect();
        let cols: Vec<&[f64]> = self.columns.iter().map(|c| c.values.as_slice()).collect();
        let body = phsv_io::csv_table::format(&names, &cols);
        let Some((name, labels)) = &self.labels else {
            return Ok(body);
        };
        let quote = |s: &str| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let mut out = String::with_capacity(body.len() + 16 * labels.len());
        for (k, line) in body.lines().enumerate() {
            let first = if k == 0 {
                quote(name)
            } else {
                labels.get(k - 1).map_or(String::new(), |l| quote(l))
            };
            out.push_str(&first);
            out.push(',');
            out.push_str(line);
            out.push('\n');
        }
        Ok(out)
    }

    /// The HDF5 bytes.
    pub fn h5(&self) -> Result<Vec<u8>, ReportError> {
        self.check()?;
        let mut w = phsv_io::h5::Writer::new();
        w.attr("", "content", &self.title);
        for (k, v) in &self.provenance {
            w.attr("", k, v);
        }
        w.attr("data", "kind", "table");
        let mut names: Vec<&str> = self.columns.iter().map(|c| c.name.as_str()).collect();
        if let Some((name, labels)) = &self.labels {
            w.strings(&format!("data/{name}"), labels);
            names.insert(0, name);
        }
        w.attr("data", "columns", &names.join(","));
        for c in &self.columns {
            w.vector(&format!("data/{}", c.name), &c.values, &c.unit);
        }
        Ok(w.to_bytes()?)
    }

    /// Write `STEM.csv` and `STEM.h5` beside `figure` (`STEM.svg`); returns both paths.
    pub fn write_beside(&self, figure: &Path) -> Result<(PathBuf, PathBuf), ReportError> {
        let csv = figure.with_extension("csv");
        let h5 = figure.with_extension("h5");
        phsv_io::atomic::write(&csv, self.csv()?.as_bytes())?;
        phsv_io::atomic::write(&h5, &self.h5()?)?;
        Ok((csv, h5))
    }
}

/// What made a file's numbers, as `(attribute, text)` for the HDF5 root: the parameter
/// set's name (`parameter_set`), its flow-force model (`flow_force_model`) and every
/// resolved parameter (`parameters_toml`).
pub fn provenance(name: &str, p: &phsv_params::ValveParams) -> Vec<(String, String)> {
    vec![
        ("parameter_set".into(), name.into()),
        ("flow_force_model".into(), force_model(p)),
        (
            "parameters_toml".into(),
            toml::to_string(p).unwrap_or_else(|e| format!("(not written: {e})")),
        ),
    ]
}

/// The flow-force model in words: `linear (10.5 N/m per bar)` or `table FILE`.
pub fn force_model(p: &phsv_params::ValveParams) -> String {
    match p.flow_force.model {
        phsv_params::FlowForceModel::Linear => format!(
            "linear ({} N/m per bar, Eq 62)",
            phsv_params::display::Num(p.flow_force.stiffness_per_bar)
        ),
        phsv_params::FlowForceModel::Table => format!(
            "table {}",
            p.flow_force.table.as_deref().unwrap_or("(unnamed)")
        ),
    }
}

/// Table 3-2: the compliances (SI) of the analytic model, the FEM and the thesis FEA.
pub fn stiffness(s: &phsv_beam::compare::StiffnessComparison) -> DataTable {
    let r = s.rows();
    DataTable::new(
        "Table 3-2: assembly compliances (analytic Eqs 32-45, FEM, thesis FEA); k1, n1 in m/V, k2, k3, n2, n3 in m/N",
    )
        .labels("name", r.iter().map(|x| x.0.to_string()).collect())
        .col("analytic", "m/V (k1, n1) or m/N", r.iter().map(|x| x.1).collect())
        .col("fem", "m/V (k1, n1) or m/N", r.iter().map(|x| x.2).collect())
        .col("thesis_fea", "m/V (k1, n1) or m/N", r.iter().map(|x| x.3).collect())
}

/// One design: `(L_r, k_r, L_dr, stroke m, bandwidth Hz)`.
pub type DesignRow = (f64, f64, f64, f64, f64);

/// `phsv optimize`: designs in long form, `set` 0 the Pareto front, 1 the §5.4 designs,
/// 2 the optimum; each `(L_r, k_r, L_dr, stroke m, bandwidth Hz)`.
pub fn pareto(sets: &[&[DesignRow]]) -> DataTable {
    let mut t = DataTable::new(
        "bandwidth against stroke (reduced model): set 0 the Pareto front, 1 the section 5.4 designs, 2 the optimum",
    );
    for (k, v) in sets.iter().enumerate() {
        let c = |f: fn(&DesignRow) -> f64| v.iter().map(f).collect::<Vec<_>>();
        t.extend(
            DataTable::default()
                .col("set", "1", vec![k as f64; v.len()])
                .col("length_ratio", "1", c(|d| d.0))
                .col("stiffness_ratio", "1", c(|d| d.1))
                .col("guide_ratio", "1", c(|d| d.2))
                .col("stroke_m", "m", c(|d| d.3))
                .col("bandwidth_hz", "Hz", c(|d| d.4)),
        );
    }
    t
}

/// A step response: time and both displacements.
pub fn step(s: &StepResponse) -> DataTable {
    DataTable::new(format!("step response to {} V", s.amplitude))
        .col("t_s", "s", s.t.clone())
        .col("x_s_m", "m", s.x_s.clone())
        .col("x_d_m", "m", s.x_d.clone())
}

/// A hysteresis loop: demand and spool displacement.
pub fn hysteresis_loop(l: &HysteresisLoop) -> DataTable {
    DataTable::new(format!(
        "spool displacement against demand, {} Hz",
        l.frequency_hz
    ))
    .col("voltage_v", "V", l.voltage.clone())
    .col("x_s_m", "m", l.x_s.clone())
}

/// Frequency responses in long form: one row a (curve, frequency); `curves` are
/// `(curve label, supply pressure Pa, amplitude V, points)`; `delay_s` the pure delay
/// removed in `phase_without_delay_deg`.
pub fn bode(title: &str, curves: &[(String, f64, f64, Vec<BodePoint>)], delay_s: f64) -> DataTable {
    let mut t = DataTable::new(format!(
        "{title}; curves (curve index, label): {}",
        curves
            .iter()
            .enumerate()
            .map(|(k, c)| format!("{k} {}", c.0))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    for (k, (_, p, a, pts)) in curves.iter().enumerate() {
        let n = pts.len();
        t.extend(
            DataTable::default()
                .col("curve", "1", vec![k as f64; n])
                .col("supply_pressure_pa", "Pa", vec![*p; n])
                .col("amplitude_v", "V", vec![*a; n])
                .col(
                    "frequency_hz",
                    "Hz",
                    pts.iter().map(|q| q.frequency_hz).collect(),
                )
                .col(
                    "magnitude_m_per_v",
                    "m/V",
                    pts.iter().map(|q| q.magnitude).collect(),
                )
                .col(
                    "phase_deg",
                    "deg",
                    pts.iter().map(|q| q.phase_deg).collect(),
                )
                .col(
                    "phase_without_delay_deg",
                    "deg",
                    phase_without_delay(pts, delay_s),
                )
                .col("amplitude_ratio_db", "dB", amplitude_ratio_db(pts)),
        );
    }
    t
}

/// Curves `y(x)` in long form: `(label, x, y)` with the names and units of x and y.
pub fn curves(
    title: &str,
    x: (&str, &str),
    y: (&str, &str),
    c: &[(String, Vec<f64>, Vec<f64>)],
) -> DataTable {
    let mut t = DataTable::new(format!(
        "{title}; curves (curve index, label): {}",
        c.iter()
            .enumerate()
            .map(|(k, c)| format!("{k} {}", c.0))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    for (k, (_, xs, ys)) in c.iter().enumerate() {
        t.extend(
            DataTable::default()
                .col("curve", "1", vec![k as f64; xs.len()])
                .col(x.0, x.1, xs.clone())
                .col(y.0, y.1, ys.clone()),
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_form_bode_and_ragged_columns_refused() {
        let p = |f: f64| BodePoint {
            frequency_hz: f,
            magnitude: 1e-3,
            phase_deg: -0.72 * f,
        };
        let t = bode(
            "b",
            &[
                ("a".into(), 1.4e7, 30.0, vec![p(1.0), p(2.0)]),
                ("b".into(), 7e6, 30.0, vec![p(1.0)]),
            ],
            2e-3,
        );
        let csv = t.csv().unwrap();
        assert!(
            csv.starts_with("curve,supply_pressure_pa,amplitude_v,frequency_hz"),
            "{csv}"
        );
        assert_eq!(csv.lines().count(), 4);
        let bad = DataTable::new("x")
            .col("a", "m", vec![1.0])
            .col("b", "m", vec![]);
        let e = bad.csv().unwrap_err().to_string();
        assert!(e.contains("column b holds 0 values"), "{e}");
    }
}

pub mod vortex;

/// A trade-off grid in long form (one row a grid point held), for `tradeoff.csv` beside
/// the grid's own HDF5 file.
pub fn grid(f: &phsv_sweep::GridFile) -> DataTable {
    let d = &f.data;
    let nx = f.length_ratios.len();
    let mut lr = Vec::new();
    let mut kr = Vec::new();
    for &iy in &d.index {
        for ix in 0..nx {
            lr.push(f.length_ratios[ix]);
            kr.push(f.stiffness_ratios.get(iy).copied().unwrap_or(f64::NAN));
        }
    }
    let flat = |a: &ndarray::Array2<f64>| a.iter().copied().collect::<Vec<_>>();
    let mut t = DataTable::new(format!(
        "trade-off grid at L_dr = {}, {} Pa, {} V (reduced model; nonlinear column with --nonlinear)",
        f.guide_ratio, f.supply_pressure, f.amplitude
    ))
    .col("length_ratio", "1", lr)
    .col("stiffness_ratio", "1", kr)
    .col("bandwidth_hz", "Hz", flat(&d.bandwidth_hz))
    .col("bandwidth_no_flow_force_hz", "Hz", flat(&d.bandwidth_no_flow_force_hz))
    .col("stroke_m", "m", flat(&d.stroke_m));
    if let Some(n) = &d.nonlinear_bandwidth_hz {
        t = t.col("nonlinear_bandwidth_hz", "Hz", flat(n));
    }
    t
}
