//! Regression tests of bad, absurd and hostile input: every case ends within seconds in a
//! clear refusal (exit code 1, a message naming the option, key, file or case) or in a
//! correct answer — never a panic, a hang, a silent NaN or a lost file. Each test names
//! its row of the robustness table (docs/limits.md, "Bad input").

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Run `phsv` in `dir`, killed after `limit` (a hang fails the test).
fn run(args: &[&str], dir: &Path, limit: Duration) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_phsv"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start phsv");
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let o = child.wait_with_output().expect("output");
            return (
                status.code().unwrap_or(-1),
                String::from_utf8_lossy(&o.stdout).into(),
                String::from_utf8_lossy(&o.stderr).into(),
            );
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("phsv {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The command fails with exit code 1 and a message holding every fragment, without a
/// panic.
fn refused(args: &[&str], fragments: &[&str]) {
    let d = tempfile::tempdir().unwrap();
    refused_in(d.path(), args, fragments);
}

fn refused_in(dir: &Path, args: &[&str], fragments: &[&str]) {
    let (rc, _, err) = run(args, dir, Duration::from_secs(60));
    assert_eq!(rc, 1, "phsv {args:?}: exit {rc}, stderr: {err}");
    assert!(!err.contains("panicked"), "phsv {args:?} panicked: {err}");
    for f in fragments {
        assert!(
            err.contains(f),
            "phsv {args:?}: `{f}` missing from the message: {err}"
        );
    }
}

fn ok_in(dir: &Path, args: &[&str]) -> String {
    let (rc, out, err) = run(args, dir, Duration::from_secs(120));
    assert_eq!(rc, 0, "phsv {args:?}: exit {rc}, stderr: {err}");
    out
}

/// H1: parameters that validation accepts but that make a mode too fast to integrate end
/// at once with the parameter named (the eigen-solver used to spin forever).
#[test]
fn h1_intractable_parameters_are_named() {
    for (set, name) in [
        ("deflector.damping=1e300", "deflector.damping"),
        ("spool.damping=1e300", "spool.damping"),
        ("flow_force.stiffness_per_bar=1e300", "K_ff"),
        ("spool.port_width=1e300", "spool.port_width"),
        ("first_stage.volume_a=1e-300", "first_stage.volume_a"),
    ] {
        refused(&["linear", "--set", set], &["cannot be integrated", name]);
    }
    refused(
        &["report", "--quiet", "--set", "spool.mass=1e-300"],
        &["spool.mass"],
    );
}

/// L1: the same absurd parameters end the chirp and the stepped sine in seconds.
#[test]
fn l1_absurd_parameters_end_in_seconds() {
    refused(
        &["bode", "--method", "chirp", "--set", "fluid.density=1e-300"],
        &["fluid.density"],
    );
    refused(
        &["loop", "--set", "fluid.density=1e-300"],
        &["fluid.density"],
    );
}

/// P1, P2, L2: output sizes are refused before anything is allocated; the integrator's
/// work budget (`[solver]`) ends a run that needs far more steps than a valve should.
#[test]
fn p1_p2_l2_sizes_and_work_are_bounded() {
    for args in [
        &["step", "--duration", "1e30"][..],
        &["step", "--duration", "1e6"],
        &["simulate", "--duration", "1e30"],
    ] {
        refused(args, &["duration"]);
    }
    for rate in ["1e9", "1e300"] {
        refused(&["simulate", "--rate", rate], &["output samples", "Hz"]);
    }
    // A 30 V, 50 Hz sine needs ~4e4 steps per simulated second; a budget of the 2e4-step
    // allowance + 1000 per second ends it near 0.5 s with the time and the state.
    refused(
        &[
            "simulate",
            "--input",
            "sine",
            "--duration",
            "10",
            "--rate",
            "1000",
            "--set",
            "solver.max_steps_per_second=1000",
        ],
        &["work limit exceeded", "solver.max_steps_per_second", "t = "],
    );
}

/// P3, C3: merging an empty, foreign or mismatched shard names the file and what is wrong.
#[test]
fn p3_c3_merge_refuses_foreign_and_mismatched_shards() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    for (i, set) in [
        (0, "operating.supply_pressure=140e5"),
        (1, "operating.supply_pressure=100e5"),
    ] {
        ok_in(
            p,
            &[
                "tradeoff",
                "--grid",
                "--nx",
                "3",
                "--ny",
                "4",
                "--shard",
                &format!("{i}/2"),
                "--set",
                set,
                "--quiet",
                "--output",
                &format!("s{i}.h5"),
            ],
        );
    }
    refused_in(
        p,
        &["merge", "m.h5", "s0.h5", "s1.h5"],
        &["s1.h5", "other parameters"],
    );
    std::fs::write(p.join("empty.h5"), b"").unwrap();
    refused_in(
        p,
        &["merge", "m.h5", "s0.h5", "empty.h5"],
        &["empty.h5", "empty"],
    );
    std::fs::write(p.join("notes.h5"), b"not hdf5 at all").unwrap();
    refused_in(p, &["merge", "m.h5", "notes.h5"], &["notes.h5"]);
    refused_in(
        p,
        &["merge", "m.h5", "s0.h5", "s0.h5"],
        &["row 0", "also in"],
    );
    refused_in(p, &["merge", "m.h5", "s0.h5"], &["rows missing"]);
    assert!(!p.join("m.h5").exists(), "a refused merge wrote its output");
}

/// P4, C1, C2: a checkpoint of another run (other parameters, another shard) or with bad
/// rows is refused, never resumed into the output.
#[test]
fn p4_c1_c2_checkpoints_of_other_runs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let grid = ["tradeoff", "--grid", "--nx", "3", "--ny", "4", "--quiet"];
    // A finished single run's file stands in for a checkpoint of that run.
    ok_in(p, &[&grid[..], &["--output", "a.h5"]].concat());
    std::fs::copy(p.join("a.h5"), p.join("b.partial.h5")).unwrap();
    refused_in(
        p,
        &[&grid[..], &["--set", "spool.damping=6", "--output", "b.h5"]].concat(),
        &["b.partial.h5", "other parameters"],
    );
    refused_in(
        p,
        &[&grid[..], &["--shard", "1/2", "--output", "b.h5"]].concat(),
        &["b.partial.h5", "shard 0/1", "shard 1/2"],
    );
    // The same run resumes from it (all rows done) and finishes identically; the
    // checkpoint goes once the result is written.
    ok_in(p, &[&grid[..], &["--output", "b.h5"]].concat());
    assert_eq!(
        std::fs::read(p.join("a.h5")).unwrap(),
        std::fs::read(p.join("b.h5")).unwrap()
    );
    assert!(
        !p.join("b.partial.h5").exists(),
        "the checkpoint is removed"
    );
}

/// C5: the FEM column at a fine starting mesh reports its best level, within 1e-5.
#[test]
fn c5_fem_study_reports_its_best_level() {
    let d = tempfile::tempdir().unwrap();
    let out = ok_in(
        d.path(),
        &[
            "stiffness",
            "--set",
            "fem.elements_per_segment=64",
            "--json",
        ],
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["k1", "k2", "k3", "n1", "n2", "n3"] {
        let (a, f) = (
            v["analytic"][k].as_f64().unwrap(),
            v["fem"][k].as_f64().unwrap(),
        );
        assert!(
            (a - f).abs() / a.abs() < 1e-5,
            "{k}: FEM {f} vs analytic {a}"
        );
    }
    refused(
        &["stiffness", "--set", "fem.elements_per_segment=4.5"],
        &["fem.elements_per_segment", "whole number"],
    );
    refused(
        &["stiffness", "--set", "fem.elements_per_segment=1000"],
        &["fem.elements_per_segment", "<= 100"],
    );
}

/// C4, C6, C7, C8, M1: inputs whose answer would be meaningless are refused.
#[test]
fn c4_c6_c7_c8_meaningless_requests_are_refused() {
    refused(
        &["loop", "--frequency", "1e-4"],
        &["loop frequency", "0.01"],
    );
    refused(
        &["step", "--duration", "0.001"],
        &["step duration", "delay"],
    );
    refused(&["step", "--amplitude", "0"], &["step amplitude"]);
    refused(&["step", "--set", "drive.delay=1"], &["drive.delay"]);
    refused(
        &["bode", "--amplitude", "1e-30"],
        &["amplitude", "tolerance"],
    );
    refused(&["bode", "--amplitude", "0"], &["amplitude"]);
    refused(&["bode", "--points", "0"], &["frequencies", "8 to 1000"]);
    // Not a finite number: refused by the option's parser (a usage error, exit code 2).
    for args in [
        &["tradeoff", "--amplitude", "nan"][..],
        &["tradeoff", "--grid", "--amplitude", "inf"][..],
    ] {
        let d = tempfile::tempdir().unwrap();
        let (rc, _, err) = run(args, d.path(), Duration::from_secs(30));
        assert_eq!(rc, 2, "{args:?}: {err}");
        assert!(
            err.contains("--amplitude") && err.contains("not a finite number"),
            "{err}"
        );
    }
    refused(&["tradeoff", "--grid", "--nx", "1"], &["nx"]);
    refused(&["tradeoff", "--shard", "0/2"], &["--grid"]);
    refused(&["optimize", "--pareto", "1"], &["Pareto"]);
}

/// C9, M2: fits of constant or scaled-away data are refused, naming the option.
#[test]
fn c9_m2_fit_refuses_constant_data() {
    let yan9a =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/measured/yan9a/Model_Vi_Do.csv");
    let f = yan9a.to_str().unwrap();
    refused(
        &["fit", f, "--output-scale", "0"],
        &["--output-scale", "constant"],
    );
    refused(&["fit", f, "--input-scale", "0"], &["--input-scale"]);
    refused(&["fit", f, "--input-scale", "nan"], &["--input-scale"]);
}

/// D2, M4: the report writes into its folder and never replaces a file or a user's
/// files; `--out .` works.
#[test]
fn d2_m4_report_folder_rules() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    std::fs::write(p.join("f.txt"), b"keep me").unwrap();
    refused_in(
        p,
        &["report", "--quiet", "--out", "f.txt"],
        &["f.txt", "not a folder"],
    );
    assert_eq!(std::fs::read(p.join("f.txt")).unwrap(), b"keep me");
    std::fs::create_dir(p.join("mine")).unwrap();
    std::fs::write(p.join("mine/notes.txt"), b"notes").unwrap();
    ok_in(p, &["simulate", "--duration", "0.01", "--out", "mine"]);
    ok_in(p, &["report", "--quiet", "--out", "mine"]);
    for f in [
        "notes.txt",
        "simulate.csv",
        "index.html",
        "results.h5",
        "summary.json",
    ] {
        assert!(
            p.join("mine").join(f).exists(),
            "{f} missing after the report"
        );
    }
    assert_eq!(std::fs::read(p.join("mine/notes.txt")).unwrap(), b"notes");
    ok_in(&p.join("mine"), &["report", "--quiet", "--out", "."]);
    let strays: Vec<_> = std::fs::read_dir(p.join("mine"))
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains("phsv-tmp"))
        .collect();
    assert!(strays.is_empty(), "temporary files left: {strays:?}");
}

/// D3, M3: special outputs: a symlink is followed, /dev/full names the path, a FIFO is
/// refused; written files respect the umask (0644 under 022, not 0600).
#[test]
fn d3_m3_special_outputs_and_modes() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let table =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tables/synthetic-jet-table.csv");
    let t = table.to_str().unwrap();
    std::fs::write(p.join("real.h5"), b"old").unwrap();
    std::os::unix::fs::symlink("real.h5", p.join("link.h5")).unwrap();
    ok_in(p, &["jet", "convert", t, "link.h5"]);
    assert!(
        std::fs::symlink_metadata(p.join("link.h5"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read(p.join("real.h5"))
            .unwrap()
            .starts_with(b"\x89HDF")
    );
    if Path::new("/dev/full").exists() {
        refused_in(p, &["jet", "convert", t, "/dev/full"], &["/dev/full"]);
    }
    let fifo = p.join("pipe.csv");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        refused_in(p, &["jet", "convert", t, "pipe.csv"], &["pipe.csv", "FIFO"]);
    }
    ok_in(p, &["step", "--out", "o"]);
    let mode = std::fs::metadata(p.join("o/step.svg"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    // The test runs under the caller's umask; 0600 would mean a private temporary mode.
    assert_ne!(mode, 0o600, "step.svg mode {mode:o}");
    assert_eq!(mode & 0o200, 0o200);
    // Flushing to disk (`--fsync`, before or after the command) changes no byte written.
    let sim = ["simulate", "--duration", "0.01", "--rate", "1000"];
    ok_in(p, &[&sim[..], &["--out", "plain"]].concat());
    ok_in(p, &[&["--fsync"], &sim[..], &["--out", "flushed"]].concat());
    ok_in(p, &[&sim[..], &["--out", "flushed2", "--fsync"]].concat());
    for f in ["simulate.csv", "simulate.h5", "simulate.svg"] {
        let plain = std::fs::read(p.join("plain").join(f)).unwrap();
        for dir in ["flushed", "flushed2"] {
            assert_eq!(
                std::fs::read(p.join(dir).join(f)).unwrap(),
                plain,
                "{dir}/{f}"
            );
        }
    }
}

/// M5, M8: huge numbers stay short in messages; a section written as an array is named.
#[test]
fn m5_m8_messages_stay_readable() {
    let d = tempfile::tempdir().unwrap();
    let (_, _, err) = run(
        &["params", "--set", "spool.mass=1e300"],
        d.path(),
        Duration::from_secs(10),
    );
    assert!(err.contains("1e300") && err.len() < 200, "{err}");
    std::fs::write(d.path().join("a.toml"), "[[bimorph]]\nd31 = 1e-10\n").unwrap();
    refused_in(d.path(), &["params", "a.toml"], &["bimorph", "[[bimorph]]"]);
}

/// M6: `-0` and `0` are one node; a duplicated row is named as such, with its lines.
#[test]
fn m6_jet_table_nodes() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let mut rows = String::from("x_d_m,p_s_pa,force_n,note\n");
    for x in ["-1e-5", "-0", "1e-5"] {
        for ps in ["7e6", "1.4e7"] {
            rows.push_str(&format!("{x},{ps},0.0,text\n"));
        }
    }
    std::fs::write(p.join("t.csv"), rows.replace("-0,1.4e7", "0,1.4e7")).unwrap();
    ok_in(p, &["jet", "convert", "t.csv", "t.h5"]);
    let dup = rows.clone() + "1e-5,7e6,0.0,text\n";
    std::fs::write(p.join("d.csv"), dup).unwrap();
    refused_in(
        p,
        &["jet", "convert", "d.csv", "d.h5"],
        &["duplicate node", "lines"],
    );
}

/// M9: a failing case of the report names it (a bulk modulus of 1 Pa, the old input here,
/// is now refused by its range: no liquid is that soft).
#[test]
fn m9_report_names_the_failing_case() {
    let table = format!(
        "flow_force.table={}/../../data/tables/mark1-openfoam.h5",
        env!("CARGO_MANIFEST_DIR")
    );
    refused(
        &[
            "report",
            "--quiet",
            "--set",
            "flow_force.model=table",
            "--set",
            &table,
            "--set",
            "flow_force.extrapolation=error",
        ],
        &["flow force at 280 bar", "outside the table's range"],
    );
    refused(
        &["report", "--quiet", "--set", "fluid.bulk_modulus=1"],
        &["fluid.bulk_modulus", ">= 1e7"],
    );
}

/// Round trip: `phsv params` output is valid TOML that reads back to the same set.
#[test]
fn params_output_reads_back() {
    let d = tempfile::tempdir().unwrap();
    for preset in ["mark1", "mark1-table3-1", "mark2"] {
        let text = ok_in(d.path(), &["params", "--preset", preset]);
        let f = d.path().join(format!("{preset}.toml"));
        std::fs::write(&f, text).unwrap();
        let a = ok_in(d.path(), &["params", f.to_str().unwrap(), "--json"]);
        let b = ok_in(d.path(), &["params", "--preset", preset, "--json"]);
        let (a, b): (serde_json::Value, serde_json::Value) = (
            serde_json::from_str(&a).unwrap(),
            serde_json::from_str(&b).unwrap(),
        );
        assert_eq!(a["parameters"], b["parameters"], "{preset}");
    }
}

/// The shipped synthetic table covers the deflector travel of the default runs.
#[test]
fn synthetic_table_covers_the_default_runs() {
    let d = tempfile::tempdir().unwrap();
    let table =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tables/synthetic-jet-table.csv");
    let set = format!("flow_force.table={}", table.display());
    ok_in(
        d.path(),
        &[
            "bode",
            "--quiet",
            "--set",
            "flow_force.model=table",
            "--set",
            &set,
        ],
    );
}

// Issue 30 ("robust past the parsers"): the rows fixed so far.

#[test]
fn issue30_p1_u2_loss_values_between_off_and_physical_are_refused_naming_the_key() {
    // 5e-324 Pa s/m^3 panicked in the first stage's flow solve (exit 101).
    for cmd in ["step", "datasheet"] {
        refused(
            &[cmd, "--set", "losses.return_laminar_resistance=5e-324"],
            &["losses.return_laminar_resistance", "0 (off) or >= 1000"],
        );
    }
    refused(
        &["step", "--set", "losses.return_orifice_area=1e-300"],
        &["losses.return_orifice_area", "0 (off) or >="],
    );
    // Off (0) and a physical value still run.
    let d = tempfile::tempdir().unwrap();
    ok_in(
        d.path(),
        &["step", "--set", "losses.return_laminar_resistance=1e9"],
    );
}

/// U2 (item 2): the derived quantities (the compliance determinant, the characteristic
/// rates) are validated once when a model is built, and a bad one names the input key
/// that makes it so, its value and the allowed range: no `D = NaN (k2 = inf ...)`, no
/// "solver failed at t = 0", no −3 dB from a valve whose chambers do not drive the spool.
#[test]
fn issue30_u2_derived_quantities_name_the_input_key() {
    for (cmd, set, fragments) in [
        (
            "linear",
            "bimorph.segment_thickness=1e-300",
            &[
                "`bimorph.segment_thickness` = 1e-300 m",
                "D / (k2 n3) (Eq 49)",
                "[1e-12, 1]",
            ][..],
        ),
        (
            "step",
            "bimorph.width=1e-300",
            &["`bimorph.width` = 1e-300 m", "Eq 49"],
        ),
        (
            "linear",
            "feedback_wire.length=1e-9",
            &["`feedback_wire.length` = 1e-9 m", "Eq 49"],
        ),
        // A −3 dB of 711 Hz and a negative steady state before.
        (
            "linear",
            "spool.area=1e-300",
            &["spool.area", ">= 1e-6 and <= 1 (m^2)"][..],
        ),
        (
            "linear",
            "flow_force.stiffness_per_bar=1e300",
            &[
                "`flow_force.stiffness_per_bar` = 1e300 N/m per bar",
                "cannot be integrated",
                "(mark1: 10.5)",
            ],
        ),
        // "solver failed at t = 2e-3 s ... Step size is too small" before.
        (
            "step",
            "solver.atol_displacement=1e-300",
            &["solver.atol_displacement", ">= 1e-18"],
        ),
    ] {
        refused(&[cmd, "--set", set], fragments);
    }
    // The spool's mass or its area repairs the slow oil column (neither volume alone):
    // the one farthest from mark1 is named, the other listed.
    refused(
        &[
            "step",
            "--set",
            "spool.area=1e-6",
            "--set",
            "spool.mass=1",
            "--set",
            "first_stage.volume_a=1e-3",
            "--set",
            "first_stage.volume_b=1e-3",
        ],
        &[
            "`spool.mass` = 1 kg",
            "slowest oil-column rate",
            "below a 1 Hz mode",
            "spool.area = 1e-6 m^2 (mark1: 3.43e-5)",
        ],
    );
    // Only the port depth repairs the slow port pressures (both volumes are large).
    refused(
        &[
            "linear",
            "--set",
            "first_stage.volume_a=1e-3",
            "--set",
            "first_stage.volume_b=1e-3",
            "--set",
            "first_stage.port_depth=10um",
        ],
        &["`first_stage.port_depth` = 1e-5 m", "port-pressure rate"],
    );
    // A drain restriction with a low recovery leaves the first stage without a null (a
    // state matrix of NaN before).
    refused(
        &[
            "linear",
            "--set",
            "losses.return_orifice_area=1e-9",
            "--set",
            "losses.flow_recovery_efficiency=0.37",
        ],
        &["`losses.return_orifice_area` = 1e-9 m^2", "no null point"],
    );
    // Two keys: the one whose return to mark1 repairs the rate is named, the other listed.
    refused(
        &[
            "linear",
            "--set",
            "spool.damping=1e6",
            "--set",
            "spool.mass=3e-3",
        ],
        &[
            "`spool.damping` = 1e6 N s/m",
            "spool damping rate",
            "spool.mass = 0.003 kg (mark1: 0.0044)",
        ],
    );
}

#[test]
fn issue30_h1_datasheet_points_are_bounded_before_work() {
    // --points 100000 ran for more than 120 s; 0 was silently raised to 8.
    for n in ["100000", "0", "7"] {
        refused(
            &["datasheet", "--points", n],
            &["--points", n, "must be 8..=1000"],
        );
    }
}

#[test]
fn issue30_u1_negative_numbers_are_values() {
    // `--demand -10` was "unexpected argument '-1'" with a wrong tip.
    let d = tempfile::tempdir().unwrap();
    ok_in(
        d.path(),
        &["linear", "--export", "op.json", "--demand", "-10"],
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.path().join("op.json")).unwrap()).unwrap();
    assert!(v["a"].is_array(), "{v}");
}

#[test]
fn issue30_d1_tables_are_never_rewritten_in_place_nor_written_to_other_kinds() {
    let d = tempfile::tempdir().unwrap();
    ok_in(d.path(), &["jet", "generate", "mine.csv"]);
    let before = std::fs::read(d.path().join("mine.csv")).unwrap();
    std::fs::write(d.path().join("notes.txt"), "my notes").unwrap();
    refused_in(
        d.path(),
        &["jet", "convert", "mine.csv", "mine.csv"],
        &["mine.csv", "is the input file"],
    );
    refused_in(
        d.path(),
        &["jet", "convert", "mine.csv", "notes.txt"],
        &["notes.txt", "extension must be one of .csv"],
    );
    refused_in(
        d.path(),
        &["merge", "notes.txt", "mine.csv"],
        &["notes.txt", "extension must be one of .h5"],
    );
    assert_eq!(std::fs::read(d.path().join("mine.csv")).unwrap(), before);
    assert_eq!(
        std::fs::read_to_string(d.path().join("notes.txt")).unwrap(),
        "my notes"
    );
    ok_in(d.path(), &["jet", "convert", "mine.csv", "mine.h5"]);
}

#[test]
fn issue30_u4_an_out_that_is_a_file_is_refused_before_any_work() {
    // It was refused only after the whole computation ("File exists").
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("file.txt"), "keep").unwrap();
    for cmd in ["bode", "datasheet", "tradeoff"] {
        let t0 = Instant::now();
        refused_in(
            d.path(),
            &[cmd, "--out", "file.txt"],
            &["--out file.txt", "not a folder"],
        );
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "{cmd}: {:?}",
            t0.elapsed()
        );
    }
    assert_eq!(
        std::fs::read_to_string(d.path().join("file.txt")).unwrap(),
        "keep"
    );
}

#[test]
fn issue30_w4_w5_answers_without_a_response_are_refused() {
    // A first stage with no flow gave "−3 dB at 1019 Hz" (1e-20) or "DC gain NaN", rc 0.
    for cd in ["1e-20", "1e-300"] {
        refused(
            &[
                "linear",
                "--set",
                &format!("first_stage.discharge_coefficient={cd}"),
            ],
            &["first_stage.discharge_coefficient", ">= 0.05"],
        );
    }
    // A loop far below the solver's resolution gave "hysteresis ±25.6 %" on 1e-34 m.
    refused(
        &["loop", "--amplitude", "1e-30"],
        &["1e-30 V", "solver's absolute tolerance"],
    );
}

#[test]
fn issue30_w8_measurement_bounds_of_keys_not_fitted_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("bench.toml");
    std::fs::write(
        &file,
        "[[point]]\nid = \"bw-140bar-22.5V\"\nquantity = \"bandwidth_3db_hz\"\nsupply_pressure_pa = 140e5\namplitude_v = 22.5\nvalue = 38.0\nunit = \"Hz\"\n\n[bounds]\n\"spool.nothing\" = [1e-3, 1e-2]\n",
    )
    .unwrap();
    refused_in(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "bench.toml",
            "--free",
            "deflector.damping",
        ],
        &["bench.toml:10", "bounds.spool.nothing", "not fitted"],
    );
}

#[test]
fn issue30_w9_w10_fits_that_cannot_mean_anything_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let t: Vec<f64> = (0..400).map(|k| k as f64 * 1e-3).collect();
    let v: Vec<f64> = t.iter().map(|t| 10.0 * (6.0 * t).sin()).collect();
    let x: Vec<f64> = v.iter().map(|v| 0.1 * v + 0.01 * v * v).collect();
    std::fs::write(
        d.path().join("loop.csv"),
        phsv_io::csv_table::format(&["t", "V", "x"], &[&t, &v, &x]),
    )
    .unwrap();
    // "nrmse 0.000 %" on an output scaled to subnormal numbers.
    refused_in(
        d.path(),
        &["fit", "loop.csv", "--output-scale", "1e-308"],
        &["--output-scale 1e-308", "1e-12..=1e12"],
    );
    // A signal against itself: a perfect fit.
    refused_in(
        d.path(),
        &[
            "fit",
            "loop.csv",
            "--input-column",
            "V",
            "--output-column",
            "V",
        ],
        &["same column `V`"],
    );
}

#[test]
fn issue30_w2_demands_far_beyond_the_rated_signal_are_refused() {
    // `step --amplitude 1e6` gave a spool position with its sign flipped.
    for cmd in ["step", "bode", "loop"] {
        refused(
            &[cmd, "--amplitude", "1e6"],
            &["1e6 V", "ten times the rated signal"],
        );
    }
}

#[test]
fn issue30_h2_long_simulations_draw_in_linear_time() {
    // 2e6 samples (the documented limit) took 419 s and 744 MB, quadratic in duration:
    // the figure. A million samples now take a few seconds and draw a bounded figure.
    let d = tempfile::tempdir().unwrap();
    let (rc, out, err) = run(
        &[
            "simulate",
            "--input",
            "sine",
            "--amplitude",
            "30",
            "--frequency",
            "50",
            "--duration",
            "50",
            "--rate",
            "20000",
            "--quiet",
        ],
        d.path(),
        Duration::from_secs(40),
    );
    assert_eq!(rc, 0, "{err}");
    assert!(out.contains("1000001 samples"), "{out}");
    assert!(
        out.contains("steps (") && !out.contains("SolverStats"),
        "{out}"
    );
    let svg = std::fs::metadata(d.path().join("phsv-out/simulate.svg")).unwrap();
    assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
}

#[test]
fn issue30_h4_underdetermined_calibrations_are_refused_before_the_search() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("bench.toml"),
        "[[point]]\nid = \"a\"\nquantity = \"bandwidth_3db_hz\"\nsupply_pressure_pa = 140e5\namplitude_v = 22.5\nvalue = 38.0\nunit = \"Hz\"\n\n[[point]]\nid = \"b\"\nquantity = \"bandwidth_3db_hz\"\nsupply_pressure_pa = 70e5\namplitude_v = 22.5\nvalue = 16.0\nunit = \"Hz\"\n",
    )
    .unwrap();
    let t0 = Instant::now();
    refused_in(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "bench.toml",
            "--free",
            "deflector.mass,spool.mass,first_stage.discharge_coefficient,losses.spool_viscous_friction,losses.flow_recovery_efficiency",
        ],
        &[
            "5 free parameters",
            "on 2 fitted residuals",
            "underdetermined",
        ],
    );
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
}

#[test]
fn issue30_h5_w12_degenerate_vortex_valves_are_refused_naming_the_key() {
    // 1e-300 ran for more than 600 s; 5e-324 kg/m^3 gave null fields with exit code 0.
    refused(
        &[
            "vortex",
            "calibrate",
            "--set",
            "vortex.supply_area_ratio=1e-300",
        ],
        &["vortex.supply_area_ratio", ">= 0.001"],
    );
    refused(
        &["vortex", "compare", "--set", "vortex.density=5e-324"],
        &["vortex.density", ">= 0.1"],
    );
}

#[test]
fn issue30_w11_datasheets_without_a_valve_to_test_are_refused() {
    // Both gave null fields in an exit-0 JSON.
    refused(
        &["datasheet", "--set", "second_stage.rated_voltage=1e-300"],
        &["second_stage.rated_voltage", ">= 0.1"],
    );
    refused(
        &["datasheet", "--set", "spool.port_width=0"],
        &["spool.port_width", "open metering port"],
    );
}

#[test]
fn issue30_w15_operating_points_take_the_ranges_and_act_only_with_export() {
    // --supply-pressure 1e300 and --load-pressure-a 1e12 bypassed the parameter ranges.
    refused(
        &[
            "linear",
            "--export",
            "op.json",
            "--supply-pressure",
            "1e300",
        ],
        &["supply pressure", "0..=1e9 Pa"],
    );
    refused(
        &[
            "linear",
            "--export",
            "op.json",
            "--load-pressure-a",
            "1e12",
            "--load-pressure-b",
            "0",
        ],
        &["load pressure A", "0..=1e9 Pa"],
    );
    // Issue 32: without --export these options were silently ignored.
    refused(
        &["linear", "--supply-pressure", "70e5", "--demand", "10"],
        &["--demand, --supply-pressure", "no effect without it"],
    );
}

#[test]
fn issue30_w13_checkpoints_and_shards_are_checked_value_by_value() {
    // A row set to NaN, inf or −5 was resumed and merged ("check every row" held for the
    // indices only).
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let grid = ["tradeoff", "--grid", "--nx", "3", "--ny", "4", "--quiet"];
    ok_in(p, &[&grid[..], &["--output", "a.h5"]].concat());
    for (value, k) in [(f64::NAN, 0), (f64::INFINITY, 1), (-5.0, 2)] {
        let mut f = phsv_sweep::GridFile::read(&p.join("a.h5")).unwrap();
        f.data.bandwidth_hz[[k, 1]] = value;
        f.write(&p.join("b.partial.h5")).unwrap();
        refused_in(
            p,
            &[&grid[..], &["--output", "b.h5"]].concat(),
            &[
                "b.partial.h5",
                &format!("`bandwidth_hz`[row {k}, column 1]"),
            ],
        );
        std::fs::rename(p.join("b.partial.h5"), p.join("shard.h5")).unwrap();
        refused_in(
            p,
            &["merge", "m.h5", "shard.h5"],
            &["shard.h5", "bandwidth"],
        );
    }
}

#[test]
fn issue30_u5_files_named_as_binary_formats_they_are_not_say_so() {
    // A MATLAB v4 file was read as CSV: "not UTF-8 … expected CSV".
    let d = tempfile::tempdir().unwrap();
    let mut v4 = vec![0u8, 0, 0, 0, 1, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0];
    v4.extend_from_slice(b"x\0");
    v4.extend(std::iter::repeat_n(0xffu8, 24));
    std::fs::write(d.path().join("old.mat"), v4).unwrap();
    refused_in(
        d.path(),
        &["fit", "old.mat"],
        &["old.mat", "MATLAB v4", "-v7"],
    );
    std::fs::write(d.path().join("cut.h5"), b"\x89HD").unwrap();
    refused_in(d.path(), &["fit", "cut.h5"], &["cut.h5", "HDF5 signature"]);
}

// Issue 32: numbers from people accept units; a unit of the wrong kind or a bare number
// plausible only in another unit is refused naming the likely mistake.

#[test]
fn issue32_numbers_accept_units_and_name_the_likely_mistake() {
    let d = tempfile::tempdir().unwrap();
    let params = |set: &str| -> serde_json::Value {
        serde_json::from_str(&ok_in(d.path(), &["params", "--set", set, "--json"])).unwrap()
    };
    let v = params("operating.supply_pressure=140bar");
    assert_eq!(v["parameters"]["operating"]["supply_pressure"], 14e6, "{v}");
    let v = params("bimorph.free_length=12.85mm");
    assert!(
        (v["parameters"]["bimorph"]["free_length"].as_f64().unwrap() - 12.85e-3).abs() < 1e-15,
        "{v}"
    );
    refused(
        &["params", "--set", "operating.supply_pressure=140V"],
        &[
            "operating.supply_pressure",
            "`V` is a voltage",
            "this is a pressure",
        ],
    );
    // Options are read by the argument parser: its refusals exit with code 2, as
    // every usage error does.
    let usage = |args: &[&str], fragments: &[&str]| {
        let (rc, _, err) = run(args, d.path(), Duration::from_secs(30));
        assert_eq!(rc, 2, "{args:?}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{args:?}: `{f}` not in {err}");
        }
    };
    usage(
        &["bode", "--pressures", "140e5"],
        &["--pressures", "did you mean 140bar"],
    );
    let a: serde_json::Value = serde_json::from_str(&ok_in(
        d.path(),
        &[
            "step",
            "--amplitude",
            "22.5V",
            "--duration",
            "50ms",
            "--json",
            "--quiet",
        ],
    ))
    .unwrap();
    assert_eq!(a["amplitude"], 22.5);
    usage(
        &["step", "--amplitude", "22.5bar"],
        &["`bar` is a pressure"],
    );
}

#[test]
fn issue30_item5_designs_against_their_demand_are_flagged() {
    // k_r = 1, L_r = 6: a −0.168 mm stroke was reported with a 44 Hz bandwidth, no word.
    let d = tempfile::tempdir().unwrap();
    let (rc, out, err) = run(
        &[
            "tradeoff",
            "--length-ratio",
            "6",
            "--stiffness-ratio",
            "1",
            "--json",
        ],
        d.path(),
        Duration::from_secs(30),
    );
    assert_eq!(rc, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["stroke"].as_f64().unwrap() < 0.0, "{v}");
    assert_eq!(v["feasible"], false);
    assert!(v["warnings"][0].as_str().unwrap().contains("opposite sign"));
    assert!(err.contains("not a working valve"), "{err}");
    let ok: serde_json::Value =
        serde_json::from_str(&ok_in(d.path(), &["tradeoff", "--json"])).unwrap();
    assert_eq!(ok["feasible"], true);
}

/// Issue 32 item 3: a drive beyond the rated signal (up to the ten times that is refused)
/// runs, and says so on stderr and in the JSON's `warnings`; at the rating it is quiet.
#[test]
fn issue32_drives_beyond_the_rated_signal_warn() {
    let d = tempfile::tempdir().unwrap();
    for cmd in ["step", "loop", "simulate"] {
        let (rc, out, err) = run(
            &[cmd, "--amplitude", "300V", "--json", "--quiet"],
            d.path(),
            Duration::from_secs(60),
        );
        assert_eq!(rc, 0, "{cmd}: {err}");
        assert!(
            err.contains("warning: the demand 300 V is 10x the rated signal (second_stage.rated_voltage = 30 V)"),
            "{cmd}: {err}"
        );
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(
            v["warnings"].as_array().map(Vec::len),
            Some(1),
            "{cmd}: {v}"
        );
        let (rc, out, err) = run(
            &[cmd, "--amplitude", "30V", "--json", "--quiet"],
            d.path(),
            Duration::from_secs(60),
        );
        assert_eq!(rc, 0, "{cmd}: {err}");
        assert!(!err.contains("warning"), "{cmd}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(
            v["warnings"].as_array().map(Vec::len),
            Some(0),
            "{cmd}: {v}"
        );
    }
}

/// A reader that closes the pipe before the output is written (`phsv params | head -0`)
/// stops the command quietly with status 141, as a writer stopped by SIGPIPE, not with a
/// panic and its backtrace.
#[test]
fn closed_stdout_stops_quietly() {
    for _ in 0..3 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_phsv"))
            .args(["params"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
        // 141 when the first line met the closed pipe; 0 only if all of it was written
        // before the pipe closed (not with a reader gone before the process starts).
        assert_eq!(out.status.code(), Some(141), "{stderr}");
    }
}
