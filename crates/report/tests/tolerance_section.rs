//! The report's tolerance section: the study of a specification on the report's valve,
//! its table, figures and data, the same study `phsv tolerance` computes.

use phsv_params::{Source, load};
use phsv_report::tolerance::{ToleranceOptions, h5, html, section};
use phsv_valve::ValveModel;
use std::path::PathBuf;

#[test]
fn the_section_shows_the_study_and_its_data() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let p = load(&Source::Preset("mark1".into()), &[]).unwrap();
    let m = ValveModel::new(&p).unwrap();
    let o = ToleranceOptions {
        spec: root.join("tolerances/mark1.toml"),
        samples: 64,
        seed: 1,
        measurements: vec![root.join("measurements/pvp1.toml")],
    };
    let s = section(&m, &o).unwrap();
    assert_eq!(s.study.samples, 64);
    assert_eq!(s.samples.len(), 64);
    assert_eq!(s.study.feasible + s.study.infeasible, 64);
    assert!(!s.study.sensitivity.is_empty());
    // The shipped specification's outputs, then PVP1's points not among them.
    assert!(
        s.study
            .outputs
            .iter()
            .any(|d| d.output.id == "null-bias-140bar")
    );
    assert!(
        s.study
            .measured
            .iter()
            .any(|x| x.id == "PVP1/bw-70bar-22.5V")
    );
    let mut h = phsv_report::html::Html {
        body: String::new(),
        toc: vec![],
        figures: 0,
    };
    html(&mut h, &s).unwrap();
    // A histogram per output and the sensitivity chart.
    assert_eq!(h.figures, s.study.outputs.len() + 1);
    assert!(h.body.contains("id=\"tolerance\""));
    assert!(h.body.contains("losses.deflector_offset"));
    assert!(h.body.contains("PVP1/bw-70bar-22.5V"));
    let mut w = phsv_io::h5::Writer::new();
    h5(&mut w, &s);
    let bytes = w.to_bytes().unwrap();
    assert!(bytes.len() > 1000);
    // A specification that is not there is named.
    let bad = ToleranceOptions {
        spec: root.join("tolerances/missing.toml"),
        ..o
    };
    let e = section(&m, &bad).unwrap_err().to_string();
    assert!(e.contains("missing.toml"), "{e}");
}
