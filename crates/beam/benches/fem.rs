//! FEM solve of the assembly at 10, 100, 1000 and 10000 elements (issue target: 10000
//! elements well under 10 ms; the system is banded).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use phsv_beam::{Assembly, fem::AssemblyFem};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = phsv_params::load(&phsv_params::Source::Default, &[]).unwrap();
    let a = Assembly::from_params(&p);
    let mut g = c.benchmark_group("fem_solve");
    for total in [10usize, 100, 1000, 10000] {
        // Elements split 40/20/40 % between bimorph, guide and wire.
        let mut m = AssemblyFem::new(a, None, 1);
        m.elements = [total * 2 / 5, total / 5, total - total * 2 / 5 - total / 5];
        g.bench_with_input(BenchmarkId::from_parameter(total), &m, |b, m| {
            b.iter(|| black_box(m.solve().unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
