//! Analytic constants against Table 3-2 and the FEM against the analytic constants.

use phsv_beam::fem::{AssemblyFem, max_relative_change};
use phsv_beam::{Assembly, Derived};
use phsv_params::{Source, load, thesis};

fn assembly(preset: &str) -> Assembly {
    Assembly::from_params(&load(&Source::Preset(preset.into()), &[]).unwrap())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Table 3-2 analytic column, L_d = 6 mm (preset `mark1-table3-1`). The thesis prints
/// three figures, so 1 % covers its rounding (0.177 vs 0.1779); k3 is compared with
/// n2 = 0.282 because reciprocity forces k3 = n2 and the printed 0.284 breaks it.
#[test]
fn analytic_constants_match_table_3_2() {
    let c = assembly("mark1-table3-1").compliances();
    let t = &thesis::table_3_2_analytic::N2;
    assert!(
        rel(c.k1 * 30.0, 0.178e-3) < 0.01,
        "k1*30V = {}",
        c.k1 * 30.0
    );
    assert!(rel(c.k2, 0.142e-3) < 0.01, "k2 = {}", c.k2);
    assert!(rel(c.k3, t.value) < 0.01, "k3 = {}", c.k3);
    assert!(
        rel(c.n1 * 30.0, 0.368e-3) < 0.01,
        "n1*30V = {}",
        c.n1 * 30.0
    );
    assert!(rel(c.n2, 0.282e-3) < 0.01, "n2 = {}", c.n2);
    assert!(rel(c.n3, 0.947e-3) < 0.01, "n3 = {}", c.n3);
    // k3 = n2 exactly (Maxwell-Betti), to rounding.
    assert!(rel(c.k3, c.n2) < 1e-12);
}

/// Section 3.3: 16.3 N mm at 30 V (Eq 4); three printed figures -> 0.5 %.
#[test]
fn piezo_moment_at_30v() {
    let p = load(&Source::Default, &[]).unwrap();
    let d = Derived::of(&p);
    assert!(
        rel(d.piezo_moment_30v, thesis::PIEZO_MOMENT_30V.value) < 0.005,
        "{}",
        d.piezo_moment_30v
    );
    // Eq 4 written out: M = d31 (n_l V / h) E_b b h^2.
    let b = &p.bimorph;
    let m = b.d31
        * (b.layers_per_segment * 30.0 / b.segment_thickness)
        * b.youngs_modulus
        * b.width
        * b.segment_thickness.powi(2);
    assert!(rel(d.piezo_moment_30v, m) < 1e-12);
}

/// Eq 13 and Eq 15 against Eq 16-17 with the Eq 4 moment: the same beam theory two ways.
#[test]
fn free_deflection_is_the_tip_moment_response() {
    let a = assembly("mark1");
    let m = a.moment_per_volt();
    let l = a.bimorph_length;
    assert!(
        rel(
            a.free_tip_deflection_per_volt(),
            m * l * l / (2.0 * a.bimorph_stiffness)
        ) < 1e-12
    );
    assert!(rel(a.free_tip_slope_per_volt(), m * l / a.bimorph_stiffness) < 1e-12);
}

/// The FEM (same idealisation: stiff guide) agrees with Eqs 32-45 to 1e-4.
#[test]
fn fem_matches_analytic() {
    for preset in ["mark1", "mark1-table3-1", "mark2"] {
        let a = assembly(preset);
        let fem = AssemblyFem::new(a, None, 4).solve().unwrap();
        let change = max_relative_change(&fem.compliances, &a.compliances());
        assert!(change < 1e-4, "{preset}: FEM vs analytic {change}");
    }
}

/// The stiffness constants invert the compliances: F = K x reproduces Eqs 31/43.
#[test]
fn stiffnesses_invert_compliances() {
    let a = assembly("mark1");
    let c = a.compliances();
    let s = a.stiffnesses().unwrap();
    assert!(c.determinant() > 0.0);
    for (v, fd, fs) in [
        (1.0, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, 0.0, 1.0),
        (30.0, 0.2, -0.5),
    ] {
        let xd = c.k1 * v - c.k2 * fd - c.k3 * fs;
        let xs = c.n1 * v - c.n2 * fd - c.n3 * fs;
        let fd2 = s.k4 * v - s.k5 * xd + s.k6 * xs;
        let fs2 = s.n4 * v + s.n5 * xd - s.n6 * xs;
        assert!(
            (fd2 - fd).abs() < 1e-9 * (1.0 + fd.abs()),
            "F_d {fd2} vs {fd}"
        );
        assert!(
            (fs2 - fs).abs() < 1e-9 * (1.0 + fs.abs()),
            "F_s {fs2} vs {fs}"
        );
    }
    // Stable sign convention: positive deflector and spool stiffness (THESIS-NOTES).
    assert!(s.k5 > 0.0 && s.k6 > 0.0 && s.n6 > 0.0);
}

/// Table 3-2's ANSYS column cannot be matched exactly (it breaks reciprocity); the
/// Euler-Bernoulli FEM stays within 20 % of each entry (10-17 % seen).
#[test]
fn fem_against_thesis_fea_column() {
    let a = assembly("mark1-table3-1");
    let c = AssemblyFem::new(a, None, 4).solve().unwrap().compliances;
    use thesis::table_3_2_fea as t;
    for (name, ours, theirs) in [
        ("k1", c.k1, t::K1.value),
        ("k2", c.k2, t::K2.value),
        ("k3", c.k3, t::K3.value),
        ("n1", c.n1, t::N1.value),
        ("n2", c.n2, t::N2.value),
        ("n3", c.n3, t::N3.value),
    ] {
        assert!(rel(ours, theirs) < 0.20, "{name}: {ours} vs FEA {theirs}");
    }
}
