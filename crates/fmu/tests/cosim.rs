//! The FMU's integrator against `phsv_valve::simulate` with the same demand.

use phsv_fmu::Instance;
use phsv_valve::{Input, SimOptions, ValveModel, idx, simulate};

fn instance(overrides: &[&str]) -> (Instance, ValveModel) {
    let p = phsv_params::load(&phsv_params::Source::Default, overrides).unwrap();
    let text = toml::to_string(&p).unwrap();
    let mut i = Instance::from_text(text, std::path::Path::new(".")).unwrap();
    i.setup(0.0).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    (i, ValveModel::new(&p).unwrap())
}

fn run(i: &mut Instance, h: f64, n: usize, v: &dyn Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let (mut ts, mut xs) = (vec![0.0], vec![0.0]);
    for k in 0..n {
        let t = k as f64 * h;
        i.set_real(&[0], &[v(t)]).unwrap();
        i.do_step(t, h).unwrap();
        let mut x = [0.0];
        i.get_real(&[10], &mut x).unwrap();
        ts.push(t + h);
        xs.push(x[0]);
    }
    (ts, xs)
}

#[test]
fn piecewise_linear_demand_matches_simulate() {
    let (mut i, m) = instance(&[]);
    let h = 1e-5;
    let n = 5000;
    let v = |t: f64| {
        if t < 1e-4 {
            15.0 * (1.0 - (std::f64::consts::PI * t / 1e-4).cos())
        } else {
            30.0
        }
    };
    let (ts, xs) = run(&mut i, h, n, &v);
    let knots: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
    let input = Input::Samples {
        v: knots.iter().map(|&t| v(t)).collect(),
        t: knots.clone(),
    };
    let tr = simulate(
        &m,
        &input,
        &SimOptions {
            t_end: ts[n],
            t_out: ts.clone(),
            initial: None,
            max_steps: 1_000_000,
        },
    )
    .unwrap();
    let xn = tr.component(idx::XS);
    let peak = xn.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let err = xs
        .iter()
        .zip(&xn)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("err {err:e} peak {peak:e} rel {}", err / peak);
    let smooth = simulate(
        &m,
        &Input::Step {
            amplitude: 30.0,
            rise: 1e-4,
        },
        &SimOptions {
            t_end: ts[n],
            t_out: ts.clone(),
            initial: None,
            max_steps: 1_000_000,
        },
    )
    .unwrap()
    .component(idx::XS);
    let e2 = xn
        .iter()
        .zip(&smooth)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("samples vs raised cosine {}", e2 / peak);
    assert!(err <= 1e-4 * peak);
}

fn table_instance() -> Instance {
    let table = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/tables/synthetic-jet-table.csv"
    );
    let p = phsv_params::load(
        &phsv_params::Source::Default,
        &[
            "flow_force.model=table",
            &format!("flow_force.table=\"{table}\""),
            "flow_force.extrapolation=error",
        ],
    )
    .unwrap();
    let mut i =
        Instance::from_text(toml::to_string(&p).unwrap(), std::path::Path::new("/")).unwrap();
    i.setup(0.0).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    i
}

#[test]
fn a_failed_step_keeps_the_last_good_state_and_says_so() {
    let mut i = table_instance();
    i.set_real(&[0], &[30.0]).unwrap();
    i.do_step(0.0, 5e-3).unwrap();
    let mut before = [0.0; 6];
    i.get_real(&[10, 11, 12, 13, 14, 15], &mut before).unwrap();
    // 50 bar of supply lies outside the table's 70-280 bar (extrapolation = error).
    i.set_real(&[1], &[50e5]).unwrap();
    let e = i.do_step(5e-3, 1e-3).unwrap_err().to_string();
    assert!(e.contains("kept") && e.contains("t = 0.005"), "{e}");
    assert!((i.time() - 5e-3).abs() < 1e-15);
    let mut after = [0.0; 6];
    i.get_real(&[10, 11, 12, 13, 14, 15], &mut after).unwrap();
    assert_eq!(before[..4], after[..4]);
    // Back in range, the instance steps on from the kept state.
    i.set_real(&[1], &[140e5]).unwrap();
    i.do_step(5e-3, 1e-3).unwrap();
    assert!((i.time() - 6e-3).abs() < 1e-15);
}

#[test]
fn bad_input_is_refused_by_name_and_nothing_changes() {
    let (mut i, _) = instance(&[]);
    let e = i
        .set_real(&[0, 3], &[1.0, f64::NAN])
        .unwrap_err()
        .to_string();
    assert!(e.contains("load_pressure_a") && e.contains("NaN"), "{e}");
    let mut v = [0.0];
    i.get_real(&[0], &mut v).unwrap();
    assert_eq!(
        v[0], 0.0,
        "the demand must not change when another value is refused"
    );
    let e = i.set_real(&[77], &[1.0]).unwrap_err().to_string();
    assert!(e.contains("unknown value reference 77"), "{e}");
    let e = i.set_real(&[100], &[1.0]).unwrap_err().to_string();
    assert!(e.contains("bimorph.d31") && e.contains("fixed"), "{e}");
    let e = i.set_real(&[10], &[1.0]).unwrap_err().to_string();
    assert!(e.contains("spool_position") && e.contains("output"), "{e}");
    let e = i.do_step(1.0, 1e-3).unwrap_err().to_string();
    assert!(e.contains("t = 1"), "{e}");
}

#[test]
fn a_parameter_set_before_initialisation_is_validated_by_key() {
    let p = phsv_params::ValveParams::default();
    let mut i =
        Instance::from_text(toml::to_string(&p).unwrap(), std::path::Path::new(".")).unwrap();
    i.setup(0.0).unwrap();
    i.enter_initialization().unwrap();
    // `spool.mass` is a parameter: find its reference by name.
    let vr = (100..200)
        .find(|&r| i.name(r).is_ok_and(|n| n == "spool.mass"))
        .unwrap();
    i.set_real(&[vr], &[-1.0]).unwrap();
    let e = i.exit_initialization().unwrap_err().to_string();
    assert!(e.contains("spool.mass") && e.contains("-1"), "{e}");
}

#[test]
fn the_guid_must_match_the_resources() {
    let dir = tempfile::tempdir().unwrap();
    let text = toml::to_string(&phsv_params::ValveParams::default()).unwrap();
    std::fs::write(dir.path().join("parameters.toml"), &text).unwrap();
    let e = Instance::new(dir.path(), "{not-this-one}")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("{not-this-one}") && e.contains("does not match"),
        "{e}"
    );
    Instance::new(dir.path(), &phsv_fmu::variables::guid(&text)).unwrap();
}

#[test]
fn load_pressures_change_the_flows_and_the_integrator_returns_to_the_communication_point() {
    let (mut i, _) = instance(&[]);
    i.set_real(&[0], &[30.0]).unwrap();
    for k in 0..20 {
        i.do_step(k as f64 * 1e-3, 1e-3).unwrap();
    }
    let mut q = [0.0; 2];
    i.get_real(&[14, 15], &mut q).unwrap();
    assert!(q[0] > 0.0 && (q[0] + q[1]).abs() < 1e-12 * q[0], "{q:?}");
    // Port A loaded to 100 bar, B at 30 bar: each open edge passes the orifice law of its
    // own drop (Eq 67's law), so Q_A scales by sqrt(40/67.5) and Q_B by sqrt(25/67.5)
    // (the spool moves a little with the changed flow force: 2 %).
    i.set_real(&[3, 4], &[100e5, 30e5]).unwrap();
    i.do_step(20e-3, 1e-3).unwrap();
    let mut l = [0.0; 2];
    i.get_real(&[14, 15], &mut l).unwrap();
    let (ra, rb) = (l[0] / q[0], l[1] / q[1]);
    assert!((ra / (40.0f64 / 67.5).sqrt() - 1.0).abs() < 0.02, "{ra}");
    assert!((rb / (25.0f64 / 67.5).sqrt() - 1.0).abs() < 0.02, "{rb}");
    let (_, restarts) = i.solver_statistics().unwrap();
    assert_eq!(restarts, 1);
}

/// Issue 30 W1: communication steps far below the drive delay (10 µs steps, 50 ms delay:
/// 5000 demand values inside the delay). A 30 V step must reach the spool as with long
/// steps; a history that kept only its newest 4096 values left the spool at 0 m.
#[test]
fn communication_steps_far_below_the_delay_keep_the_delayed_demand() {
    let (mut fine, _) = instance(&["drive.delay=0.05"]);
    let (ts, xs) = run(&mut fine, 1e-5, 8000, &|_| 30.0);
    let (mut coarse, _) = instance(&["drive.delay=0.05"]);
    let (tc, xc) = run(&mut coarse, 1e-3, 80, &|_| 30.0);
    assert!((ts[8000] - tc[80]).abs() < 1e-12);
    let (a, b) = (xs[8000], xc[80]);
    assert!(b > 1e-4, "coarse steps: spool {b} m after 80 ms");
    assert!(
        (a - b).abs() < 1e-3 * b,
        "10 µs steps {a} m, 1 ms steps {b} m"
    );
}

/// Issue 30 W2, W3: inputs outside their physical range are refused by name with the
/// range (a 1e12 Pa load pressure and a 1e6 V demand gave a spool at −1.5e288 m with
/// fmi2OK; 1e10 Pa supply was taken although the parameters cap pressures at 1e9 Pa), and
/// a step that cannot advance the time is refused (from t = 1e20 s, 200 "OK" steps of
/// 1 ms left the time where it was).
#[test]
fn inputs_are_range_checked_and_every_step_advances_the_time() {
    let (mut i, _) = instance(&[]);
    for (vr, v, name) in [
        (0, 1e6, "demand_voltage"),
        (1, 1e10, "supply_pressure"),
        (4, 1e12, "load_pressure_b"),
        (3, -1.0, "load_pressure_a"),
    ] {
        let e = i.set_real(&[vr], &[v]).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("must be within"), "{e}");
    }
    i.set_real(&[0], &[300.0]).unwrap();
    let p = phsv_params::ValveParams::default();
    let mut late =
        Instance::from_text(toml::to_string(&p).unwrap(), std::path::Path::new(".")).unwrap();
    late.setup(1e20).unwrap();
    late.enter_initialization().unwrap();
    late.exit_initialization().unwrap();
    let e = late.do_step(1e20, 1e-3).unwrap_err().to_string();
    assert!(e.contains("cannot advance the time"), "{e}");
}
