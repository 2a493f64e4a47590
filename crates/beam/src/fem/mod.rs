//! A 2-D Euler–Bernoulli frame solver: the independent finite-element cross-check of the
//! analytic constants (the thesis used ANSYS, section 3.3).
//!
//! Each node has three degrees of freedom (`u`, `v`, `theta`); each element is a straight
//! two-node frame element with axial stiffness `EA` and Hermite-cubic bending stiffness
//! `EI`, rotated into the global axes. The piezoelectric actuation is an element
//! eigen-curvature `kappa` (the bimorph's free curvature, Eq 6), whose equivalent nodal
//! loads are the end moments `-EI kappa`, `+EI kappa`. The global stiffness is assembled
//! as a sparse matrix and factorised once by faer's sparse Cholesky; every load case is a
//! right-hand side of that one factorisation.
//!
//! [`AssemblyFem`] builds the bimorph / deflector guide / feedback wire of Fig 3.3 as
//! three collinear segments of any element count and reports the six compliances of
//! Eqs 31 and 43, with a mesh-convergence study.

mod assembly;
mod frame;

pub use assembly::{AssemblyFem, Convergence, FemResult, max_relative_change};
pub use frame::{Displacements, Element, Frame, LoadCase, NodalLoad};
