//! The deflector flow force `F_f(x_d, P_s)` behind one small interface (section 3.4.1.1).

use crate::{JetError, Table2};
use phsv_params::{BAR, ValveParams};

/// Flow force on the deflector, opposing its displacement.
#[derive(Debug, Clone, PartialEq)]
pub enum FlowForce {
    /// `F_f = K_ff x_d` with `K_ff = c P_s` (Eqs 61–62); `c` in N/m per pascal.
    Linear {
        /// `c`, N/m per Pa (10.5 N/m per bar = 1.05e-4 N/m per Pa).
        stiffness_per_pa: f64,
    },
    /// `F_f(x_d, P_s)` interpolated from a table of force (N) over x_d (m) × P_s (Pa).
    Table(Box<Table2>),
}

impl FlowForce {
    /// The linear law of a parameter set (`flow_force.stiffness_per_bar`).
    pub fn linear(p: &ValveParams) -> Self {
        Self::Linear {
            stiffness_per_pa: p.flow_force.stiffness_per_bar / BAR,
        }
    }

    /// `(F_f, dF_f/dx_d)` at deflector displacement `x_d` (m) and supply pressure `p_s` (Pa).
    pub fn eval(&self, x_d: f64, p_s: f64) -> Result<(f64, f64), JetError> {
        match self {
            Self::Linear { stiffness_per_pa } => {
                let k = stiffness_per_pa * p_s;
                Ok((k * x_d, k))
            }
            Self::Table(t) => t.eval(x_d, p_s),
        }
    }

    /// Flow-force stiffness at null, `dF_f/dx_d (0, P_s)`, N/m (the `K_ff` of Eq 130).
    pub fn stiffness(&self, p_s: f64) -> Result<f64, JetError> {
        self.eval(0.0, p_s).map(|(_, k)| k)
    }

    /// Short name: `linear` or `table`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Linear { .. } => "linear",
            Self::Table(_) => "table",
        }
    }
}

impl FlowForce {
    /// The flow-force model a parameter set selects: the linear law, or the force table
    /// of `flow_force.table` (a relative path is taken from `base_dir`).
    pub fn from_params(p: &ValveParams, base_dir: &std::path::Path) -> Result<Self, JetError> {
        match p.flow_force.model {
            phsv_params::FlowForceModel::Linear => Ok(Self::linear(p)),
            phsv_params::FlowForceModel::Table => {
                let path = p
                    .flow_force
                    .table
                    .as_deref()
                    .ok_or_else(|| JetError::BadTable {
                        table: "flow_force.table".into(),
                        message: "flow_force.model = \"table\" needs flow_force.table = \"path\""
                            .into(),
                    })?;
                let path = std::path::Path::new(path);
                let full = if path.is_absolute() {
                    path.to_path_buf()
                } else {
                    base_dir.join(path)
                };
                let t = crate::io::read(
                    &full,
                    p.flow_force.interpolation,
                    p.flow_force.extrapolation,
                )?;
                Ok(Self::Table(Box::new(t.force)))
            }
        }
    }
}
