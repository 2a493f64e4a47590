//! Physical properties of the finite-element solver: reciprocity, linearity, rotation
//! invariance and convergence under mesh refinement.

use phsv_beam::Assembly;
use phsv_beam::fem::{AssemblyFem, Element, Frame, LoadCase, NodalLoad};
use proptest::prelude::*;

fn arb_assembly() -> impl Strategy<Value = Assembly> {
    (
        5e-3..40e-3,
        1e-3..0.1f64,
        1e-3..1.0f64,
        1e-3..20e-3,
        5e-3..30e-3,
        1e-4..0.05f64,
    )
        .prop_map(|(lb, eib, kappa, ld, lf, eif)| Assembly {
            bimorph_length: lb,
            bimorph_stiffness: eib,
            curvature_per_volt: kappa,
            guide_length: ld,
            wire_length: lf,
            wire_stiffness: eif,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Maxwell-Betti: x_d under a unit F_s equals x_s under a unit F_d, for any
    /// geometry, stiffness and mesh, to round-off of the factorisation.
    #[test]
    fn reciprocity(a in arb_assembly(), n0 in 1usize..12, n1 in 1usize..6, n2 in 1usize..12, ratio in prop::option::of(0.1..1e4f64)) {
        let mut m = AssemblyFem::new(a, ratio, 1);
        m.elements = [n0, n1, n2];
        let c = m.solve().unwrap().compliances;
        // The forward error of a backward-stable solve is ~ eps * cond(K); with Jacobi
        // scaling cond(K) grows like the spread of element stiffnesses EI/l^3 times the
        // square of the element count.
        let ei_l3 = |ei: f64, l: f64, n: usize| ei / (l / n as f64).powi(3);
        let mut k = vec![ei_l3(a.bimorph_stiffness, a.bimorph_length, n0), ei_l3(a.wire_stiffness, a.wire_length, n2)];
        if let Some(r) = ratio {
            k.push(ei_l3(r * a.wire_stiffness, a.guide_length, n1));
        }
        let spread = k.iter().cloned().fold(0.0, f64::max) / k.iter().cloned().fold(f64::INFINITY, f64::min);
        let cond = spread * ((n0 + n1 + n2) as f64).powi(2);
        let tol = (1e3 * f64::EPSILON * cond).max(1e-12);
        prop_assert!((c.k3 - c.n2).abs() <= tol * c.n2.abs(), "k3 {} n2 {}", c.k3, c.n2);
    }

    /// Displacement is linear in the voltage: the piezo load case at V volts is V times
    /// the one at 1 V (checked on the frame directly, with two curvatures).
    #[test]
    fn linear_in_voltage(a in arb_assembly(), volts in -200.0..200.0f64) {
        let m = AssemblyFem::new(a, None, 3);
        let (frame, defl, spool, bim) = m.frame();
        let case = |v: f64| LoadCase { nodal: vec![], curvature: bim.clone().map(|e| (e, v * a.curvature_per_volt)).collect() };
        let s = frame.solve(&[case(1.0), case(volts)]).unwrap();
        for node in [defl, spool] {
            let (one, many) = (s[0].nodes[node][1], s[1].nodes[node][1]);
            prop_assert!((many - volts * one).abs() <= 1e-9 * (volts * one).abs().max(1e-300));
        }
    }

    /// Hermite cubics are exact for end loads on prismatic segments, so refining the
    /// mesh changes nothing beyond round-off (which grows like elements^4, the condition
    /// number of a beam stiffness); the analytic Eqs 32-45 are that limit for a rigid
    /// guide, and are approached as an elastic guide's stiffness ratio grows.
    #[test]
    fn refinement_is_stationary_and_matches_analytic(a in arb_assembly()) {
        let conv = AssemblyFem::new(a, None, 1).convergence(1e-7, 4).unwrap();
        prop_assert!(conv.converged, "last change {}", conv.last_change);
        let last = conv.levels.last().unwrap().compliances;
        let ana = a.compliances();
        prop_assert!(phsv_beam::fem::max_relative_change(&last, &ana) < 1e-6);
        let soft = AssemblyFem::new(a, Some(10.0), 2).solve().unwrap().compliances;
        let stiff = AssemblyFem::new(a, Some(1e3), 2).solve().unwrap().compliances;
        let (e_soft, e_stiff) = (phsv_beam::fem::max_relative_change(&soft, &ana), phsv_beam::fem::max_relative_change(&stiff, &ana));
        prop_assert!(e_stiff < e_soft, "stiffer guide must be closer to rigid: {e_stiff} vs {e_soft}");
    }
}

/// The same cantilever laid along any direction gives the same displacement magnitude:
/// the rotation to global axes is right.
#[test]
fn rotation_invariance() {
    let (l, ei, ea, f) = (0.02, 0.05, 1e5, 1.0);
    let mut tips = Vec::new();
    for deg in [0.0f64, 30.0, 90.0, 137.0, 250.0] {
        let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
        let n = 5;
        let nodes = (0..=n)
            .map(|k| [c * l * k as f64 / n as f64, s * l * k as f64 / n as f64])
            .collect();
        let elements = (0..n)
            .map(|k| Element {
                i: k,
                j: k + 1,
                ea,
                ei,
            })
            .collect();
        let frame = Frame {
            nodes,
            elements,
            clamped: vec![0],
            rigid_links: vec![],
        };
        // Force perpendicular to the beam.
        let load = LoadCase {
            nodal: vec![NodalLoad {
                node: n,
                fx: -s * f,
                fy: c * f,
                moment: 0.0,
            }],
            curvature: vec![],
        };
        let d = &frame.solve(&[load]).unwrap()[0].nodes[n];
        tips.push((d[0].hypot(d[1]), d[2]));
    }
    let exact = f * l.powi(3) / (3.0 * ei); // Eq 16
    for (mag, rot) in tips {
        assert!((mag - exact).abs() < 1e-10 * exact, "{mag} vs {exact}");
        assert!((rot - f * l * l / (2.0 * ei)).abs() < 1e-10); // Eq 17
    }
}

/// A tapered cantilever, EI(x) = EI0 (1 - x/(2L)), meshed with prismatic elements of the
/// midpoint stiffness: the tip deflection converges to the exact integral
/// delta = F int_0^L (L-x)^2 / EI(x) dx at second order in the element size.
#[test]
fn tapered_cantilever_converges_at_second_order() {
    let (l, ei0, f) = (0.03, 0.02, 1.0);
    let ei = |x: f64| ei0 * (1.0 - x / (2.0 * l));
    // Exact: with u = 1 - x/(2L), int (L-x)^2/(EI0 u) dx, by composite Simpson on 2e5 panels.
    let m = 200_000;
    let h = l / m as f64;
    let g = |x: f64| (l - x).powi(2) / ei(x);
    let mut s = g(0.0) + g(l);
    for k in 1..m {
        s += g(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    let exact = f * s * h / 3.0;
    let mut errors = Vec::new();
    for n in [4usize, 8, 16, 32, 64] {
        let nodes = (0..=n).map(|k| [l * k as f64 / n as f64, 0.0]).collect();
        let elements = (0..n)
            .map(|k| Element {
                i: k,
                j: k + 1,
                ea: 1e6,
                ei: ei(l * (k as f64 + 0.5) / n as f64),
            })
            .collect();
        let frame = Frame {
            nodes,
            elements,
            clamped: vec![0],
            rigid_links: vec![],
        };
        let load = LoadCase {
            nodal: vec![NodalLoad {
                node: n,
                fy: f,
                ..Default::default()
            }],
            curvature: vec![],
        };
        let tip = frame.solve(&[load]).unwrap()[0].nodes[n][1];
        errors.push((tip - exact).abs() / exact);
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.8..2.2).contains(&order),
            "observed order {order}: errors {errors:?}"
        );
    }
}

/// A frame without supports, or with a bad element, is an error, not a panic.
#[test]
fn bad_meshes_are_errors() {
    let nodes = vec![[0.0, 0.0], [1.0, 0.0]];
    let e = Element {
        i: 0,
        j: 1,
        ea: 1.0,
        ei: 1.0,
    };
    let free = Frame {
        nodes: nodes.clone(),
        elements: vec![e],
        clamped: vec![],
        rigid_links: vec![],
    };
    assert!(free.solve(&[LoadCase::default()]).is_err());
    let bad = Frame {
        nodes: nodes.clone(),
        elements: vec![Element { j: 7, ..e }],
        clamped: vec![0],
        rigid_links: vec![],
    };
    assert!(bad.solve(&[LoadCase::default()]).is_err());
    let neg = Frame {
        nodes,
        elements: vec![Element { ei: -1.0, ..e }],
        clamped: vec![0],
        rigid_links: vec![],
    };
    assert!(neg.solve(&[LoadCase::default()]).is_err());
}
