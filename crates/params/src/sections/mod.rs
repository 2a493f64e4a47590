//! The sections of a valve parameter file. SI units everywhere; each field cites its
//! thesis source. Derived quantities are methods, never keys.
//!
//! * `mechanics`: bimorph, deflector, feedback wire, spool;
//! * `hydraulics`: first stage, fluid, operating pressures, losses, second stage;
//! * `laws`: drive, flow-force and hysteresis laws;
//! * `numerics`: FEM and time-integration settings;
//! * `vortex`: the vortex valves of Appendix A.

mod hydraulics;
mod laws;
mod mechanics;
mod numerics;
mod vortex;

pub use hydraulics::*;
pub use laws::*;
pub use mechanics::*;
pub use numerics::*;
pub use vortex::*;

use serde::{Deserialize, Serialize};

/// The whole valve: one struct a reader can take in at a glance.
///
/// `Default` is the `mark1` preset. Build it with [`crate::load`], which validates it; a
/// value built by hand should go through [`ValveParams::validate`] before use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveParams {
    /// Piezoelectric multilayer bimorph (Table 3-1).
    pub bimorph: Bimorph,
    /// Deflector and its guide (Tables 3-1, 3-6).
    pub deflector: Deflector,
    /// Feedback wire from the deflector to the spool (Table 3-1).
    pub feedback_wire: FeedbackWire,
    /// Deflector-jet first stage: jet, slot, receivers, control volumes (Table 3-6).
    pub first_stage: FirstStage,
    /// Second-stage spool (Table 3-6, Eq 76-77).
    pub spool: Spool,
    /// Hydraulic fluid (Table 3-6).
    pub fluid: Fluid,
    /// Operating pressures.
    pub operating: Operating,
    /// Bimorph drive amplifier (section 3.5).
    pub drive: Drive,
    /// Deflector flow-force model (Eq 61-62 or a CFD table).
    pub flow_force: FlowForce,
    /// Bimorph hysteresis model (Eq 64).
    pub hysteresis: Hysteresis,
    /// Settings of the finite-element cross-check (section 3.3).
    #[serde(default)]
    pub fem: Fem,
    /// Settings of the time integration of the nonlinear model.
    #[serde(default)]
    pub solver: Solver,
    /// Vortex-amplifier valve (Appendix A).
    #[serde(default)]
    pub vortex: Vortex,
    /// Rotary vortex valve (Appendix A).
    #[serde(default)]
    pub rotary_vortex: RotaryVortex,
    /// Loss and tolerance mechanisms the thesis model neglects (chapter 4); all off by
    /// default, so every thesis reproduction is unchanged.
    #[serde(default, skip_serializing_if = "Losses::is_off")]
    pub losses: Losses,
    /// Second-stage metering and load ports (defaults: the thesis's no-load valve; not
    /// printed while at its defaults, so the outputs of the thesis reproductions stay).
    #[serde(default, skip_serializing_if = "SecondStage::is_default")]
    pub second_stage: SecondStage,
}

impl ValveParams {
    /// `L_r = L_b / L_f` (Eq 146).
    pub fn length_ratio(&self) -> f64 {
        self.bimorph.free_length / self.feedback_wire.length
    }
    /// `k_r = E_b I_b / (E_f I_f)` (Eq 147).
    pub fn stiffness_ratio(&self) -> f64 {
        self.bimorph.flexural_stiffness() / self.feedback_wire.flexural_stiffness()
    }
    /// `L_dr = L_d / L_f` (Eq 148).
    pub fn guide_ratio(&self) -> f64 {
        self.deflector.guide_length / self.feedback_wire.length
    }
}
