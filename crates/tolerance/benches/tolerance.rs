//! The tolerance study of `phsv tolerance`: Mark-1 with its shipped tolerances (17
//! parameters) and the −3 dB frequency at 70, 100 and 140 bar, 22.5 V, per sample. The
//! issue's target is 10 000 samples x 3 pressures in <= 60 s on 2 cores, i.e. <= 6 ms
//! a sample; this bench times 256 samples (one checkpoint chunk) and prints the solver
//! statistics of one such chunk beside the time.

use criterion::{Criterion, criterion_group, criterion_main};
use phsv_params::{Source, load};
use phsv_tolerance::{Evaluator, Spec, outputs_with};
use std::hint::black_box;
use std::path::PathBuf;

fn bench(c: &mut Criterion) {
    let p = load(&Source::Default, &[]).unwrap();
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/tolerances/mark1.toml");
    let mut spec = Spec::read(&file, &p).unwrap();
    spec.outputs
        .retain(|o| o.quantity == phsv_calibrate::Quantity::Bandwidth3Db);
    assert_eq!(spec.outputs.len(), 3);
    let ev = Evaluator::new(&spec, &p, ".".into(), outputs_with(&spec, &[]), 1).unwrap();
    let mut stats = phsv_valve::SolverStats::default();
    for s in ev.samples(0..256, &|| {}) {
        stats += s.stats;
    }
    println!(
        "tolerance_256_samples_3_pressures: solver statistics of one run: {stats} ({} threads)",
        rayon::current_num_threads()
    );
    let mut g = c.benchmark_group("tolerance");
    g.sample_size(10);
    g.bench_function("256_samples_3_pressures", |b| {
        b.iter(|| black_box(ev.samples(0..256, &|| {})))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
