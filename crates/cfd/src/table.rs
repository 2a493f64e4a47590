//! The CFD results as the project's jet table (`x_d`, `p_s`, `force`, `recovery`;
//! [`phsv_jet::io`]) with provenance.
//!
//! Only converged cases are tabulated. A grid node without a converged case cannot be
//! left empty in a rectangular table, so its whole deflector position (`x_d` column) is
//! left out — and named in `left_out` and in the file's `left_out` attribute — rather
//! than filled in.

use crate::CfdError;
use crate::result::CaseResult;
use crate::study::{MeshStudy, Richardson};
use phsv_io::h5::Dataset;
use phsv_jet::io::{FORCE_COLUMN, P_COLUMN, RECOVERY_COLUMN, X_COLUMN};
use phsv_jet::{JetTable, Table2};
use phsv_params::{BAR, Extrapolation, Interpolation};
use std::collections::BTreeMap;

/// A table built from CFD results.
#[derive(Debug, Clone, PartialEq)]
pub struct CfdTable {
    /// Force and recovery.
    pub table: JetTable,
    /// Provenance attributes (written on the HDF5 root).
    pub attrs: Vec<(String, String)>,
    /// Per-node diagnostics (HDF5 group `cfd/`): force band, residuals, cells.
    pub extra: Vec<(String, Dataset)>,
    /// What was left out and why.
    pub left_out: Vec<String>,
}

impl CfdTable {
    /// The HDF5 file.
    pub fn to_hdf5(&self) -> Result<Vec<u8>, CfdError> {
        Ok(phsv_jet::io::to_hdf5_with(
            &self.table,
            &self.attrs,
            &self.extra,
        )?)
    }
    /// The CSV file (numbers only; the provenance is in the HDF5 attributes).
    pub fn to_csv(&self) -> String {
        phsv_jet::io::to_csv(&self.table)
    }
}

fn axis(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut a: Vec<f64> = v.collect();
    a.sort_by(f64::total_cmp);
    a.dedup_by(|x, y| x.to_bits() == y.to_bits());
    a
}

fn list(v: &[f64], scale: f64) -> String {
    v.iter()
        // 12 significant digits: 1e7 Pa shown in bar is 100, not 100.00000000000001.
        .map(|x| {
            format!(
                "{}",
                format!("{:.11e}", x * scale)
                    .parse::<f64>()
                    .unwrap_or(x * scale)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Complete a sweep over `x_d >= 0` by the mirror symmetry of the section: the geometry
/// and the boundary conditions are symmetric under `x -> -x`, so the case at `-x_d` is
/// the mirror image of the one at `x_d`, with `F(-x_d) = -F(x_d)` and the loop flow
/// reversed, `recovery(-x_d) = -recovery(x_d)` (checked by the tests that run
/// OpenFOAM). Only positions without a computed case at `-x_d` are added; returns the
/// completed results and the mirrored positions.
pub fn mirror(results: &[CaseResult]) -> (Vec<CaseResult>, Vec<f64>) {
    let mut out = results.to_vec();
    let mut added = Vec::new();
    for r in results.iter().filter(|r| r.x_d_m > 0.0) {
        let exists = results.iter().any(|o| {
            o.x_d_m.to_bits() == (-r.x_d_m).to_bits() && o.p_s_pa.to_bits() == r.p_s_pa.to_bits()
        });
        if exists {
            continue;
        }
        let mut m = r.clone();
        m.x_d_m = -r.x_d_m;
        m.force_n = -r.force_n;
        m.force_pressure_n = -r.force_pressure_n;
        m.force_viscous_n = -r.force_viscous_n;
        m.recovery_1 = -r.recovery_1;
        std::mem::swap(&mut m.receiver_a_flow_m3_s, &mut m.receiver_b_flow_m3_s);
        m.receiver_a_flow_m3_s = -m.receiver_a_flow_m3_s;
        m.receiver_b_flow_m3_s = -m.receiver_b_flow_m3_s;
        m.fingerprint = format!("mirror of {}", r.fingerprint);
        if !added.iter().any(|x: &f64| x.to_bits() == m.x_d_m.to_bits()) {
            added.push(m.x_d_m);
        }
        out.push(m);
    }
    added.sort_by(f64::total_cmp);
    (out, added)
}

/// Build the table from the results of a sweep (any order), with the mesh study of
/// the same settings when there is one. `name` is used in messages.
pub fn build(
    name: &str,
    results: &[CaseResult],
    study: &[Richardson],
    describe: &[(String, String)],
) -> Result<CfdTable, CfdError> {
    let mut left_out = Vec::new();
    for r in results.iter().filter(|r| !r.converged) {
        left_out.push(format!(
            "x_d = {} um, P_s = {} bar: not converged ({})",
            r.x_d_m * 1e6,
            r.p_s_pa / BAR,
            r.not_converged_because.join("; ")
        ));
    }
    let ok: Vec<&CaseResult> = results.iter().filter(|r| r.converged).collect();
    let ps = axis(results.iter().map(|r| r.p_s_pa));
    let all_x = axis(results.iter().map(|r| r.x_d_m));
    let node = |x: f64, p: f64| {
        ok.iter()
            .find(|r| r.x_d_m.to_bits() == x.to_bits() && r.p_s_pa.to_bits() == p.to_bits())
    };
    let mut xs = Vec::new();
    for &x in &all_x {
        let missing: Vec<f64> = ps
            .iter()
            .copied()
            .filter(|&p| node(x, p).is_none())
            .collect();
        if missing.is_empty() {
            xs.push(x);
        } else {
            left_out.push(format!(
                "x_d = {} um left out of the table: no converged case at P_s = {} bar",
                x * 1e6,
                list(&missing, 1.0 / BAR)
            ));
        }
    }
    if xs.len() < 2 {
        return Err(CfdError::Table {
            message: format!(
                "{name}: {} deflector position(s) have converged cases at every pressure; a table needs 2 (left out: {})",
                xs.len(),
                left_out.join(" | ")
            ),
        });
    }
    let mut grid: Vec<&CaseResult> = Vec::with_capacity(xs.len() * ps.len());
    for &p in &ps {
        for &x in &xs {
            if let Some(r) = node(x, p) {
                grid.push(r);
            }
        }
    }
    let get = |f: fn(&CaseResult) -> f64| grid.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let (i, e) = (Interpolation::MonotoneCubic, Extrapolation::Error);
    let table = JetTable {
        force: Table2::new(
            name,
            [X_COLUMN, P_COLUMN, FORCE_COLUMN],
            xs.clone(),
            ps.clone(),
            get(|r| r.force_n),
            i,
            e,
        )?,
        recovery: Some(Table2::new(
            name,
            [X_COLUMN, P_COLUMN, RECOVERY_COLUMN],
            xs.clone(),
            ps.clone(),
            get(|r| r.recovery_1),
            i,
            e,
        )?),
    };
    let shape = vec![ps.len(), xs.len()];
    let ds = |data: Vec<f64>, units: &str| Dataset {
        data,
        shape: shape.clone(),
        units: units.into(),
        attrs: Default::default(),
    };
    let mut extra = vec![
        (
            "cfd/force_band".to_string(),
            ds(get(|r| r.force_band_n), "N"),
        ),
        (
            "cfd/force_pressure".to_string(),
            ds(get(|r| r.force_pressure_n), "N"),
        ),
        (
            "cfd/force_viscous".to_string(),
            ds(get(|r| r.force_viscous_n), "N"),
        ),
        (
            "cfd/supply_flow".to_string(),
            ds(get(|r| r.supply_flow_m3_s), "m^3/s"),
        ),
        (
            "cfd/receiver_a_flow".to_string(),
            ds(get(|r| r.receiver_a_flow_m3_s), "m^3/s"),
        ),
        (
            "cfd/min_pressure".to_string(),
            ds(get(|r| r.min_pressure_pa), "Pa"),
        ),
        (
            "cfd/force_standard_error".to_string(),
            ds(get(|r| r.force_standard_error_n.unwrap_or(f64::NAN)), "N"),
        ),
        (
            "cfd/cavitation_number".to_string(),
            ds(get(|r| r.cavitation_number_1), "1"),
        ),
        (
            "cfd/cavitating_area_fraction".to_string(),
            ds(
                get(|r| r.cavitating_area_fraction_1.unwrap_or(f64::NAN)),
                "1",
            ),
        ),
        (
            "cfd/y_plus_max".to_string(),
            ds(get(|r| r.y_plus_max.unwrap_or(f64::NAN)), "1"),
        ),
        ("cfd/cells".to_string(), ds(get(|r| r.cells as f64), "1")),
        (
            "cfd/iterations".to_string(),
            ds(get(|r| r.iterations as f64), "1"),
        ),
    ];
    let mut worst: BTreeMap<String, f64> = BTreeMap::new();
    let fields: Vec<String> = axis_names(&grid);
    for f in &fields {
        let v: Vec<f64> = grid
            .iter()
            .map(|r| r.residuals.get(f).copied().unwrap_or(0.0))
            .collect();
        worst.insert(f.clone(), v.iter().copied().fold(0.0, f64::max));
        extra.push((format!("cfd/residual_{f}"), ds(v, "1")));
    }
    let first = grid[0];
    let cells = axis(grid.iter().map(|r| r.cells as f64));
    let band_rel = grid
        .iter()
        .map(|r| r.force_band_n / r.force_n.abs().max(f64::MIN_POSITIVE))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let run_time: f64 = grid.iter().filter_map(|r| r.wall_time_s).sum();
    let cpu_time: f64 = grid.iter().map(|r| r.execution_time_s).sum();
    let mut attrs: Vec<(String, String)> = vec![
        ("source".into(), "phsv cfd sweep: OpenFOAM 2-D section of the deflector-jet first stage (crates/cfd)".into()),
        ("solver".into(), format!("OpenFOAM {} {}", first.openfoam_version, first.solver)),
        ("openfoam_version".into(), first.openfoam_version.clone()),
        ("turbulence".into(), first.turbulence.clone()),
        ("mesh_cells".into(), list(&cells, 1.0)),
        ("residuals_max".into(), worst.iter().map(|(k, v)| format!("{k} {v:.3e}")).collect::<Vec<_>>().join(", ")),
        ("force_sign".into(), "force = -F_x on the deflector walls (restoring, > 0 for x_d > 0, as F_f in Eqs 60-61), pressure + viscous, over the port depth d".into()),
        ("force_window_band_max".into(), format!("{band_rel:.3e} of |force| (max - min over the convergence window)")),
        ("recovery_definition".into(), "flow down receiver a (the +x receiver, looped to b) over the supply flow".into()),
        ("x_d_um".into(), list(&xs, 1e6)),
        ("p_s_bar".into(), list(&ps, 1.0 / BAR)),
        ("cases".into(), format!("{} tabulated, {} run", grid.len(), results.len())),
        ("convergence".into(), format!(
            "{}: {}",
            first.solver,
            if first.solver == "pimpleFoam" {
                format!("time averages over [{:e}, {:e}] s; the averages over the two halves of the window agree to {:e} of the force scale (P_s - P_r) S_w d (force) and to {:e} of the supply flow (flows)", first.window_start, first.window_end, first.monitor_tolerance, if first.flow_tolerance > 0.0 { first.flow_tolerance } else { first.monitor_tolerance })
            } else {
                format!("residuals below the residual tolerance and force and flows steady to {:e} over the last iterations", first.monitor_tolerance)
            }
        )),
        ("run_time_s".into(), format!("{run_time:.0} wall, {cpu_time:.0} CPU (OpenFOAM ExecutionTime), summed over the tabulated cases")),
        ("left_out".into(), if left_out.is_empty() { "none".into() } else { left_out.join(" | ") }),
        ("cavitating".into(), cavitating(&grid)),
    ];
    for s in study {
        attrs.push((
            format!("mesh_study_{}", s.quantity),
            format!(
                "values {:?} on cell sizes {:?} m: observed order {:.3}, extrapolated {:.6e}, GCI_fine {:.3e}, GCI_medium {:.3e}{}",
                s.values,
                s.cell_size_m,
                s.order,
                s.extrapolated,
                s.gci_fine,
                s.gci_medium,
                if s.monotone { "" } else { " (oscillatory)" }
            ),
        ));
    }
    attrs.extend(describe.iter().cloned());
    Ok(CfdTable {
        table,
        attrs,
        extra,
        left_out,
    })
}

fn axis_names(grid: &[&CaseResult]) -> Vec<String> {
    let mut v: Vec<String> = grid
        .iter()
        .flat_map(|r| r.residuals.keys().cloned())
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Flow-force stiffness of a table: at each pressure, the least-squares slope through
/// the origin `K = sum(x F) / sum(x^2)` over the nodes with `|x_d| <= max_x` (Eq 61),
/// and `K / P_s` in N/m per bar (Eq 62's 10.5). Returns (P_s Pa, K N/m, K/P_s N/m/bar).
pub fn stiffness(force: &Table2, max_x: f64) -> Result<Vec<(f64, f64, f64)>, CfdError> {
    force
        .p
        .iter()
        .enumerate()
        .map(|(ip, &ps)| {
            let (mut sxf, mut sxx) = (0.0, 0.0);
            for (ix, &x) in force.x.iter().enumerate() {
                if x.abs() <= max_x {
                    sxf += x * force.node(ix, ip);
                    sxx += x * x;
                }
            }
            if sxx <= 0.0 {
                return Err(no_fit_points(force, max_x));
            }
            let k = sxf / sxx;
            Ok((ps, k, k / (ps / BAR)))
        })
        .collect()
}

fn no_fit_points(force: &Table2, max_x: f64) -> CfdError {
    CfdError::Table {
        message: format!(
            "{}: no node with 0 < |x_d| <= {max_x:e} m to fit K_ff through (x_d nodes: {})",
            force.name,
            list(&force.x, 1.0)
        ),
    }
}

/// One `c` in `F = c P_s x_d` for the whole table (least squares over the nodes with
/// `|x_d| <= max_x`), N/m per bar.
pub fn stiffness_per_bar(force: &Table2, max_x: f64) -> Result<f64, CfdError> {
    let (mut s1, mut s2) = (0.0, 0.0);
    for (ip, &ps) in force.p.iter().enumerate() {
        for (ix, &x) in force.x.iter().enumerate() {
            if x.abs() <= max_x {
                let a = x * ps / BAR;
                s1 += a * force.node(ix, ip);
                s2 += a * a;
            }
        }
    }
    if s2 <= 0.0 {
        return Err(no_fit_points(force, max_x));
    }
    Ok(s1 / s2)
}

/// The table of a sweep's results: mirrored to `x_d < 0` when asked ([`mirror`]), with
/// the provenance of the runs and, when given, the mesh study's error estimate.
pub fn from_results(
    name: &str,
    results: &[CaseResult],
    mirrored: bool,
    study: Option<&MeshStudy>,
) -> Result<CfdTable, CfdError> {
    let mut describe = vec![(
        "boundary_conditions".to_string(),
        "nozzle inlet: total pressure P_s; return boundaries of both gaps: static pressure P_r; walls no-slip (k-omega SST wall functions); 2-D (empty front and back), extruded by the port depth d".to_string(),
    )];
    if let Some(r) = results.first() {
        describe.push((
            "reynolds".into(),
            format!(
                "jet Re = U J_w rho / mu = {:.0} at {:.0} bar",
                r.reynolds_1,
                r.p_s_pa / BAR
            ),
        ));
    }
    if let Some(s) = study {
        describe.push((
            "mesh_study_cells".into(),
            format!("{:?} cells at refinement {:?}", s.cells, s.refinements),
        ));
    }
    let (all, added) = if mirrored {
        mirror(results)
    } else {
        (results.to_vec(), Vec::new())
    };
    describe.push((
        "mirrored_x_d_um".into(),
        if added.is_empty() {
            "none (every node computed)".into()
        } else {
            format!(
                "{} (from the cases at +x_d by the section's mirror symmetry)",
                list(&added, 1e6)
            )
        },
    ));
    let studies: Vec<Richardson> = study
        .iter()
        .flat_map(|s| [s.force.clone(), s.recovery.clone()])
        .collect();
    build(name, &all, &studies, &describe)
}

/// The nodes whose single-phase solution falls below the vapour pressure somewhere (their
/// force is that of a flow that would cavitate), with the area fraction and the
/// cavitation number; `none`, or `not recorded` for cases written before the check.
fn cavitating(grid: &[&CaseResult]) -> String {
    let mut v = Vec::new();
    let mut unknown = 0;
    for r in grid {
        match r.cavitating_area_fraction_1 {
            Some(f) if f > 0.0 => v.push(format!(
                "x_d {:.1} um, P_s {:.0} bar: {:.3} % of the area below the vapour pressure (sigma {:.3})",
                r.x_d_m * 1e6,
                r.p_s_pa / BAR,
                100.0 * f,
                r.cavitation_number_1
            )),
            Some(_) => {}
            None => unknown += 1,
        }
    }
    match (v.is_empty(), unknown) {
        (true, 0) => "none".into(),
        (true, _) => "not recorded (cases made before the cavitation check)".into(),
        (false, 0) => v.join(" | "),
        (false, n) => format!("{} | {n} cases not recorded", v.join(" | ")),
    }
}
