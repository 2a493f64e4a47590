//! One module per command.

pub mod jet;
pub mod linear;
pub mod params;
pub mod stiffness;
pub mod valve;
