//! `phsv fit` end to end: the JSON fields scripts rely on, the fragment the valve model
//! reads back, columns found by name, loops at several rates with the default model,
//! and bad input refused with a message naming the option or column (never a panic).

use std::path::{Path, PathBuf};

mod common;
use common::{json, phsv};

fn yan9a(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/measured/yan9a")
        .join(file)
}

fn refused(args: &[&str], dir: &Path, needle: &str) {
    let o = phsv(args, dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: message must name `{needle}`: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// `phsv fit` on the yan9a identification run with validation, thesis form: the JSON
/// fields, the honest pre-processing (nothing removed by default), and the fragment the
/// valve model reads back (its loop widens).
#[test]
fn fit_command_and_fragment() {
    let d = tempfile::tempdir().unwrap();
    let a = yan9a("Model_Vi_Do.csv");
    let b = yan9a("Test_Vi_Do_Di.csv");
    let v = json(
        &[
            "fit",
            a.to_str().unwrap(),
            "--input-column",
            "control_input_V",
            "--output-column",
            "cap_sensor_displacement_um_offset",
            "--time-column",
            "t_s_assumed_200Hz",
            "--validate",
            b.to_str().unwrap(),
            "--model",
            "thesis",
            "--json",
        ],
        d.path(),
    );
    assert_eq!(v["model"], "thesis");
    assert!(v["parameters"]["alpha"].is_number() && v["parameters"]["beta"].is_number());
    assert!(v["rms"].as_f64().unwrap() > 0.0);
    assert!(v["nrmse"].as_f64().unwrap() < 0.02);
    assert!(v["validation"][0]["nrmse"].as_f64().unwrap() < 0.025);
    assert!(v["preprocessing"]["steps"].as_array().unwrap().is_empty());
    assert!(
        v["preprocessing"]["rule"]
            .as_str()
            .unwrap()
            .contains("fit data's mean")
    );
    assert_eq!(v["straight_line"]["beaten"], true);
    for f in [
        "fit-loop.svg",
        "fit-residuals.svg",
        "fit-validation-0.svg",
        "fit-data.csv",
        "fit.h5",
    ] {
        assert!(d.path().join("phsv-out").join(f).exists(), "{f}");
    }
    let frag = d.path().join("phsv-out/hysteresis.toml");
    let l = json(&["loop", frag.to_str().unwrap(), "--json"], d.path());
    // The fragment carries the fit data's input range (issue 32 item 3), and a drive
    // beyond it warns, naming the key; within it the loop is quiet.
    let fitted = v["fitted_max_input"].as_f64().unwrap();
    assert!(fitted > 0.0);
    let text = std::fs::read_to_string(&frag).unwrap();
    assert!(text.contains("fitted_max_input_v = "), "{text}");
    let warned = l["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str()
            .unwrap()
            .contains("hysteresis.fitted_max_input_v")
    });
    assert_eq!(
        warned,
        30.0 > 1.001 * fitted,
        "{fitted} V: {}",
        l["warnings"]
    );
    let inside = format!("{}V", 0.9 * fitted);
    let q = json(
        &[
            "loop",
            frag.to_str().unwrap(),
            "--amplitude",
            &inside,
            "--json",
        ],
        d.path(),
    );
    assert!(
        q["warnings"].as_array().unwrap().is_empty(),
        "{}",
        q["warnings"]
    );
    let plain = json(&["loop", "--json"], d.path());
    assert!(
        l["hysteresis_percent"].as_f64().unwrap() > plain["hysteresis_percent"].as_f64().unwrap()
    );
    // With --remove-mean the fit data's mean is applied to both, and said so.
    let m = json(
        &[
            "fit",
            a.to_str().unwrap(),
            "--validate",
            b.to_str().unwrap(),
            "--model",
            "thesis",
            "--remove-mean",
            "--json",
        ],
        d.path(),
    );
    let shift = m["preprocessing"]["output_shift"].as_f64().unwrap();
    assert!((shift + 95.917).abs() < 0.01, "{shift}");
    let e0 = v["validation"][0]["nrmse"].as_f64().unwrap();
    let e1 = m["validation"][0]["nrmse"].as_f64().unwrap();
    assert!((e0 - e1).abs() < 1e-6, "{e0} vs {e1}");
}

/// The default model on loops at three drive rates, columns found by name, time column
/// named: the choice is explained, made on the fit file alone (the same with and without
/// `--validate`), and beats the thesis form by more than 10 % in validation.
#[test]
fn default_model_on_three_rates() {
    let d = tempfile::tempdir().unwrap();
    let mut files = vec![];
    for (k, f) in [1.0, 5.0, 25.0].into_iter().enumerate() {
        let l = phsv_fit::reference::synthetic_piezo_loop(f, 1 + k as u64);
        let p = d.path().join(format!("loop_{f}hz.csv"));
        std::fs::write(
            &p,
            phsv_io::csv_table::format(&["t", "V", "x_um"], &[&l.t, &l.input, &l.output]),
        )
        .unwrap();
        files.push(p.to_str().unwrap().to_string());
    }
    let v = json(
        &[
            "fit",
            &files[0],
            "--validate",
            &files[1],
            "--validate",
            &files[2],
            "--time-column",
            "t",
            "--json",
        ],
        d.path(),
    );
    let chosen = v["validation_nrmse"].as_f64().unwrap();
    let thesis = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["model"] == "thesis")
        .unwrap()["validation_nrmse"]
        .as_f64()
        .unwrap();
    assert!(chosen < 0.9 * thesis, "{chosen} vs {thesis}");
    assert!(
        v["selection"]["reason"]
            .as_str()
            .unwrap()
            .contains("lowest AICc")
    );
    let alone = json(
        &["fit", &files[0], "--time-column", "t", "--json"],
        d.path(),
    );
    assert_eq!(alone["selection"]["chosen"], v["selection"]["chosen"]);
    assert_eq!(alone["parameters"], v["parameters"]);
    assert_eq!(v["columns"]["input"], "V");
    assert_eq!(v["columns"]["output"], "x_um");
    assert!(v["time_s"].as_f64().unwrap() < 30.0);
    // A joint fit over two files gives one parameter set and an error per file.
    let j = json(
        &["fit", &files[0], &files[1], "--model", "creep", "--json"],
        d.path(),
    );
    assert_eq!(j["fit"].as_array().unwrap().len(), 2);
}

/// Bad options and data: refused with the option, column or file named.
#[test]
fn bad_input_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let a = yan9a("Model_Vi_Do.csv");
    let a = a.to_str().unwrap();
    refused(
        &["fit", a, "--output-scale", "0"],
        d.path(),
        "--output-scale 0",
    );
    refused(
        &["fit", a, "--input-scale", "nan"],
        d.path(),
        "--input-scale NaN",
    );
    refused(
        &["fit", a, "--input-scale", "0"],
        d.path(),
        "--input-scale 0",
    );
    refused(&["fit", a, "--keep-every", "0"], d.path(), "--keep-every 0");
    refused(
        &[
            "fit",
            a,
            "--input-column",
            "volts",
            "--output-column",
            "y",
            "--time-column",
            "t",
        ],
        d.path(),
        "volts",
    );
    std::fs::write(d.path().join("amb.csv"), "t,a,b\n0,1,2\n1,2,3\n2,3,5\n").unwrap();
    refused(&["fit", "amb.csv"], d.path(), "`a`, `b`");
    // A constant output (after scaling by a tiny factor it is still a loop; a constant
    // column is not).
    std::fs::write(d.path().join("flat.csv"), "t,V,x\n0,1,2\n1,2,2\n2,3,2\n").unwrap();
    refused(&["fit", "flat.csv"], d.path(), "constant");
    // HDF5 under a foreign extension is read by its signature, not refused as "not
    // UTF-8".
    let mut w = phsv_io::h5::Writer::new();
    let l = phsv_fit::reference::yan9a(phsv_fit::reference::YAN9A_IDENTIFICATION).unwrap();
    w.vector("t", &l.t, "s")
        .vector("V", &l.input, "V")
        .vector("x", &l.output, "um");
    std::fs::write(d.path().join("data.he5"), w.to_bytes().unwrap()).unwrap();
    let v = json(
        &["fit", "data.he5", "--model", "prandtl-ishlinskii", "--json"],
        d.path(),
    );
    assert!(v["nrmse"].as_f64().unwrap() < 0.02);
    // Nothing was left half-written.
    assert!(
        !d.path()
            .join("phsv-out")
            .join("fit-report.json.tmp")
            .exists()
    );
}

/// `phsv fit --inverse`: the compensator of the thesis form fitted to the yan9a
/// identification run, checked on the tracking run: the demand it computes from the
/// measured displacement is within 2 % of the input range of the voltage that produced it
/// (seen 1.5 %; the model's own validation error is 2.1 % of the output range), the model
/// tracks with it, and every file is written; without `--validate` it is checked on the
/// fit file and says so.
#[test]
fn fit_inverse_compensator() {
    let d = tempfile::tempdir().unwrap();
    let a = yan9a("Model_Vi_Do.csv");
    let b = yan9a("Test_Vi_Do_Di.csv");
    let cols = [
        "--input-column",
        "control_input_V",
        "--output-column",
        "cap_sensor_displacement_um_offset",
        "--model",
        "thesis",
        "--inverse",
        "--json",
    ];
    let mut args = vec![
        "fit",
        a.to_str().unwrap(),
        "--validate",
        b.to_str().unwrap(),
    ];
    args.extend(cols);
    args.extend(["--out", "inv"]);
    let v = json(&args, d.path());
    let inv = &v["inverse"];
    assert_eq!(inv["model"], "thesis");
    assert_eq!(inv["on"], "validation");
    let c = &inv["checks"][0];
    let demand = c["demand_nrmse"].as_f64().unwrap();
    assert!(demand > 0.0 && demand < 0.02, "{c}");
    assert!(c["tracking_nrmse"].as_f64().unwrap() < 1e-6, "{c}");
    assert_eq!(c["saturated"], 0);
    assert_eq!(inv["input_range"][0].as_f64(), Some(0.0));
    assert_eq!(inv["input_range"][1].as_f64(), Some(3.6));
    for f in [
        "inverse.json",
        "phsv_inverse.py",
        "inverse-data.csv",
        "inverse.h5",
        "fit-inverse.svg",
    ] {
        assert!(d.path().join("inv").join(f).is_file(), "{f}");
    }
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("inv/inverse.json")).unwrap())
            .unwrap();
    assert!(model["fitted"]["Thesis"]["d_v"].is_number(), "{model}");
    assert_eq!(model["evaluator"], "phsv_inverse.py");
    // Without a validation file: checked on the fit data, not a prediction.
    let mut args = vec!["fit", a.to_str().unwrap()];
    args.extend(cols);
    args.extend(["--out", "inv-fit"]);
    let v = json(&args, d.path());
    assert_eq!(v["inverse"]["on"], "fit");
}
