//! The `phsv` binary end to end: published numbers through `--json`, bad input refused
//! with a message and a non-zero exit (never a panic), the report, shards and merge.

use serde_json::Value;
use std::path::Path;

mod common;
use common::{json, phsv};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Table 3-2 (L_d = 6 mm) within 1 %, FEM within 1e-4 of analytic, 16.3 N mm at 30 V.
#[test]
fn stiffness_json_matches_table_3_2() {
    let d = tempfile::tempdir().unwrap();
    let v = json(
        &["stiffness", "--preset", "mark1-table3-1", "--json"],
        d.path(),
    );
    let a = &v["analytic"];
    let g = |k: &str| a[k].as_f64().unwrap();
    for (k, scale, expect) in [
        ("k1", 30e3, 0.178),
        ("k2", 1e3, 0.142),
        ("k3", 1e3, 0.282),
        ("n1", 30e3, 0.368),
        ("n2", 1e3, 0.282),
        ("n3", 1e3, 0.947),
    ] {
        assert!(rel(g(k) * scale, expect) < 0.01, "{k}: {}", g(k) * scale);
        let fem = v["fem"][k].as_f64().unwrap();
        assert!(rel(fem, g(k)) < 1e-4, "FEM {k}: {fem} vs {}", g(k));
    }
    assert!(v["fem"]["elements"].as_u64().unwrap() > 0);
    assert!(rel(v["piezo_moment_30v"].as_f64().unwrap(), 16.3e-3) < 0.005);
    assert!(d.path().join("phsv-out/stiffness.svg").exists());
}

fn refused(toml: &str, key: &str) {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("bad.toml"), toml).unwrap();
    for cmd in ["stiffness", "params", "bode", "report"] {
        let o = phsv(&[cmd, "bad.toml"], d.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{cmd}: exit {:?}, stderr {err}",
            o.status.code()
        );
        assert!(err.contains(key), "{cmd}: message must name `{key}`: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Nothing was computed or written.
    assert!(!d.path().join("phsv-out").exists());
}

#[test]
fn negative_length_is_refused() {
    refused("[feedback_wire]\nlength = -0.01\n", "feedback_wire.length");
}

#[test]
fn nan_is_refused() {
    refused("[deflector]\nmass = nan\n", "deflector.mass");
}

#[test]
fn unknown_key_is_refused() {
    refused("[spool]\narea = 3.43e-5\ncolour = 2\n", "spool.colour");
}

#[test]
fn slot_not_narrower_than_jet_is_refused() {
    refused(
        "[first_stage]\nslot_width = 2e-4\n",
        "first_stage.slot_width",
    );
}

#[test]
fn return_at_supply_is_refused() {
    refused(
        "[operating]\nreturn_pressure = 140e5\n",
        "operating.return_pressure",
    );
}

#[test]
fn unknown_set_key_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let o = phsv(&["step", "--set", "spool.diameter=3"], d.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("spool.diameter"));
}

#[test]
fn valve_commands_give_their_json_fields() {
    let d = tempfile::tempdir().unwrap();
    let s = json(&["step", "--json"], d.path());
    assert!(rel(s["steady_state"].as_f64().unwrap(), 0.2e-3) < 0.05);
    assert!(s["time_constant"].as_f64().unwrap() > 0.0);
    let b = json(
        &["bode", "--json", "--pressures", "140,70", "--points", "20"],
        d.path(),
    );
    for k in ["bandwidth_3db_hz", "phase_90_hz", "low_frequency_gain"] {
        assert!(b[k].as_f64().unwrap() > 0.0, "{k}");
    }
    let p0 = &b["points"][0];
    assert!(
        p0["frequency_hz"].is_number()
            && p0["magnitude"].is_number()
            && p0["phase_deg"].is_number()
    );
    assert_eq!(b["pressures"].as_array().unwrap().len(), 2);
    let l = json(&["loop", "--json"], d.path());
    assert!(
        l["hysteresis_percent"].is_number() && rel(l["stroke"].as_f64().unwrap(), 0.4e-3) < 0.05
    );
    let lin = json(&["linear", "--json", "--amplitude", "0"], d.path());
    assert_eq!(lin["poles"].as_array().unwrap().len(), 6);
    assert!(lin["poles"][0]["re"].is_number() && lin["poles"][0]["im"].is_number());
    assert!(lin["zeros"].is_array() && lin["dc_gain"].as_f64().unwrap() > 0.0);
    assert!(
        rel(lin["reduced"]["gain"].as_f64().unwrap(), 1.97e-3) < 0.03
            && rel(lin["reduced"]["pole"].as_f64().unwrap(), 284.4) < 0.03
    );
    let t = json(
        &[
            "tradeoff",
            "--length-ratio",
            "2.1",
            "--stiffness-ratio",
            "28",
            "--guide-ratio",
            "1.4",
            "--json",
        ],
        d.path(),
    );
    assert!(
        rel(t["bandwidth_hz"].as_f64().unwrap(), 60.0) < 0.05
            && rel(t["stroke"].as_f64().unwrap(), 0.5e-3) < 0.05
    );
    let j = json(&["jet", "--json"], d.path());
    assert_eq!(j["model"], "linear");
    assert!(rel(j["stiffness"].as_f64().unwrap(), 1470.0) < 1e-12);
    assert!(
        j["curves"][0]["supply_pressure"].is_number()
            && j["curves"][0]["x_d"].is_array()
            && j["curves"][0]["force"].is_array()
    );
}

/// A table model selected in a parameter file (relative to the file) drives the valve.
#[test]
fn table_flow_force_from_a_parameter_file() {
    let d = tempfile::tempdir().unwrap();
    let o = phsv(&["jet", "generate", "tables/synthetic.h5"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(
        d.path().join("tables/valve.toml"),
        "[flow_force]\nmodel = \"table\"\ntable = \"synthetic.h5\"\n",
    )
    .unwrap();
    let j = json(&["jet", "tables/valve.toml", "--json"], d.path());
    assert_eq!(j["model"], "table");
    assert!(
        rel(j["stiffness"].as_f64().unwrap(), 1470.0) < 1e-3,
        "{}",
        j["stiffness"]
    );
    let s = json(&["step", "tables/valve.toml", "--json"], d.path());
    assert!(rel(s["steady_state"].as_f64().unwrap(), 0.2e-3) < 0.05);
    let o = phsv(
        &[
            "jet",
            "convert",
            "tables/synthetic.h5",
            "tables/synthetic.csv",
        ],
        d.path(),
    );
    assert!(o.status.success());
    let back = phsv(
        &["jet", "convert", "tables/synthetic.csv", "tables/again.h5"],
        d.path(),
    );
    assert!(back.status.success());
}

/// Four shards merged equal the single-process grid bit for bit.
#[test]
fn sharded_sweep_merges_bit_for_bit() {
    let d = tempfile::tempdir().unwrap();
    let grid = ["tradeoff", "--grid", "--nx", "37", "--ny", "41", "--quiet"];
    let one = phsv(&[&grid[..], &["--output", "single.h5"]].concat(), d.path());
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let mut shards = vec![];
    for i in 0..4 {
        let name = format!("s{i}.h5");
        let s = format!("{i}/4");
        let o = phsv(
            &[&grid[..], &["--shard", &s, "--output", &name]].concat(),
            d.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        shards.push(name);
    }
    let mut args = vec!["merge", "merged.h5"];
    args.extend(shards.iter().map(String::as_str));
    assert!(phsv(&args, d.path()).status.success());
    assert_eq!(
        std::fs::read(d.path().join("single.h5")).unwrap(),
        std::fs::read(d.path().join("merged.h5")).unwrap()
    );
    // A missing shard is refused.
    let o = phsv(&["merge", "bad.h5", "s0.h5", "s1.h5"], d.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
}

/// The main job on the default: every section filled, headline numbers in summary.json;
/// Mark-2's report shows its own numbers.
#[test]
fn report_default_and_mark2() {
    let d = tempfile::tempdir().unwrap();
    let o = phsv(&["report", "--quiet", "--out", "r1"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(d.path().join("r1/index.html")).unwrap();
    for id in [
        "params",
        "stiffness",
        "jet",
        "nonlinear",
        "bode",
        "linear",
        "tradeoff",
        "thesis",
    ] {
        assert!(
            html.contains(&format!("id=\"{id}\"")),
            "section {id} missing"
        );
    }
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r1/summary.json")).unwrap())
            .unwrap();
    let figures = s["figures"].as_u64().unwrap() as usize;
    assert!(figures >= 7);
    assert_eq!(
        html.matches("<svg").count(),
        figures,
        "every figure is inline SVG"
    );
    // Self-contained: nothing is fetched (the SVG namespace URI is a name, not a fetch).
    for fetch in [
        "src=\"http",
        "href=\"http",
        "<link",
        "<script src",
        "url(http",
    ] {
        assert!(!html.contains(fetch), "the page loads `{fetch}...`");
    }
    assert!(rel(s["step"]["steady_state"].as_f64().unwrap(), 0.2e-3) < 0.05);
    assert!(rel(s["bode"][0]["bandwidth_3db_hz"].as_f64().unwrap(), 40.0) < 0.1);
    assert!(s["linear"]["poles"].as_array().unwrap().len() == 6);
    assert!(s["stiffness"]["analytic"]["k4"].is_number());
    assert!(s["loop"]["hysteresis_percent"].is_number());
    assert_eq!(s["prototype"], "Mark-1");
    assert!(d.path().join("r1/results.h5").exists());
    let o = phsv(
        &["report", "--quiet", "--preset", "mark2", "--out", "r2"],
        d.path(),
    );
    assert!(o.status.success());
    let s2: Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r2/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s2["prototype"], "Mark-2");
    assert!(rel(s2["step"]["steady_state"].as_f64().unwrap(), 0.16e-3) < 0.05);
    assert!(
        s2["bode"][0]["bandwidth_3db_hz"].as_f64().unwrap()
            > s["bode"][0]["bandwidth_3db_hz"].as_f64().unwrap()
    );
    // With a measured loop, the report adds the Bouc-Wen fit.
    let data =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/measured/yan9a/Model_Vi_Do.csv");
    let o = phsv(
        &[
            "report",
            "--quiet",
            "--out",
            "r3",
            "--measured",
            data.to_str().unwrap(),
            "--input-column",
            "control_input_V",
            "--output-column",
            "cap_sensor_displacement_um_offset",
            "--time-column",
            "t_s_assumed_200Hz",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s3: Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r3/summary.json")).unwrap())
            .unwrap();
    assert!(s3["fit"]["nrmse"].as_f64().unwrap() < 0.03);
    assert!(
        std::fs::read_to_string(d.path().join("r3/index.html"))
            .unwrap()
            .contains("id=\"fit\"")
    );
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".phsv-report"))
        .collect();
    assert!(leftovers.is_empty());
}

/// `phsv vortex compare --json`: the fields scripts rely on, with the calibrated maximum
/// flow and shut-off control flow.
#[test]
fn vortex_compare_json() {
    let d = tempfile::tempdir().unwrap();
    let v = json(&["vortex", "compare", "--json"], d.path());
    // SI keys, the unit in each name (issue 32 item 6: `_lpm`/`_bar` keys).
    for side in ["conventional", "rotary"] {
        for k in [
            "max_flow_m3_s",
            "turndown",
            "control_pressure_ratio",
            "outlet_pressure_limit_pa",
        ] {
            assert!(v[side][k].is_number(), "{side}.{k}");
        }
        // The keys issue 7 fixed, in their display units, agree with the SI ones.
        for k in [
            "max_flow_lpm",
            "flow_gain",
            "control_pressure_ratio",
            "outlet_pressure_limit_bar",
        ] {
            assert!(v[side][k].is_number(), "{side}.{k}");
        }
        let si = |k: &str| v[side][k].as_f64().unwrap();
        assert!(rel(si("max_flow_lpm") * 1e-3 / 60.0, si("max_flow_m3_s")) < 1e-12);
        assert!(
            rel(
                si("outlet_pressure_limit_bar") * 1e5,
                si("outlet_pressure_limit_pa")
            ) < 1e-12
        );
    }
    assert!(rel(v["conventional"]["max_flow_lpm"].as_f64().unwrap(), 300.0) < 0.05);
    assert!(
        rel(
            v["conventional"]["shutoff_control_flow_lpm"]
                .as_f64()
                .unwrap(),
            33.0
        ) < 0.05
    );
    assert!(v["conventional"]["flow_gain"].is_number());
    assert!(v["rotary"]["flow_gain_m3_s_per_deg"].is_number());
    let lpm = 1e-3 / 60.0;
    assert!(
        rel(
            v["conventional"]["max_flow_m3_s"].as_f64().unwrap() / lpm,
            300.0
        ) < 0.05
    );
    assert!(
        rel(
            v["conventional"]["shutoff_control_flow_m3_s"]
                .as_f64()
                .unwrap()
                / lpm,
            33.0
        ) < 0.05
    );
    assert!(
        rel(
            v["conventional"]["outlet_pressure_limit_pa"]
                .as_f64()
                .unwrap(),
            1e5
        ) < 0.05
    );
    // The calibration: a table without --json, SI keys with it, its fragment and figure.
    let o = phsv(&["vortex", "calibrate"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && !text.contains('{'), "{text}");
    assert!(
        text.contains("maximum flow (l/min)") && text.contains("[vortex]"),
        "{text}"
    );
    let c = json(&["vortex", "calibrate", "--json"], d.path());
    assert!(
        rel(
            c["reproduced"]["max_flow_m3_s"].as_f64().unwrap(),
            c["targets"]["max_flow_m3_s"].as_f64().unwrap()
        ) < 0.01
    );
    for f in [
        "vortex-calibrated.toml",
        "vortex-calibrated.svg",
        "vortex-calibrated.csv",
        "vortex-calibrated.h5",
    ] {
        assert!(d.path().join("phsv-out").join(f).exists(), "{f}");
    }
    // The characteristic's columns are labelled with their units.
    let o = phsv(&["vortex", "characteristic"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("control flow (l/min)") && text.contains("engine flow (l/min)"),
        "{text}"
    );
    let o = phsv(
        &["vortex", "compare", "--set", "vortex.back_pressure=141e5"],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("vortex.back_pressure"));
}
