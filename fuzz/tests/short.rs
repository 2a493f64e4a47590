//! The short fuzzing run of every reader (the long one is `phsv-fuzz all --runs 1e6`,
//! README "Fuzzing"): no panic, no input over 2 s, no result that reads but is not
//! finite.
use std::time::Duration;

fn campaign(name: &str, runs: u64) {
    campaign_within(name, runs, Duration::from_secs(2));
}

fn campaign_within(name: &str, runs: u64, bound: Duration) {
    let t = phsv_fuzz::targets::all()
        .into_iter()
        .find(|t| t.name == name)
        .expect("target exists");
    let r = phsv_fuzz::run(&t, runs, 0x5eed, bound, |_| {});
    let show = |v: &[(String, Vec<u8>)]| {
        v.iter()
            .take(3)
            .map(|(m, i)| format!("{m}: {:?}", String::from_utf8_lossy(&i[..i.len().min(300)])))
            .collect::<Vec<_>>()
    };
    assert!(
        r.panics.is_empty(),
        "{name}: {} panics, e.g. {:?}",
        r.panics.len(),
        show(&r.panics)
    );
    assert!(
        r.wrong.is_empty(),
        "{name}: {} wrong results, e.g. {:?}",
        r.wrong.len(),
        show(&r.wrong)
    );
    assert!(
        r.slow.is_empty(),
        "{name}: {} inputs over {bound:?} (slowest {:?})",
        r.slow.len(),
        r.slowest
    );
    // The mutator reaches the readers' refusals, not only one of them.
    assert!(r.refusals.len() >= 5, "{name}: only {:?}", r.refusals);
    assert_eq!(r.runs, runs);
}

#[test]
fn params_toml() {
    campaign("params-toml", 3000);
}

#[test]
fn csv() {
    campaign("csv", 5000);
}

#[test]
fn hdf5() {
    campaign("hdf5", 3000);
}

#[test]
fn measurements() {
    campaign("measurements", 3000);
}

#[test]
fn measured_loop() {
    campaign("measured-loop", 3000);
}

/// Past the parsers (issue 30, item 3): drawn parameter sets through the model, every
/// answer within its physical envelope or a refusal (naming a drawn key when it prints a
/// non-number). Each input is a linear analysis, two simulations and 20 FMU steps, one in
/// eight a datasheet (about 8 ms on average, the slowest seen 1.1 s): bounded at 10 s.
#[test]
fn model() {
    campaign_within("model", 600, Duration::from_secs(10));
}
