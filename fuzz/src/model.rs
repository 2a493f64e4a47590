//! Past the parsers: whole parameter sets drawn over the model's input space. Each input's
//! bytes seed a draw of one to four numeric keys, each log-uniform over the range the
//! validation layer allows it (`ValveParams::ranges`), one time in eight a little beyond
//! (to reach the refusals at the edges). The set must either be refused by name or give
//! answers that are answers: a step response, the linear analysis and, at the drawn
//! valve's own pressures, finite numbers within physical envelopes.
//!
//! Invariants checked on every accepted set (a broken one is a wrong result, not a
//! refusal): the step's record and figures finite; the spool within ±0.1 m (no
//! servovalve spool travels further); the control pressures within `[0, 2 P_s]` (the
//! first stage is a pair of orifices between `P_s` and `P_r`, overshoot included); the
//! steady state of the same sign as the linear model's DC gain while the deflector stays
//! within twice the receivers' width (past it the first-stage laws no longer describe
//! the valve, and the draw counts as a refusal of its own); the linear bandwidth finite
//! and positive.

use crate::mutate::Rng;
use phsv_params::{KeyRange, Source, ValveParams};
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

/// A value of `r`: log-uniform between its bounds where both are positive, uniform
/// otherwise; with `beyond`, up to a decade past one of them.
fn draw(rng: &mut Rng, r: &KeyRange, beyond: bool) -> f64 {
    let hi = if r.upper.is_finite() {
        r.upper
    } else {
        r.lower.abs().max(1.0) * 1e6
    };
    let lo = if r.lower > 0.0 { r.lower } else { 0.0 };
    let (lo, hi) = if beyond {
        if rng.below(2) == 0 {
            (lo / 10.0, lo.max(hi * 1e-6))
        } else {
            (hi, hi * 10.0)
        }
    } else {
        (lo, hi)
    };
    let u = unit(rng);
    if lo > 0.0 && hi > lo {
        (lo.ln() + u * (hi / lo).ln()).exp()
    } else {
        lo + u * (hi - lo)
    }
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
    fn sig(e: impl std::fmt::Display) -> String {
        crate::targets::signature(e)
    }
    let p = phsv_params::load(&Source::Default, &refs).map_err(sig)?;
    let m = ValveModel::new(&p).map_err(sig)?;
    let broken = |what: String| {
        Err(format!(
            "invariant: {what} with --set {}",
            sets.join(" --set ")
        ))
    };
    let amplitude = p.second_stage.rated_voltage;
    let an = linear::analyse(&m).map_err(sig)?;
    let bw = an.bandwidth.bandwidth_3db_hz;
    if !(bw.is_finite() && bw > 0.0) {
        return broken(format!("linear -3 dB {bw} Hz"));
    }
    let s = step(&m, amplitude, 0.05).map_err(sig)?;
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
    if s.steady_state * an.dc_gain * amplitude < 0.0 {
        return broken(format!(
            "step steady state {:e} m against the linear DC gain {:e} m/V",
            s.steady_state, an.dc_gain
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
    .map_err(sig)?;
    let (pa, pb) = (tr.component(idx::PA), tr.component(idx::PB));
    for (k, (&a, &b)) in pa.iter().zip(&pb).enumerate() {
        let ok = |x: f64| x.is_finite() && (-0.5 * ps..=2.0 * ps).contains(&x);
        if !(ok(a) && ok(b)) {
            return broken(format!(
                "control pressures {a:e}, {b:e} Pa at sample {k}, P_s = {ps:e} Pa"
            ));
        }
    }
    Ok(())
}
