//! The fixed-size SDIRK stepper with diffsol's predictor against diffsol's generic
//! `Sdirk`: the same steps, the same statistics and the same states, bit for bit.

use super::{Backend, SimOptions, Variant, simulate_with};
use crate::input::Input;
use crate::model::ValveModel;
use phsv_params::{Source, load};

fn model(sets: &[&str]) -> ValveModel {
    ValveModel::new(&load(&Source::Default, sets).unwrap()).unwrap()
}

fn same(m: &ValveModel, input: &Input, opts: &SimOptions) {
    let fixed = simulate_with(m, input, opts, Backend::Fixed(Variant::Diffsol)).unwrap();
    let generic = simulate_with(m, input, opts, Backend::Diffsol).unwrap();
    assert_eq!(fixed.stats, generic.stats);
    assert!(fixed.stats.steps > 10, "{:?}", fixed.stats);
    assert_eq!(fixed.t, generic.t);
    for (a, b) in fixed.states.iter().zip(&generic.states) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{a:?} vs {b:?}");
    }
}

/// ESDIRK3(4) (Hermite dense output) through the clipped-orifice kinks at 30 V and
/// 50 Hz, with the delayed start as a stop time; a step with its ramp's two kinks; a chirp.
#[test]
fn esdirk34_takes_diffsols_steps() {
    let m = model(&[]);
    let sine = Input::Sine {
        amplitude: 30.0,
        frequency: 50.0,
    };
    same(&m, &sine, &SimOptions::uniform(0.2, 5000.0).unwrap());
    let step = Input::Step {
        amplitude: 30.0,
        rise: 1e-3,
    };
    same(&m, &step, &SimOptions::uniform(0.03, 20_000.0).unwrap());
    let chirp = Input::Chirp {
        amplitude: 20.0,
        f0: 5.0,
        f1: 200.0,
        duration: 0.1,
    };
    same(&m, &chirp, &SimOptions::uniform(0.12, 2000.0).unwrap());
}

/// TR-BDF2 (the tableau's own dense output), and a model with Bouc–Wen hysteresis (which
/// reads dV/dt) from a state off equilibrium.
#[test]
fn tr_bdf2_and_hysteresis_take_diffsols_steps() {
    let sine = Input::Sine {
        amplitude: 30.0,
        frequency: 30.0,
    };
    let m = model(&["solver.method=tr-bdf2"]);
    same(&m, &sine, &SimOptions::uniform(0.1, 5000.0).unwrap());
    let m = model(&[
        "hysteresis.model=bouc-wen",
        "hysteresis.alpha=0.4",
        "hysteresis.beta=0.02",
        "hysteresis.gamma=0.01",
    ]);
    let mut opts = SimOptions::uniform(0.1, 5000.0).unwrap();
    let mut x0 = m.null_state();
    x0[0] = 2e-6;
    x0[4] += 1e5;
    opts.initial = Some(x0);
    same(&m, &sine, &opts);
}

/// A failing run fails the same way: the step budget runs out at the same time.
#[test]
fn failures_match() {
    let m = model(&[]);
    let mut opts = SimOptions::uniform(0.05, 1000.0).unwrap();
    opts.max_steps = 5;
    let step = Input::Step {
        amplitude: 30.0,
        rise: 0.0,
    };
    let a = simulate_with(&m, &step, &opts, Backend::Fixed(Variant::Diffsol)).unwrap_err();
    let b = simulate_with(&m, &step, &opts, Backend::Diffsol).unwrap_err();
    assert_eq!(a.to_string(), b.to_string());
}
