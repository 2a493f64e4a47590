//! The valve: stiffness constants, simulation, step and frequency responses, the linear
//! model. Each function builds the model as the CLI does
//! (`ValveModel::from_params(p, ".")`) and releases the GIL while it computes.

use crate::convert::{self, array1, array2};
use crate::errors::{Error, Result, value};
use crate::params;
use numpy::{Complex64, IntoPyArray};
use phsv_beam::compare::StiffnessComparison;
use phsv_params::{BAR, ValveParams};
use phsv_valve::linear::{self as lin, StateSpace};
use phsv_valve::response::bode::MAX_POINTS as MAX_BODE_POINTS;
use phsv_valve::response::step::MAX_STEP_DURATION;
use phsv_valve::response::{self, Method};
use phsv_valve::{Input, NSTATES, SimOptions, ValveModel};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

/// Names of the nonlinear model's states, in order (`phsv_valve::idx`), with units.
pub const STATES: [(&str, &str); NSTATES] = [
    ("x_d", "m"),
    ("v_d", "m/s"),
    ("x_s", "m"),
    ("v_s", "m/s"),
    ("p_pa", "Pa"),
    ("p_pb", "Pa"),
    ("n", "m"),
];

fn model(p: &ValveParams) -> Result<ValveModel> {
    Ok(ValveModel::from_params(p, Path::new("."))?)
}

/// The Table 3-2 comparison: the analytic compliances and stiffness constants
/// (Eqs 32-45, 49-59), the finite-element cross-check with its mesh study (section 3.3)
/// and the thesis's FEA column. Same keys and numbers as ``phsv stiffness --json``
/// (k1, n1 in m/V; k2, k3, n2, n3 in m/N; k4, n4 in N/V; k5, k6, n5, n6 in N/m).
#[pyfunction]
#[pyo3(signature = (p = None))]
pub fn stiffness<'py>(py: Python<'py>, p: Option<&Bound<'py, PyAny>>) -> Result<Bound<'py, PyAny>> {
    let p = params::extract(p)?;
    let s = py.detach(|| StiffnessComparison::of(&p))?;
    convert::json(py, &phsv_report::json::stiffness(&s))
}

struct SimArgs {
    input: Input,
    opts: SimOptions,
}

fn sim_args(
    t: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
    t_out: Option<&Bound<'_, PyAny>>,
    initial: Option<&Bound<'_, PyAny>>,
    max_steps: usize,
) -> Result<SimArgs> {
    let t = convert::vector(t, "t")?;
    let v = convert::vector(v, "v")?;
    if t.len() != v.len() || t.len() < 2 {
        return Err(value(format!(
            "`t` and `v` must have the same length, at least 2 (got {} and {})",
            t.len(),
            v.len()
        )));
    }
    let input = Input::Samples { t, v };
    input.validate()?;
    let Input::Samples { t, .. } = &input else {
        return Err(value("internal: samples expected"));
    };
    let t_out = match t_out {
        Some(o) if !o.is_none() => convert::vector(o, "t_out")?,
        _ => t.clone(),
    };
    let t_end = t_out.last().copied().unwrap_or(0.0);
    if let Some(k) = t_out.iter().position(|x| !x.is_finite() || *x < 0.0) {
        return Err(value(format!(
            "`t_out`[{k}] = {} s: output times must be finite and >= 0",
            t_out[k]
        )));
    }
    if t_end <= 0.0 {
        return Err(value(format!(
            "the last output time {t_end} s must be > 0 (the simulation runs from 0 to it)"
        )));
    }
    let initial = match initial {
        Some(o) if !o.is_none() => {
            let x = convert::vector(o, "initial")?;
            let arr: [f64; NSTATES] = x.as_slice().try_into().map_err(|_| {
                value(format!(
                    "`initial` must hold the {NSTATES} states [x_d, v_d, x_s, v_s, p_pa, p_pb, n], got {}",
                    x.len()
                ))
            })?;
            Some(arr)
        }
        _ => None,
    };
    if max_steps == 0 {
        return Err(value("`max_steps` = 0: must be >= 1"));
    }
    Ok(SimArgs {
        input,
        opts: SimOptions {
            t_end,
            t_out,
            initial,
            max_steps,
        },
    })
}

/// Simulate the nonlinear valve (section 3.4, Eqs 60-77) under the demand voltage
/// samples ``v`` [V] at times ``t`` [s] (joined linearly, held after the last; the
/// amplifier delay of section 3.5 is applied, so the model sees ``v(t - tau)``).
///
/// Returns a dict of float64 arrays sampled at ``t_out`` (default ``t``), from 0 to the
/// last output time: ``t`` [s], ``v`` (the delayed demand the model sees) [V], and the
/// states ``x_d`` [m], ``v_d`` [m/s], ``x_s`` [m] (spool axis), ``v_s`` [m/s],
/// ``p_pa``, ``p_pb`` [Pa] and the Bouc-Wen state ``n`` [m] (Eq 64); ``solver`` holds the
/// integrator statistics. ``initial`` is the state at t = 0 (default: the null
/// operating point).
#[pyfunction]
#[pyo3(signature = (p, t, v, *, t_out = None, initial = None, max_steps = 2_000_000))]
pub fn simulate<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    t: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    t_out: Option<&Bound<'py, PyAny>>,
    initial: Option<&Bound<'py, PyAny>>,
    max_steps: usize,
) -> Result<Bound<'py, PyDict>> {
    Ok(simulate_impl(py, p, t, v, t_out, initial, max_steps)?.0)
}

/// ``simulate`` and the seconds its Rust part took in the same call — building the
/// model and integrating, without any conversion to or from Python: ``(dict, seconds)``.
/// For the overhead benchmark (``python/benchmarks/bench_simulate.py``).
#[pyfunction]
#[pyo3(signature = (p, t, v, *, t_out = None, initial = None, max_steps = 2_000_000))]
pub fn simulate_timed<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    t: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    t_out: Option<&Bound<'py, PyAny>>,
    initial: Option<&Bound<'py, PyAny>>,
    max_steps: usize,
) -> Result<(Bound<'py, PyDict>, f64)> {
    simulate_impl(py, p, t, v, t_out, initial, max_steps)
}

fn simulate_impl<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    t: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    t_out: Option<&Bound<'py, PyAny>>,
    initial: Option<&Bound<'py, PyAny>>,
    max_steps: usize,
) -> Result<(Bound<'py, PyDict>, f64)> {
    let p = params::extract(p)?;
    let a = sim_args(t, v, t_out, initial, max_steps)?;
    let (tr, seconds) = py.detach(|| -> Result<_> {
        let start = std::time::Instant::now();
        let m = model(&p)?;
        let tr = phsv_valve::simulate(&m, &a.input, &a.opts)?;
        Ok((tr, start.elapsed().as_secs_f64()))
    })?;
    let d = PyDict::new(py);
    let n = tr.t.len();
    let mut cols: Vec<Vec<f64>> = (0..NSTATES).map(|_| Vec::with_capacity(n)).collect();
    for s in &tr.states {
        for (c, x) in cols.iter_mut().zip(s) {
            c.push(*x);
        }
    }
    d.set_item("t", array1(py, tr.t))?;
    d.set_item("v", array1(py, tr.input))?;
    for ((name, _), c) in STATES.iter().zip(cols) {
        d.set_item(*name, array1(py, c))?;
    }
    d.set_item("solver", convert::serde(py, &tr.stats)?)?;
    Ok((d, seconds))
}

/// The step response of the nonlinear model (Fig 3.20): a step of ``amplitude`` volts
/// (through a 0.1 ms raised-cosine ramp) simulated for ``duration`` seconds, recorded at
/// 20 kHz. Same numbers as ``phsv step --json``.
///
/// Returns ``t`` [s], ``x_s`` and ``x_d`` [m] arrays and the scalars ``steady_state``
/// (mean of the last 5 %) [m], ``time_constant`` (to 63.2 % after the amplifier delay)
/// [s], ``overshoot_percent``, ``delay`` [s], ``rise`` [s] and ``amplitude`` [V].
/// ``rise`` is the demand's raised-cosine ramp (default 0.1 ms, the amplifier's slew, as
/// ``phsv step --rise``; 0 is a true step).
#[pyfunction]
#[pyo3(signature = (p = None, amplitude = 30.0, duration = 0.05, rise = response::STEP_RISE))]
pub fn step<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    amplitude: f64,
    duration: f64,
    rise: f64,
) -> Result<Bound<'py, PyDict>> {
    let p = params::extract(p)?;
    if !(duration.is_finite() && duration > 0.0 && duration <= MAX_STEP_DURATION) {
        return Err(value(format!(
            "duration = {duration} s: must be > 0 and at most {MAX_STEP_DURATION} s"
        )));
    }
    let s = py.detach(|| -> Result<_> {
        Ok(response::step_with_rise(
            &model(&p)?,
            amplitude,
            duration,
            rise,
        )?)
    })?;
    let d = PyDict::new(py);
    d.set_item("amplitude", s.amplitude)?;
    d.set_item("steady_state", s.steady_state)?;
    d.set_item("rise", s.rise)?;
    d.set_item("time_constant", s.time_constant)?;
    d.set_item("overshoot_percent", s.overshoot_percent)?;
    d.set_item("delay", s.delay)?;
    d.set_item("t", array1(py, s.t))?;
    d.set_item("x_s", array1(py, s.x_s))?;
    d.set_item("x_d", array1(py, s.x_d))?;
    Ok(d)
}

/// The frequency response of the nonlinear model at the parameter set's supply pressure
/// (Fig 3.18): a stepped sine over ``points`` frequencies log-spaced from 1 Hz to 1 kHz
/// (at least 8) with the -3 dB and -90 degree crossings refined to 0.01 Hz by further
/// simulations, or a chirp with Welch-averaged spectra (``method="chirp"``). The -3 dB
/// bandwidth is relative to the 1 Hz gain; the phase includes the amplifier delay.
/// Same numbers as ``phsv bode --json`` for the same parameters.
///
/// Returns ``frequency_hz``, ``magnitude`` (spool displacement per volt) [m/V] and
/// ``phase_deg`` (unwrapped) arrays and the scalars ``bandwidth_3db_hz``,
/// ``phase_90_hz`` (with the delay), ``phase_90_without_delay_hz`` (the valve's own lag;
/// ``None`` beyond the sweep), ``low_frequency_gain`` [m/V], ``supply_pressure`` [Pa],
/// ``amplitude`` [V] and ``method``.
#[pyfunction]
#[pyo3(signature = (p = None, amplitude = 30.0, points = 30, method = "stepped"))]
pub fn bode<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    amplitude: f64,
    points: usize,
    method: &str,
) -> Result<Bound<'py, PyDict>> {
    let p = params::extract(p)?;
    let method: Method = method.parse().map_err(Error::Value)?;
    if points > MAX_BODE_POINTS {
        return Err(value(format!(
            "points = {points}: at most {MAX_BODE_POINTS} frequencies"
        )));
    }
    let c = py.detach(|| -> Result<_> {
        let m = model(&p)?;
        // As `phsv bode`: the model at the parameter set's pressure given in bar.
        let q = phsv_report::study::at_pressure(&m, p.operating.supply_pressure / BAR)?;
        Ok(response::bode_curve(&q, amplitude, method, points, &|| {})?)
    })?;
    let d = PyDict::new(py);
    d.set_item(
        "frequency_hz",
        array1(py, c.points.iter().map(|x| x.frequency_hz).collect()),
    )?;
    d.set_item(
        "magnitude",
        array1(py, c.points.iter().map(|x| x.magnitude).collect()),
    )?;
    d.set_item(
        "phase_deg",
        array1(py, c.points.iter().map(|x| x.phase_deg).collect()),
    )?;
    d.set_item("bandwidth_3db_hz", c.bandwidth.bandwidth_3db_hz)?;
    d.set_item("phase_90_hz", c.bandwidth.phase_90_hz)?;
    d.set_item(
        "phase_90_without_delay_hz",
        c.bandwidth.phase_90_without_delay_hz,
    )?;
    d.set_item("low_frequency_gain", c.bandwidth.low_frequency_gain)?;
    d.set_item("supply_pressure", c.supply_pressure)?;
    d.set_item("amplitude", amplitude)?;
    d.set_item("method", method.to_string())?;
    Ok(d)
}

fn complex<'py>(py: Python<'py>, z: &[(f64, f64)]) -> Bound<'py, PyAny> {
    z.iter()
        .map(|&(re, im)| Complex64::new(re, im))
        .collect::<Vec<_>>()
        .into_pyarray(py)
        .into_any()
}

fn matrices<'py>(py: Python<'py>, ss: &StateSpace, d: &Bound<'py, PyDict>) -> Result<()> {
    let n = ss.a.nrows();
    let a: Vec<f64> = (0..n)
        .flat_map(|r| (0..n).map(move |c| (r, c)))
        .map(|rc| ss.a[rc])
        .collect();
    d.set_item("A", array2(py, n, n, a)?)?;
    d.set_item("B", array2(py, n, 1, ss.b.iter().copied().collect())?)?;
    d.set_item("C", array2(py, 1, n, ss.c.iter().copied().collect())?)?;
    d.set_item("D", array2(py, 1, 1, vec![0.0])?)?;
    d.set_item("delay", ss.delay)?;
    Ok(())
}

/// The linearised valve about the null operating point (section 3.7, Eqs 78-131) and
/// the reduced first-order model (Eqs 132-141).
///
/// ``method="analytic"`` builds ``x' = A x + B V, x_s = C x + D V`` from the thesis's
/// linearised equations (Eqs 95-126); ``"jacobian"`` from the nonlinear model's analytic
/// Jacobian at null (the two agree). States ``x_d, v_d, x_s, v_s, p_pa, p_pb`` (SI);
/// input V; output ``x_s`` [m]. The amplifier delay ``delay`` [s] is not in A..D (it is
/// ``exp(-s delay)``; in python-control, ``control.pade`` approximates it).
///
/// Returns ``A`` (6x6), ``B`` (6x1), ``C`` (1x6), ``D`` (1x1), ``delay``, ``states``,
/// ``poles`` and ``zeros`` (complex arrays, rad/s), ``gain`` (of
/// ``K prod(s - z)/prod(s - p)``), ``dc_gain`` [m/V], ``bandwidth_3db_hz``,
/// ``phase_90_hz`` (with the delay), ``phase_90_without_delay_hz`` and ``reduced`` (``gain``, ``pole``,
/// ``steady_state_gain``, ``bandwidth_hz``: Eqs 137-140); with ``"analytic"`` also
/// ``numerator``/``denominator`` (Eq 130, highest power first) and
/// ``flow_coefficients`` (Eqs 83, 96-98).
#[pyfunction]
#[pyo3(signature = (p = None, method = "analytic"))]
pub fn linear<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    method: &str,
) -> Result<Bound<'py, PyDict>> {
    let p = params::extract(p)?;
    let jacobian = match method {
        "analytic" => false,
        "jacobian" => true,
        other => {
            return Err(value(format!(
                "method = {other:?}: allowed are \"analytic\", \"jacobian\""
            )));
        }
    };
    let (ss, zpk, dc, bw, red, analysis) = py.detach(|| -> Result<_> {
        let m = model(&p)?;
        let ss = if jacobian {
            lin::from_jacobian(&m)?
        } else {
            lin::analytic(&m)?
        };
        let zpk = ss.zpk()?;
        let dc = ss.dc_gain()?;
        let bw = ss.bandwidth()?;
        let red = lin::reduced(&m)?;
        let analysis = if jacobian {
            None
        } else {
            Some(lin::analyse(&m)?)
        };
        Ok((ss, zpk, dc, bw, red, analysis))
    })?;
    let d = PyDict::new(py);
    matrices(py, &ss, &d)?;
    d.set_item(
        "states",
        STATES[..lin::NLIN].iter().map(|s| s.0).collect::<Vec<_>>(),
    )?;
    let (k, zeros, poles) = zpk;
    let zeros: Vec<(f64, f64)> = zeros.iter().map(|z| (z.re, z.im)).collect();
    let poles: Vec<(f64, f64)> = poles.iter().map(|z| (z.re, z.im)).collect();
    d.set_item("poles", complex(py, &poles))?;
    d.set_item("zeros", complex(py, &zeros))?;
    d.set_item("gain", k)?;
    d.set_item("dc_gain", dc)?;
    d.set_item("bandwidth_3db_hz", bw.bandwidth_3db_hz)?;
    d.set_item("phase_90_hz", bw.phase_90_hz)?;
    d.set_item("phase_90_without_delay_hz", bw.phase_90_without_delay_hz)?;
    d.set_item("reduced", convert::serde(py, &red)?)?;
    if let Some(a) = analysis {
        d.set_item("numerator", array1(py, a.numerator))?;
        d.set_item("denominator", array1(py, a.denominator))?;
        d.set_item("flow_coefficients", convert::serde(py, &a.flow)?)?;
    }
    d.set_item("method", method)?;
    Ok(d)
}
