//! Reading measured loops: formats told by signature, column detection, extra columns,
//! delimiters, MATLAB files, and bad data refused with clear errors.

use phsv_fit::data::{ColumnRequest, Columns, Preprocess, read, read_detected};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn cols() -> Columns {
    Columns {
        input: "v".into(),
        output: "y".into(),
        time: Some("t".into()),
    }
}

fn bad(text: &str) -> String {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "d.csv", text.as_bytes());
    read(&p, &cols(), None).unwrap_err().to_string()
}

#[test]
fn bad_data_is_refused() {
    assert!(bad("").contains("empty"), "{}", bad(""));
    assert!(bad("t,v,y\n").contains("no samples"), "{}", bad("t,v,y\n"));
    assert!(
        bad("t,v,y\n0,1,2\n").contains("1 sample"),
        "{}",
        bad("t,v,y\n0,1,2\n")
    );
    let m = bad("t,v,y\n0,1,2\n1,nan,2\n2,3,4\n");
    assert!(
        m.contains("`v`") && (m.contains("NaN") || m.contains("not finite")),
        "{m}"
    );
    let m = bad("t,v,y\n0,1,2\n2,2,2\n1,3,4\n");
    assert!(m.contains("strictly increasing"), "{m}");
    let m = bad("t,v,y\n0,1,2\n1,1,3\n2,1,4\n");
    assert!(m.contains("constant") && m.contains("input"), "{m}");
    let m = bad("t,v,y\n0,1,2\n1,2,2\n2,3,2\n");
    assert!(m.contains("constant") && m.contains("output"), "{m}");
    let m = bad("t,volts,y\n0,1,2\n1,2,3\n2,3,4\n");
    assert!(m.contains("`v`") && m.contains("volts"), "{m}");
}

/// Extra columns (text or numbers), `;` with decimal commas, tabs: all read.
#[test]
fn extra_columns_and_delimiters() {
    let d = tempfile::tempdir().unwrap();
    for (name, text) in [
        (
            "a.csv",
            "t,v,y,note,T_C\n0,1,2,start,21\n1,2,3,,21\n2,3,5,end,22\n",
        ),
        ("b.csv", "t;v;y;note\n0;1,0;2;x\n1;2,0;3;y\n2;3,0;5;z\n"),
        (
            "c.tsv",
            "t\tv\ty\tnote\n0\t1\t2\tx\n1\t2\t3\ty\n2\t3\t5\tz\n",
        ),
    ] {
        let p = write(d.path(), name, text.as_bytes());
        let l = read(&p, &cols(), None).unwrap();
        assert_eq!(l.input, [1.0, 2.0, 3.0], "{name}");
        assert_eq!(l.output, [2.0, 3.0, 5.0], "{name}");
    }
}

/// Columns named like a time, a drive and a response are found without being named;
/// a file where that is ambiguous gets an error listing its columns.
#[test]
fn columns_are_detected_by_name() {
    let d = tempfile::tempdir().unwrap();
    for (header, input, output) in [
        ("t,V,x", "V", "x"),
        (
            "time_s,voltage_V,displacement_um",
            "voltage_V",
            "displacement_um",
        ),
        (
            "Time (s),Drive (V),Position (um),comment",
            "Drive (V)",
            "Position (um)",
        ),
        ("t_s,u_N,y_m", "u_N", "y_m"),
    ] {
        let text = format!("{header}\n0,1,2{}\n1,2,3{}\n2,3,5{}\n", "", "", "");
        let text = if header.ends_with("comment") {
            text.replace("2\n", "2,a\n")
                .replace("3\n", "3,b\n")
                .replace("5\n", "5,c\n")
        } else {
            text
        };
        let p = write(d.path(), "f.csv", text.as_bytes());
        let (l, c, notes) = read_detected(&p, &ColumnRequest::default(), None).unwrap();
        assert_eq!(
            (c.input.as_str(), c.output.as_str()),
            (input, output),
            "{header}"
        );
        assert!(c.time.is_some() && notes.len() == 3, "{header}: {notes:?}");
        assert_eq!(l.output, [2.0, 3.0, 5.0]);
    }
    let p = write(d.path(), "g.csv", b"t,a,b\n0,1,2\n1,2,3\n2,3,5\n");
    let e = read_detected(&p, &ColumnRequest::default(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`a`") && e.contains("`b`") && e.contains("--input-column"),
        "{e}"
    );
    let p = write(d.path(), "h.csv", b"a,V,x\n0,1,2\n1,2,3\n2,3,5\n");
    let e = read_detected(&p, &ColumnRequest::default(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no time column") && e.contains("--sample-rate"),
        "{e}"
    );
}

/// HDF5 is told by its signature whatever the extension (`data.he5`, `data.csv`).
#[test]
fn hdf5_by_signature() {
    let d = tempfile::tempdir().unwrap();
    let mut w = phsv_io::h5::Writer::new();
    w.vector("t", &[0.0, 1.0, 2.0], "s")
        .vector("v", &[1.0, 2.0, 3.0], "V")
        .vector("y", &[2.0, 3.0, 5.0], "um");
    let bytes = w.to_bytes().unwrap();
    for name in ["data.he5", "data.csv", "data"] {
        let p = write(d.path(), name, &bytes);
        let l = read(&p, &cols(), None).unwrap();
        assert_eq!(l.output, [2.0, 3.0, 5.0], "{name}");
    }
}

/// A MATLAB v5 file with one variable per column, written here by hand (the format's
/// 128-byte header, then one miMATRIX element per double vector).
fn mat5(vars: &[(&str, &[f64])]) -> Vec<u8> {
    let mut b = vec![b' '; 116];
    let head = b"MATLAB 5.0 MAT-file, written by the phsv tests";
    b[..head.len()].copy_from_slice(head);
    b.extend_from_slice(&[0u8; 8]);
    b.extend_from_slice(&0x0100u16.to_le_bytes());
    b.extend_from_slice(b"IM");
    let pad8 = |v: &mut Vec<u8>| {
        while !v.len().is_multiple_of(8) {
            v.push(0);
        }
    };
    for (name, data) in vars {
        let mut m = vec![];
        // Array flags: miUINT32, 8 bytes: class mxDOUBLE_CLASS (6).
        m.extend_from_slice(&6u32.to_le_bytes());
        m.extend_from_slice(&8u32.to_le_bytes());
        m.extend_from_slice(&6u32.to_le_bytes());
        m.extend_from_slice(&0u32.to_le_bytes());
        // Dimensions: miINT32, n x 1.
        m.extend_from_slice(&5u32.to_le_bytes());
        m.extend_from_slice(&8u32.to_le_bytes());
        m.extend_from_slice(&(data.len() as i32).to_le_bytes());
        m.extend_from_slice(&1i32.to_le_bytes());
        // Name: miINT8.
        m.extend_from_slice(&1u32.to_le_bytes());
        m.extend_from_slice(&(name.len() as u32).to_le_bytes());
        m.extend_from_slice(name.as_bytes());
        pad8(&mut m);
        // Real part: miDOUBLE.
        m.extend_from_slice(&9u32.to_le_bytes());
        m.extend_from_slice(&((8 * data.len()) as u32).to_le_bytes());
        for x in *data {
            m.extend_from_slice(&x.to_le_bytes());
        }
        pad8(&mut m);
        b.extend_from_slice(&14u32.to_le_bytes());
        b.extend_from_slice(&(m.len() as u32).to_le_bytes());
        b.extend_from_slice(&m);
    }
    b
}

#[test]
fn matlab_files_by_variable_name() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "loop.mat",
        &mat5(&[
            ("t", &[0.0, 1.0, 2.0]),
            ("v", &[1.0, 2.0, 3.0]),
            ("y", &[2.0, 3.0, 5.0]),
        ]),
    );
    let l = read(&p, &cols(), None).unwrap();
    assert_eq!(l.output, [2.0, 3.0, 5.0]);
    let e = read(
        &p,
        &Columns {
            input: "volts".into(),
            ..cols()
        },
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("volts") && e.contains("t, v, y"), "{e}");
}

/// The benchmark's own `.mat` files read by variable name.
#[test]
#[cfg_attr(
    not(phsv_reference_data),
    ignore = "needs the reference data: set PHSV_REFERENCE_DATA (README, Reference data)"
)]
fn the_benchmark_mat_files() {
    let dir = Path::new(option_env!("PHSV_REFERENCE_DATA_DIR").unwrap_or_default());
    let m = phsv_io::mat::MatFile::open(&dir.join("boucwen_benchmark/uval_multisine.mat")).unwrap();
    let names = m.names();
    let u = m.vector(&names[0]).unwrap();
    assert_eq!(u.len(), 8192);
    let rms = (u.iter().map(|x| x * x).sum::<f64>() / u.len() as f64).sqrt();
    assert!((rms - 50.0).abs() < 0.01, "{rms}");
}

/// Scales that would fit nonsense are refused, naming what is wrong.
#[test]
fn preprocessing_refuses_nonsense() {
    let l = phsv_fit::reference::yan9a(phsv_fit::reference::YAN9A_IDENTIFICATION).unwrap();
    let e = Preprocess {
        output_scale: Some(0.0),
        ..Default::default()
    }
    .apply(&l)
    .unwrap_err()
    .to_string();
    assert!(e.contains("output scale 0"), "{e}");
    let e = Preprocess {
        input_scale: Some(f64::NAN),
        ..Default::default()
    }
    .apply(&l)
    .unwrap_err()
    .to_string();
    assert!(e.contains("input scale NaN"), "{e}");
    let e = Preprocess {
        trim_start: Some(1e9),
        ..Default::default()
    }
    .apply(&l)
    .unwrap_err()
    .to_string();
    assert!(e.contains("samples left"), "{e}");
}

/// The sample limit is checked before any fitting work (after the decimation asked
/// for): a loop over it is refused with the limit and the way out.
#[test]
fn sample_limit() {
    let n = phsv_fit::data::MAX_SAMPLES + 1;
    let l = phsv_fit::data::Loop {
        name: "long".into(),
        t: (0..n).map(|k| k as f64).collect(),
        input: (0..n).map(|k| (k % 7) as f64).collect(),
        output: (0..n).map(|k| (k % 5) as f64).collect(),
    };
    let e = Preprocess::default().apply(&l).unwrap_err().to_string();
    assert!(e.contains("2000000") && e.contains("--keep-every"), "{e}");
    // Decimation brings it within the limit.
    let (d, _) = Preprocess {
        keep_every: Some(2),
        ..Default::default()
    }
    .apply(&l)
    .unwrap();
    assert_eq!(d.input.len(), n.div_ceil(2));
}

/// A time column written with too few digits (ties, never decreasing) becomes the
/// uniform grid over its span, with a note; a decreasing one is still refused.
#[test]
fn rounded_time_column() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "r.csv",
        b"t,V,x\n0.000,1,2\n0.000,2,3\n0.001,3,5\n0.001,2,4\n0.002,1,3\n",
    );
    let (l, _, notes) = read_detected(&p, &ColumnRequest::default(), None).unwrap();
    assert!((l.t[1] - 0.0005).abs() < 1e-15 && (l.t[4] - 0.002).abs() < 1e-15);
    assert!(
        notes.iter().any(|n| n.contains("repeats 2 value")),
        "{notes:?}"
    );
    let p = write(d.path(), "s.csv", b"t,V,x\n0,1,2\n0.002,2,3\n0.001,3,5\n");
    let e = read_detected(&p, &ColumnRequest::default(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("strictly increasing"), "{e}");
}

/// Issue 32: a time column named in ms or µs is read in that unit, and says so.
#[test]
fn time_columns_named_in_ms_or_us_are_read_in_their_unit() {
    use phsv_fit::data::time_unit;
    assert_eq!(time_unit("time_ms"), Some((1e-3, "ms")));
    assert_eq!(time_unit("t [µs]"), Some((1e-6, "µs")));
    assert_eq!(time_unit("t_s_assumed_200Hz"), Some((1.0, "s")));
    assert_eq!(time_unit("time"), None);
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("ms.csv");
    let mut text = String::from("time_ms,V,x_um\n");
    for k in 0..200 {
        let t = k as f64 * 0.5;
        let v = (t * 1e-3 * 2.0 * std::f64::consts::PI * 5.0).sin();
        text.push_str(&format!("{t},{v},{}\n", 3.0 * v));
    }
    std::fs::write(&p, text).unwrap();
    let (l, _, notes) =
        phsv_fit::data::read_detected(&p, &phsv_fit::data::ColumnRequest::default(), None).unwrap();
    assert!((l.t[199] - 0.0995).abs() < 1e-12, "{}", l.t[199]);
    assert!(notes.iter().any(|n| n.contains("read in ms")), "{notes:?}");
}
