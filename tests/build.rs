//! Test configuration only: `cfg(phsv_h5py)` when `python3` imports h5py (the HDF5
//! interoperability test runs; otherwise it is ignored with its reason shown).
include!("../build/python_probe.rs");

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    probe_python(&[("phsv_h5py", "h5py, numpy")]);
}
