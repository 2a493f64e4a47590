use phsv_valve::*;
fn main() {
    for preset in ["mark1", "mark2"] {
        let p = phsv_params::load(&phsv_params::Source::Preset(preset.into()), &[]).unwrap();
        let m = ValveModel::new(&p).unwrap();
        let a = linear::analyse(&m).unwrap();
        println!(
            "{preset}: poles {:?}",
            a.poles.iter().map(|p| (p.re, p.im)).collect::<Vec<_>>()
        );
        println!(
            " zeros {:?} k {}",
            a.zeros.iter().map(|p| (p.re, p.im)).collect::<Vec<_>>(),
            a.zpk_gain
        );
        println!(
            " dc {} bw {:?} reduced {:?}",
            a.dc_gain, a.bandwidth, a.reduced
        );
        let j = linear::from_jacobian(&m).unwrap();
        println!(" jac poles {:?}", j.poles());
        let mut q = p.clone();
        q.drive.delay = 0.0;
        let m0 = ValveModel::new(&q).unwrap();
        println!(" no delay {:?}", linear::analytic(&m0).unwrap().bandwidth());
    }
}
