//! The CFD section: the shipped OpenFOAM map of the Mark-1 first stage
//! (`data/tables/mark1-openfoam.h5`, README there) against the linear flow-force law
//! (Eqs 61–62, `K_ff = c P_s`), and the nonlinear valve's frequency response with each.
//! Shown when the valve's first stage is the one the map was computed for.

use crate::ReportError;
use crate::html::{Html, f};
use crate::plot::{self, Axes, Series};
use crate::study::{BodeCase, stepped_case};
use phsv_jet::FlowForce;
use phsv_jet::io::JetTable;
use phsv_params::{BAR, Extrapolation, Interpolation, ValveParams};
use phsv_valve::ValveModel;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Value, json};

/// The OpenFOAM map, as shipped.
pub const MAP_H5: &[u8] = include_bytes!("../../../data/tables/mark1-openfoam.h5");
/// Its name in messages and in the report.
pub const MAP_NAME: &str = "data/tables/mark1-openfoam.h5";

/// The map read as the valve reads tables: monotone cubic in x_d, linear in P_s, linear
/// extrapolation past its ±200 µm (a 30 V sine near the deflector resonance swings
/// further).
pub fn map() -> Result<JetTable, ReportError> {
    Ok(phsv_jet::io::parse_hdf5(
        MAP_H5.to_vec(),
        MAP_NAME,
        Interpolation::MonotoneCubic,
        Extrapolation::Linear,
    )?)
}

/// Whether the map applies to `p`: the same first stage (nozzle, deflector, receivers,
/// port depth) as the `mark1` preset it was computed from.
pub fn applies(p: &ValveParams) -> bool {
    phsv_params::load(&phsv_params::Source::Default, &[])
        .is_ok_and(|m| m.first_stage == p.first_stage)
}

/// One pressure's flow-force stiffness from the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapStiffness {
    /// Supply pressure, Pa.
    pub supply_pressure_pa: f64,
    /// `K_ff`, N/m: least squares through the origin over `0 < |x_d| <= x0`.
    pub stiffness_n_per_m: f64,
    /// `K_ff / P_s`, N/m per bar (the thesis's 10.5, Eq 62).
    pub stiffness_per_bar: f64,
}

/// One frequency response with the linear law and with the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapBode {
    /// With the linear law of the parameter set.
    pub linear: BodeCase,
    /// With the OpenFOAM map.
    pub map: BodeCase,
}

/// The map against the linear law.
#[derive(Debug, Clone, Serialize)]
pub struct CfdComparison {
    /// The map.
    #[serde(skip)]
    pub table: JetTable,
    /// The fit range `x0 = (J_w − S_w)/2`, m: the slot outlet's overlap of each receiver
    /// at null (Eq 68), beyond which the 2-D section's force is no longer linear.
    pub fit_max_x_d_m: f64,
    /// `K_ff` per pressure.
    pub stiffness: Vec<MapStiffness>,
    /// The linear law's `c`, N/m per bar.
    pub linear_per_bar: f64,
    /// Frequency responses at the report's pressures and amplitudes.
    pub bode: Vec<MapBode>,
}

impl CfdComparison {
    /// Compare the map with the linear law of `model` (its parameters, any pressure) at
    /// each (bar, volt) case, `points` frequencies each. `computed` are responses the
    /// caller already has (the report's own Bode cases): when `model` uses the linear law,
    /// those at the same case are taken as they are, not simulated again.
    pub fn run(
        model: &ValveModel,
        cases: &[(f64, f64)],
        points: usize,
        computed: &[BodeCase],
    ) -> Result<Self, ReportError> {
        let p = model.params();
        let table = map()?;
        let x0 = p.first_stage.initial_width();
        let stiffness = phsv_cfd::table::stiffness(&table.force, x0)?
            .into_iter()
            .map(|(ps, k, kb)| MapStiffness {
                supply_pressure_pa: ps,
                stiffness_n_per_m: k,
                stiffness_per_bar: kb,
            })
            .collect();
        let with_map =
            ValveModel::with_flow_force(p, FlowForce::Table(Box::new(table.force.clone())))?;
        let linear_law = match model.flow_force() {
            FlowForce::Linear { .. } => None,
            FlowForce::Table(_) => Some(ValveModel::with_flow_force(p, FlowForce::linear(p))?),
        };
        let bode = cases
            .par_iter()
            .map(|&(bar, v)| -> Result<MapBode, ReportError> {
                // The same case: the very values of the report's options, so equal bit for bit.
                let same = |c: &&BodeCase| {
                    c.pressure_bar.to_bits() == bar.to_bits()
                        && c.amplitude.to_bits() == v.to_bits()
                };
                let linear = match (&linear_law, computed.iter().find(same)) {
                    (None, Some(c)) => c.clone(),
                    (law, _) => stepped_case(
                        law.as_ref().unwrap_or(model),
                        bar,
                        v,
                        points,
                        " with the linear law",
                    )?,
                };
                Ok(MapBode {
                    linear,
                    map: stepped_case(&with_map, bar, v, points, " with the OpenFOAM map")?,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            table,
            fit_max_x_d_m: x0,
            stiffness,
            linear_per_bar: p.flow_force.stiffness_per_bar,
            bode,
        })
    }

    /// The figure: force against x_d at each pressure, the map's nodes and the linear law.
    pub fn figure(&self) -> Result<String, ReportError> {
        map_figure(
            &self.table,
            &FlowForce::Linear {
                stiffness_per_pa: self.linear_per_bar / BAR,
            },
        )
    }

    /// The section's JSON (`summary.json`, key `cfd_map`), SI units in the key names.
    pub fn json(&self) -> Value {
        json!({
            "table": MAP_NAME,
            "fit_max_x_d_m": self.fit_max_x_d_m,
            "linear_stiffness_per_bar": self.linear_per_bar,
            "stiffness": self.stiffness,
            "bode": self.bode.iter().map(|b| json!({
                "supply_pressure_pa": b.linear.pressure_bar * BAR,
                "amplitude_v": b.linear.amplitude,
                "linear_law_bandwidth_3db_hz": b.linear.curve.bandwidth.bandwidth_3db_hz,
                "map_bandwidth_3db_hz": b.map.curve.bandwidth.bandwidth_3db_hz,
                "linear_law_phase_90_hz": b.linear.curve.bandwidth.phase_90_hz,
                "map_phase_90_hz": b.map.curve.bandwidth.phase_90_hz,
            })).collect::<Vec<_>>(),
        })
    }

    /// The report section.
    pub fn section(&self, h: &mut Html) -> Result<(), ReportError> {
        h.section("cfd", "First stage: the OpenFOAM flow-force map");
        h.p(&format!(
            "The map {MAP_NAME} (made by phsv cfd sweep; its README gives the case, boundary conditions, mesh study and the limits of a 2-D section) against the linear law F_f = c P_s x_d with c = {} N/m per bar (Eq 62). K_ff is fitted through the origin over 0 < |x_d| <= x0 = {} µm, the slot outlet's overlap of each receiver at null (Eq 68): beyond it the 2-D section's force is not linear in x_d.",
            f(self.linear_per_bar, 2),
            f(self.fit_max_x_d_m * 1e6, 1)
        ));
        let rows: Vec<Vec<String>> = self
            .stiffness
            .iter()
            .map(|s| {
                vec![
                    f(s.supply_pressure_pa / BAR, 0),
                    f(s.stiffness_n_per_m, 1),
                    f(s.stiffness_per_bar, 2),
                    format!(
                        "{:+.1} %",
                        100.0 * (s.stiffness_per_bar / self.linear_per_bar - 1.0)
                    ),
                ]
            })
            .collect();
        h.table(
            &[
                "P_s (bar)",
                "K_ff (N/m)",
                "K_ff / P_s (N/m per bar)",
                "vs the linear law",
            ],
            &rows,
        );
        h.figure(
            &self.figure()?,
            "Flow force on the deflector: the OpenFOAM map's nodes and the linear law.",
        );
        let rows: Vec<Vec<String>> = self
            .bode
            .iter()
            .map(|b| {
                let (l, m) = (&b.linear.curve.bandwidth, &b.map.curve.bandwidth);
                vec![
                    f(b.linear.pressure_bar, 0),
                    f(b.linear.amplitude, 1),
                    f(l.bandwidth_3db_hz, 1),
                    f(m.bandwidth_3db_hz, 1),
                    format!(
                        "{:+.1} %",
                        100.0 * (m.bandwidth_3db_hz / l.bandwidth_3db_hz - 1.0)
                    ),
                    f(l.phase_90_hz, 1),
                    f(m.phase_90_hz, 1),
                ]
            })
            .collect();
        h.p("The nonlinear valve (stepped sine) with the linear law and with the map:");
        h.table(
            &[
                "P_s (bar)",
                "demand (V)",
                "−3 dB, linear law (Hz)",
                "−3 dB, map (Hz)",
                "difference",
                "−90°, linear law (Hz)",
                "−90°, map (Hz)",
            ],
            &rows,
        );
        Ok(())
    }
}

/// The one figure of a CFD flow-force map (the report's section and `phsv cfd collect`):
/// the force nodes at each pressure against the linear law `law` (Eq 62, evaluated by
/// [`FlowForce::eval`]) over the map's range and, when the map has them, the recovery
/// nodes in a panel below.
pub fn map_figure(map: &JetTable, law: &FlowForce) -> Result<String, ReportError> {
    let t = &map.force;
    let mut series = Vec::new();
    for (ip, &ps) in t.p.iter().enumerate() {
        let bar = ps / BAR;
        let nodes: Vec<(f64, f64)> =
            t.x.iter()
                .enumerate()
                .map(|(ix, &x)| (x * 1e6, t.node(ix, ip)))
                .collect();
        series.push(Series::points(format!("OpenFOAM, {bar:.0} bar"), nodes));
        let mut line = Vec::new();
        for x in [t.x[0], t.x[t.x.len() - 1]] {
            line.push((x * 1e6, law.eval(x, ps)?.0));
        }
        series.push(Series::dashed(format!("linear law, {bar:.0} bar"), line));
    }
    let force = Axes {
        title: "Deflector flow force: OpenFOAM 2-D section vs the linear law (Eq 62)".into(),
        x_label: "x_d (µm)".into(),
        y_label: "F_f (N)".into(),
        log_x: false,
        ..Default::default()
    };
    let Some(r) = &map.recovery else {
        return plot::line_chart(&force, &series);
    };
    let rec: Vec<Series> =
        r.p.iter()
            .enumerate()
            .map(|(ip, &ps)| {
                Series::points(
                    format!("OpenFOAM, {:.0} bar", ps / BAR),
                    r.x.iter()
                        .enumerate()
                        .map(|(ix, &x)| (x * 1e6, 100.0 * r.node(ix, ip)))
                        .collect(),
                )
            })
            .collect();
    plot::stacked(&[
        (force, series),
        (
            Axes {
                title: "Flow recovery (looped receivers)".into(),
                x_label: "x_d (µm)".into(),
                y_label: "recovery (% of supply flow)".into(),
                log_x: false,
                ..Default::default()
            },
            rec,
        ),
    ])
}
