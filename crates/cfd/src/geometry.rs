//! The 2-D planar section of the deflector-jet first stage (section A-A, Fig 2.31).
//!
//! `x` is the deflector's direction of travel, `y` the jet axis (the jet flows towards
//! `-y`), `z` the port depth `d` (the section is extruded by `d`, so OpenFOAM's surface
//! integrals are the force and flows of a port of depth `d`: `F = d F'`, with `F'` the
//! force per unit depth of the 2-D solution). From the top:
//!
//! * the supply **nozzle**, width `J_w`, its inlet at the supply pressure;
//! * the upper **return chamber** between the nozzle plate and the deflector;
//! * the **deflector**, a plate with a slot that tapers from `J_w + 2 k x0` at its inlet
//!   to `S_w` at its outlet, displaced by `x_d`; by default the plate reaches the
//!   return boundaries (the spill from the nozzle–deflector gap and the flow under the
//!   plate leave separately), or it ends in the return chamber a land beyond the slot
//!   (`geometry.deflector_land_receiver_widths`);
//! * the lower gap between the deflector and the receiver face; both gaps end at the
//!   return boundaries at `x = ±X` (return pressure);
//! * the two **receivers**, width `R_w`, separated by a splitter of width
//!   `S_w - 2 x0 = 2 S_w - J_w`: the slot outlet then overlaps each receiver by
//!   `x0 = (J_w - S_w)/2` at null, the orifice opening of Eq 68, and by `x0 ± x_d` when
//!   displaced (Eqs 67, 71). Receiver `a` is on the `+x` side (it gains flow for
//!   `x_d > 0`, Eq 67);
//! * a channel below that **loops** the receivers (the CFD configuration of Fig 3.8).
//!
//! The remaining dimensions (nozzle length, gaps, plate thickness, taper) are not in the
//! thesis; they are [`crate::settings::Geometry`] ratios.

use crate::CfdError;
use crate::settings::CfdSettings;
use phsv_params::ValveParams;

/// The first stage's widths (Table 3-6), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Widths {
    /// Jet (nozzle) width `J_w`.
    pub jet: f64,
    /// Deflector slot (outlet) width `S_w`.
    pub slot: f64,
    /// Receiver width `R_w`.
    pub receiver: f64,
    /// Port depth `d`.
    pub depth: f64,
}

/// The dimensions of one section, m.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Deflector displacement `x_d`.
    pub x_d: f64,
    /// Extrusion depth: the port depth `d` (Table 3-6).
    pub depth: f64,
    /// Nozzle (jet) width `J_w`.
    pub jet_width: f64,
    /// Slot outlet width `S_w`.
    pub slot_width: f64,
    /// Slot inlet width `J_w + 2 k x0`.
    pub slot_inlet_width: f64,
    /// Half-width of the deflector plate (from the slot centre to its ends); `None`:
    /// the plate reaches the return boundaries.
    pub deflector_half_width: Option<f64>,
    /// Splitter between the receivers, `S_w - 2 x0`.
    pub splitter_width: f64,
    /// Receiver width `R_w`.
    pub receiver_width: f64,
    /// Nozzle length.
    pub nozzle_length: f64,
    /// Nozzle exit to deflector.
    pub nozzle_gap: f64,
    /// Deflector thickness.
    pub deflector_thickness: f64,
    /// Deflector to receiver face.
    pub receiver_gap: f64,
    /// Receiver channel length.
    pub receiver_length: f64,
    /// Loop channel height.
    pub loop_height: f64,
    /// Half-width `X` of the return chambers.
    pub half_width: f64,
}

/// `y` of the layer boundaries, bottom to top.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// Bottom of the loop channel.
    pub loop_bottom: f64,
    /// Receiver outlets / loop top (where the receiver flows are measured).
    pub receiver_bottom: f64,
    /// Receiver face.
    pub receiver_face: f64,
    /// Deflector lower face (slot outlet).
    pub deflector_bottom: f64,
    /// Deflector upper face (slot inlet).
    pub deflector_top: f64,
    /// Nozzle exit.
    pub nozzle_exit: f64,
    /// Nozzle inlet.
    pub nozzle_inlet: f64,
}

impl Section {
    /// The section of a parameter set with the deflector at `x_d` (m).
    pub fn new(p: &ValveParams, s: &CfdSettings, x_d: f64) -> Result<Self, CfdError> {
        let f = &p.first_stage;
        Self::from_widths(
            Widths {
                jet: f.jet_width,
                slot: f.slot_width,
                receiver: f.receiver_width,
                depth: f.port_depth,
            },
            s,
            x_d,
        )
    }

    /// The section from the first stage's widths.
    pub fn from_widths(f: Widths, s: &CfdSettings, x_d: f64) -> Result<Self, CfdError> {
        let g = &s.geometry;
        let x0 = 0.5 * (f.jet - f.slot);
        let splitter = f.slot - 2.0 * x0;
        if splitter <= 0.0 {
            return Err(CfdError::Geometry {
                key: "first_stage.slot_width".into(),
                value: f.slot,
                rule: format!(
                    "the splitter between the receivers, S_w - 2 x0 = 2 S_w - J_w = {splitter:e} m, must be > 0 (J_w = {:e} m)",
                    f.jet
                ),
            });
        }
        let sec = Self {
            x_d,
            depth: f.depth,
            jet_width: f.jet,
            slot_width: f.slot,
            slot_inlet_width: f.jet + 2.0 * g.groove_inlet_overlap_x0 * x0,
            deflector_half_width: (g.deflector_land_receiver_widths > 0.0).then_some(
                0.5 * (f.jet + 2.0 * g.groove_inlet_overlap_x0 * x0)
                    + g.deflector_land_receiver_widths * f.receiver,
            ),
            splitter_width: splitter,
            receiver_width: f.receiver,
            nozzle_length: g.nozzle_length_jet_widths * f.jet,
            nozzle_gap: g.nozzle_gap_jet_widths * f.jet,
            deflector_thickness: g.deflector_thickness_slot_widths * f.slot,
            receiver_gap: g.receiver_gap_slot_widths * f.slot,
            receiver_length: g.receiver_length_receiver_widths * f.receiver,
            loop_height: g.loop_height_receiver_widths * f.receiver,
            half_width: splitter / 2.0 + f.receiver * (1.0 + g.return_margin_receiver_widths),
        };
        let half = sec
            .deflector_half_width
            .unwrap_or(sec.slot_inlet_width / 2.0);
        let reach = sec.half_width - half - 2.0 * s.mesh.cell_size_m;
        if !x_d.is_finite() || x_d.abs() >= reach {
            return Err(CfdError::Geometry {
                key: "x_d".into(),
                value: x_d,
                rule: format!(
                    "the deflector slot (or plate) must stay inside the return chamber: |x_d| < X - (its half-width) - 2 cells = {reach:e} m (geometry.return_margin_receiver_widths widens it)"
                ),
            });
        }
        Ok(sec)
    }

    /// `x0 = (J_w - S_w)/2` (Eq 68).
    pub fn initial_width(&self) -> f64 {
        0.5 * (self.jet_width - self.slot_width)
    }

    /// Outer edge of each receiver, `|x|`.
    pub fn receiver_outer(&self) -> f64 {
        self.splitter_width / 2.0 + self.receiver_width
    }

    /// The layer boundaries; the receiver face is at `y = 0`.
    pub fn levels(&self) -> Levels {
        let deflector_bottom = self.receiver_gap;
        let deflector_top = deflector_bottom + self.deflector_thickness;
        let nozzle_exit = deflector_top + self.nozzle_gap;
        Levels {
            loop_bottom: -self.receiver_length - self.loop_height,
            receiver_bottom: -self.receiver_length,
            receiver_face: 0.0,
            deflector_bottom,
            deflector_top,
            nozzle_exit,
            nozzle_inlet: nozzle_exit + self.nozzle_length,
        }
    }

    /// Volume of the looped receivers (both channels and the loop below them), m^3.
    pub fn loop_volume(&self) -> f64 {
        let r = self.receiver_width;
        (2.0 * r * self.receiver_length + (2.0 * r + self.splitter_width) * self.loop_height)
            * self.depth
    }

    /// Volume of the two return chambers (the gaps above and below the deflector across
    /// the section), m^3.
    pub fn chamber_volume(&self) -> f64 {
        2.0 * self.half_width * (self.nozzle_gap + self.receiver_gap) * self.depth
    }

    /// Natural force scale `(P_s - P_r) S_w d`, N.
    pub fn force_scale(&self, p_s: f64, p_r: f64) -> f64 {
        (p_s - p_r) * self.slot_width * self.depth
    }
}
