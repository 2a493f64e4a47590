//! A tolerance study end to end: the specification's errors name their line, a study is
//! reproducible bit for bit (the same seed, any chunking or thread count, resumed from a
//! checkpoint), its −3 dB frequencies are the stepped-sine Bode's, and infeasible
//! samples are counted with their reasons.

use phsv_params::{Source, ValveParams, load};
use phsv_tolerance::checkpoint::{Checkpoint, FileCheckpoint, NoCheckpoint};
use phsv_tolerance::{Evaluator, Settings, Spec, ToleranceError, outputs_with, run};
use std::path::PathBuf;

fn base() -> ValveParams {
    load(&Source::Default, &[]).unwrap()
}

const HEAD: &str = r#"
name = "test"
[[output]]
id = "bw-70"
quantity = "bandwidth_3db_hz"
supply_pressure = "70bar"
amplitude = "22.5V"
"#;

fn spec(tolerances: &str) -> Result<Spec, ToleranceError> {
    Spec::parse(&format!("{HEAD}{tolerances}"), "test.toml", &base())
}

fn message(tolerances: &str) -> String {
    spec(tolerances).unwrap_err().to_string()
}

/// Every bad specification is refused naming the file, the line, the key and what is
/// allowed.
#[test]
fn bad_specifications_name_their_line() {
    let unknown = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"normal\"\nsigma = \"1um\"\nsgma = 1\n",
    );
    assert!(
        unknown.starts_with("test.toml:12: `tolerance[0].sgma`: unknown key"),
        "{unknown}"
    );
    let no_key = message(
        "[[tolerance]]\nkey = \"first_stage.jet_wdth\"\ndistribution = \"normal\"\nsigma = \"1um\"\n",
    );
    assert!(
        no_key.contains("test.toml:9: `tolerance[0].key`: `first_stage.jet_wdth` does not exist"),
        "{no_key}"
    );
    let negative = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"uniform\"\nlow = \"-5um\"\nhigh = \"5um\"\n",
    );
    assert!(
        negative.contains("test.toml:8")
            && negative.contains("outside the physical range of `first_stage.jet_width`"),
        "{negative}"
    );
    let wide = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"normal\"\nsigma = \"50um\"\n",
    );
    assert!(
        wide.contains("nominal ± 4 sigma") && wide.contains("truncated-normal"),
        "{wide}"
    );
    let unit = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"normal\"\nsigma = \"5bar\"\n",
    );
    assert!(
        unit.contains("test.toml:11: `tolerance[0].sigma`") && unit.contains("a length"),
        "{unit}"
    );
    let no_effect = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"normal\"\nsigma = \"1um\"\nlow = \"130um\"\n",
    );
    assert!(
        no_effect.contains("`tolerance[0].low`: has no effect"),
        "{no_effect}"
    );
    let kind = message(
        "[[tolerance]]\nkey = \"first_stage.jet_width\"\ndistribution = \"gauss\"\nsigma = \"1um\"\n",
    );
    assert!(
        kind.contains("`gauss`: allowed: normal, uniform, truncated-normal"),
        "{kind}"
    );
    let twice = message(
        "[[tolerance]]\nkey = \"bimorph.d31\"\ndistribution = \"normal\"\nsigma_percent = 5\n[[tolerance]]\nkey = \"bimorph.d31\"\ndistribution = \"normal\"\nsigma_percent = 5\n",
    );
    assert!(
        twice.contains("already varied by the tolerance on line 8"),
        "{twice}"
    );
    let both = message(
        "[[tolerance]]\nkey = \"bimorph.d31\"\ndistribution = \"normal\"\nsigma_percent = 5\nsigma = 1e-11\n",
    );
    assert!(both.contains("not both"), "{both}");
    let quantity = Spec::parse(
        "[[output]]\nquantity = \"bandwidth\"\nsupply_pressure = 7e6\namplitude = 1\n[[tolerance]]\nkey = \"bimorph.d31\"\ndistribution = \"normal\"\nsigma_percent = 5\n",
        "q.toml",
        &base(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        quantity
            .starts_with("q.toml:2: `output[0].quantity`: `bandwidth`: allowed: bandwidth_3db_hz"),
        "{quantity}"
    );
}

/// The shipped specifications read against their presets.
#[test]
fn shipped_specifications_are_valid() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/tolerances");
    for (file, preset) in [("mark1.toml", "mark1"), ("mark2.toml", "mark2")] {
        let p = load(&Source::Preset(preset.into()), &[]).unwrap();
        let s = Spec::read(&root.join(file), &p).unwrap();
        assert!(s.tolerances.len() >= 12, "{file}");
        assert_eq!(s.preset.as_deref(), Some(preset));
        assert!(s.outputs.iter().any(|o| o.id == "bw-70bar-22.5V"));
    }
}

const TWO: &str = r#"
[[tolerance]]
key = "first_stage.jet_width"
distribution = "normal"
sigma = "1.67um"
[[tolerance]]
key = "bimorph.d31"
distribution = "truncated-normal"
sigma_percent = 7.5
half_width_percent = 20
"#;

/// The same seed gives the same samples bit for bit, however the range is split; the
/// study's sampled −3 dB of a sample equals the stepped-sine Bode's (coarse sweep and
/// refinement, `phsv bode`) of that sample's parameters to within both crossing
/// tolerances; another seed gives other samples.
#[test]
fn studies_are_reproducible_and_measure_what_bode_measures() {
    let s = spec(TWO).unwrap();
    let p = base();
    let outs = outputs_with(&s, &[]);
    let ev = Evaluator::new(&s, &p, ".".into(), outs.clone(), 7).unwrap();
    let whole = ev.samples(0..16, &|| {});
    let mut parts = ev.samples(0..5, &|| {});
    parts.extend(ev.samples(5..16, &|| {}));
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| ev.samples(0..16, &|| {}));
    for (a, (b, c)) in whole.iter().zip(parts.iter().zip(&single)) {
        assert_eq!(a.failure, None);
        for (x, y) in a
            .outputs
            .iter()
            .chain(&a.values)
            .zip(b.outputs.iter().chain(&b.values))
        {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        assert_eq!(a.outputs[0].to_bits(), c.outputs[0].to_bits());
    }
    let other = Evaluator::new(&s, &p, ".".into(), outs, 8).unwrap();
    assert_ne!(other.values(3), ev.values(3));
    // The guided search against the full stepped sine, on sample 3's parameters.
    let q = {
        let mut q = ev.params(&whole[3].values).unwrap();
        q.operating.supply_pressure = 70e5;
        q
    };
    let m = phsv_valve::ValveModel::new(&q).unwrap();
    let bode = phsv_valve::response::bandwidth_3db_stepped(
        &m,
        &phsv_valve::response::SteppedSine::new(22.5),
        16,
        1e-3,
    )
    .unwrap();
    assert!(
        (whole[3].outputs[0] - bode).abs() < 0.011,
        "{} vs {bode} Hz",
        whole[3].outputs[0]
    );
}

/// A study resumed from its checkpoint is the uninterrupted study, bit for bit; a
/// checkpoint of another study is refused.
#[test]
fn resumed_study_is_the_uninterrupted_one() {
    let s = spec(TWO).unwrap();
    let p = base();
    let ev = Evaluator::new(&s, &p, ".".into(), outputs_with(&s, &[]), 3).unwrap();
    let settings = Settings::new(300, 3).unwrap();
    let (whole, _) = run(&ev, settings, &[], &mut NoCheckpoint, &|_, _| {}).unwrap();
    let dir = std::env::temp_dir().join(format!("phsv-tol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.partial.txt");
    // An interrupted run: the first chunk only.
    let mut cp = FileCheckpoint::new(&path, "abc".into());
    let first = ev.samples(0..256, &|| {});
    cp.save(&first).unwrap();
    let (resumed, _) = run(&ev, settings, &[], &mut cp, &|_, _| {}).unwrap();
    assert_eq!(
        serde_json::to_string(&whole).unwrap(),
        serde_json::to_string(&resumed).unwrap()
    );
    let mut other = FileCheckpoint::new(&path, "def".into());
    let e = other.load().unwrap_err().to_string();
    assert!(e.contains("belongs to another study"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Samples the model cannot answer are counted, listed with their reason and excluded
/// from the distributions, never dropped silently: a return pressure spread up to the
/// supply pressure exceeds the 70 bar supply of the output on part of the samples.
#[test]
fn infeasible_samples_are_counted_with_their_reason() {
    let s = spec(
        "[[tolerance]]\nkey = \"operating.return_pressure\"\ndistribution = \"uniform\"\nlow = \"1bar\"\nhigh = \"100bar\"\n",
    )
    .unwrap();
    let p = base();
    let ev = Evaluator::new(&s, &p, ".".into(), outputs_with(&s, &[]), 1).unwrap();
    let (study, samples) = run(
        &ev,
        Settings::new(64, 1).unwrap(),
        &[],
        &mut NoCheckpoint,
        &|_, _| {},
    )
    .unwrap();
    let failed = samples.iter().filter(|x| x.failure.is_some()).count() as u64;
    assert!(
        failed > 0 && failed < 64,
        "{failed} infeasible of 64: {:?}",
        study.infeasible_by_reason
    );
    assert_eq!(study.infeasible, failed);
    assert_eq!(study.feasible + study.infeasible, 64);
    assert_eq!(study.infeasible_by_reason.values().sum::<u64>(), failed);
    assert_eq!(study.infeasible_samples.len() as u64, failed.min(50));
}

/// The null bias is measured at rest (no amplitude, which is refused as having no
/// effect); a deflector misalignment moves it by `k5 delta / k6` uncompensated, by
/// nothing fully compensated, and leaves the −3 dB where the aligned valve has it.
#[test]
fn the_null_bias_follows_the_misalignment_and_the_bandwidth_does_not() {
    let with_amplitude = Spec::parse(
        "[[output]]\nquantity = \"null_bias_m\"\nsupply_pressure = \"140bar\"\namplitude = \"1V\"\n[[tolerance]]\nkey = \"losses.deflector_offset\"\ndistribution = \"uniform\"\nhalf_width = \"5um\"\n",
        "n.toml",
        &base(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        with_amplitude.starts_with("n.toml:4: `output[0].amplitude`: has no effect on null_bias_m"),
        "{with_amplitude}"
    );
    let text = format!(
        "{HEAD}[[output]]\nid = \"bias\"\nquantity = \"null_bias_m\"\nsupply_pressure = \"140bar\"\n\
         [[tolerance]]\nkey = \"losses.deflector_offset\"\ndistribution = \"uniform\"\nhalf_width = \"5um\"\n\
         [[tolerance]]\nkey = \"losses.null_compensation\"\ndistribution = \"uniform\"\nlow = 0\nhigh = 1\n"
    );
    let s = Spec::parse(&text, "n.toml", &base()).unwrap();
    // The compensation solves the body offset: varying both is refused.
    let both = Spec::parse(
        &format!(
            "{text}[[tolerance]]\nkey = \"losses.second_stage_offset\"\ndistribution = \"uniform\"\nhalf_width = \"1um\"\n"
        ),
        "n.toml",
        &base(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        both.contains("losses.null_compensation") && both.contains("vary one"),
        "{both}"
    );
    let ev = Evaluator::new(&s, &base(), ".".into(), outputs_with(&s, &[]), 5).unwrap();
    let aligned = ev.nominal()[0];
    let st = *phsv_valve::ValveModel::new(&base()).unwrap().stiffness();
    for sample in ev.samples(0..8, &|| {}) {
        assert_eq!(sample.failure, None);
        let (delta, c) = (sample.values[0], sample.values[1]);
        // Uncompensated the spool rests at k5 delta / k6 (to the flow force's and the
        // pressure difference's share, 5 %); the compensation removes the share c.
        let expected = (1.0 - c) * st.k5 * delta / st.k6;
        let bias = sample.outputs[1];
        assert!(
            (bias - expected).abs() <= 0.05 * (st.k5 * delta / st.k6).abs(),
            "delta {delta:e} m, c {c}: bias {bias:e} m, expected {expected:e} m"
        );
        // The misalignment moves the null, not the dynamics (docs/tolerance.md).
        assert!(
            (sample.outputs[0] - aligned).abs() < 0.01 * aligned,
            "{} against {aligned} Hz",
            sample.outputs[0]
        );
    }
}
