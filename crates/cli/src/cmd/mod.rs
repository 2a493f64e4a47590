//! One module per command.

pub mod params;
pub mod stiffness;
