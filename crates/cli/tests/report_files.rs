//! The files of one default report (`phsv report`, run once for all the checks here):
//!
//! * one unit convention: every numeric key of `summary.json` either names its unit
//!   (`_hz`, `_pa`, `_m_per_v`, …) or is one of the keys fixed by earlier releases, listed
//!   with its unit in docs/files.md ("Units in files and JSON");
//! * `results.h5` read by the reference HDF5 library (h5py) and pandas:
//!   `.ci/h5_interop.py` checks str attributes, units, rank-0 scalars, dimension scales,
//!   tables as DataFrames and agreement with `summary.json`. CI installs h5py and pandas;
//!   on a machine without them the test says so and fails only when `CI` is set;
//! * the figures pass the visual check (`.ci/visual.py`): text at least 12 px at the
//!   display size, no legend box over a curve, marker or bar, no stair-stepped curve.
//!   Needs only python3 (no browser: `--no-browser`); CI also renders the page.

mod common;

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The default report's folder, made by the first test that asks for it.
fn default_report() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_files");
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let o = common::phsv(&["report", "--quiet", "--out", "r"], &d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        d.join("r")
    })
}

/// The interpreter `build.rs` found (the Python tests are ignored where there is none).
fn python() -> &'static str {
    option_env!("PHSV_PYTHON_FOUND").unwrap_or("python3")
}

/// Unit suffixes a new key may end in.
const SUFFIXES: &[&str] = &[
    "_hz", "_rad_s", "_pa", "_m", "_m2", "_m3", "_m4", "_m3_s", "_m2_s", "_s", "_v", "_n", "_n_m",
    "_kg", "_deg", "_rad", "_percent", "_m_per_v", "_m_per_n", "_n_per_v", "_n_per_m", "_per_s",
    "_si",
];

fn documented() -> BTreeSet<String> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/files.md"))
            .expect("docs/files.md");
    let begin = readme
        .find("<!-- json-legacy-keys:begin -->")
        .expect("legacy key table");
    let end = readme
        .find("<!-- json-legacy-keys:end -->")
        .expect("end of the table");
    readme[begin..end]
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(str::to_string)
        .collect()
}

fn walk(v: &Value, path: &str, key: &str, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                walk(x, &format!("{path}.{k}"), k, out);
            }
        }
        Value::Array(a) => {
            for x in a {
                walk(x, &format!("{path}[]"), key, out);
            }
        }
        Value::Number(_) => out.push((path.to_string(), key.to_string())),
        _ => {}
    }
}

#[test]
fn every_numeric_key_of_summary_json_names_its_unit_or_is_documented() {
    let s: Value = serde_json::from_str(
        &std::fs::read_to_string(default_report().join("summary.json")).unwrap(),
    )
    .unwrap();
    let doc = documented();
    assert!(
        doc.len() > 40,
        "the docs/files.md table lists {} keys",
        doc.len()
    );
    let mut keys = Vec::new();
    walk(&s, "", "", &mut keys);
    assert!(keys.len() > 50, "{} numeric values", keys.len());
    let bad: BTreeSet<&str> = keys
        .iter()
        // The fitted parameters are named by the model (their units in fit-report.json).
        .filter(|(p, _)| !p.contains(".parameters."))
        .filter(|(_, k)| !SUFFIXES.iter().any(|s| k.ends_with(s)) && !doc.contains(k))
        .map(|(p, _)| p.as_str())
        .collect();
    assert!(bad.is_empty(), "numeric keys without a unit: {bad:?}");
    // The new SI keys beside the display-unit ones agree.
    let b = &s["bode"][0];
    let bar = b["supply_pressure_bar"].as_f64().unwrap();
    assert!((b["supply_pressure_pa"].as_f64().unwrap() - bar * 1e5).abs() < 1e-6);
    let p = &s["linear"]["poles"][0];
    let wn = p["natural_frequency"].as_f64().unwrap();
    let hz = p["natural_frequency_hz"].as_f64().unwrap();
    assert!((wn / (2.0 * std::f64::consts::PI) - hz).abs() <= 1e-12 * hz);
}

#[test]
fn a_key_without_a_unit_would_be_refused() {
    // The check itself can fail: an invented key is neither suffixed nor documented.
    let doc = documented();
    for k in ["bandwidth", "pressure", "delay"] {
        assert!(
            !doc.contains(k) && !SUFFIXES.iter().any(|s| k.ends_with(s)),
            "{k}"
        );
    }
}

#[test]
#[cfg_attr(
    not(phsv_h5py_pandas),
    ignore = "needs python3 with h5py, pandas and numpy (pip install h5py pandas; then rebuild)"
)]
fn h5py_and_pandas_read_the_report_file() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.ci/h5_interop.py");
    let out = Command::new(python())
        .arg(script)
        .arg(default_report())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[cfg_attr(
    not(phsv_python),
    ignore = "needs python3 (the figure check .ci/visual.py)"
)]
fn the_report_figures_pass_the_visual_check() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.ci/visual.py");
    let out = Command::new(python())
        .arg(script)
        .arg(default_report())
        .arg("--no-browser")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("no legend over data"), "{text}");
}
