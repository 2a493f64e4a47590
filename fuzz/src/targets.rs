//! The readers under test, each with its seeds (the project's own shipped files and
//! files its writers make) and the call that reads one input. A call returns the
//! outcome's signature: `ok`, or the first words of the refusal — so the campaign can
//! keep inputs that reach a new refusal in its corpus.

use phsv_params::{Extrapolation, Interpolation};

/// One reader under test.
pub struct Target {
    /// Name on the command line.
    pub name: &'static str,
    /// What it reads.
    pub about: &'static str,
    /// Whether the input is text (enables the number-replacing edit).
    pub text: bool,
    /// Starting inputs.
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// Read one input; `Ok` or the refusal's signature.
    pub read: fn(&[u8]) -> Result<(), String>,
}

/// Every target.
pub fn all() -> Vec<Target> {
    vec![
        Target {
            name: "params-toml",
            about: "parameter files (phsv_params::load_str, merged over the preset, validated) and --set overrides",
            text: true,
            seeds: params_seeds,
            read: read_params,
        },
        Target {
            name: "csv",
            about: "CSV tables (phsv_io::csv_table::parse) read as jet tables (phsv_jet::io::parse_csv)",
            text: true,
            seeds: csv_seeds,
            read: read_csv,
        },
        Target {
            name: "hdf5",
            about: "HDF5 files (phsv_io::h5::Reader::from_bytes, every dataset) read as jet tables (phsv_jet::io::parse_hdf5)",
            text: false,
            seeds: hdf5_seeds,
            read: read_hdf5,
        },
        Target {
            name: "measurements",
            about: "calibration measurement files (phsv_calibrate::Measurements::parse: [[point]] and [[curve]] tables)",
            text: true,
            seeds: measurement_seeds,
            read: read_measurements,
        },
        Target {
            name: "model",
            about: "whole parameter sets drawn over each key's allowed range (and a little beyond) through the model: load, linear analysis, step and trajectory, with physical invariants (crate::model)",
            text: false,
            seeds: crate::model::model_seeds,
            read: crate::model::read_model,
        },
        Target {
            name: "measured-loop",
            about: "measured loops for phsv fit (CSV, HDF5 or MATLAB v5 by signature; columns detected; phsv_fit::data::read_table)",
            text: false,
            seeds: loop_seeds,
            read: read_loop,
        },
    ]
}

/// The refusal's signature: its words without the numbers and quoted names that vary.
pub fn signature(e: impl std::fmt::Display) -> String {
    // Numbers, quoted names and echoed input vary with the input; the words of the first
    // and last lines without them identify the branch that refused.
    let s = e.to_string();
    let strip = |line: &str| -> String {
        let mut out = String::new();
        let mut quoted = None;
        for c in line.chars() {
            match (quoted, c) {
                (Some(q), c) if c == q => quoted = None,
                (Some(_), _) => {}
                (None, '`' | '"' | '\'') => quoted = Some(c),
                (None, c) if c.is_ascii_digit() => {
                    if !out.ends_with('#') {
                        out.push('#');
                    }
                }
                (None, c) => out.push(c),
            }
        }
        // Listings of what the file has (after `;` or `has:`) echo the input, too.
        let cut = out
            .find(';')
            .or_else(|| out.find("has:"))
            .unwrap_or(out.len());
        out[..cut].chars().take(80).collect()
    };
    let mut lines = s.lines().filter(|l| !l.trim().is_empty());
    let first = lines.next().map(strip).unwrap_or_default();
    match lines.next_back() {
        Some(last) => format!("{first} / {}", strip(last)),
        None => first,
    }
}

fn params_seeds() -> Vec<Vec<u8>> {
    let mut v: Vec<Vec<u8>> = phsv_params::preset_names()
        .into_iter()
        .filter_map(|n| phsv_params::preset_text(n).ok())
        .map(|t| t.as_bytes().to_vec())
        .collect();
    v.push(b"base = \"mark2\"\n[operating]\nsupply_pressure = 70e5\n".to_vec());
    v.push(
        b"[flow_force]\nmodel = \"linear\"\nstiffness_per_bar = 10.5\n[[bimorph]]\nlayers = 3\n"
            .to_vec(),
    );
    v.push(b"solver.rtol = 1e-4\nfem.elements_per_segment = 4\n".to_vec());
    v
}

fn read_params(b: &[u8]) -> Result<(), String> {
    let text = std::str::from_utf8(b).map_err(|_| "not UTF-8".to_string())?;
    // The first line, read as a --set override, too.
    if let Some(line) = text.lines().next() {
        let _ = phsv_params::parse_override(line);
    }
    let p = phsv_params::load_str(text, "input.toml", &[]).map_err(signature)?;
    // What `phsv params` prints must read back.
    let text = toml::to_string_pretty(&p).map_err(|e| format!("not printable as TOML: {e}"))?;
    let back = phsv_params::load_str(&text, "fuzz-roundtrip.toml", &[])
        .map_err(|e| format!("round trip refused: {e}"))?;
    if back != p {
        return Err("round trip changed the parameter set".into());
    }
    Ok(())
}

fn first_lines(text: &str, n: usize) -> Vec<u8> {
    text.lines()
        .take(n)
        .collect::<Vec<_>>()
        .join("\n")
        .into_bytes()
}

fn measurement_seeds() -> Vec<Vec<u8>> {
    vec![
        include_bytes!("../../data/measurements/pvp1.toml").to_vec(),
        include_bytes!("../../data/measurements/pvp2.toml").to_vec(),
        include_bytes!("../../data/measurements/mark2.toml").to_vec(),
    ]
}

fn read_measurements(b: &[u8]) -> Result<(), String> {
    let text = std::str::from_utf8(b).map_err(|_| "not UTF-8".to_string())?;
    let m = phsv_calibrate::Measurements::parse(text, std::path::Path::new("input.toml"))
        .map_err(signature)?;
    if m.ids().is_empty() {
        return Err("measurements read but hold no point".into());
    }
    Ok(())
}

fn csv_seeds() -> Vec<Vec<u8>> {
    vec![
        include_bytes!("../../data/tables/synthetic-jet-table.csv").to_vec(),
        b"x_d_m,p_s_pa,force_n,recovery_1\n-1e-5,7e6,-0.01,-0.1\n1e-5,7e6,0.01,0.1\n-1e-5,14e6,-0.02,-0.1\n1e-5,14e6,0.02,0.1\n".to_vec(),
        b"# comment\nx_d_m;p_s_pa;force_n;recovery_1;note\n0;7e6;0;0;a\n1e-5;7e6;1e-2;1e-1;b\n".to_vec(),
        first_lines(include_str!("../../data/measured/yan9a/Model_Vi_Do.csv"), 200),
    ]
}

fn read_csv(b: &[u8]) -> Result<(), String> {
    let text = std::str::from_utf8(b).map_err(|_| "not UTF-8".to_string())?;
    phsv_io::csv_table::parse(text, "input.csv").map_err(signature)?;
    let t = phsv_jet::io::parse_csv(
        text,
        "input.csv",
        Interpolation::MonotoneCubic,
        Extrapolation::Error,
    )
    .map_err(signature)?;
    // A table that reads must answer inside its range with finite numbers.
    let (x, p) = (t.force.x[0], t.force.p[0]);
    let (f, _) = t.force.eval(x, p).map_err(signature)?;
    if !f.is_finite() {
        return Err(format!("table read but force({x}, {p}) = {f}"));
    }
    Ok(())
}

fn hdf5_seeds() -> Vec<Vec<u8>> {
    let mut v = vec![include_bytes!("../../data/tables/synthetic-jet-table.h5").to_vec()];
    let mut w = phsv_io::h5::Writer::new();
    w.dataset("x", &[1.0, 2.0, 3.0], &[3], "m").dataset(
        "grid",
        &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
        &[2, 3],
        "Pa",
    );
    if let Ok(b) = w.to_bytes() {
        v.push(b);
    }
    v
}

fn read_hdf5(b: &[u8]) -> Result<(), String> {
    let r = phsv_io::h5::Reader::from_bytes(b.to_vec(), "input.hdf").map_err(signature)?;
    for name in r.datasets("/").map_err(signature)? {
        let _ = r.read(&name);
        let _ = r.units(&name);
    }
    let t = phsv_jet::io::parse_hdf5(
        b.to_vec(),
        "input.hdf",
        Interpolation::Bilinear,
        Extrapolation::Clamp,
    )
    .map_err(signature)?;
    let (f, _) = t.force.eval(0.0, t.force.p[0]).map_err(signature)?;
    if !f.is_finite() {
        return Err(format!("table read but force = {f}"));
    }
    Ok(())
}

fn loop_seeds() -> Vec<Vec<u8>> {
    let mut v = vec![
        first_lines(include_str!("../../data/measured/yan9a/Test_Vi_Do_Di.csv"), 300),
        b"time_s,voltage_v,displacement_m\n0,0,0\n0.001,1,1e-6\n0.002,2,1.5e-6\n0.003,1,1.2e-6\n0.004,0,0.2e-6\n".to_vec(),
    ];
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 1e-3).collect();
    let u: Vec<f64> = t.iter().map(|t| (60.0 * t).sin()).collect();
    let y: Vec<f64> = u.iter().map(|u| 1e-6 * u * u.abs()).collect();
    let mut m = phsv_io::mat_write::MatWriter::new();
    if m.matrix("time", 50, 1, &t)
        .and_then(|m| m.matrix("voltage", 50, 1, &u))
        .and_then(|m| m.matrix("displacement", 50, 1, &y))
        .is_ok()
    {
        v.push(m.to_bytes());
    }
    let mut h = phsv_io::h5::Writer::new();
    h.dataset("time", &t, &[50], "s")
        .dataset("voltage", &u, &[50], "V")
        .dataset("displacement", &y, &[50], "m");
    if let Ok(b) = h.to_bytes() {
        v.push(b);
    }
    v
}

fn read_loop(b: &[u8]) -> Result<(), String> {
    use phsv_fit::data::{ColumnRequest, Table, read_table, resolve_columns};
    let head = &b[..b.len().min(2056)];
    let table = match phsv_io::sniff_bytes(head) {
        phsv_io::Format::Hdf5 => Table::Hdf5(
            phsv_io::h5::Reader::from_bytes(b.to_vec(), "input.hdf").map_err(signature)?,
        ),
        phsv_io::Format::Mat5 => {
            Table::Mat(phsv_io::mat::MatFile::from_bytes(b, "input.mat").map_err(signature)?)
        }
        phsv_io::Format::Text => {
            let text = std::str::from_utf8(b).map_err(|_| "not UTF-8".to_string())?;
            Table::Csv(phsv_io::csv_table::parse(text, "input.csv").map_err(signature)?)
        }
    };
    let (cols, _) =
        resolve_columns(&table, &ColumnRequest::default(), "fuzz").map_err(signature)?;
    let l =
        read_table(&table, std::path::Path::new("fuzz"), &cols, Some(200.0)).map_err(signature)?;
    if l.t
        .iter()
        .chain(&l.input)
        .chain(&l.output)
        .any(|v| !v.is_finite())
    {
        return Err("loop read with a non-finite sample".into());
    }
    Ok(())
}
