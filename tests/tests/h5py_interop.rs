//! Interoperability with the reference HDF5 library through h5py: a table written here
//! is read by h5py, and a table written by h5py is read here. CI installs h5py; on a
//! machine without it (see `build.rs`) the test is ignored with its reason shown.

use phsv_jet::io::{parse_hdf5, to_hdf5};
use phsv_params::{Extrapolation, Interpolation};
use std::process::Command;

/// The interpreter `build.rs` found h5py in.
fn python() -> &'static str {
    option_env!("PHSV_PYTHON_FOUND").unwrap_or("python3")
}

#[test]
#[cfg_attr(
    not(phsv_h5py),
    ignore = "needs python3 with h5py and numpy (pip install h5py numpy; then rebuild)"
)]
fn h5py_reads_ours_and_we_read_h5pys() {
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("ours.h5");
    let theirs = dir.path().join("theirs.h5");
    let p = phsv_params::load(&phsv_params::Source::Default, &[]).unwrap();
    let t = phsv_jet::recovery::synthetic_table(&p).unwrap();
    std::fs::write(&ours, to_hdf5(&t).unwrap()).unwrap();
    let script = r#"
import sys, h5py, numpy as np
ours, theirs = sys.argv[1], sys.argv[2]
with h5py.File(ours, "r") as f:
    x, p, F = f["x_d"][...], f["p_s"][...], f["force"][...]
    u = f["force"].attrs["units"]
    u = u.decode() if isinstance(u, bytes) else str(u)
    assert u == "N", u
    assert F.shape == (len(p), len(x)), F.shape
    print(f"{x[0]!r} {p[1]!r} {F[1, 30]!r}")
with h5py.File(theirs, "w") as f:
    xs = np.linspace(-1e-4, 1e-4, 11)
    ps = np.array([7e6, 1.4e7])
    f["x_d"] = xs; f["x_d"].attrs["units"] = "m"
    f["p_s"] = ps; f["p_s"].attrs["units"] = "Pa"
    f["force"] = np.outer(ps, xs) * 1.05e-4; f["force"].attrs["units"] = "N"
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(&ours)
        .arg(&theirs)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "h5py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8_lossy(&out.stdout);
    let v: Vec<f64> = printed
        .split_whitespace()
        .map(|s| {
            s.trim_start_matches("np.float64(")
                .trim_end_matches(')')
                .parse()
                .unwrap()
        })
        .collect();
    assert_eq!(v[0], t.force.x[0]);
    assert_eq!(v[1], t.force.p[1]);
    assert_eq!(v[2], t.force.node(30, 1));
    let back = parse_hdf5(
        std::fs::read(&theirs).unwrap(),
        "theirs.h5",
        Interpolation::Bilinear,
        Extrapolation::Error,
    )
    .unwrap();
    assert_eq!(back.force.x.len(), 11);
    let (f, k) = back.force.eval(5e-5, 1.4e7).unwrap();
    assert!((f - 1.05e-4 * 1.4e7 * 5e-5).abs() < 1e-12 && (k - 1.05e-4 * 1.4e7).abs() < 1e-6);
}
