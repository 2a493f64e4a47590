//! Test configuration only: `cfg(phsv_python)` when `python3` runs with numpy (the figure
//! check of `.ci/visual.py`), `cfg(phsv_h5py_pandas)` when it also imports h5py and pandas
//! (the report's HDF5 interoperability). Without them those tests are ignored with their
//! reason shown.
include!("../../build/python_probe.rs");

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    probe_python(&[
        ("phsv_python", "sys"),
        ("phsv_h5py_pandas", "h5py, pandas, numpy"),
    ]);
}
