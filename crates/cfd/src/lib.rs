//! # phsv-cfd — OpenFOAM flow-force maps of the deflector-jet first stage
//!
//! The thesis took the deflector flow force `F_f(x_d, P_s)` from ANSYS CFX (section
//! 3.4.1.1, Fig 3.13) and condensed it into the linear law `F_f = K_ff x_d`,
//! `K_ff = 10.5 P_s` (Eqs 61–62, N/m with `P_s` in bar). This crate makes such a map
//! with OpenFOAM (v1912, Debian's `openfoam`), so a user without a CFX licence can
//! produce the table the valve model reads (`flow_force.model = "table"`).
//!
//! * [`geometry`], [`mesh`]: a 2-D planar section through nozzle, deflector slot and the
//!   two looped receivers, built from `first_stage` (`J_w`, `S_w`, `R_w`, `d`, Table 3-6)
//!   with the deflector displaced by `x_d`, as a multi-block `blockMesh`; the section is
//!   extruded by the port depth `d`, so the force and flows OpenFOAM integrates are those
//!   of the port: `F = d F'` with `F'` the 2-D force per unit depth;
//! * [`case`]: the case files — incompressible, `rho` from `fluid.density` and the
//!   thesis's CFD viscosity 0.01 Pa s (Table 3-4); total pressure `P_s` at the nozzle
//!   inlet and `P_r` at the return boundaries; k-omega SST RANS (default; the jet
//!   Reynolds number is 1600–2300) or laminar; function objects for the force on the
//!   deflector walls and the flow through each receiver — byte-identical for the same
//!   input;
//! * [`run`]: finding OpenFOAM and running a case's `Allrun` at `nice 19`; a finished
//!   case is never rerun;
//! * [`parse`], [`result`]: reading the outputs and judging convergence — the impinging
//!   jet is unsteady, so by default a short SIMPLE start is followed by a PIMPLE run
//!   whose last 30 µs are time-averaged, and a case whose averages drift is reported and
//!   never tabulated;
//! * [`sweep`]: a grid of cases in parallel (or on a cluster, one `Allrun` per case),
//!   resumable, and the mesh-refinement study; [`slurm`]: the same cases as a Slurm job
//!   array;
//! * [`diagnostics`]: batch-means standard errors, the slowest path's transit time, y+
//!   and the cavitation region;
//! * [`study`]: observed order, Richardson extrapolation and grid convergence index;
//! * [`table`]: the results as the project's jet table ([`phsv_jet::JetTable`], CSV and
//!   HDF5) with provenance, and the `K_ff` fit.
//!
//! ```
//! use phsv_cfd::{CaseSpec, CfdSettings, generate};
//! let p = phsv_params::ValveParams::default();
//! let spec = CaseSpec::new(&p, &CfdSettings::default(), 25e-6, 140e5).unwrap();
//! let case = generate(&spec).unwrap();
//! assert!(case.files.iter().any(|(path, _)| path == "system/blockMeshDict"));
//! assert_eq!(case.mesh.cells(), generate(&spec).unwrap().mesh.cells());
//! ```
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod case;
pub mod diagnostics;
mod dicts;
mod error;
mod fields;
pub mod foam;
pub mod geometry;
pub mod mesh;
pub mod parse;
pub mod result;
pub mod run;
pub mod settings;
pub mod slurm;
pub mod study;
pub mod sweep;
pub mod table;

pub use case::{CaseFiles, CaseSpec, generate};
pub use error::CfdError;
pub use result::CaseResult;
pub use run::OpenFoam;
pub use settings::CfdSettings;
