//! The nonlinear servovalve model of thesis section 3.4 (Eqs 60–77).
//!
//! State `x = [x_d, v_d, x_s, v_s, P_pa, P_pb, n]` ([`idx`]):
//!
//! ```text
//! m_d v_d' = k4 V - k5 x_d - k6 x_s - F_f(x_d, P_s) - n / k2 - c_d v_d    (Eqs 60, 66, 50)
//! Q_pa = C [w(x0 + x_d) r(P_s - P_pa) - w(R_w - x0 - x_d) r(P_pa - P_r)] (Eqs 67, 69, 70)
//! Q_pb = C [w(R_w - x0 + x_d) r(P_pb - P_r) - w(x0 - x_d) r(P_s - P_pb)] (Eqs 71-73)
//! P_pa' = beta_f / V_pa (Q_pa - A_s v_s)                                  (Eq 74)
//! P_pb' = beta_f / V_pb (A_s v_s - Q_pb)                                  (Eq 75)
//! m_s v_s' = A_s (P_pa - P_pb) - (n4 V + n5 x_d + n6 x_s) - F_fs - c_s v_s (Eqs 76, 56)
//! F_fs = 2 c_sf S_fw cos(phi) (P_s - P_r) x_s                             (Eq 77)
//! n' = alpha d_v V' - beta |V'| n - gamma V' |n|                          (Eq 64)
//! ```
//!
//! with `C = c_df d sqrt(2/rho)`, `w` the orifice width clipped at zero and `r` the
//! signed square root (both C1-smoothed, [`crate::smooth`]), and `V` the demand delayed
//! by the amplifier, `V(t - tau)`.
//!
//! The spool axis points opposite to the deflector's (section 3.4.2), so in the spool's
//! axis the wire's force on the spool is `-F_s = -(n4 V + n5 x_d + n6 x_s)`; Eq 126 writes
//! `+n4 V + n5 x_d - n6 x_s`, which is not consistent with that axis (THESIS-NOTES).

use crate::ValveError;
use crate::smooth::{clip, ssqrt};
use phsv_beam::{Assembly, Compliances, Stiffnesses};
use phsv_jet::FlowForce;
use phsv_params::{HysteresisModel, ValveParams};

/// Number of states.
pub const NSTATES: usize = 7;

/// Indices of the state vector.
pub mod idx {
    /// Deflector displacement `x_d`, m.
    pub const XD: usize = 0;
    /// Deflector velocity, m/s.
    pub const VD: usize = 1;
    /// Spool displacement `x_s`, m (spool axis).
    pub const XS: usize = 2;
    /// Spool velocity, m/s.
    pub const VS: usize = 3;
    /// Control-port a pressure `P_pa`, Pa.
    pub const PA: usize = 4;
    /// Control-port b pressure `P_pb`, Pa.
    pub const PB: usize = 5;
    /// Bouc–Wen hysteresis state `n`, m.
    pub const N: usize = 6;
}

/// Bouc–Wen parameters in the thesis form (Eq 64).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BoucWen {
    /// `alpha`.
    pub alpha: f64,
    /// `beta`, 1/V.
    pub beta: f64,
    /// `gamma`, 1/V.
    pub gamma: f64,
    /// `d_v`, m/V.
    pub d_v: f64,
}

/// The valve model with every constant resolved.
#[derive(Debug)]
pub struct ValveModel {
    /// The parameters it was built from.
    pub params: ValveParams,
    /// Compliances of the assembly (Eqs 32–45).
    pub compliances: Compliances,
    /// Stiffness constants (Eqs 49–59).
    pub stiffness: Stiffnesses,
    /// Deflector flow-force model.
    pub flow_force: FlowForce,
    /// Hysteresis, if any.
    pub hysteresis: Option<BoucWen>,
    /// `C = c_df d sqrt(2 / rho)`: flow per metre of orifice width per sqrt(Pa).
    pub orifice: f64,
    /// `x0`, m (Eq 68).
    pub x0: f64,
    /// `R_w`, m.
    pub receiver_width: f64,
    /// `P_s`, Pa.
    pub supply: f64,
    /// `P_r`, Pa.
    pub ret: f64,
    /// Spool flow-force stiffness `2 c_sf S_fw cos(phi) (P_s - P_r)`, N/m (Eq 77).
    pub spool_flow_stiffness: f64,
}

/// First-stage flows and their partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flows {
    /// Net flow into port a, m^3/s (Eq 70).
    pub q_a: f64,
    /// Net flow out of port b, m^3/s (Eq 73).
    pub q_b: f64,
    /// `dQ_pa/dx_d`.
    pub dqa_dxd: f64,
    /// `dQ_pa/dP_pa`.
    pub dqa_dpa: f64,
    /// `dQ_pb/dx_d`.
    pub dqb_dxd: f64,
    /// `dQ_pb/dP_pb`.
    pub dqb_dpb: f64,
}

impl ValveModel {
    /// Build the model of a validated parameter set with the linear flow-force law, or
    /// with the given flow force.
    pub fn new(p: &ValveParams) -> Result<Self, ValveError> {
        Self::with_flow_force(p, FlowForce::linear(p))
    }

    /// Build the model with an explicit flow-force model (e.g. a CFD table).
    pub fn with_flow_force(p: &ValveParams, flow_force: FlowForce) -> Result<Self, ValveError> {
        p.validate()?;
        let assembly = Assembly::from_params(p);
        let compliances = assembly.compliances();
        let stiffness = compliances.stiffnesses()?;
        let hysteresis = match p.hysteresis.model {
            HysteresisModel::None => None,
            HysteresisModel::BoucWen => Some(BoucWen {
                alpha: p.hysteresis.alpha,
                beta: p.hysteresis.beta,
                gamma: p.hysteresis.gamma,
                d_v: p.hysteresis.d_v.unwrap_or(compliances.k1),
            }),
        };
        let f = &p.first_stage;
        let s = &p.spool;
        Ok(Self {
            compliances,
            stiffness,
            flow_force,
            hysteresis,
            orifice: f.discharge_coefficient * f.port_depth * (2.0 / p.fluid.density).sqrt(),
            x0: f.initial_width(),
            receiver_width: f.receiver_width,
            supply: p.operating.supply_pressure,
            ret: p.operating.return_pressure,
            spool_flow_stiffness: 2.0
                * s.port_discharge_coefficient
                * s.port_width
                * s.jet_angle_deg.to_radians().cos()
                * (p.operating.supply_pressure - p.operating.return_pressure),
            params: p.clone(),
        })
    }

    /// Equilibrium control-port pressure at null, Eq 83:
    /// `P_pae = (x0^2 P_s + (R_w - x0)^2 P_r) / ((R_w - x0)^2 + x0^2)`.
    pub fn null_pressure(&self) -> f64 {
        let a = self.x0 * self.x0;
        let b = (self.receiver_width - self.x0).powi(2);
        (a * self.supply + b * self.ret) / (a + b)
    }

    /// The null operating point: everything at rest, both ports at `P_pae`.
    pub fn null_state(&self) -> [f64; NSTATES] {
        let p = self.null_pressure();
        let mut x = [0.0; NSTATES];
        x[idx::PA] = p;
        x[idx::PB] = p;
        x
    }

    /// First-stage flows (Eqs 67–73) at deflector displacement `xd` and port pressures.
    pub fn flows(&self, xd: f64, pa: f64, pb: f64) -> Flows {
        let eps = self.params.solver.width_smoothing;
        let pt = self.params.solver.laminar_pressure;
        let rw0 = self.receiver_width - self.x0;
        let (w1, dw1) = clip(self.x0 + xd, eps);
        let (w2, dw2) = clip(rw0 - xd, eps);
        let (w3, dw3) = clip(self.x0 - xd, eps);
        let (w4, dw4) = clip(rw0 + xd, eps);
        let (s1, ds1) = ssqrt(self.supply - pa, pt);
        let (s2, ds2) = ssqrt(pa - self.ret, pt);
        let (s3, ds3) = ssqrt(self.supply - pb, pt);
        let (s4, ds4) = ssqrt(pb - self.ret, pt);
        let c = self.orifice;
        Flows {
            q_a: c * (w1 * s1 - w2 * s2),
            q_b: c * (w4 * s4 - w3 * s3),
            dqa_dxd: c * (dw1 * s1 + dw2 * s2),
            dqa_dpa: -c * (w1 * ds1 + w2 * ds2),
            dqb_dxd: c * (dw4 * s4 + dw3 * s3),
            dqb_dpb: c * (w4 * ds4 + w3 * ds3),
        }
    }

    /// Right-hand side `x' = f(x, V, V')` with `V`, `V'` the delayed demand and its rate.
    /// Fails only when the flow-force model cannot answer (a table query out of range).
    pub fn rhs(&self, x: &[f64], v: f64, dv: f64, out: &mut [f64]) -> Result<(), ValveError> {
        let p = &self.params;
        let st = &self.stiffness;
        let (xd, vd, xs, vs, pa, pb, n) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
        let (ff, _) = self.flow_force.eval(xd, self.supply)?;
        let fl = self.flows(xd, pa, pb);
        let a_s = p.spool.area;
        out[idx::XD] = vd;
        out[idx::VD] = (st.k4 * v
            - st.k5 * xd
            - st.k6 * xs
            - ff
            - n / self.compliances.k2
            - p.deflector.damping * vd)
            / p.deflector.mass;
        out[idx::XS] = vs;
        out[idx::VS] = (a_s * (pa - pb)
            - (st.n4 * v + st.n5 * xd + st.n6 * xs)
            - self.spool_flow_stiffness * xs
            - p.spool.damping * vs)
            / p.spool.mass;
        out[idx::PA] = p.fluid.bulk_modulus / p.first_stage.volume_a * (fl.q_a - a_s * vs);
        out[idx::PB] = p.fluid.bulk_modulus / p.first_stage.volume_b * (a_s * vs - fl.q_b);
        out[idx::N] = match &self.hysteresis {
            Some(h) => h.alpha * h.d_v * dv - h.beta * dv.abs() * n - h.gamma * dv * n.abs(),
            None => 0.0,
        };
        Ok(())
    }

    /// Analytic Jacobian `df/dx` (row-major 7×7).
    pub fn jacobian(
        &self,
        x: &[f64],
        _v: f64,
        dv: f64,
    ) -> Result<[[f64; NSTATES]; NSTATES], ValveError> {
        use idx::*;
        let p = &self.params;
        let st = &self.stiffness;
        let (xd, pa, pb, n) = (x[XD], x[PA], x[PB], x[N]);
        let (_, dff) = self.flow_force.eval(xd, self.supply)?;
        let fl = self.flows(xd, pa, pb);
        let a_s = p.spool.area;
        let (md, ms) = (p.deflector.mass, p.spool.mass);
        let ba = p.fluid.bulk_modulus / p.first_stage.volume_a;
        let bb = p.fluid.bulk_modulus / p.first_stage.volume_b;
        let mut j = [[0.0; NSTATES]; NSTATES];
        j[XD][VD] = 1.0;
        j[VD][XD] = (-st.k5 - dff) / md;
        j[VD][VD] = -p.deflector.damping / md;
        j[VD][XS] = -st.k6 / md;
        j[VD][N] = -1.0 / (self.compliances.k2 * md);
        j[XS][VS] = 1.0;
        j[VS][XD] = -st.n5 / ms;
        j[VS][XS] = -(st.n6 + self.spool_flow_stiffness) / ms;
        j[VS][VS] = -p.spool.damping / ms;
        j[VS][PA] = a_s / ms;
        j[VS][PB] = -a_s / ms;
        j[PA][XD] = ba * fl.dqa_dxd;
        j[PA][PA] = ba * fl.dqa_dpa;
        j[PA][VS] = -ba * a_s;
        j[PB][XD] = -bb * fl.dqb_dxd;
        j[PB][PB] = -bb * fl.dqb_dpb;
        j[PB][VS] = bb * a_s;
        if let Some(h) = &self.hysteresis {
            j[N][N] = -h.beta * dv.abs() - h.gamma * dv * n.signum() * f64::from(n != 0.0);
        }
        Ok(j)
    }

    /// Input Jacobian `df/dV` (the `B` column of the linearisation).
    pub fn input_jacobian(&self) -> [f64; NSTATES] {
        let mut b = [0.0; NSTATES];
        b[idx::VD] = self.stiffness.k4 / self.params.deflector.mass;
        b[idx::VS] = -self.stiffness.n4 / self.params.spool.mass;
        b
    }

    /// Absolute tolerances per state from `solver.atol_displacement`: velocities at
    /// 1e4 1/s times it (the deflector mode is ~5e3 rad/s), pressures at 1e10 Pa/m times
    /// it (1 Pa for 1e-10 m), the hysteresis state like a displacement.
    pub fn atol(&self) -> [f64; NSTATES] {
        let a = self.params.solver.atol_displacement;
        [a, a * 1e4, a, a * 1e4, a * 1e10, a * 1e10, a]
    }
}
