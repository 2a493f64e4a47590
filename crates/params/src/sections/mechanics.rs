//! The mechanical parts: the bimorph (section 3.2.1), the deflector and its guide, the
//! feedback wire, the spool (Eqs 76-77), and how the deflector damping is read.

use serde::{Deserialize, Serialize};

/// Piezoelectric multilayer bimorph, modelled as a conventional bimorph of two active
/// segments (section 3.2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bimorph {
    /// `d31`: piezoelectric strain constant, m/V (= C/N). Table 3-1.
    pub d31: f64,
    /// `n_l`: number of layers in one segment (a whole number). Table 3-1.
    pub layers_per_segment: f64,
    /// `h`: thickness of one segment, m. Table 3-1.
    pub segment_thickness: f64,
    /// `b`: width, m (PL127.10: 9.6 mm, from I_b of Table 3-1).
    pub width: f64,
    /// `E_b`: Young's modulus, Pa. Table 3-1.
    pub youngs_modulus: f64,
    /// `L_b`: free (cantilevered) length, m. Table 3-1; Mark-2: 20 mm (section 5.4).
    pub free_length: f64,
}

impl Bimorph {
    /// `I_b = b (2h)^3 / 12 = 2 b h^3 / 3` (Eq 5), m^4.
    pub fn second_moment(&self) -> f64 {
        2.0 * self.width * self.segment_thickness.powi(3) / 3.0
    }
    /// Flexural stiffness `E_b I_b`, N m^2.
    pub fn flexural_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment()
    }
    /// Free curvature per volt `1/(R V) = 3 d31 n_l / (2 h^2)` (Eqs 6, 12), 1/(m V).
    pub fn curvature_per_volt(&self) -> f64 {
        1.5 * self.d31 * self.layers_per_segment / self.segment_thickness.powi(2)
    }
}

/// Deflector: the moving element of the first stage at the end of its guide.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Deflector {
    /// `L_d`: length of the (stiff) deflector guide beyond the bimorph tip, m. Table 3-1
    /// prints 6 mm; the dynamic results need 0.7 L_f (section 5.4).
    pub guide_length: f64,
    /// `m_d`: effective mass at the deflector, kg. Table 3-6.
    pub mass: f64,
    /// `c_d`: deflector damping, N s/m. Table 3-6 (printed without unit).
    pub damping: f64,
}

/// Feedback wire from the deflector to the spool.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackWire {
    /// `L_f`: wire length, m. Table 3-1.
    pub length: f64,
    /// `E_f`: Young's modulus, Pa. Table 3-1.
    pub youngs_modulus: f64,
    /// `I_f`: second moment of area, m^4. Table 3-1.
    pub second_moment: f64,
}

impl FeedbackWire {
    /// Flexural stiffness `E_f I_f`, N m^2.
    pub fn flexural_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
}

/// Second-stage spool (Eqs 76-77).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spool {
    /// `A_s`: spool cross-sectional area, m^2. Table 3-6.
    pub area: f64,
    /// `m_s`: spool mass, kg. Table 3-6.
    pub mass: f64,
    /// `c_s`: spool damping, N s/m. Table 3-6 (printed without unit).
    pub damping: f64,
    /// `c_sf`: spool flow-port discharge coefficient. Table 3-6.
    pub port_discharge_coefficient: f64,
    /// `S_fw`: spool flow-port width, m. Table 3-6.
    pub port_width: f64,
    /// `phi`: jet angle at the spool port, degrees (Table 3-6's "cos phi = 69").
    pub jet_angle_deg: f64,
}

/// How `deflector.damping` (Table 3-6's `c_d = 1`, printed without a unit) is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DampingReading {
    /// `c_d` in N s/m (the default; reproduces the 30 V bandwidths and −90° frequencies
    /// of Fig 3.18).
    #[default]
    Absolute,
    /// `c_d` as the damping ratio `zeta` of the deflector on its null stiffness:
    /// `c = 2 zeta sqrt((k5 + K_ff) m_d)` (`zeta = 1` is about 6.75 N s/m for `mark1`;
    /// THESIS-NOTES: closer to the 3 V, 22.5 V and Mark-2 bandwidths).
    Ratio,
}
