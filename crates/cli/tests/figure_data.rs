//! Every command that draws a figure writes its data beside it: `NAME.csv` and `NAME.h5`
//! (the same SI columns, each with its unit), and nothing else in the folder.

use std::path::Path;
use std::process::Command;

/// The commands that draw a figure, and the stem of their files.
const CASES: &[(&[&str], &str)] = &[
    (&["step"], "step"),
    (&["loop"], "loop"),
    (&["bode", "--pressures", "140,70", "--points", "12"], "bode"),
    (&["linear"], "linear"),
    (&["jet"], "jet"),
    (&["stiffness"], "stiffness"),
    (&["vortex", "compare"], "vortex-compare"),
];

/// Runs `args` with `--out DIR/STEM --json` and returns the JSON it printed.
fn run(dir: &Path, args: &[&str], stem: &str) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_phsv"))
        .args(args)
        .arg("--out")
        .arg(dir.join(stem))
        .arg("--json")
        .output()
        .expect("run phsv");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn figure_commands_write_csv_and_hdf5_beside_the_svg() {
    let d = tempfile::tempdir().unwrap();
    for (args, stem) in CASES {
        let out = d.path().join(stem);
        let v = run(d.path(), args, stem);
        let csv = out.join(format!("{stem}.csv"));
        let h5 = out.join(format!("{stem}.h5"));
        assert_eq!(v["data"]["csv"].as_str(), csv.to_str(), "{args:?}");
        assert_eq!(v["data"]["hdf5"].as_str(), h5.to_str(), "{args:?}");
        let mut files: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        files.sort();
        assert_eq!(
            files,
            [
                format!("{stem}.csv"),
                format!("{stem}.h5"),
                format!("{stem}.svg")
            ],
            "{args:?}"
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let rows = text.lines().count() - 1;
        assert!(rows >= 6, "{args:?}: {rows} rows");
        let r = phsv_io::h5::Reader::open(&h5).unwrap();
        // Issue 32 item 4: the data file names what made it and stores the resolved
        // parameters; the figure's title names the parameter set and force model.
        assert_eq!(
            r.root_attr("parameter_set").as_deref(),
            Some("mark1 (default)"),
            "{args:?}"
        );
        let force = r.root_attr("flow_force_model").unwrap_or_default();
        assert!(
            force.starts_with("linear (10.5 N/m per bar"),
            "{args:?}: {force}"
        );
        let toml = r.root_attr("parameters_toml").unwrap_or_default();
        let back: phsv_params::ValveParams = toml::from_str(&toml).unwrap();
        assert_eq!(
            back,
            phsv_params::load(&phsv_params::Source::Default, &[]).unwrap()
        );

        if ["step", "loop", "bode", "linear", "jet", "stiffness"].contains(stem) {
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
            assert!(
                svg.contains("mark1 (default), linear flow force"),
                "{args:?}"
            );
        } else {
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
            assert!(svg.contains("(mark1 (default))"), "{args:?}");
        }
        let cols = r.datasets("data").unwrap();
        for name in header.iter().filter(|h| **h != "name") {
            assert!(
                cols.iter().any(|c| c == name),
                "{args:?}: {name} not in {cols:?}"
            );
            let (vals, shape) = r.read(&format!("data/{name}")).unwrap();
            assert_eq!(shape, vec![rows], "{args:?}: {name}");
            assert!(vals.iter().any(|x| x.is_finite()), "{args:?}: {name}");
            assert!(
                r.units(&format!("data/{name}")).unwrap().is_some(),
                "{args:?}: {name} without units"
            );
        }
    }
}

#[test]
#[cfg_attr(
    not(phsv_python),
    ignore = "needs python3 (the figure check .ci/visual.py)"
)]
fn every_commands_figure_passes_the_visual_check() {
    let d = tempfile::tempdir().unwrap();
    for (args, stem) in CASES {
        run(d.path(), args, stem);
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.ci/visual.py");
    let out = Command::new(option_env!("PHSV_PYTHON_FOUND").unwrap_or("python3"))
        .arg(script)
        .arg(d.path())
        .arg("--no-browser")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}
