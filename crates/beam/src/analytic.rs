//! Euler–Bernoulli model of the bimorph / deflector-guide / feedback-wire assembly
//! (thesis section 3.2, Eqs 1–59).
//!
//! The bimorph (length `L_b`, stiffness `E_b I_b`) is a cantilever bent by the piezo
//! moment `M = d31 e E_b b h^2` (Eq 4, `e = n_l V / h`, Eq 12). A rigid deflector guide of
//! length `L_d` carries the deflector; the feedback wire (`L_f`, `E_f I_f`) continues to
//! the spool. Forces `F_d` (deflector) and `F_s` (spool) oppose the bimorph. Then
//!
//! ```text
//! x_d = k1 V - k2 F_d - k3 F_s          (Eq 31)
//! x_s = n1 V - n2 F_d - n3 F_s          (Eq 43)
//! F_d = k4 V - k5 x_d + k6 x_s          (Eq 50)
//! F_s = n4 V + n5 x_d - n6 x_s          (Eq 56)
//! ```
//!
//! with the compliances of Eqs 32–45 and the stiffnesses of Eqs 51–59, inverted with the
//! stable denominator `D = k2 n3 - k3 n2 > 0` (chapter 5 prints its negative; see
//! THESIS-NOTES).

use phsv_params::ValveParams;
use serde::Serialize;

/// Geometry and stiffness of the assembly, the inputs of Eqs 32–45.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Assembly {
    /// `L_b`, m.
    pub bimorph_length: f64,
    /// `E_b I_b`, N m^2.
    pub bimorph_stiffness: f64,
    /// `3 d31 n_l / (2 h^2)`: free curvature per volt, 1/(m V) (Eqs 6, 12).
    pub curvature_per_volt: f64,
    /// `L_d`, m.
    pub guide_length: f64,
    /// `L_f`, m.
    pub wire_length: f64,
    /// `E_f I_f`, N m^2.
    pub wire_stiffness: f64,
}

impl Assembly {
    /// The assembly of a parameter set.
    pub fn from_params(p: &ValveParams) -> Self {
        Self {
            bimorph_length: p.bimorph.free_length,
            bimorph_stiffness: p.bimorph.flexural_stiffness(),
            curvature_per_volt: p.bimorph.curvature_per_volt(),
            guide_length: p.deflector.guide_length,
            wire_length: p.feedback_wire.length,
            wire_stiffness: p.feedback_wire.flexural_stiffness(),
        }
    }

    /// The assembly of the chapter-5 ratio form (Eqs 146–148): `L_b = L_r L_f`,
    /// `E_b I_b = k_r E_f I_f`, `L_d = L_dr L_f`, holding the wire (`L_f`, `E_f I_f`) and
    /// the bimorph's free curvature per volt of `base` fixed. Holding the curvature per
    /// volt fixed is what the thesis's ratio form does (Eqs 167–168 keep `d31/h^2`): a
    /// change of `k_r` is a change of width (or of side-by-side actuators), not of layer
    /// thickness.
    pub fn from_ratios(
        base: &Self,
        length_ratio: f64,
        stiffness_ratio: f64,
        guide_ratio: f64,
    ) -> Self {
        Self {
            bimorph_length: length_ratio * base.wire_length,
            bimorph_stiffness: stiffness_ratio * base.wire_stiffness,
            curvature_per_volt: base.curvature_per_volt,
            guide_length: guide_ratio * base.wire_length,
            wire_length: base.wire_length,
            wire_stiffness: base.wire_stiffness,
        }
    }

    /// Piezo bending moment per volt `M/V = E_b I_b / (R V)`, N m/V. Equal to
    /// `d31 n_l E_b b h` of Eq 4 with Eq 12 (`I_b = 2bh^3/3`).
    pub fn moment_per_volt(&self) -> f64 {
        self.bimorph_stiffness * self.curvature_per_volt
    }

    /// Free tip deflection per volt of the bare bimorph, `3 L_b^2 d31 n_l / (4 h^2)` (Eq 13), m/V.
    pub fn free_tip_deflection_per_volt(&self) -> f64 {
        0.5 * self.curvature_per_volt * self.bimorph_length.powi(2)
    }

    /// Free tip slope per volt, `3 d31 L_b n_l / (2 h^2)` (Eq 15), rad/V.
    pub fn free_tip_slope_per_volt(&self) -> f64 {
        self.curvature_per_volt * self.bimorph_length
    }

    /// The six compliances of Eqs 32–45.
    pub fn compliances(&self) -> Compliances {
        let lb = self.bimorph_length;
        let ld = self.guide_length;
        let lf = self.wire_length;
        let c = lb / (2.0 * self.bimorph_stiffness); // Eq 149
        let k1 = (lb + 2.0 * ld) * 0.5 * self.curvature_per_volt * lb; // Eq 32
        let k2 = c * (2.0 * lb * lb / 3.0 + 2.0 * ld * lb + 2.0 * ld * ld); // Eq 33
        let k3 = c * (2.0 * lb * lb / 3.0 + lb * (ld + lf) + 2.0 * ld * (ld + lf) + ld * lb); // Eq 34
        let n1 = k1 + self.curvature_per_volt * lf * lb; // Eq 44
        let n2 = k2 + c * lf * (lb + 2.0 * ld); // Eq 45
        let n3 = k3 + c * lf * (lb + 2.0 * (ld + lf)) + lf.powi(3) / (3.0 * self.wire_stiffness); // Eq 46
        Compliances {
            k1,
            k2,
            k3,
            n1,
            n2,
            n3,
        }
    }

    /// The stiffness constants of Eqs 49–59.
    pub fn stiffnesses(&self) -> Result<Stiffnesses, crate::BeamError> {
        self.compliances().stiffnesses()
    }
}

/// Compliance constants (Eqs 31, 43). `k1`, `n1` in m/V; the others in m/N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Compliances {
    /// Deflector displacement per volt, free of forces.
    pub k1: f64,
    /// Deflector displacement per newton at the deflector.
    pub k2: f64,
    /// Deflector displacement per newton at the spool.
    pub k3: f64,
    /// Spool-end displacement per volt.
    pub n1: f64,
    /// Spool-end displacement per newton at the deflector (= k3 by reciprocity).
    pub n2: f64,
    /// Spool-end displacement per newton at the spool.
    pub n3: f64,
}

impl Compliances {
    /// `D = k2 n3 - k3 n2`, the determinant of the force-compliance block; > 0 for any
    /// physical assembly (it is positive definite).
    pub fn determinant(&self) -> f64 {
        self.k2 * self.n3 - self.k3 * self.n2
    }

    /// Invert Eqs 31/43 for the forces (Eqs 49–59) with `D = k2 n3 - k3 n2 > 0`.
    pub fn stiffnesses(&self) -> Result<Stiffnesses, crate::BeamError> {
        let d = self.determinant();
        let scale = self.k2 * self.n3;
        if !(d.is_finite() && d > 1e-12 * scale.abs()) {
            return Err(crate::BeamError::SingularAssembly {
                determinant: d,
                k2: self.k2,
                k3: self.k3,
                n2: self.n2,
                n3: self.n3,
            });
        }
        let k4 = (self.k1 * self.n3 - self.k3 * self.n1) / d; // Eq 51
        let k5 = self.n3 / d; // Eq 52
        let k6 = self.k3 / d; // Eq 53
        let n4 = (self.n1 - self.n2 * k4) / self.n3; // Eq 57
        let n5 = self.n2 * k5 / self.n3; // Eq 58
        let n6 = (self.n2 * k6 + 1.0) / self.n3; // Eq 59
        Ok(Stiffnesses {
            k4,
            k5,
            k6,
            n4,
            n5,
            n6,
        })
    }
}

/// Stiffness constants (Eqs 50, 56). `k4`, `n4` in N/V; the others in N/m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stiffnesses {
    /// Deflector force per volt with the deflector and spool held at null.
    pub k4: f64,
    /// Deflector stiffness with the spool held at null.
    pub k5: f64,
    /// Deflector force per metre of spool displacement.
    pub k6: f64,
    /// Spool force per volt.
    pub n4: f64,
    /// Spool force per metre of deflector displacement.
    pub n5: f64,
    /// Spool stiffness with the deflector held at null.
    pub n6: f64,
}

impl Stiffnesses {
    /// Steady-state spool gain `K_ss = k4 / k6` (Eq 138), m/V.
    pub fn steady_state_gain(&self) -> f64 {
        self.k4 / self.k6
    }
}
