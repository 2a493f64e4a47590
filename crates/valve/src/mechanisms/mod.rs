//! Loss and tolerance mechanisms of the `[losses]` section: what the thesis model
//! neglects and its prototypes suggest (section 4.3, THESIS-NOTES "Measured results").
//! Each is off by default; with all off the model is Eqs 60–77 exactly (the model then
//! holds no [`Mechanisms`] and takes its original path).
//!
//! ```text
//! supply restriction    S(P_s − P_n) = J_a + J_b,  ΔP = K Q|Q| + R Q   (first_stage)
//! return restriction    D(P_d − P_r) = O_a + O_b + (1 − eta)(J_a + J_b)
//! flow recovery         Q_pa = eta J_a − O_a,   Q_pb = O_b − eta J_b
//! spool friction        F = c_v v_s + F_c tanh(v_s / v_c)  opposing the spool (Eq 76)
//! spool leakage         P_p' −= beta_f / V_p · G (P_p − P_r)           (Eqs 74–75)
//! damping reading       c_d = 2 zeta sqrt((k5 + K_ff) m_d)  when c_d is a ratio
//! ```
//!
//! The deflector flow force (Eqs 61–62) is taken at the jet's pressure drop at null,
//! `P_n − (P_d − P_r)`, in place of `P_s`: a restriction lowers the pressure the jet
//! sees. The spool flow force (Eq 77) keeps `P_s − P_r` (the second stage is fed
//! directly). [`linear`] gives the same mechanisms in closed form at null for the
//! analytic linearisation.

pub mod first_stage;
pub mod linear;
pub mod restriction;

pub use first_stage::{LossyFirstStage, PortFlows};
pub use restriction::Restriction;

use phsv_jet::orifice::Orifices;
use phsv_params::{DampingReading, ValveParams};
use serde::Serialize;

/// The null operating point with the mechanisms on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NullPoint {
    /// Control-port pressure at null `P_pae`, Pa (Eq 83 without losses).
    pub port_pressure: f64,
    /// Nozzle pressure `P_n`, Pa (`P_s` without a supply restriction).
    pub nozzle_pressure: f64,
    /// Drain pressure `P_d`, Pa (`P_r` without a return restriction).
    pub drain_pressure: f64,
}

/// The active mechanisms of a parameter set, resolved once.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanisms {
    orifices: Orifices,
    first_stage: Option<LossyFirstStage>,
    leakage: f64,
    viscous: f64,
    coulomb: f64,
    coulomb_velocity: f64,
    null: NullPoint,
}

impl Mechanisms {
    /// The mechanisms `p.losses` switches on, `None` when all are off.
    pub fn new(p: &ValveParams, orifices: Orifices) -> Option<Self> {
        let l = &p.losses;
        if !l.is_active() {
            return None;
        }
        let (ps, pr) = (p.operating.supply_pressure, p.operating.return_pressure);
        let (rho, pt) = (p.fluid.density, p.solver.laminar_pressure);
        let leakage = l.spool_leakage_conductance;
        let first_stage = (l.changes_flows() || leakage > 0.0).then_some(LossyFirstStage {
            orifices,
            supply: Restriction::of(l.supply_orifice_area, l.supply_laminar_resistance, rho, pt),
            drain: Restriction::of(l.return_orifice_area, l.return_laminar_resistance, rho, pt),
            recovery: l.flow_recovery_efficiency,
            p_s: ps,
            p_r: pr,
        });
        let null = match &first_stage {
            Some(f) => {
                let (port, nozzle, drain) = f.null_point(leakage);
                NullPoint {
                    port_pressure: port,
                    nozzle_pressure: nozzle,
                    drain_pressure: drain,
                }
            }
            None => NullPoint {
                port_pressure: orifices.null_pressure(ps, pr),
                nozzle_pressure: ps,
                drain_pressure: pr,
            },
        };
        Some(Self {
            orifices,
            first_stage,
            leakage,
            viscous: l.spool_viscous_friction,
            coulomb: l.spool_coulomb_friction,
            coulomb_velocity: l.coulomb_velocity,
            null,
        })
    }

    /// The same mechanisms at other supply and return pressures (their null point
    /// found anew): for the right-hand side at ports other than the parameter set's.
    pub fn at_pressures(&self, ps: f64, pr: f64) -> Self {
        let mut m = self.clone();
        if let Some(f) = &mut m.first_stage {
            f.p_s = ps;
            f.p_r = pr;
            let (port, nozzle, drain) = f.null_point(self.leakage);
            m.null = NullPoint {
                port_pressure: port,
                nozzle_pressure: nozzle,
                drain_pressure: drain,
            };
        } else {
            m.null = NullPoint {
                port_pressure: self.orifices.null_pressure(ps, pr),
                nozzle_pressure: ps,
                drain_pressure: pr,
            };
        }
        m
    }

    /// The first stage with its restrictions and recovery, if they (or a leakage) are on.
    pub fn first_stage(&self) -> Option<&LossyFirstStage> {
        self.first_stage.as_ref()
    }

    /// The null operating point.
    pub fn null_point(&self) -> NullPoint {
        self.null
    }

    /// Pressure drop the deflector jet sees at null, `P_n − (P_d − P_r)`, Pa: the
    /// pressure of the flow-force law (Eq 62's `P_s` without losses).
    pub fn jet_pressure(&self) -> Option<f64> {
        let f = self.first_stage.as_ref()?;
        (f.supply.is_some() || f.drain.is_some())
            .then_some(self.null.nozzle_pressure - (self.null.drain_pressure - f.p_r))
    }

    /// Port flows at `x_d` and port pressures (the original Eqs 67–73 when the first
    /// stage is unchanged).
    pub fn flows(
        &self,
        orifices: &Orifices,
        x_d: f64,
        pa: f64,
        pb: f64,
        ps: f64,
        pr: f64,
    ) -> PortFlows {
        match &self.first_stage {
            Some(f) => f.flows(
                x_d,
                pa,
                pb,
                (self.null.nozzle_pressure, self.null.drain_pressure),
            ),
            None => PortFlows::lossless(&orifices.flows(x_d, pa, pb, ps, pr), ps, pr),
        }
    }

    /// Spool friction force opposing the spool velocity `v_s` (m/s), N, and its slope in
    /// `v_s`: `c_v v_s + F_c tanh(v_s / v_c)`.
    #[inline]
    pub fn spool_friction(&self, v_s: f64) -> (f64, f64) {
        let t = (v_s / self.coulomb_velocity).tanh();
        (
            self.viscous * v_s + self.coulomb * t,
            self.viscous + self.coulomb * (1.0 - t * t) / self.coulomb_velocity,
        )
    }

    /// Leakage conductance `G` of each control chamber to return, m^3/(s Pa).
    pub fn leakage(&self) -> f64 {
        self.leakage
    }
}

/// Pressure of the flow-force law: the jet's drop with a supply or drain restriction,
/// else `P_s` (Eqs 61–62).
pub fn jet_pressure(p: &ValveParams, mechanisms: Option<&Mechanisms>) -> f64 {
    mechanisms
        .and_then(Mechanisms::jet_pressure)
        .unwrap_or(p.operating.supply_pressure)
}

/// Deflector damping coefficient, N s/m, from `deflector.damping` read as
/// `losses.deflector_damping_reading` says: as given (N s/m), or as the damping ratio
/// `zeta` of the deflector on its null stiffness, `2 zeta sqrt((k5 + K_ff) m_d)`.
pub fn deflector_damping(p: &ValveParams, k5: f64, flow_force_stiffness: f64) -> f64 {
    match p.losses.deflector_damping_reading {
        DampingReading::Absolute => p.deflector.damping,
        DampingReading::Ratio => {
            2.0 * p.deflector.damping * ((k5 + flow_force_stiffness) * p.deflector.mass).sqrt()
        }
    }
}
