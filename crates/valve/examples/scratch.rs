use phsv_valve::*;
fn main() {
    let sets: Vec<String> = std::env::args().skip(1).collect();
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let p = phsv_params::load(&phsv_params::Source::Preset("mark1".into()), &refs).unwrap();
    let m = ValveModel::new(&p).unwrap();
    let t0 = std::time::Instant::now();
    let tr = simulate(
        &m,
        &Input::Sine {
            amplitude: 30.0,
            frequency: 50.0,
        },
        &SimOptions::uniform(1.0, 5000.0),
    )
    .unwrap();
    let xs = tr.component(idx::XS);
    let mx = xs[2500..].iter().cloned().fold(f64::MIN, f64::max);
    println!(
        " sine 50Hz: max x_s {:.6} mm, stats {:?} {:?}",
        mx * 1e3,
        tr.stats,
        t0.elapsed()
    );
}
