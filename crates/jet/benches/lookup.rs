//! Table lookup cost (issue target: < 50 ns per query on a 100 x 10 grid).

use criterion::{Criterion, criterion_group, criterion_main};
use phsv_jet::Table2;
use phsv_params::{Extrapolation, Interpolation};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let x: Vec<f64> = (0..100).map(|k| -1e-4 + 2e-6 * k as f64).collect();
    let p: Vec<f64> = (0..10).map(|k| 5e6 + 3e6 * k as f64).collect();
    let v: Vec<f64> = p
        .iter()
        .flat_map(|&ps| {
            x.iter()
                .map(move |&xd| 1e-4 * ps * 1.6e-4 * (xd / 1.6e-4).tanh())
        })
        .collect();
    for interp in [Interpolation::Bilinear, Interpolation::MonotoneCubic] {
        let t = Table2::new(
            "bench",
            ["x_d_m", "p_s_pa", "force_n"],
            x.clone(),
            p.clone(),
            v.clone(),
            interp,
            Extrapolation::Error,
        )
        .unwrap();
        // 1024 pseudo-random queries inside the grid.
        let q: Vec<(f64, f64)> = (0..1024u64)
            .map(|k| {
                let a = ((k * 2654435761) % 1000) as f64 / 1000.0;
                let b = ((k * 40503) % 997) as f64 / 997.0;
                (-1e-4 + 1.98e-4 * a, 5e6 + 2.7e7 * b)
            })
            .collect();
        c.bench_function(&format!("lookup_100x10_{interp:?}_per_1024"), |bch| {
            bch.iter(|| {
                let mut s = 0.0;
                for &(xd, ps) in &q {
                    s += t
                        .eval(black_box(xd), black_box(ps))
                        .map(|r| r.0)
                        .unwrap_or(0.0);
                }
                black_box(s)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
