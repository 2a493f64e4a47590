//! Past the parsers: whole parameter sets drawn over the model's input space. Each input's
//! bytes seed a draw of one to four numeric keys, each log-uniform over the range the
//! validation layer allows it (`ValveParams::ranges`; a range from 0 over its top 15
//! decades), one time in eight beyond it (a decade past a bound, or down to 1e-300 and
//! the subnormals, to reach the refusals at the edges). The set must either be refused
//! or give answers that are answers: a step response, the linear analysis, a trajectory,
//! the FMU's `doStep` and, one draw in eight each, the calibration's evaluation of one
//! measured point and the datasheet.
//!
//! Invariants checked on every accepted set (a broken one is a wrong result, not a
//! refusal): the step's record and figures finite; the spool within ±0.1 m (no
//! servovalve spool travels further); the control pressures within `[−0.5 P_s, 2 P_s]`
//! (the first stage is a pair of orifices between `P_s` and `P_r`, overshoot included);
//! a small step's (1 % of the rated signal) steady state of the same sign as the linear
//! model's DC gain while the rated step's deflector stays within twice the receivers' width (past it the first-stage laws no longer
//! describe the valve, and the draw counts as a refusal of its own); the linear
//! bandwidth finite and positive; 20 FMU communication steps of a drawn size (1e-6 to
//! 1e-2 s) each advancing time, with finite outputs in the same envelopes; the
//! calibration point's model value and every number of the datasheet finite. A refusal
//! that prints NaN or inf must name a drawn key.
//!
//! Not an invariant: a −3 dB that rises with the supply pressure. Mark-1's does (29.7,
//! 35.3 and 41.2 Hz at 70, 100 and 140 bar in this model), but Eq 140 gives
//! `w_b ∝ sqrt(P_s) / (k5 + K_ff(P_s))`, which falls with pressure once the flow-force
//! stiffness `K_ff ∝ P_s` outweighs the bimorph's k5.

use crate::mutate::Rng;
use phsv_params::{KeyRange, Source, ValveParams};
use phsv_valve::datasheet::{Bench, datasheet};
use phsv_valve::response::step::step;
use phsv_valve::{Input, SimOptions, ValveModel, idx, linear, simulate};

/// Keys that set the integrator's work budget.
const WORK_BUDGET: &[&str] = &["solver.max_steps_per_second", "solver.max_wall_time"];

/// The seeds: 32 draws.
pub fn model_seeds() -> Vec<Vec<u8>> {
    (0u64..32).map(|k| k.to_le_bytes().to_vec()).collect()
}

fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn unit(rng: &mut Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A value of `r`: log-uniform between its bounds where both are positive; a range
/// starting at 0 is drawn log-uniform over its top 15 decades (its bottom, 0 itself, one
/// time in four when allowed). With `beyond`, up to a decade past one of the bounds, or for
/// a range starting at 0 the decades below those, down to 1e-300 and the subnormals.
fn draw(rng: &mut Rng, r: &KeyRange, beyond: bool) -> f64 {
    let hi = if r.upper.is_finite() {
        r.upper
    } else {
        r.lower.abs().max(1.0) * 1e6
    };
    let log_uniform = |rng: &mut Rng, lo: f64, hi: f64| {
        let u = unit(rng);
        if lo > 0.0 && hi > lo {
            (lo.ln() + u * (hi / lo).ln()).exp()
        } else {
            lo + u * (hi - lo)
        }
    };
    if r.lower == 0.0 && hi > 0.0 {
        return match (beyond, rng.below(4)) {
            (false, 0) if r.lower_inclusive => 0.0,
            (false, _) => log_uniform(rng, hi * 1e-15, hi),
            (true, 0) => 5e-324,
            (true, 1) => log_uniform(rng, hi, hi * 10.0),
            (true, _) => log_uniform(rng, 1e-300, hi * 1e-15),
        };
    }
    let lo = r.lower.max(0.0);
    let (lo, hi) = if beyond {
        if rng.below(2) == 0 {
            (lo / 10.0, lo)
        } else {
            (hi, hi * 10.0)
        }
    } else {
        (lo, hi)
    };
    log_uniform(rng, lo, hi)
}

/// One parameter set drawn from `input`, as `--set` overrides.
pub fn overrides(input: &[u8]) -> Vec<String> {
    let mut rng = Rng::new(fnv(input));
    // The work budget's own knobs are left at their defaults: raising them buys a
    // longer run by design (the default budget bounds every other draw).
    let ranges: Vec<KeyRange> = ValveParams::default()
        .ranges()
        .into_iter()
        .filter(|r| !WORK_BUDGET.contains(&r.key.as_str()))
        .collect();
    let n = 1 + rng.below(4);
    (0..n)
        .map(|_| {
            let r = &ranges[rng.below(ranges.len())];
            let beyond = rng.below(8) == 0;
            format!("{}={:e}", r.key, draw(&mut rng, r, beyond))
        })
        .collect()
}

/// Load, build and run the drawn set; `Ok` or the refusal's signature, or an
/// `invariant:` signature when an answer is not one.
pub fn read_model(input: &[u8]) -> Result<(), String> {
    let sets = overrides(input);
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    // A refusal that prints a number that is not one (NaN, inf) must name a key drawn:
    // "D = NaN (k2 = inf ...)" leaves the user no way back to the input (issue 30, U2).
    let keys: Vec<&str> = sets.iter().filter_map(|s| s.split('=').next()).collect();
    let sig = |e: &dyn std::fmt::Display| -> String {
        let text = e.to_string();
        let non_number = text.contains("NaN")
            || text
                .split(|c: char| !c.is_alphanumeric())
                .any(|w| w == "inf");
        if non_number && !keys.iter().any(|k| text.contains(k)) {
            return format!(
                "invariant: a refusal prints a non-number without naming a drawn key: {text} with --set {}",
                sets.join(" --set ")
            );
        }
        crate::targets::signature(text)
    };
    let p = phsv_params::load(&Source::Default, &refs).map_err(|e| sig(&e))?;
    let m = ValveModel::new(&p).map_err(|e| sig(&e))?;
    let broken = |what: String| {
        Err(format!(
            "invariant: {what} with --set {}",
            sets.join(" --set ")
        ))
    };
    let amplitude = p.second_stage.rated_voltage;
    let an = linear::analyse(&m).map_err(|e| sig(&e))?;
    let bw = an.bandwidth.bandwidth_3db_hz;
    if !(bw.is_finite() && bw > 0.0) {
        return broken(format!("linear -3 dB {bw} Hz"));
    }
    let s = step(&m, amplitude, 0.05).map_err(|e| sig(&e))?;
    let ps = m.ports().supply;
    for (k, (&xs, &xd)) in s.x_s.iter().zip(&s.x_d).enumerate() {
        if !(xs.is_finite() && xd.is_finite() && xs.abs() <= 0.1) {
            return broken(format!("step sample {k}: x_s = {xs:e} m, x_d = {xd:e} m"));
        }
    }
    if !(s.steady_state.is_finite() && s.time_constant.is_finite()) {
        return broken(format!(
            "step steady state {} m, time constant {} s",
            s.steady_state, s.time_constant
        ));
    }
    // Past twice the receivers' width the deflector has left the first stage the laws
    // describe (Eqs 67-73): no sign is owed there (a drive the commands warn about).
    let travel = s.x_d.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    if travel > 2.0 * p.first_stage.receiver_width {
        return Err("beyond the first stage's travel".into());
    }
    // The linearisation is owed the sign of a small step (1 % of the rated signal), not
    // of the rated one: a valve whose pilot barely drives its spool can reverse at large
    // signal while both models agree near null (spool.area = 1.2e-5 m^2 at 5.7 bar: a DC
    // gain of -2.9e-6 m/V, -3.1e-6 m/V from a 0.3 V step, +5.4e-7 m/V from a 30 V one).
    // A small step the solver cannot resolve owes nothing.
    if let Ok(small) = step(&m, 0.01 * amplitude, 0.05)
        && small.steady_state * an.dc_gain < 0.0
    {
        return broken(format!(
            "a {} V step's steady state {:e} m against the linear DC gain {:e} m/V",
            0.01 * amplitude,
            small.steady_state,
            an.dc_gain
        ));
    }
    // The control pressures over the same step, from the trajectory.
    let t_end = 0.02;
    let tr = simulate(
        &m,
        &Input::Step {
            amplitude,
            rise: 1e-4,
        },
        &SimOptions {
            t_end,
            t_out: (0..=200).map(|k| f64::from(k) * t_end / 200.0).collect(),
            initial: None,
            max_steps: 1_000_000,
        },
    )
    .map_err(|e| sig(&e))?;
    let (pa, pb) = (tr.component(idx::PA), tr.component(idx::PB));
    for (k, (&a, &b)) in pa.iter().zip(&pb).enumerate() {
        let ok = |x: f64| x.is_finite() && (-0.5 * ps..=2.0 * ps).contains(&x);
        if !(ok(a) && ok(b)) {
            return broken(format!(
                "control pressures {a:e}, {b:e} Pa at sample {k}, P_s = {ps:e} Pa"
            ));
        }
    }
    // The FMU's doStep path: 20 communication steps of one drawn size at the rated
    // demand; time must advance by each step and the outputs stay finite and physical.
    let mut rng = Rng::new(fnv(input) ^ 0x5eed);
    let h = (1e-6f64.ln() + unit(&mut rng) * (1e-2f64 / 1e-6).ln()).exp();
    let text = toml::to_string(&p).map_err(|e| sig(&e))?;
    let mut fmu =
        phsv_fmu::Instance::from_text(text, std::path::Path::new(".")).map_err(|e| sig(&e))?;
    fmu.setup(0.0).map_err(|e| sig(&e))?;
    fmu.enter_initialization().map_err(|e| sig(&e))?;
    fmu.exit_initialization().map_err(|e| sig(&e))?;
    fmu.set_real(&[0], &[amplitude]).map_err(|e| sig(&e))?;
    let mut out = [0.0f64; 6];
    for k in 0..20 {
        let t = fmu.time();
        fmu.do_step(t, h).map_err(|e| sig(&e))?;
        if fmu.time() <= t {
            return broken(format!(
                "FMU step {k} of {h:e} s from t = {t:e} s did not advance time"
            ));
        }
        fmu.get_real(&[10, 11, 12, 13, 14, 15], &mut out)
            .map_err(|e| sig(&e))?;
        let ok = |x: f64| x.is_finite() && (-0.5 * ps..=2.0 * ps).contains(&x);
        if !(out.iter().all(|v| v.is_finite()) && out[0].abs() <= 0.1 && ok(out[2]) && ok(out[3])) {
            return broken(format!("FMU outputs {out:?} after step {k} of {h:e} s"));
        }
    }
    // One draw in eight: the calibration's own evaluation of one measured point (a step's
    // steady state at the drawn valve's pressure and rated signal), finite.
    if fnv(input) % 8 == 4 {
        let text = format!(
            "[[point]]\nid = \"fuzz\"\nquantity = \"step_steady_state_m\"\nsupply_pressure_pa = {:e}\namplitude_v = {amplitude:e}\nvalue = 1e-4\nunit = \"m\"\n",
            p.operating.supply_pressure
        );
        let m = phsv_calibrate::Measurements::parse(&text, std::path::Path::new("fuzz.toml"))
            .map_err(|e| sig(&e))?;
        let plan = phsv_calibrate::evaluate::Plan::of(&m);
        for e in &plan.experiments {
            let values = phsv_calibrate::evaluate::run(e, &p, &m).map_err(|e| sig(&e))?;
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return broken(format!("calibration point value {v}"));
            }
        }
    }
    // One draw in eight: the whole datasheet, every number in it finite.
    if fnv(input).is_multiple_of(8) {
        let ds = datasheet(&m, &Bench::default(), &|| {}).map_err(|e| sig(&e))?;
        let value = toml::Value::try_from(&ds).map_err(|e| sig(&e))?;
        if let Some(path) = non_finite(&value, "datasheet") {
            return broken(format!("{path} is not finite"));
        }
    }
    Ok(())
}

/// The path of the first non-finite number in `v`, if any.
fn non_finite(v: &toml::Value, path: &str) -> Option<String> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => Some(format!("{path} = {x}")),
        toml::Value::Table(t) => t
            .iter()
            .find_map(|(k, v)| non_finite(v, &format!("{path}.{k}"))),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, v)| non_finite(v, &format!("{path}[{i}]"))),
        _ => None,
    }
}
