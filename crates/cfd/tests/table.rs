//! The CFD results as the project's jet table: built only from converged cases, written
//! as HDF5 (with provenance) and CSV, and read back through phsv-jet — by the file
//! reader and by the valve's flow-force model — unchanged.

use phsv_cfd::CaseResult;
use phsv_cfd::table::{build, stiffness, stiffness_per_bar};
use phsv_jet::FlowForce;
use phsv_params::{BAR, Extrapolation, FlowForceModel, Interpolation, ValveParams};
use std::path::Path;

/// The stored sample result, moved to (x_d, p_s) with the force of `F = c P_s x_d`.
fn result(x_d: f64, p_s: f64, c: f64, converged: bool) -> CaseResult {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/samples/tiny-x50um-140bar");
    let text = std::fs::read_to_string(dir.join("phsv-case.json")).unwrap();
    let spec: phsv_cfd::CaseSpec = serde_json::from_str(&text).unwrap();
    let mut r = phsv_cfd::result::assess_case(&dir, &spec, "sample", Some(1.0)).unwrap();
    r.x_d_m = x_d;
    r.p_s_pa = p_s;
    r.force_n = c * (p_s / BAR) * x_d;
    r.recovery_1 = x_d / 1e-4;
    r.converged = converged;
    if !converged {
        r.not_converged_because = vec!["force varies".into()];
    }
    r
}

const C: f64 = 7.25; // N/m per bar

fn grid(skip: Option<(f64, f64)>) -> Vec<CaseResult> {
    let mut v = Vec::new();
    for p in [70e5, 100e5, 140e5] {
        for x in [-50e-6, -10e-6, 0.0, 10e-6, 50e-6] {
            let bad = skip.is_some_and(|(sx, sp)| sx == x && sp == p);
            v.push(result(x, p, C, !bad));
        }
    }
    v
}

/// Round trip: HDF5 and CSV read back by phsv-jet give the same nodes; the provenance
/// attributes are on the HDF5 root; the flow-force model of a parameter set pointing at
/// the file interpolates the nodes exactly.
#[test]
fn round_trip_through_phsv_jet() {
    let t = build("test", &grid(None), &[], &[]).unwrap();
    assert!(t.left_out.is_empty());
    let h5 = t.to_hdf5().unwrap();
    let back = phsv_jet::io::parse_hdf5(
        h5.clone(),
        "t.h5",
        Interpolation::Bilinear,
        Extrapolation::Error,
    )
    .unwrap();
    assert_eq!(back.force.x, t.table.force.x);
    assert_eq!(back.force.p, t.table.force.p);
    assert_eq!(back.force.values, t.table.force.values);
    assert_eq!(
        back.recovery.as_ref().unwrap().values,
        t.table.recovery.as_ref().unwrap().values
    );
    let csv = phsv_jet::io::parse_csv(
        &t.to_csv(),
        "t.csv",
        Interpolation::Bilinear,
        Extrapolation::Error,
    )
    .unwrap();
    assert_eq!(csv.force.values, t.table.force.values);
    let r = phsv_io::h5::Reader::from_bytes(h5.clone(), "t.h5").unwrap();
    assert_eq!(r.root_attr("openfoam_version").as_deref(), Some("v1912"));
    assert_eq!(
        r.root_attr("solver").as_deref(),
        Some("OpenFOAM v1912 pimpleFoam")
    );
    assert_eq!(r.root_attr("mesh_cells").as_deref(), Some("3845"));
    assert!(r.root_attr("residuals_max").unwrap().contains("p 1.239e-3"));
    let (band, shape) = r.read("cfd/force_band").unwrap();
    assert_eq!(shape, [3, 5]);
    assert!(band.iter().all(|b| *b > 0.0));

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cfd.h5");
    std::fs::write(&path, &h5).unwrap();
    let mut p = ValveParams::default();
    p.flow_force.model = FlowForceModel::Table;
    p.flow_force.table = Some(path.display().to_string());
    p.flow_force.extrapolation = phsv_params::Extrapolation::Error;
    let ff = FlowForce::from_params(&p, Path::new(".")).unwrap();
    for (x, ps) in [(10e-6, 100e5), (-50e-6, 70e5), (0.0, 140e5)] {
        let (f, _) = ff.eval(x, ps).unwrap();
        assert!((f - C * ps / BAR * x).abs() < 1e-15, "{x} {ps}: {f}");
    }
    // Outside the computed travel the table refuses (extrapolation = "error").
    assert!(ff.eval(60e-6, 140e5).is_err());
}

/// A case that did not converge is never tabulated: its deflector position is left out
/// (at every pressure, to keep the grid rectangular) and named.
#[test]
fn non_converged_cases_are_left_out() {
    let t = build("test", &grid(Some((10e-6, 100e5))), &[], &[]).unwrap();
    assert_eq!(t.table.force.x, [-50e-6, -10e-6, 0.0, 50e-6]);
    assert_eq!(t.left_out.len(), 2, "{:?}", t.left_out);
    assert!(t.left_out[0].contains("x_d = 10 um, P_s = 100 bar: not converged (force varies)"));
    assert!(t.left_out[1].contains("x_d = 10 um left out"));
    let mut all_bad = grid(None);
    for r in &mut all_bad {
        r.converged = false;
    }
    let e = build("test", &all_bad, &[], &[]).unwrap_err();
    assert!(e.to_string().contains("a table needs 2"), "{e}");
}

/// The least-squares K_ff through the origin recovers the slope of a linear table.
#[test]
fn stiffness_fit() {
    let t = build("test", &grid(None), &[], &[]).unwrap();
    for (p, k, kp) in stiffness(&t.table.force, 10e-6).unwrap() {
        assert!((k - C * p / BAR).abs() < 1e-9 * k, "{k}");
        assert!((kp - C).abs() < 1e-12, "{kp}");
    }
    assert!((stiffness_per_bar(&t.table.force, 50e-6).unwrap() - C).abs() < 1e-12);
    assert!(stiffness(&t.table.force, 1e-6).is_err());
}

/// Mirror completion of a sweep over x_d >= 0: antisymmetric force and recovery at the
/// added positions; a computed case at -x_d is kept, not replaced.
#[test]
fn mirror_completion() {
    let mut half: Vec<CaseResult> = grid(None).into_iter().filter(|r| r.x_d_m >= 0.0).collect();
    let mut computed = result(-10e-6, 140e5, C, true);
    computed.force_n = -1.234e-3;
    half.push(computed);
    let (all, added) = phsv_cfd::table::mirror(&half);
    assert_eq!(added, [-50e-6, -10e-6]);
    let t = build("test", &all, &[], &[]).unwrap();
    let f = &t.table.force;
    assert_eq!(f.x, [-50e-6, -10e-6, 0.0, 10e-6, 50e-6]);
    for ip in 0..f.p.len() {
        assert_eq!(f.node(0, ip), -f.node(4, ip));
        let r = t.table.recovery.as_ref().unwrap();
        assert_eq!(r.node(0, ip), -r.node(4, ip));
    }
    assert_eq!(
        f.node(1, 2),
        -1.234e-3,
        "the computed case at -10 µm, 140 bar is kept"
    );
    assert_eq!(f.node(1, 0), -f.node(3, 0));
}

/// Nodes whose single-phase flow falls below the vapour pressure are named in the
/// `cavitating` attribute with their area fraction and cavitation number; without the
/// check's record (cases made before it) the attribute says so rather than "none".
#[test]
fn cavitating_nodes_are_flagged() {
    let attr = |t: &phsv_cfd::table::CfdTable| {
        t.attrs
            .iter()
            .find(|(k, _)| k == "cavitating")
            .map(|(_, v)| v.clone())
            .unwrap()
    };
    let g = grid(None);
    let t = build("test", &g, &[], &[]).unwrap();
    assert!(attr(&t).starts_with("not recorded"), "{}", attr(&t));
    let mut g: Vec<CaseResult> = g
        .into_iter()
        .map(|mut r| {
            r.cavitating_area_fraction_1 = Some(0.0);
            r.cavitation_number_1 = 0.1;
            r
        })
        .collect();
    assert_eq!(attr(&build("test", &g, &[], &[]).unwrap()), "none");
    let k = g
        .iter()
        .position(|r| r.x_d_m == 10e-6 && r.p_s_pa == 140e5)
        .unwrap();
    g[k].cavitating_area_fraction_1 = Some(0.06);
    let a = attr(&build("test", &g, &[], &[]).unwrap());
    assert_eq!(
        a,
        "x_d 10.0 um, P_s 140 bar: 6.000 % of the area below the vapour pressure (sigma 0.100)"
    );
}
