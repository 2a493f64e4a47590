//! Mesh-refinement study on three meshes (Celik et al., "Procedure for estimation and
//! reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng.
//! 130, 2008): observed order of accuracy, Richardson-extrapolated value and the grid
//! convergence index of the finest mesh (safety factor 1.25).
//!
//! With representative cell sizes `h1 < h2 < h3` (`h = sqrt(A / N)` for a 2-D mesh of
//! area `A` and `N` cells), ratios `r21 = h2/h1`, `r32 = h3/h2` and the values
//! `f1, f2, f3`: `e21 = f2 - f1`, `e32 = f3 - f2`, `s = sign(e32 / e21)`,
//!
//! * `p = |ln|e32/e21| + q(p)| / ln r21`, `q(p) = ln((r21^p - s) / (r32^p - s))`
//!   (fixed-point iteration; `q = 0` when the ratios are equal);
//! * `f_ext = (r21^p f1 - f2) / (r21^p - 1)`;
//! * `GCI_fine = 1.25 |(f1 - f2)/f1| / (r21^p - 1)` (and of the middle mesh
//!   `GCI_medium = 1.25 |(f2 - f3)/f2| / (r32^p - 1)`, for a table made on it).
//!
//! `s < 0` is oscillatory convergence: reported, with the same formulas.

use crate::CfdError;
use serde::{Deserialize, Serialize};

/// The study of one quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Richardson {
    /// What was studied (with unit), e.g. `force_n`.
    pub quantity: String,
    /// Representative cell sizes, coarse to fine, m.
    pub cell_size_m: [f64; 3],
    /// Values, coarse to fine.
    pub values: [f64; 3],
    /// Observed order of accuracy `p`.
    pub order: f64,
    /// Richardson-extrapolated value.
    pub extrapolated: f64,
    /// Grid convergence index of the finest mesh (fraction of `f1`).
    pub gci_fine: f64,
    /// Grid convergence index of the middle mesh, `1.25 |(f2 - f3)/f2| / (r32^p - 1)`.
    pub gci_medium: f64,
    /// Monotone convergence (`s > 0`); false: oscillatory.
    pub monotone: bool,
    /// Monotone with an observed order from 1 to 3: the asymptotic range in which the
    /// extrapolation and the GCI are to be believed for a second-order scheme.
    #[serde(default)]
    pub asymptotic: bool,
}

/// Richardson extrapolation of `values` (coarse to fine) on meshes of cell sizes `h`
/// (coarse to fine).
pub fn richardson(quantity: &str, h: [f64; 3], values: [f64; 3]) -> Result<Richardson, CfdError> {
    let err = |message: &str| CfdError::Study {
        quantity: quantity.into(),
        message: message.into(),
        values: values.to_vec(),
    };
    if values.iter().chain(&h).any(|v| !v.is_finite()) {
        return Err(err("a value or cell size is not finite"));
    }
    let (f3, f2, f1) = (values[0], values[1], values[2]);
    let (h3, h2, h1) = (h[0], h[1], h[2]);
    if !(h3 > h2 && h2 > h1 && h1 > 0.0) {
        return Err(err(
            "the cell sizes must decrease from the coarse to the fine mesh",
        ));
    }
    let (r21, r32) = (h2 / h1, h3 / h2);
    let (e21, e32) = (f2 - f1, f3 - f2);
    if e21 == 0.0 || e32 == 0.0 {
        return Err(err(
            "two meshes give the same value: the order is undefined (the quantity is mesh-independent to the printed precision, or not resolved)",
        ));
    }
    let s = (e32 / e21).signum();
    let mut p = (e32 / e21).abs().ln().abs() / r21.ln();
    for _ in 0..100 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = ((e32 / e21).abs().ln() + q).abs() / r21.ln();
        if !next.is_finite() {
            return Err(err("the observed order does not converge"));
        }
        let done = (next - p).abs() < 1e-12;
        p = next;
        if done {
            break;
        }
    }
    let rp = r21.powf(p);
    if !(rp - 1.0).is_normal() {
        return Err(err(
            "the observed order is zero: no convergence with refinement",
        ));
    }
    let extrapolated = (rp * f1 - f2) / (rp - 1.0);
    let gci_fine = 1.25 * ((f1 - f2) / f1).abs() / (rp - 1.0);
    let gci_medium = 1.25 * ((f2 - f3) / f2).abs() / (r32.powf(p) - 1.0);
    Ok(Richardson {
        quantity: quantity.into(),
        cell_size_m: h,
        values,
        order: p,
        extrapolated,
        gci_fine,
        gci_medium,
        monotone: s > 0.0,
        asymptotic: s > 0.0 && (1.0..=3.0).contains(&p),
    })
}

/// A mesh-refinement study: the same case on three meshes.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MeshStudy {
    /// Refinement levels, coarse to fine (`mesh.refinement`).
    pub refinements: [u32; 3],
    /// Cells, coarse to fine.
    pub cells: [usize; 3],
    /// The three results, coarse to fine.
    pub results: Vec<crate::CaseResult>,
    /// The restoring force.
    pub force: Richardson,
    /// The flow recovery.
    pub recovery: Richardson,
    /// The pressure part of the force (`None`: no order, e.g. two equal values).
    #[serde(default)]
    pub force_pressure: Option<Richardson>,
    /// The viscous (wall-shear) part of the force.
    #[serde(default)]
    pub force_viscous: Option<Richardson>,
    /// The secant flow-force stiffness over the supply pressure, `F / (x_d P_s)` in N/m
    /// per bar — Eq 62's coefficient when `x_d` is in the linear range (`None` at
    /// `x_d = 0`).
    #[serde(default)]
    pub stiffness_per_bar: Option<Richardson>,
}
