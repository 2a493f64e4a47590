//! The virtual ISO 10770-1 bench: each number against an independent reading of the
//! same physics, or against the thesis where it states one.

use phsv_valve::ValveModel;
use phsv_valve::datasheet::{Bench, Datasheet, datasheet, flow};
use phsv_valve::idx;
use phsv_valve::linear::operating::{OperatingPoint, equilibrium};
use std::sync::OnceLock;

fn model(over: &[&str]) -> ValveModel {
    ValveModel::new(&phsv_params::load(&phsv_params::Source::Default, over).unwrap()).unwrap()
}

fn mark1() -> &'static Datasheet {
    static D: OnceLock<Datasheet> = OnceLock::new();
    D.get_or_init(|| datasheet(&model(&[]), &Bench::default(), &|| {}).unwrap())
}

/// Steady spool stroke at `v` volts, no load.
fn stroke(m: &ValveModel, v: f64) -> f64 {
    let op = OperatingPoint {
        demand_voltage: v,
        ..OperatingPoint::null(m)
    };
    equilibrium(m, &op).unwrap().state[idx::XS]
}

#[test]
fn rated_flow_is_the_orifice_law_at_the_steady_rated_stroke() {
    // Two metering edges in series, half the valve drop each (Eq 67's law):
    // Q = c_sf S_fw x_s sqrt((P_s - P_r)/rho). The slow cycle lags by < 0.05 % of signal.
    let m = model(&[]);
    let p = m.params();
    let x = stroke(&m, 30.0);
    let q = 0.75
        * 2.24e-3
        * x
        * ((p.operating.supply_pressure - p.operating.return_pressure) / 1004.0).sqrt();
    let d = mark1();
    assert!(
        (d.flow.rated_flow / q - 1.0).abs() < 5e-4,
        "{} vs {q}",
        d.flow.rated_flow
    );
    // The steady stroke at 30 V is the thesis's 0.2 mm (Fig 3.20, section 3.4).
    assert!((x / 0.2e-3 - 1.0).abs() < 0.01, "{x}");
}

#[test]
fn a_critically_centred_symmetric_valve_is_linear_and_symmetric() {
    let f = &mark1().flow;
    // Normal flow gain = rated flow / rated signal for a linear valve.
    assert!(
        (f.flow_gain * 30.0 / f.rated_flow - 1.0).abs() < 2e-3,
        "{f:?}"
    );
    assert!(f.linearity_percent < 0.1, "{}", f.linearity_percent);
    assert!(f.symmetry_percent < 1e-3, "{}", f.symmetry_percent);
    // No Bouc-Wen parameters (Table 3-5 is empty): only the valve's own lag over a
    // 100 s cycle, well under the thesis's +/-4 % of the hysteretic prototype.
    assert!(f.hysteresis_percent < 0.1, "{}", f.hysteresis_percent);
}

#[test]
fn bouc_wen_hysteresis_widens_the_flow_loop() {
    let m = model(&[
        "hysteresis.model=\"bouc-wen\"",
        "hysteresis.alpha=0.3",
        "hysteresis.beta=0.03",
        "hysteresis.gamma=0.01",
    ]);
    let f = flow::flow_test(&m, &Bench::default()).unwrap();
    assert!(
        f.hysteresis_percent > 10.0 * mark1().flow.hysteresis_percent,
        "{}",
        f.hysteresis_percent
    );
}

#[test]
fn null_leakage_is_the_pilot_jet_of_eq_67() {
    // At null both first-stage inlets are x0 wide and see P_s - P_pae (Eqs 67, 83); a
    // critically centred spool without clearance adds nothing.
    let m = model(&[]);
    let p = m.params();
    let c = 0.78 * 0.21e-3 * (2.0 / 1004.0f64).sqrt();
    let x0 = 0.5 * (0.14e-3 - 0.1e-3);
    let q = 2.0 * c * x0 * (p.operating.supply_pressure - m.null_pressure()).sqrt();
    let d = mark1();
    assert!(
        (d.leakage.null / q - 1.0).abs() < 1e-9,
        "{} vs {q}",
        d.leakage.null
    );
    // The spool's share: only what the blocked-port pressure solve leaves (1e-13 P_s).
    assert!(
        d.leakage.spool.iter().all(|&s| s.abs() < 1e-4 * q),
        "{:?}",
        d.leakage.spool
    );
}

#[test]
fn pressure_gain_is_unbounded_without_a_leak_path_and_follows_the_clearance() {
    assert!(mark1().pressure.pressure_gain.is_none());
    assert!(
        mark1()
            .pressure
            .note
            .as_deref()
            .is_some_and(|n| n.contains("radial_clearance"))
    );
    let g = |c: &str| {
        flow::pressure_test(
            &model(&[&format!("second_stage.radial_clearance={c}")]),
            &Bench::default(),
        )
        .unwrap()
        .pressure_gain
        .unwrap()
    };
    let (g1, g2) = (g("1e-6"), g("2e-6"));
    // Merritt's practical critical-centre valve: K_p0 = 32 mu C_d sqrt(P_s/rho) / (pi c^2)
    // per metre of spool travel; times the static spool gain 6.66e-3 mm/V. Same law, an
    // independent derivation: agree within a factor of two (the entry-length model of
    // the clearance differs from Merritt's).
    let merritt =
        32.0 * 0.01 * 0.75 * (140e5 / 1004.0f64).sqrt() / (std::f64::consts::PI * 1e-12) * 6.66e-6;
    assert!(
        g1 / merritt > 0.5 && g1 / merritt < 2.0,
        "{g1} vs {merritt}"
    );
    // A wider clearance, a softer valve: the gain falls between 1/c (the leak over a
    // covered length, c^3/l) and 1/c^2 (the sharp-edge leak at null, c^2).
    assert!((g1 / g2) > 2.0 && (g1 / g2) < 4.0, "{}", g1 / g2);
}

#[test]
fn frequency_response_reproduces_the_thesis_and_saturates_at_full_signal() {
    let d = mark1();
    let (small, full) = (&d.frequency[0], &d.frequency[1]);
    // Fig 3.18 / THESIS-NOTES: 30 V at 140 bar, -3 dB at 40 Hz (re-derivation 39.2 Hz);
    // the -3 dB point does not depend on the delay.
    assert!(
        (full.bandwidth_3db_hz / 40.0 - 1.0).abs() < 0.05,
        "{}",
        full.bandwidth_3db_hz
    );
    // Smaller signal, less first-stage saturation, wider band (thesis: 52 Hz at 3 V).
    assert!(small.bandwidth_3db_hz > full.bandwidth_3db_hz);
    // Without the 2 ms delay the 90 degree lag comes later than the thesis's 50 Hz with it.
    assert!(full.phase_90_without_delay_hz > 50.0);
    // With it, Fig 3.18's 50 Hz (140 bar, 30 V) within the 10 % the Bode test allows
    // against the printed figure.
    assert!(
        (full.phase_90_with_delay_hz / 50.0 - 1.0).abs() < 0.10,
        "{}",
        full.phase_90_with_delay_hz
    );
    // Normalised to 1 Hz: 0 dB there.
    assert!(full.amplitude_ratio_db[0].abs() < 1e-12);
}

#[test]
fn step_times_follow_the_delay_and_the_reduced_model() {
    let d = mark1();
    for s in &d.steps {
        // The 10 % point comes after the 2 ms amplifier delay.
        assert!(s.t10 > 2e-3, "{s:?}");
        // Reduced model (Eq 141, pole 282 1/s): a first-order lag rises 10-90 % in
        // ln(9)/282 = 7.8 ms; the nonlinear valve within 10 %.
        assert!(
            (s.rise_time / (9f64.ln() / 282.0) - 1.0).abs() < 0.1,
            "{}",
            s.rise_time
        );
    }
    // Antisymmetric: +x and -x steps mirror each other.
    assert!((d.steps[0].final_value + d.steps[1].final_value).abs() < 1e-15);
}

#[test]
fn rated_flow_sizes_the_port_width_for_the_26_series_donor() {
    // Moog 26-series donor: 29 l/min at 210 bar no-load valve drop (section 2.4).
    let q = 29.0 / 60_000.0;
    let m = model(&[
        &format!("second_stage.rated_flow={q}"),
        "second_stage.rated_pressure_drop=210e5",
    ]);
    let f = flow::flow_test(&m, &Bench::default()).unwrap();
    assert!(
        (f.rated_flow_at_rated_drop / q - 1.0).abs() < 1e-3,
        "{}",
        f.rated_flow_at_rated_drop
    );
    let w = m.metering().port_width;
    let x = stroke(&m, 30.0);
    let direct = q / (0.75 * x * (210e5 / 1004.0f64).sqrt());
    assert!((w / direct - 1.0).abs() < 1e-9, "{w} vs {direct}");
}

#[test]
fn exclusive_and_paired_keys_are_refused_by_name() {
    let e = phsv_params::load(
        &phsv_params::Source::Default,
        &[
            "second_stage.rated_flow=1e-4",
            "second_stage.port_width=1e-3",
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("second_stage.rated_flow") && e.contains("port_width"),
        "{e}"
    );
    let e = phsv_params::load(
        &phsv_params::Source::Default,
        &["second_stage.load_pressure_a=1e6"],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("second_stage.load_pressure_b") && e.contains("missing"),
        "{e}"
    );
    let e = phsv_params::load(&phsv_params::Source::Default, &["second_stage.lap=0.1"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("second_stage.lap") && e.contains("0.1"), "{e}");
}
