//! The rest state of a misaligned assembly at zero demand (section 4.3).
//!
//! With the deflector slot offset by `delta` from the jet and receiver axis and the
//! second-stage body by `e`, the valve does not rest at the null of Eq 83. At rest
//! (`V = 0`, every velocity zero, `n = 0`) the model's right-hand side vanishes:
//!
//! ```text
//! 0 = -k5 x_d - k6 (x_s + e) - F_f(x_d + delta)                       (Eqs 60, 50)
//! 0 = A_s (P_pa - P_pb) - n5 x_d - n6 (x_s + e) - F_fs(x_s)           (Eqs 76, 56)
//! 0 = Q_pa(x_d + delta, P_pa, P_pb),   0 = Q_pb(x_d + delta, P_pa, P_pb)   (Eqs 74-75)
//! ```
//!
//! The spool integrates the first-stage flow, so the slot rests at hydraulic null
//! (`x_d ≈ −delta`) and the spool where the wire's force balances: `x_s + e ≈ k5 delta /
//! k6`. With `losses.null_compensation` the body offset `e` is the unknown instead of
//! `x_s`, which is held at the metering null (`x_s = 0`): the assembler's adjustment;
//! a compensation `c < 1` applies the share `c` of that offset (the adjustment's
//! residual), and the rest state is solved again with it.
//! Newton's method on the four unknowns, with the model's analytic Jacobian, starts from
//! that estimate.

use crate::ValveError;
use crate::model::{NSTATES, ValveModel, idx};
use nalgebra::{Matrix4, Vector4};

/// Newton iterations allowed (the estimate is within the first-stage pressure gain's
/// reach of the root; a few iterations suffice).
const MAX_ITERATIONS: usize = 50;

/// Convergence of a displacement, m: far below the solver's absolute tolerance
/// (`solver.atol_displacement`, 1e-10 m by default).
const DISPLACEMENT_TOL: f64 = 1e-15;

/// Convergence of a pressure, relative to the supply pressure.
const PRESSURE_TOL: f64 = 1e-12;

/// `(rest state, body offset e)` of `model`'s misaligned assembly: the state where every
/// simulation starts, and the second-stage offset (given, or solved by the null
/// compensation). The model's body offset is left at the solution.
pub(crate) fn solve(model: &mut ValveModel) -> Result<([f64; NSTATES], f64), ValveError> {
    let c = model.params().losses.null_compensation;
    if c > 0.0 {
        // The offset that centres the spool, then the share `c` of it.
        let (centred, full) = newton(model, None)?;
        if c >= 1.0 {
            return Ok((centred, full));
        }
        return newton(model, Some(c * full));
    }
    newton(model, Some(model.params().losses.second_stage_offset))
}

/// Newton's method on the rest equations with the body offset `e` given, or (`None`)
/// solved with the spool held at its metering null.
fn newton(model: &mut ValveModel, given: Option<f64>) -> Result<([f64; NSTATES], f64), ValveError> {
    let p = model.params().clone();
    let st = *model.stiffness();
    let delta = model.deflector_offset();
    let compensated = given.is_none();
    let e_given = given.unwrap_or(0.0);
    let x0 = p.first_stage.initial_width();
    let ps = model.supply_pressure();
    let pn = model.null_pressure();
    // Unknowns u = [x_d, s, P_pa, P_pb], s = x_s, or e with the compensation.
    let wire = st.k5 * delta / st.k6;
    let mut u = Vector4::new(
        -delta,
        if compensated { wire } else { wire - e_given },
        pn,
        pn,
    );
    let state = |u: &Vector4<f64>| {
        let mut x = [0.0; NSTATES];
        x[idx::XD] = u[0];
        x[idx::XS] = if compensated { 0.0 } else { u[1] };
        x[idx::PA] = u[2];
        x[idx::PB] = u[3];
        x
    };
    let offset = |u: &Vector4<f64>| {
        if compensated { u[1] } else { e_given }
    };
    let fail = |iterations: usize, u: &Vector4<f64>, message: String| ValveError::NoRest {
        deflector_offset: delta,
        body_offset: offset(u),
        iterations,
        message,
    };
    let rows = [idx::VD, idx::VS, idx::PA, idx::PB];
    for it in 1..=MAX_ITERATIONS {
        model.set_body_offset(offset(&u));
        let x = state(&u);
        let mut f = [0.0; NSTATES];
        model.rhs(&x, 0.0, 0.0, &mut f)?;
        let j = model.jacobian(&x, 0.0, 0.0)?;
        let r = Vector4::from_fn(|i, _| f[rows[i]]);
        let jac = Matrix4::from_fn(|i, k| match k {
            0 => j[rows[i]][idx::XD],
            // The body offset enters the wire's terms only: -k6/m_d and -n6/m_s.
            1 if compensated => match rows[i] {
                idx::VD => -st.k6 / p.deflector.mass,
                idx::VS => -st.n6 / p.spool.mass,
                _ => 0.0,
            },
            1 => j[rows[i]][idx::XS],
            2 => j[rows[i]][idx::PA],
            _ => j[rows[i]][idx::PB],
        });
        let Some(step) = jac.lu().solve(&(-r)) else {
            return Err(fail(it, &u, "the rest equations are singular".into()));
        };
        // Keep each displacement step within half the null inlet width: the orifice
        // laws change slope where a width closes.
        let reach = step[0].abs().max(step[1].abs()) / (0.5 * x0);
        let limited = reach > 1.0;
        u += if limited { step / reach } else { step };
        if !u.iter().all(|v| v.is_finite()) {
            return Err(fail(it, &u, "the iteration left the finite numbers".into()));
        }
        if !limited
            && step[0].abs() < DISPLACEMENT_TOL
            && step[1].abs() < DISPLACEMENT_TOL
            && step[2].abs().max(step[3].abs()) < PRESSURE_TOL * ps
        {
            model.set_body_offset(offset(&u));
            return Ok((state(&u), offset(&u)));
        }
    }
    Err(fail(
        MAX_ITERATIONS,
        &u,
        "the iteration did not converge".into(),
    ))
}
