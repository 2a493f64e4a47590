//! The lumped vortex valves: physical checks, calibration against the SCFP'11 numbers
//! (Appendix A) and the held-back predictions.

use phsv_params::{Source, load};
use phsv_vortex::calibrate::{Targets, calibrate, held_back};
use phsv_vortex::compare::{conventional, outlet_study, rotary};
use phsv_vortex::{LPM, VortexValve};

fn valve(sets: &[&str]) -> VortexValve {
    let p = load(&Source::Default, sets).unwrap();
    VortexValve::new(&p.vortex, &p.rotary_vortex).unwrap()
}

/// No control flow, no rotation: the valve is two orifices in series (analytic).
#[test]
fn without_swirl_it_is_a_pair_of_orifices() {
    let v = valve(&[]);
    let o = v.operate(0.0, 0.0, 0.0).unwrap();
    assert!((o.exit_flow - v.orifice_pair_flow()).abs() < 1e-9 * o.exit_flow);
    assert!(o.exit_swirl.abs() < 1e-15 && (o.pickoff_fraction - 1.0).abs() < 1e-15);
}

/// Mass is conserved at every operating point to 1e-9 relative: supply + control =
/// exit = engine + return.
#[test]
fn mass_is_conserved() {
    let v = valve(&[]);
    for k in 0..40 {
        let qc = 33.0 * LPM * k as f64 / 40.0;
        let o = v.operate(qc, 0.0, 0.0).unwrap();
        assert!(
            (o.supply_flow + o.control_flow - o.exit_flow).abs() < 1e-9 * o.exit_flow,
            "{k}"
        );
        assert!((o.engine_flow + o.return_flow - o.exit_flow).abs() < 1e-12 * o.exit_flow);
        let r = v
            .operate(0.0, 1.5 * k as f64, 0.3e5 * (k as f64 / 40.0 - 0.5))
            .unwrap();
        assert!((r.supply_flow - r.exit_flow).abs() < 1e-9 * r.exit_flow);
    }
}

/// The supply flow falls monotonically with control flow (the vortex throttles it, as
/// in the paper's Fig 4), and the engine flow with the chamber angle.
#[test]
fn monotone_in_control_flow_and_angle() {
    let v = valve(&[]);
    let mut prev = f64::INFINITY;
    for k in 0..=50 {
        let o = v.operate(33.0 * LPM * k as f64 / 50.0, 0.0, 0.0).unwrap();
        assert!(
            o.supply_flow <= prev * (1.0 + 1e-12),
            "{k}: {} after {prev}",
            o.supply_flow
        );
        prev = o.supply_flow;
    }
    let mut prev = f64::INFINITY;
    for k in 0..=60 {
        let o = v.operate(0.0, k as f64, 0.0).unwrap();
        assert!(o.engine_flow <= prev * (1.0 + 1e-12));
        prev = o.engine_flow;
    }
}

/// A denser fluid gives less volumetric flow at the same pressures (water vs fuel).
#[test]
fn denser_fluid_less_flow() {
    let fuel = valve(&[]).operate(0.0, 20.0, 0.0).unwrap().engine_flow;
    let water = valve(&["vortex.density=1000"])
        .operate(0.0, 20.0, 0.0)
        .unwrap()
        .engine_flow;
    assert!(water < fuel);
}

/// Calibration reproduces its targets within 5 % (300 l/min, 33 l/min, 1 bar); the
/// held-back control-port pressure ratio (151 bar / 140 bar = 1.079) is predicted within
/// 15 % (seen 1.050, -2.7 %), and the flow gain of about 9 follows.
#[test]
fn calibration_and_held_back_prediction() {
    let p = load(&Source::Default, &[]).unwrap();
    let mut base = p.vortex.clone();
    base.exit_discharge_coefficient = 0.8;
    base.momentum_efficiency = 0.5;
    let cal = calibrate(&base, &p.rotary_vortex, Targets::default()).unwrap();
    let v = VortexValve::new(&cal, &p.rotary_vortex).unwrap();
    let s = conventional(&v, 41).unwrap();
    assert!(
        (s.max_flow_m3_s / LPM - 300.0).abs() / 300.0 < 0.05,
        "{}",
        s.max_flow_m3_s
    );
    assert!((s.shutoff_control_flow_m3_s.unwrap() / LPM - 33.0).abs() / 33.0 < 0.05);
    assert!((s.outlet_pressure_limit_pa / 1e5 - 1.0).abs() < 0.05);
    assert!(
        (s.control_pressure_ratio - held_back::CONTROL_PRESSURE_RATIO).abs()
            / held_back::CONTROL_PRESSURE_RATIO
            < 0.15,
        "{}",
        s.control_pressure_ratio
    );
    assert!(
        (s.flow_gain.unwrap() - held_back::FLOW_GAIN).abs() / held_back::FLOW_GAIN < 0.15,
        "{:?}",
        s.flow_gain
    );
    // eta and n are calibrated to one number (the shut-off flow), so only their
    // combination is determined; the shipped defaults are one such calibration and
    // reproduce the targets themselves.
    assert!((cal.exit_discharge_coefficient - p.vortex.exit_discharge_coefficient).abs() < 1e-3);
    let d = conventional(&valve(&[]), 41).unwrap();
    assert!(
        (d.shutoff_control_flow_m3_s.unwrap() / LPM - 33.0).abs() / 33.0 < 0.01
            && (d.max_flow_m3_s / LPM - 300.0).abs() / 300.0 < 0.01
    );
}

/// The rotary valve: insensitive at small angles, steep at large ones (Fig 11), and
/// beyond about 1 bar outlet difference the flow goes to the lower-pressure outlet
/// whatever the angle.
#[test]
fn rotary_characteristic_and_outlet_pressure_study() {
    let v = valve(&[]);
    let r = rotary(&v, 61).unwrap();
    let q = |deg: f64| v.operate(0.0, deg, 0.0).unwrap().engine_flow / LPM;
    let small = (q(0.0) - q(6.0)) / 6.0;
    let large = (q(12.0) - q(18.0)) / 6.0;
    assert!(large > 10.0 * small, "slopes {small} vs {large} l/min/deg");
    assert!(r.shutoff_angle_deg.unwrap() > 10.0);
    let study = outlet_study(&v, &[0.0, 10.0, 20.0, 30.0], &[-1.2e5, 1.2e5]).unwrap();
    for (angle, pts) in &study {
        // Engine outlet 1.2 bar higher: nothing reaches it; 1.2 bar lower: all of it.
        assert!(pts[1].1 < 1e-9, "angle {angle}: {pts:?}");
        let o = v.operate(0.0, *angle, -1.2e5).unwrap();
        assert!((o.engine_flow - o.exit_flow).abs() < 1e-12 * o.exit_flow);
    }
}

/// Bad input: negative areas, r_e >= r_o, back pressure >= supply are refused; so are a
/// negative control flow and an angle of 90 degrees or more.
#[test]
fn bad_input_is_refused() {
    for (set, key) in [
        ("vortex.exit_area=-1e-4", "vortex.exit_area"),
        ("vortex.exit_radius_ratio=1.0", "vortex.exit_radius_ratio"),
        ("vortex.back_pressure=150e5", "vortex.back_pressure"),
    ] {
        let e = load(&Source::Default, &[set]).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
    }
    let v = valve(&[]);
    assert!(v.operate(-1.0, 0.0, 0.0).is_err());
    assert!(v.operate(0.0, 95.0, 0.0).is_err());
    assert!(
        v.operate(10.0, 0.0, 0.0).is_err(),
        "a control flow no chamber pressure can pass"
    );
}
