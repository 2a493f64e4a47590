//! The result of one case: force and flows from the function objects, averaged over a
//! window, with the convergence assessment.
//!
//! * **Steady** (`simpleFoam`): the window is the last `solver.window_iterations`
//!   iterations. Converged when the solver ended normally, every field's initial
//!   residual at the last iteration is below `solver.residual_tolerance`, and the band
//!   (max − min) of the force over the window is below `solver.monitor_tolerance` times
//!   the force scale `(P_s − P_r) S_w d`, and that of each flow below the same fraction
//!   of the supply flow.
//! * **Transient** (`pimpleFoam`): the window is the last `solver.average_fraction` of
//!   the simulated time; values are time averages (each sample weighted by its time
//!   step) with their standard deviation as the fluctuation; converged when the solver
//!   ended normally and the averages over the two halves of the window differ by less
//!   than the same tolerances (statistically stationary).
//!
//! The tabulated force is the **restoring** force `F = −F_x` on the deflector (pressure
//! plus viscous, over the port depth `d`): positive for `x_d > 0`, as `F_f` in Eqs 60–61.
//! The flow recovery is the loop flow (down receiver `a`) over the supply flow.

use crate::CfdError;
use crate::case::CaseSpec;
use crate::diagnostics::{batch_means_error, cavitating_fraction, deflector_y_plus};
use crate::parse::{Series, function_object_file, parse_check_mesh, parse_solver_log, read_series};
use crate::settings::Mode;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A case's result (stored as `phsv-result.json`; SI units in the keys).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The case's fingerprint (its files).
    pub fingerprint: String,
    /// Deflector displacement, m.
    pub x_d_m: f64,
    /// Supply pressure, Pa.
    pub p_s_pa: f64,
    /// Return pressure, Pa.
    pub p_r_pa: f64,
    /// Whether the case converged (only converged cases are tabulated).
    pub converged: bool,
    /// Why it did not (empty when converged).
    pub not_converged_because: Vec<String>,
    /// The tolerance the force was judged with (`solver.monitor_tolerance`).
    #[serde(default)]
    pub monitor_tolerance: f64,
    /// The tolerance the flows were judged with (the same unless re-judged by
    /// `phsv cfd collect --flow-tolerance`).
    #[serde(default)]
    pub flow_tolerance: f64,
    /// The residual tolerance a steady case was judged with (`solver.residual_tolerance`
    /// unless re-judged with `--residual-tolerance`).
    #[serde(default)]
    pub residual_tolerance: f64,
    /// Restoring flow force on the deflector `−F_x`, N (window mean).
    pub force_n: f64,
    /// Pressure part of `−F_x`, N.
    pub force_pressure_n: f64,
    /// Viscous part of `−F_x`, N.
    pub force_viscous_n: f64,
    /// Force along the jet axis on the deflector, N (`F_y`).
    pub force_axial_n: f64,
    /// Band (max − min) of the force over the window, N.
    pub force_band_n: f64,
    /// Standard deviation of the force over the window, N.
    pub force_std_n: f64,
    /// Supply flow, m^3/s (for the port depth).
    pub supply_flow_m3_s: f64,
    /// Flow out through the return boundaries, m^3/s.
    pub return_flow_m3_s: f64,
    /// Flow down receiver `a` (into the loop), m^3/s.
    pub receiver_a_flow_m3_s: f64,
    /// Flow down receiver `b`, m^3/s (`−` the loop flow when the loop conserves it).
    pub receiver_b_flow_m3_s: f64,
    /// Flow recovery: receiver `a` flow over supply flow.
    pub recovery_1: f64,
    /// Largest band of the flows over the window relative to the supply flow.
    pub flow_band_1: f64,
    /// Lowest absolute pressure `P_r + rho p` in the domain over the window, Pa (below
    /// the vapour pressure the fluid would cavitate; not modelled).
    pub min_pressure_pa: f64,
    /// Standard error of the mean force, N: batch means over the window (transient), or
    /// half the force band over the window (steady: the iterative error). `None`: too
    /// few samples for batch means.
    #[serde(default)]
    pub force_standard_error_n: Option<f64>,
    /// Standard error of the flow recovery (batch means of the loop flow over the mean
    /// supply flow; steady: half the band).
    #[serde(default)]
    pub recovery_standard_error_1: Option<f64>,
    /// Transit time of the slowest path, s: the larger of loop volume over loop flow and
    /// chamber volume over return flow (the loop is left out when its flow is below
    /// 0.1 % of the supply: at null it carries none). Transient cases only.
    #[serde(default)]
    pub slowest_transit_s: Option<f64>,
    /// Averaging window over the slowest transit.
    #[serde(default)]
    pub window_transits: Option<f64>,
    /// Cavitation number `(P_r - p_v) / (P_s - P_r)` with `p_v` = `vapour_pressure_pa`.
    #[serde(default)]
    pub cavitation_number_1: f64,
    /// Fraction of the section's area below the vapour pressure (window-mean pressure
    /// of a transient case, last pressure of a steady one); `None`: fields not written.
    #[serde(default)]
    pub cavitating_area_fraction_1: Option<f64>,
    /// Largest y+ of the first cells on the deflector at the last written time.
    #[serde(default)]
    pub y_plus_max: Option<f64>,
    /// Area-weighted mean y+ on the deflector.
    #[serde(default)]
    pub y_plus_mean: Option<f64>,
    /// Initial residual of each field at the last iteration.
    pub residuals: BTreeMap<String, f64>,
    /// Iterations (steady) or time steps (transient) run.
    pub iterations: usize,
    /// Start of the averaging window (iteration or s).
    pub window_start: f64,
    /// End of the averaging window (iteration or s).
    pub window_end: f64,
    /// Mesh cells.
    pub cells: usize,
    /// checkMesh reported no failed check.
    pub mesh_ok: bool,
    /// Largest non-orthogonality, degrees.
    pub max_non_orthogonality_deg: f64,
    /// Largest skewness.
    pub max_skewness: f64,
    /// Solver application.
    pub solver: String,
    /// OpenFOAM version.
    pub openfoam_version: String,
    /// Turbulence model.
    pub turbulence: String,
    /// Jet Reynolds number `U J_w rho / mu`.
    pub reynolds_1: f64,
    /// Solver execution time, s (CPU time OpenFOAM reports; the SIMPLE start and the
    /// PIMPLE run together for a transient case).
    pub execution_time_s: f64,
    /// Wall time of all steps, s (unknown for a case run elsewhere and collected).
    pub wall_time_s: Option<f64>,
}

/// Fewest force samples in a transient case's averaging window.
const MIN_WINDOW_SAMPLES: usize = 10;
/// Largest plausible force, in multiples of the section's force scale (the supply
/// pressure over the jet's area): a deflector cannot feel many times the jet's thrust.
const MAX_FORCE_OVER_SCALE: f64 = 10.0;

/// Mean, band and standard deviation of `v` over `t` in `[t0, t1]`; samples weighted
/// by their time step (uniform for iterations).
fn window_stats(t: &[f64], v: &[f64], t0: f64) -> (f64, f64, f64) {
    let mut sw = 0.0;
    let mut s = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut prev = None;
    let mut pts = Vec::new();
    for (&ti, &vi) in t.iter().zip(v) {
        if ti >= t0 {
            let w = prev.map_or(1.0, |p: f64| (ti - p).max(0.0));
            let w = if w > 0.0 { w } else { 1.0 };
            sw += w;
            s += w * vi;
            lo = lo.min(vi);
            hi = hi.max(vi);
            pts.push((w, vi));
        }
        prev = Some(ti);
    }
    if sw <= 0.0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mean = s / sw;
    let var = pts.iter().map(|(w, x)| w * (x - mean).powi(2)).sum::<f64>() / sw;
    (mean, hi - lo, var.sqrt())
}

/// Mean of `v` over `t` in `[a, b)`.
fn mean_between(t: &[f64], v: &[f64], a: f64, b: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for (&ti, &vi) in t.iter().zip(v) {
        if ti >= a && ti < b {
            s += vi;
            n += 1.0;
        }
    }
    s / n
}

struct Monitor {
    t: Vec<f64>,
    v: Vec<f64>,
}

fn monitor(s: &Series, col: &str, file: &Path, sign: f64) -> Result<Monitor, CfdError> {
    Ok(Monitor {
        t: s.time(),
        v: s.column(col, file)?.into_iter().map(|x| sign * x).collect(),
    })
}

fn flow(case: &Path, name: &str, sign: f64) -> Result<Monitor, CfdError> {
    let f = function_object_file(case, name, "surfaceFieldValue.dat")?;
    monitor(&read_series(&f)?, "sum(phi)", &f, sign)
}

/// Parse and assess a finished run in `case`.
pub fn assess_case(
    case: &Path,
    spec: &CaseSpec,
    fingerprint: &str,
    wall_time_s: Option<f64>,
) -> Result<CaseResult, CfdError> {
    assess_with(case, spec, fingerprint, wall_time_s, None)
}

/// [`assess_case`] with the flows judged at `flow_tolerance` (a fraction of the supply
/// flow) instead of `solver.monitor_tolerance`: the flows set only the flow recovery,
/// and the loop flow, behind the inertia of the loop channel, settles more slowly than
/// the force.
pub fn assess_with(
    case: &Path,
    spec: &CaseSpec,
    fingerprint: &str,
    wall_time_s: Option<f64>,
    flow_tolerance: Option<f64>,
) -> Result<CaseResult, CfdError> {
    let s = &spec.settings.solver;
    let flow_tol = flow_tolerance.unwrap_or(s.monitor_tolerance);
    let app = spec.application();
    let log_path = case.join(format!("log.{app}"));
    let out = case.join(spec.result_dir());
    let log_text = std::fs::read_to_string(&log_path).map_err(|e| CfdError::file(&log_path, e))?;
    let log = parse_solver_log(&log_text, &log_path)?;
    // The CPU time of the steady start, for a transient case.
    let start_cpu = if spec.is_transient() {
        let p = case.join("log.simpleFoam");
        let t = std::fs::read_to_string(&p).map_err(|e| CfdError::file(&p, e))?;
        parse_solver_log(&t, &p)?.execution_time_s
    } else {
        0.0
    };
    let cm_path = case.join("log.checkMesh");
    let cm_text = std::fs::read_to_string(&cm_path).map_err(|e| CfdError::file(&cm_path, e))?;
    let mesh = parse_check_mesh(&cm_text, &cm_path)?;

    let ff = function_object_file(&out, "deflectorForce", "force.dat")?;
    let forces = read_series(&ff)?;
    let fx = monitor(&forces, "total_x", &ff, -1.0)?;
    let fxp = monitor(&forces, "pressure_x", &ff, -1.0)?;
    let fxv = monitor(&forces, "viscous_x", &ff, -1.0)?;
    let fy = monitor(&forces, "total_y", &ff, 1.0)?;
    // Inlet flux is negative (into the domain); receiver zones are oriented along -y.
    let supply = flow(&out, "flowInlet", -1.0)?;
    let ret = flow(&out, "flowReturn", 1.0)?;
    let qa = flow(&out, "flowReceiverA", 1.0)?;
    let qb = flow(&out, "flowReceiverB", 1.0)?;
    let pf = function_object_file(&out, "pressureRange", "fieldMinMax.dat")?;
    let pmin = monitor(&read_series(&pf)?, "min(p)", &pf, 1.0)?;

    let Some(&t_end) = fx.t.last() else {
        return Err(CfdError::Parse {
            file: ff,
            line: 0,
            message: "no force was written (the solver stopped before its first iteration)".into(),
        });
    };
    let t0 = match s.mode {
        Mode::Steady => (t_end - f64::from(s.window_iterations) + 1.0).max(1.0),
        Mode::Transient => t_end * (1.0 - s.average_fraction),
    };
    let st = |m: &Monitor| window_stats(&m.t, &m.v, t0);
    let (force, fband, fstd) = st(&fx);
    let (q_s, _, _) = st(&supply);
    let sec = spec.section()?;
    let scale_f = sec.force_scale(spec.p_s_pa, spec.p_r_pa);
    let mut reasons = Vec::new();
    if !log.ended {
        reasons.push(format!("{app} did not end normally (no `End` in its log)"));
    }
    if !mesh.ok {
        reasons.push(format!(
            "checkMesh: {} failed mesh checks",
            mesh.failed.max(1)
        ));
    }
    let flows = [&supply, &ret, &qa, &qb];
    // The records themselves: time strictly increasing, the whole window run, and a
    // force the section's pressures can produce (a one-row force.dat, a constant 1e5 N
    // or a reversed time were judged converged and tabulated).
    for (name, m) in [
        ("force", &fx),
        ("supply flow", &supply),
        ("return flow", &ret),
        ("receiver A flow", &qa),
        ("receiver B flow", &qb),
    ] {
        if let Some(k) = (1..m.t.len())
            .find(|&k| m.t[k].partial_cmp(&m.t[k - 1]) != Some(std::cmp::Ordering::Greater))
        {
            reasons.push(format!(
                "the {name} record's time is not increasing at row {} ({} after {})",
                k + 1,
                m.t[k],
                m.t[k - 1]
            ));
        }
    }
    let in_window = fx.t.iter().filter(|&&t| t >= t0).count();
    let needed = match s.mode {
        Mode::Steady => s.window_iterations as usize,
        Mode::Transient => MIN_WINDOW_SAMPLES,
    };
    let whole = match s.mode {
        Mode::Steady => t_end >= f64::from(s.window_iterations),
        Mode::Transient => fx.t.first().is_some_and(|&t| t <= t0),
    };
    if in_window < needed || !whole {
        reasons.push(format!(
            "the force record holds {in_window} samples in its averaging window from {t0:e} to {t_end:e}, of the {needed} a whole window has: the run stopped early or its record was cut"
        ));
    }
    if !(force.is_finite() && force.abs() <= MAX_FORCE_OVER_SCALE * scale_f) {
        reasons.push(format!(
            "the mean force {force:.3e} N is beyond {MAX_FORCE_OVER_SCALE} times the section's force scale {scale_f:.3e} N: no jet of these pressures gives it"
        ));
    }
    if !(q_s.is_finite() && q_s > 0.0) {
        reasons.push(format!(
            "the supply flow {q_s:.3e} m^3/s is not a flow into the case"
        ));
    }
    let mut flow_band: f64 = 0.0;
    match s.mode {
        Mode::Steady => {
            for (k, r) in log.final_residuals() {
                if r > s.residual_tolerance {
                    reasons.push(format!(
                        "initial residual of {k} is {r:.3e} at the last iteration, above {:.1e}",
                        s.residual_tolerance
                    ));
                }
            }
            for m in flows {
                flow_band = flow_band.max(st(m).1 / q_s.abs());
            }
            if fband > s.monitor_tolerance * scale_f {
                reasons.push(format!(
                    "force varies by {fband:.3e} N over the last {} iterations, above {:.1e} of the force scale {scale_f:.3e} N",
                    s.window_iterations, s.monitor_tolerance
                ));
            }
            if s.force_tolerance > 0.0 && fband > s.force_tolerance * force.abs() {
                reasons.push(format!(
                    "force varies by {fband:.3e} N over the last {} iterations, above {:.1e} of the force {force:.3e} N itself",
                    s.window_iterations, s.force_tolerance
                ));
            }
        }
        Mode::Transient => {
            let mid = 0.5 * (t0 + t_end);
            let drift = |m: &Monitor| {
                (mean_between(&m.t, &m.v, t0, mid) - mean_between(&m.t, &m.v, mid, t_end + 1.0))
                    .abs()
            };
            for m in flows {
                flow_band = flow_band.max(drift(m) / q_s.abs());
            }
            let d = drift(&fx);
            if d > s.monitor_tolerance * scale_f {
                reasons.push(format!(
                    "force averages over the two halves of the window differ by {d:.3e} N, above {:.1e} of the force scale {scale_f:.3e} N",
                    s.monitor_tolerance
                ));
            }
            if s.force_tolerance > 0.0 && d > s.force_tolerance * force.abs() {
                reasons.push(format!(
                    "force averages over the two halves of the window differ by {d:.3e} N, above {:.1e} of the force {force:.3e} N itself",
                    s.force_tolerance
                ));
            }
        }
    }
    if flow_band > flow_tol {
        reasons.push(format!(
            "flows vary by {flow_band:.3e} of the supply flow over the window, above {flow_tol:.1e}"
        ));
    }
    let (qa_m, qa_band, _) = st(&qa);
    let q_r = st(&ret).0;
    let (force_se, recovery_se, transit) = match s.mode {
        Mode::Steady => (Some(fband / 2.0), Some(qa_band / 2.0 / q_s), None),
        Mode::Transient => {
            let loop_t = (qa_m.abs() > 1e-3 * q_s).then(|| sec.loop_volume() / qa_m.abs());
            let chamber_t = (q_r > 0.0).then(|| sec.chamber_volume() / q_r);
            (
                batch_means_error(&fx.t, &fx.v, t0),
                batch_means_error(&qa.t, &qa.v, t0).map(|e| e / q_s),
                loop_t.into_iter().chain(chamber_t).reduce(f64::max),
            )
        }
    };
    let window_transits = transit.map(|tr| (t_end - t0) / tr);
    if s.mode == Mode::Transient && s.min_window_transits > 0.0 {
        match window_transits {
            Some(n) if n >= s.min_window_transits => {}
            Some(n) => reasons.push(format!(
                "the averaging window spans {n:.2} transits of the slowest path ({:.3e} s), fewer than solver.min_window_transits = {}",
                transit.unwrap_or(f64::NAN),
                s.min_window_transits
            )),
            None => reasons.push(
                "no transit time of the slowest path (no mean flow through the loop or the returns)".into(),
            ),
        }
    }
    let p_v = spec.settings.vapour_pressure_pa;
    let cavitating = cavitating_fraction(&out, spec.p_r_pa, spec.density_kg_m3, p_v)?;
    let y_plus = deflector_y_plus(&out)?;
    let pmin_window = pmin
        .t
        .iter()
        .zip(&pmin.v)
        .filter(|(t, _)| **t >= t0)
        .map(|(_, v)| *v)
        .fold(f64::INFINITY, f64::min);
    Ok(CaseResult {
        fingerprint: fingerprint.into(),
        x_d_m: spec.x_d_m,
        p_s_pa: spec.p_s_pa,
        p_r_pa: spec.p_r_pa,
        converged: reasons.is_empty(),
        not_converged_because: reasons,
        monitor_tolerance: s.monitor_tolerance,
        residual_tolerance: s.residual_tolerance,
        flow_tolerance: flow_tol,
        force_n: force,
        force_pressure_n: st(&fxp).0,
        force_viscous_n: st(&fxv).0,
        force_axial_n: st(&fy).0,
        force_band_n: fband,
        force_std_n: fstd,
        supply_flow_m3_s: q_s,
        return_flow_m3_s: q_r,
        receiver_a_flow_m3_s: qa_m,
        receiver_b_flow_m3_s: st(&qb).0,
        recovery_1: qa_m / q_s,
        flow_band_1: flow_band,
        min_pressure_pa: spec.p_r_pa + spec.density_kg_m3 * pmin_window,
        force_standard_error_n: force_se,
        recovery_standard_error_1: recovery_se,
        slowest_transit_s: transit,
        window_transits,
        cavitation_number_1: (spec.p_r_pa - p_v) / (spec.p_s_pa - spec.p_r_pa),
        cavitating_area_fraction_1: cavitating,
        y_plus_max: y_plus.map(|y| y.0),
        y_plus_mean: y_plus.map(|y| y.1),
        residuals: log.final_residuals(),
        iterations: log.iterations,
        window_start: t0,
        window_end: t_end,
        cells: mesh.cells,
        mesh_ok: mesh.ok,
        max_non_orthogonality_deg: mesh.max_non_orthogonality_deg,
        max_skewness: mesh.max_skewness,
        solver: app.into(),
        openfoam_version: log.version,
        turbulence: match spec.settings.turbulence {
            crate::settings::Turbulence::KOmegaSst => "kOmegaSST (RAS)".into(),
            crate::settings::Turbulence::Laminar => "laminar".into(),
        },
        reynolds_1: spec.reynolds(),
        execution_time_s: log.execution_time_s + start_cpu,
        wall_time_s,
    })
}
