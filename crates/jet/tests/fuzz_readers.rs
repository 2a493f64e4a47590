//! No input takes the table readers down: random bytes, and random mutations of valid
//! CSV and HDF5 files, give a table or an error, never a panic. (A proptest fuzz target:
//! 3 x 2000 inputs per run by default; `PROPTEST_CASES` raises it.)

use phsv_jet::io::{parse_csv, parse_hdf5, to_hdf5};
use phsv_params::{Extrapolation, Interpolation};
use proptest::prelude::*;

fn valid_h5() -> Vec<u8> {
    let p = phsv_params::load(&phsv_params::Source::Default, &[]).unwrap();
    to_hdf5(&phsv_jet::recovery::synthetic_table(&p).unwrap()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn csv_reader_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_csv(&text, "fuzz.csv", Interpolation::MonotoneCubic, Extrapolation::Error);
        let with_header = format!("x_d_m,p_s_pa,force_n\n{text}");
        let _ = parse_csv(&with_header, "fuzz.csv", Interpolation::Bilinear, Extrapolation::Clamp);
    }

    #[test]
    fn hdf5_reader_never_panics_on_random_bytes(mut bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        // Half the inputs start with the HDF5 signature so the parser goes deeper.
        if bytes.len() > 8 && bytes[0] % 2 == 0 {
            bytes[..8].copy_from_slice(b"\x89HDF\r\n\x1a\n");
        }
        let _ = parse_hdf5(bytes, "fuzz.h5", Interpolation::Bilinear, Extrapolation::Error);
    }

    #[test]
    fn hdf5_reader_never_panics_on_mutated_files(flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..40), cut in any::<prop::sample::Index>()) {
        let mut b = valid_h5();
        for (i, v) in flips {
            let k = i.index(b.len());
            b[k] ^= v;
        }
        if cut.index(4) == 0 {
            let n = cut.index(b.len());
            b.truncate(n);
        }
        let _ = parse_hdf5(b, "mutated.h5", Interpolation::Bilinear, Extrapolation::Error);
    }
}
