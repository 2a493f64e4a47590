//! Parsing OpenFOAM v1912 outputs, on real samples from a run of `phsv cfd sweep`
//! (`tests/samples/tiny-x50um-140bar`: the Mark-1 section at x_d = 50 µm, 140 bar, on
//! the 10 µm study mesh; function-object files complete, solver logs with their middle
//! cut out). The expected numbers were computed from the same files by an independent
//! script (time-step-weighted means over the last half of the run).

use phsv_cfd::parse::{parse_check_mesh, parse_series, parse_solver_log, read_series};
use phsv_cfd::result::assess_case;
use phsv_cfd::{CaseSpec, CfdError};
use std::path::{Path, PathBuf};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/samples/tiny-x50um-140bar")
}

fn spec() -> CaseSpec {
    let text = std::fs::read_to_string(sample().join("phsv-case.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The forces file: vector groups become columns; the first row as written.
#[test]
fn forces_file() {
    let f = sample().join("transient/postProcessing/deflectorForce/0/force.dat");
    let s = read_series(&f).unwrap();
    assert_eq!(
        s.columns,
        [
            "Time",
            "total_x",
            "total_y",
            "total_z",
            "pressure_x",
            "pressure_y",
            "pressure_z",
            "viscous_x",
            "viscous_y",
            "viscous_z"
        ]
    );
    assert_eq!(s.rows.len(), 582);
    assert_eq!(s.rows[0][0], 5.853087504e-09);
    assert_eq!(s.rows[0][1], 6.5846790661e-02);
    assert_eq!(s.rows[0][7], -2.6839620978e-02);
    // total = pressure + viscous, to the printed precision (11 digits).
    for r in &s.rows {
        assert!((r[1] - r[4] - r[7]).abs() <= 1e-10 * r[4].abs().max(r[7].abs()).max(1e-3));
    }
}

/// surfaceFieldValue and fieldMinMax files: names with parentheses kept.
#[test]
fn flow_and_pressure_files() {
    let s = read_series(
        &sample().join("transient/postProcessing/flowReceiverA/0/surfaceFieldValue.dat"),
    )
    .unwrap();
    assert_eq!(s.columns, ["Time", "sum(phi)"]);
    assert_eq!(s.rows[0], [5.853087504e-09, 8.5897050684e-07]);
    let s = read_series(&sample().join("transient/postProcessing/pressureRange/0/fieldMinMax.dat"))
        .unwrap();
    assert_eq!(s.columns, ["Time", "min(p)", "max(p)"]);
    assert_eq!(
        s.rows[1],
        [1.287597016e-08, -6.7535515322e+03, 1.1174633162e+04]
    );
}

/// The solver log: version, steps, first-solve residuals (U: largest component), end.
#[test]
fn solver_log() {
    let p = sample().join("log.pimpleFoam");
    let log = parse_solver_log(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
    assert_eq!(log.version, "v1912");
    assert!(log.ended);
    assert_eq!(log.last_time, 2e-5);
    let r = log.final_residuals();
    assert_eq!(r["U"], 0.0004400259638);
    assert_eq!(r["p"], 0.001239026353);
    assert_eq!(r["k"], 0.0006712500657);
    assert_eq!(r["omega"], 0.0001567879579);
    assert_eq!(log.execution_time_s, 8.66);
    let p = sample().join("log.simpleFoam");
    let log = parse_solver_log(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
    assert!(log.ended);
    assert_eq!(log.last_time, 300.0);
}

/// checkMesh: cells, quality, verdict.
#[test]
fn check_mesh_log() {
    let p = sample().join("log.checkMesh");
    let m = parse_check_mesh(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
    assert_eq!(m.cells, 3845);
    assert!(m.ok);
    assert_eq!(m.failed, 0);
    assert_eq!(m.max_non_orthogonality_deg, 10.6965108);
    assert_eq!(m.max_skewness, 0.2016479401);
}

/// The whole assessment of the sample: converged, the window means as computed
/// independently, and the conservation the solver must satisfy — supply flow out through
/// the return (mass), and the loop flow down receiver a coming back up receiver b.
#[test]
fn assessment_of_the_sample() {
    let r = assess_case(&sample(), &spec(), "sample", None).unwrap();
    assert!(r.converged, "{:?}", r.not_converged_because);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(r.force_n, -0.010192776341304534) < 1e-12,
        "{}",
        r.force_n
    );
    assert!(rel(r.force_band_n, 0.0012850569378000005) < 1e-9);
    assert!(rel(r.supply_flow_m3_s, 4.0003775418975504e-06) < 1e-12);
    assert!(rel(r.recovery_1, 0.21891477539489385) < 1e-12);
    assert!(rel(r.min_pressure_pa, -7649313.7590944) < 1e-9);
    assert!(rel(r.return_flow_m3_s, r.supply_flow_m3_s) < 1e-9, "mass");
    assert!(
        rel(-r.receiver_b_flow_m3_s, r.receiver_a_flow_m3_s) < 1e-9,
        "loop"
    );
    assert_eq!(r.cells, 3845);
    assert_eq!(r.solver, "pimpleFoam");
    assert_eq!((r.window_start, r.window_end), (1e-5, 2e-5));
}

/// Malformed outputs: errors name the file and the line.
#[test]
fn malformed_outputs() {
    let f = Path::new("force.dat");
    let e = parse_series("# Time a b\n1 2\n", f)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("force.dat") && e.contains("line 2") && e.contains("2 values for 3"),
        "{e}"
    );
    let e = parse_series("1 2 3\n", f).unwrap_err().to_string();
    assert!(e.contains("line 1") && e.contains("header"), "{e}");
    let e = parse_series("", f).unwrap_err().to_string();
    assert!(e.contains("no `# Time"), "{e}");
    let e = parse_series("# Time a\n1 nan\n", f)
        .unwrap_err()
        .to_string();
    assert!(e.contains("column `a` is NaN"), "{e}");
    let l = Path::new("log.simpleFoam");
    let e = parse_solver_log(
        "Time = 1\n\n--> FOAM FATAL ERROR:\n    Maximum number of iterations exceeded\n",
        l,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("Maximum number of iterations"), "{e}");
    let e = parse_solver_log("Starting time loop\n", l)
        .unwrap_err()
        .to_string();
    assert!(e.contains("did not iterate"), "{e}");
    let e = parse_check_mesh("Checking geometry...\n", Path::new("log.checkMesh")).unwrap_err();
    assert!(e.to_string().contains("cells:"), "{e}");
}

/// An edit of a record's rows.
type RowEdit = dyn Fn(Vec<String>) -> Vec<String>;

/// Copy of the sample case with its force record replaced by `edit` of its rows.
fn edited_sample(edit: impl Fn(Vec<String>) -> Vec<String>) -> tempfile::TempDir {
    fn copy(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            let dst = to.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                copy(&e.path(), &dst);
            } else {
                std::fs::copy(e.path(), dst).unwrap();
            }
        }
    }
    let d = tempfile::tempdir().unwrap();
    copy(&sample(), d.path());
    let f = d
        .path()
        .join("transient/postProcessing/deflectorForce/0/force.dat");
    let text = std::fs::read_to_string(&f).unwrap();
    let (head, rows): (Vec<String>, Vec<String>) = text
        .lines()
        .map(str::to_string)
        .partition(|l| l.starts_with('#'));
    let mut out = head;
    out.extend(edit(rows));
    std::fs::write(&f, out.join("\n") + "\n").unwrap();
    d
}

/// Issue 30 W14: a force record of one row, a constant 1e5 N, or a reversed time was
/// judged converged and tabulated; each is now not converged, with the reason.
#[test]
fn implausible_force_records_are_not_converged() {
    let cases: [(&str, Box<RowEdit>); 3] = [
        (
            "samples in its averaging window",
            Box::new(|r| r[r.len() - 1..].to_vec()),
        ),
        (
            "beyond 10 times the section's force scale",
            Box::new(|r| {
                r.iter()
                    .map(|l| {
                        let t = l.split_whitespace().next().unwrap();
                        format!("{t}\t(-1e5 0 0)\t(-1e5 0 0)\t(0 0 0)")
                    })
                    .collect()
            }),
        ),
        (
            "time is not increasing",
            Box::new(|mut r| {
                let n = r.len();
                r.swap(n - 2, n - 1);
                r
            }),
        ),
    ];
    for (why, edit) in cases {
        let d = edited_sample(edit);
        let r = assess_case(d.path(), &spec(), "sample", None).unwrap();
        assert!(!r.converged, "{why}");
        assert!(
            r.not_converged_because.iter().any(|m| m.contains(why)),
            "`{why}` not in {:?}",
            r.not_converged_because
        );
    }
}

/// Judging again: no other tolerance gives the stored result back unchanged; a force
/// tolerance far below the sample's drift makes it not converged and is recorded; a
/// residual tolerance is recorded (it judges steady runs only: the sample is
/// time-resolved, so its verdict stands); an impossible tolerance is refused naming the
/// option.
#[test]
fn finished_cases_are_judged_again() {
    use phsv_cfd::sweep::{Tolerances, rejudge};
    let r = assess_case(&sample(), &spec(), "sample", None).unwrap();
    assert_eq!(rejudge(&sample(), &r, Tolerances::default()).unwrap(), r);
    let strict = Tolerances {
        force: Some(1e-9),
        ..Default::default()
    };
    let s = rejudge(&sample(), &r, strict).unwrap();
    assert!(!s.converged);
    assert_eq!(s.monitor_tolerance, 1e-9);
    let res = Tolerances {
        residual: Some(1e-3),
        ..Default::default()
    };
    let q = rejudge(&sample(), &r, res).unwrap();
    assert!(q.converged);
    assert_eq!(q.residual_tolerance, 1e-3);
    let bad = Tolerances {
        residual: Some(-1.0),
        ..Default::default()
    };
    match rejudge(&sample(), &r, bad) {
        Err(CfdError::Setting { key, .. }) => assert_eq!(key, "--residual-tolerance"),
        other => panic!("{other:?}"),
    }
}
