//! Published values of the thesis and of the measured prototypes, for comparison only.
//!
//! No model in the workspace reads these numbers: they are the reference column of the
//! tables that tests, benches and `phsv report` print beside the model's own results.
//! Each constant cites its table, figure or section.

/// One published number with its source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Published {
    /// Value in SI units (per volt where the thesis quotes "at 30 V": divided by 30).
    pub value: f64,
    /// Where it is printed.
    pub source: &'static str,
}

const fn p(value: f64, source: &'static str) -> Published {
    Published { value, source }
}

/// Table 3-2, ANSYS column (the thesis's FEA), in SI: k1, n1 in m/V; others in m/N.
pub mod table_3_2_fea {
    use super::{Published, p};
    /// x_d at 30 V, divided by 30: 0.16 mm / 30 V.
    pub const K1: Published = p(0.16e-3 / 30.0, "Table 3-2 FEA, 0.16 mm at 30 V");
    /// x_d per newton at the deflector: 0.13 mm/N.
    pub const K2: Published = p(0.13e-3, "Table 3-2 FEA, 0.13 mm/N");
    /// x_d per newton at the spool: 0.28 mm/N.
    pub const K3: Published = p(0.28e-3, "Table 3-2 FEA, 0.28 mm/N");
    /// x_s at 30 V, divided by 30: 0.316 mm / 30 V.
    pub const N1: Published = p(0.316e-3 / 30.0, "Table 3-2 FEA, 0.316 mm at 30 V");
    /// x_s per newton at the deflector: 0.26 mm/N.
    pub const N2: Published = p(0.26e-3, "Table 3-2 FEA, 0.26 mm/N");
    /// x_s per newton at the spool: 0.96 mm/N.
    pub const N3: Published = p(0.96e-3, "Table 3-2 FEA, 0.96 mm/N");
}

/// Table 3-2, analytic column (reproduced with `mark1-table3-1`, L_d = 6 mm).
pub mod table_3_2_analytic {
    use super::{Published, p};
    /// 0.177 mm at 30 V (THESIS-NOTES: 0.178 recomputed).
    pub const K1: Published = p(0.177e-3 / 30.0, "Table 3-2 analytic, 0.177 mm at 30 V");
    /// 0.142 mm/N.
    pub const K2: Published = p(0.142e-3, "Table 3-2 analytic, 0.142 mm/N");
    /// 0.284 mm/N printed; reciprocity with n2 gives 0.282.
    pub const K3: Published = p(0.284e-3, "Table 3-2 analytic, 0.284 mm/N");
    /// 0.368 mm at 30 V.
    pub const N1: Published = p(0.368e-3 / 30.0, "Table 3-2 analytic, 0.368 mm at 30 V");
    /// 0.282 mm/N.
    pub const N2: Published = p(0.282e-3, "Table 3-2 analytic, 0.282 mm/N");
    /// 0.947 mm/N.
    pub const N3: Published = p(0.947e-3, "Table 3-2 analytic, 0.947 mm/N");
}

/// Piezo moment at 30 V: 16.3 N mm (section 3.3).
pub const PIEZO_MOMENT_30V: Published = p(16.3e-3, "section 3.3, 16.3 N mm at 30 V");
