//! One operating point and a 1000-point characteristic.

use criterion::{Criterion, criterion_group, criterion_main};
use phsv_vortex::VortexValve;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = phsv_params::load(&phsv_params::Source::Default, &[]).unwrap();
    let v = VortexValve::new(&p.vortex, &p.rotary_vortex).unwrap();
    c.bench_function("vortex_operating_point", |b| {
        b.iter(|| black_box(v.operate(black_box(2e-4), 0.0, 0.0).unwrap()))
    });
    c.bench_function("vortex_characteristic_1000", |b| {
        b.iter(|| black_box(phsv_vortex::compare::conventional(&v, 1000).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
