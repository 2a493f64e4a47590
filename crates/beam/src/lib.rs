//! # phsv-beam — the bimorph / deflector guide / feedback wire assembly
//!
//! Two independent models of the first-stage actuator assembly of thesis section 3.2–3.3:
//!
//! * [`analytic`]: Euler–Bernoulli closed forms — piezo moment (Eq 4), free tip deflection
//!   and slope (Eqs 13, 15), the compliances k1…n3 (Eqs 32–45), the stiffness constants
//!   k4…n6 (Eqs 49–59) and the chapter-5 ratios L_r, k_r, L_dr (Eqs 146–148).
//! * [`fem`]: a 2-D Euler–Bernoulli frame solver (Hermite elements, sparse Cholesky by
//!   faer) that computes the same compliances from a mesh of any size.
//! * [`compare`]: the Table 3-2 comparison of the two with the thesis's FEA column.
//!
//! ```
//! use phsv_beam::{Assembly, fem::AssemblyFem};
//! let p = phsv_params::load(&phsv_params::Source::Preset("mark1-table3-1".into()), &[]).unwrap();
//! let a = Assembly::from_params(&p);
//! let c = a.compliances();
//! assert!((c.k1 * 30.0 - 0.178e-3).abs() < 0.002e-3); // Table 3-2: 0.177 mm at 30 V
//! let fem = AssemblyFem::new(a, None, 8).solve().unwrap();
//! assert!((fem.compliances.n3 - c.n3).abs() / c.n3 < 1e-4);
//! ```
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod analytic;
pub mod compare;
pub mod fem;

pub use analytic::{Assembly, Compliances, Stiffnesses};

/// Errors of the beam models.
#[derive(Debug, thiserror::Error)]
pub enum BeamError {
    /// `D = k2 n3 - k3 n2` is not positive: the compliances cannot be inverted (Eq 49).
    #[error(
        "assembly compliances cannot be inverted: D = k2*n3 - k3*n2 = {determinant:e} \
         (k2 = {k2:e}, k3 = {k3:e}, n2 = {n2:e}, n3 = {n3:e} m/N); D must be > 0"
    )]
    SingularAssembly {
        /// The determinant.
        determinant: f64,
        /// k2, m/N.
        k2: f64,
        /// k3, m/N.
        k3: f64,
        /// n2, m/N.
        n2: f64,
        /// n3, m/N.
        n3: f64,
    },
    /// A frame that cannot be assembled (bad node index, zero length, no support...).
    #[error("finite-element mesh: {message}")]
    Mesh {
        /// What is wrong.
        message: String,
    },
    /// The global stiffness is not positive definite (a mechanism, or absurd stiffness).
    #[error("stiffness matrix of {equations} equations is not positive definite: {message}")]
    NotPositiveDefinite {
        /// Solver message.
        message: String,
        /// Number of equations.
        equations: usize,
    },
}

/// Derived quantities of a parameter set that the beam layer defines.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Derived {
    /// `I_b = 2 b h^3 / 3` (Eq 5), m^4.
    pub bimorph_second_moment: f64,
    /// `x0 = (J_w - S_w)/2` (Eq 68), m.
    pub initial_width: f64,
    /// `L_r = L_b / L_f` (Eq 146).
    pub length_ratio: f64,
    /// `k_r = E_b I_b / (E_f I_f)` (Eq 147).
    pub stiffness_ratio: f64,
    /// `L_dr = L_d / L_f` (Eq 148).
    pub guide_ratio: f64,
    /// Piezo moment at 30 V, `M = d31 e E_b b h^2` (Eq 4), N m.
    pub piezo_moment_30v: f64,
    /// Free bimorph tip deflection at 30 V (Eq 13), m.
    pub free_tip_deflection_30v: f64,
}

impl Derived {
    /// Compute the derived quantities of `p`.
    pub fn of(p: &phsv_params::ValveParams) -> Self {
        let a = Assembly::from_params(p);
        Self {
            bimorph_second_moment: p.bimorph.second_moment(),
            initial_width: p.first_stage.initial_width(),
            length_ratio: p.length_ratio(),
            stiffness_ratio: p.stiffness_ratio(),
            guide_ratio: p.guide_ratio(),
            piezo_moment_30v: 30.0 * a.moment_per_volt(),
            free_tip_deflection_30v: 30.0 * a.free_tip_deflection_per_volt(),
        }
    }
}
