use phsv_valve::response::*;
use phsv_valve::*;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    for ps in [140e5, 100e5, 70e5] {
        let mut o = refs.clone();
        let s = format!("operating.supply_pressure={ps}");
        o.push(&s);
        let p = phsv_params::load(&phsv_params::Source::Preset("mark1".into()), &o).unwrap();
        let m = ValveModel::new(&p).unwrap();
        let t0 = std::time::Instant::now();
        let cfg = SteppedSine::new(30.0);
        let f = log_frequencies(1.0, 1000.0, 30);
        let pts = stepped_sine(&m, &cfg, &f, &|| {}).unwrap();
        let t1 = t0.elapsed();
        let bi = bandwidth_interpolated(&pts).unwrap();
        let bs = bandwidth_stepped(&m, &cfg, &pts, 0.01).unwrap();
        println!(
            "{ps}: sweep {t1:?} interp {bi:?}\n   refined {bs:?} {:?}",
            t0.elapsed()
        );
        if ps == 140e5 {
            let t0 = std::time::Instant::now();
            let c = chirp(&m, &ChirpConfig::new(30.0)).unwrap();
            let bc = bandwidth_interpolated(&c).unwrap();
            println!("   chirp {bc:?} {:?}", t0.elapsed());
            let st = step(&m, 30.0, 0.05).unwrap();
            println!(
                "   step ss {} tc {} os {}",
                st.steady_state, st.time_constant, st.overshoot_percent
            );
            let l = hysteresis_loop(&m, 30.0, 0.5).unwrap();
            println!("   loop stroke {} hyst {}", l.stroke, l.hysteresis_percent);
            let pts3 = stepped_sine(&m, &SteppedSine::new(3.0), &f, &|| {}).unwrap();
            println!(
                "   3V {:?}",
                bandwidth_stepped(&m, &SteppedSine::new(3.0), &pts3, 0.01).unwrap()
            );
        }
    }
}
#[allow(dead_code)]
fn lin() {}
