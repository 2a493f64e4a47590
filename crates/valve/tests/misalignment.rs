//! An assembly misalignment (section 4.3): the deflector slot offset from the jet axis
//! and the second-stage body offset from the first stage's. The spool integrates the
//! first-stage flow, so the slot must rest at hydraulic null and the spool where the
//! wire's force balances; the compensation of section 4.3 brings the spool back to its
//! metering null. Offsets only move the rest point: the responses measured from rest
//! stay those of the aligned valve.

use phsv_params::{Source, ValveParams, load};
use phsv_valve::response::{hysteresis_loop, step};
use phsv_valve::{Input, NSTATES, SimOptions, ValveModel, idx, linear, simulate};

fn params(sets: &[&str]) -> ValveParams {
    load(&Source::Preset("mark1".into()), sets).unwrap()
}

fn model(sets: &[&str]) -> ValveModel {
    ValveModel::new(&params(sets)).unwrap()
}

/// The right-hand side at `x` with no demand.
fn rhs(m: &ValveModel, x: &[f64; NSTATES]) -> [f64; NSTATES] {
    let mut f = [0.0; NSTATES];
    m.rhs(x, 0.0, 0.0, &mut f).unwrap();
    f
}

#[test]
fn the_rest_state_is_an_equilibrium_with_the_slot_at_hydraulic_null() {
    let delta = 5e-6;
    let m = model(&["losses.deflector_offset=5e-6"]);
    let x = m.null_state();
    let f = rhs(&m, &x);
    // Accelerations against the wire's force on a 5 µm offset (k5 delta / m_d), pressure
    // rates against the bulk modulus over the control volume times the null flow.
    let st = m.stiffness();
    let p = m.params();
    let acc = st.k5 * delta / p.deflector.mass;
    assert!(f[idx::VD].abs() < 1e-9 * acc, "{f:?}");
    assert!(f[idx::VS].abs() < 1e-9 * acc, "{f:?}");
    let rate = p.fluid.bulk_modulus / p.first_stage.volume_a * 1e-6;
    assert!(
        f[idx::PA].abs() < 1e-9 * rate && f[idx::PB].abs() < 1e-9 * rate,
        "{f:?}"
    );
    // The slot rests at hydraulic null to within the pressure difference that holds the
    // wire's force on the spool: 0.07 bar across the spool ends needs the slot 3 % of the
    // offset past null (mark1's pressure gain, about 460 bar/mm); 5 % bounds it.
    assert!((x[idx::XD] + delta).abs() < 0.05 * delta, "{x:?}");
    // The spool sits where the wire's force on the deflector balances: x_s = k5 delta / k6
    // (to the flow force's share).
    let expected = st.k5 * delta / st.k6;
    assert!(
        (x[idx::XS] - expected).abs() < 0.05 * expected.abs(),
        "x_s {} against k5 delta / k6 = {expected}",
        x[idx::XS]
    );
    assert_eq!(m.body_offset().to_bits(), 0.0f64.to_bits());
}

#[test]
fn the_rest_state_is_mirrored_with_the_offset() {
    let a = model(&["losses.deflector_offset=4e-6"]).null_state();
    let b = model(&["losses.deflector_offset=-4e-6"]).null_state();
    for k in [idx::XD, idx::XS] {
        assert!((a[k] + b[k]).abs() < 1e-12 * a[k].abs(), "{a:?} {b:?}");
    }
    assert!(
        (a[idx::PA] - b[idx::PB]).abs() < 1e-9 * a[idx::PA],
        "{a:?} {b:?}"
    );
}

#[test]
fn the_compensation_centres_the_spool_by_the_body_offset() {
    let delta = 5e-6;
    let m = model(&["losses.deflector_offset=5e-6", "losses.null_compensation=1"]);
    let x = m.null_state();
    assert_eq!(x[idx::XS].to_bits(), 0.0f64.to_bits());
    let st = m.stiffness();
    let e = st.k5 * delta / st.k6;
    assert!(
        (m.body_offset() - e).abs() < 0.05 * e,
        "{} against {e}",
        m.body_offset()
    );
    // The same body offset given by hand is the same valve.
    let given = model(&[
        "losses.deflector_offset=5e-6",
        &format!("losses.second_stage_offset={:e}", m.body_offset()),
    ]);
    assert!(given.null_state()[idx::XS].abs() < 1e-9 * e);
}

#[test]
fn at_rest_nothing_moves() {
    let m = model(&[
        "losses.deflector_offset=-8e-6",
        "losses.second_stage_offset=2e-5",
    ]);
    let x0 = m.null_state();
    let tr = simulate(
        &m,
        &Input::Step {
            amplitude: 0.0,
            rise: 1e-3,
        },
        &SimOptions::uniform(0.05, 1000.0).unwrap(),
    )
    .unwrap();
    let last = tr.states.last().unwrap();
    let atol = m.params().solver.atol_displacement;
    assert!(
        (last[idx::XS] - x0[idx::XS]).abs() < 10.0 * atol,
        "{last:?} {x0:?}"
    );
    assert!(
        (last[idx::XD] - x0[idx::XD]).abs() < 10.0 * atol,
        "{last:?} {x0:?}"
    );
}

/// The offsets shift the rest point only: measured from rest, the step and the loop are
/// the aligned valve's (to 1 %: the metering of the no-load spool is linear in `x_s` and
/// the slot moves about hydraulic null either way).
#[test]
fn responses_from_rest_are_the_aligned_valves() {
    let aligned = model(&[]);
    for sets in [
        &["losses.deflector_offset=1e-5"][..],
        &["losses.deflector_offset=1e-5", "losses.null_compensation=1"][..],
        &["losses.second_stage_offset=-3e-5"][..],
    ] {
        let m = model(sets);
        let (a, b) = (
            step(&aligned, 22.5, 0.2).unwrap(),
            step(&m, 22.5, 0.2).unwrap(),
        );
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(
            rel(b.steady_state, a.steady_state) < 0.01,
            "{sets:?}: {} {}",
            b.steady_state,
            a.steady_state
        );
        assert!(rel(b.time_constant, a.time_constant) < 0.01, "{sets:?}");
        let (la, lb) = (
            hysteresis_loop(&aligned, 22.5, 1.0).unwrap(),
            hysteresis_loop(&m, 22.5, 1.0).unwrap(),
        );
        assert!(rel(lb.stroke, la.stroke) < 0.01, "{sets:?}");
    }
}

#[test]
fn an_offset_past_the_null_inlet_width_is_refused_naming_the_key() {
    let p = load(
        &Source::Preset("mark1".into()),
        &["losses.deflector_offset=3e-5"],
    );
    let e = p.unwrap_err().to_string();
    assert!(
        e.contains("losses.deflector_offset") && e.contains("3e-5"),
        "{e}"
    );
    let p = load(
        &Source::Preset("mark1".into()),
        &[
            "losses.deflector_offset=1e-6",
            "losses.second_stage_offset=1e-5",
            "losses.null_compensation=1",
        ],
    );
    let e = p.unwrap_err().to_string();
    assert!(
        e.contains("losses.second_stage_offset") && e.contains("null_compensation"),
        "{e}"
    );
    // A compensation with nothing to compensate has no effect.
    let p = load(
        &Source::Preset("mark1".into()),
        &["losses.null_compensation=1"],
    );
    let e = p.unwrap_err().to_string();
    assert!(
        e.contains("losses.null_compensation") && e.contains("no effect"),
        "{e}"
    );
    let p = load(
        &Source::Preset("mark1".into()),
        &[
            "losses.deflector_offset=1e-6",
            "losses.null_compensation=1.5",
        ],
    );
    let e = p.unwrap_err().to_string();
    assert!(
        e.contains("losses.null_compensation") && e.contains("1.5"),
        "{e}"
    );
}

/// A compensation short of 1 leaves the share `1 − c` of the bias (the rest equations
/// are nearly linear in the offsets at these sizes).
#[test]
fn a_partial_compensation_leaves_its_share_of_the_bias() {
    let free = model(&["losses.deflector_offset=6e-6"]).null_state()[idx::XS];
    let part = model(&[
        "losses.deflector_offset=6e-6",
        "losses.null_compensation=0.75",
    ]);
    let left = part.null_state()[idx::XS];
    assert!(
        (left - 0.25 * free).abs() < 0.01 * free.abs(),
        "{left} against {}",
        0.25 * free
    );
}

#[test]
fn an_aligned_valve_rests_at_the_null_of_eq_83() {
    let m = model(&[]);
    let x = m.null_state();
    assert_eq!(x[idx::XD].to_bits(), 0.0f64.to_bits());
    assert_eq!(x[idx::XS].to_bits(), 0.0f64.to_bits());
    assert_eq!(x[idx::PA].to_bits(), m.null_pressure().to_bits());
}

/// The linearisation about the rest state (the Jacobian's) is the closed form at null to
/// 0.5 %: the slot rests at hydraulic null and the no-load metering is linear in `x_s`.
#[test]
fn the_linearisation_about_rest_is_the_closed_form_at_null() {
    for sets in [
        &["losses.deflector_offset=1e-5"][..],
        &[
            "losses.deflector_offset=-1e-5",
            "losses.null_compensation=1",
        ][..],
        &["losses.second_stage_offset=5e-5"][..],
    ] {
        let m = model(sets);
        let a = linear::analytic(&m).unwrap().bandwidth_3db_hz().unwrap();
        let j = linear::from_jacobian(&m)
            .unwrap()
            .bandwidth_3db_hz()
            .unwrap();
        assert!(
            (a - j).abs() < 5e-3 * a,
            "{sets:?}: closed form {a} Hz, about rest {j} Hz"
        );
    }
}
