//! The valve model as diffsol equations: the right-hand side and the analytic Jacobian of
//! [`ValveModel`] under a delayed demand, written straight into diffsol's vectors and
//! matrix (no closure adapters, no Jacobian assembled column by column from products).

use super::sdirk::System;
use crate::ValveError;
use crate::input::Input;
use crate::model::{NSTATES, ValveModel};
use diffsol::{
    ConstantOp, Matrix, NalgebraContext, NalgebraMat, NalgebraVec, NonLinearOp,
    NonLinearOpJacobian, OdeEquations, OdeEquationsRef, Op, ParameterisedOp, UnitCallable, Vector,
    VectorCommon,
};
use std::cell::{Cell, RefCell};

type M = NalgebraMat<f64>;
type V = NalgebraVec<f64>;

/// `x' = f(x, V(t - tau))` for one model and demand, with the counters and the first
/// fault of its evaluations.
pub(crate) struct ValveEquations<'a> {
    model: &'a ValveModel,
    input: &'a Input,
    delay: f64,
    /// Whether the model reads `dV/dt` (Eq 64, hysteresis).
    needs_rate: bool,
    init: [f64; NSTATES],
    ctx: NalgebraContext,
    params: V,
    /// The last demand evaluated, `(t, V, dV/dt)`: the Newton iterations of a stage share it.
    last_drive: Cell<(f64, f64, f64)>,
    rhs_evaluations: Cell<usize>,
    jacobian_evaluations: Cell<usize>,
    /// A fault inside the right-hand side (e.g. a flow-force table queried out of range)
    /// is kept here; the integrator sees NaN and stops, and the caller gets the fault.
    fault: RefCell<Option<ValveError>>,
}

impl<'a> ValveEquations<'a> {
    pub(crate) fn new(model: &'a ValveModel, input: &'a Input, init: [f64; NSTATES]) -> Self {
        let ctx = NalgebraContext::default();
        Self {
            model,
            input,
            delay: model.params().drive.delay,
            needs_rate: model.hysteresis().is_some(),
            init,
            params: V::zeros(0, ctx),
            ctx,
            last_drive: Cell::new((f64::NAN, 0.0, 0.0)),
            rhs_evaluations: Cell::new(0),
            jacobian_evaluations: Cell::new(0),
            fault: RefCell::new(None),
        }
    }

    /// The demand (undelayed).
    pub(crate) fn input(&self) -> &'a Input {
        self.input
    }

    /// The amplifier delay `tau`, s.
    pub(crate) fn delay(&self) -> f64 {
        self.delay
    }

    /// The delayed demand `(V, dV/dt)` at `t`; `dV/dt` is zero unless the model needs it.
    pub(crate) fn drive(&self, t: f64) -> (f64, f64) {
        let (tl, v, dv) = self.last_drive.get();
        if tl.to_bits() == t.to_bits() {
            return (v, dv);
        }
        let (v, dv) = if self.needs_rate {
            self.input.eval(t - self.delay)
        } else {
            (self.input.value(t - self.delay), 0.0)
        };
        self.last_drive.set((t, v, dv));
        (v, dv)
    }

    /// `(right-hand-side, Jacobian)` evaluations so far.
    pub(crate) fn evaluations(&self) -> (usize, usize) {
        (self.rhs_evaluations.get(), self.jacobian_evaluations.get())
    }

    /// The first fault raised by the model, taken.
    pub(crate) fn take_fault(&self) -> Option<ValveError> {
        self.fault.borrow_mut().take()
    }

    fn record(&self, e: ValveError) {
        let mut f = self.fault.borrow_mut();
        if f.is_none() {
            *f = Some(e);
        }
    }

    /// `df/dx` at `(x, t)`, NaN (with the fault kept) if the model cannot answer.
    fn jacobian(&self, x: &[f64], t: f64) -> [[f64; NSTATES]; NSTATES] {
        self.jacobian_evaluations
            .set(self.jacobian_evaluations.get() + 1);
        let (v, dv) = self.drive(t);
        self.model.jacobian(x, v, dv).unwrap_or_else(|e| {
            self.record(e);
            [[f64::NAN; NSTATES]; NSTATES]
        })
    }
}

impl System<NSTATES> for ValveEquations<'_> {
    #[inline]
    fn rhs(&self, x: &[f64; NSTATES], t: f64, out: &mut [f64; NSTATES]) {
        self.rhs_evaluations.set(self.rhs_evaluations.get() + 1);
        let (v, dv) = self.drive(t);
        if let Err(err) = self.model.state_rhs(x, v, dv, self.model.ports(), out) {
            self.record(err);
            out.fill(f64::NAN);
        }
    }
    fn jacobian(&self, x: &[f64; NSTATES], t: f64) -> [[f64; NSTATES]; NSTATES] {
        ValveEquations::jacobian(self, x, t)
    }
}

/// The right-hand side `f(x, t)` of [`ValveEquations`].
pub(crate) struct ValveRhs<'e, 'a>(&'e ValveEquations<'a>);

/// The initial state of [`ValveEquations`].
pub(crate) struct ValveInit<'e, 'a>(&'e ValveEquations<'a>);

macro_rules! op {
    ($ty:ty, $nstates:expr) => {
        impl Op for $ty {
            type T = f64;
            type V = V;
            type M = M;
            type C = NalgebraContext;
            fn context(&self) -> &NalgebraContext {
                &self.0.ctx
            }
            fn nstates(&self) -> usize {
                $nstates
            }
            fn nout(&self) -> usize {
                NSTATES
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}
op!(ValveRhs<'_, '_>, NSTATES);
op!(ValveInit<'_, '_>, 0);

impl NonLinearOp for ValveRhs<'_, '_> {
    fn call_inplace(&self, x: &V, t: f64, y: &mut V) {
        let e = self.0;
        e.rhs_evaluations.set(e.rhs_evaluations.get() + 1);
        let (v, dv) = e.drive(t);
        let out = y.inner_mut().as_mut_slice();
        if let Err(err) = e.model.rhs(x.inner().as_slice(), v, dv, out) {
            e.record(err);
            out.fill(f64::NAN);
        }
    }
}

impl NonLinearOpJacobian for ValveRhs<'_, '_> {
    fn jac_mul_inplace(&self, x: &V, t: f64, v: &V, y: &mut V) {
        let j = self.0.jacobian(x.inner().as_slice(), t);
        let v = v.inner().as_slice();
        for (yr, row) in y.inner_mut().as_mut_slice().iter_mut().zip(&j) {
            *yr = row.iter().zip(v).map(|(a, b)| a * b).sum();
        }
    }

    fn jacobian_inplace(&self, x: &V, t: f64, y: &mut M) {
        let j = self.0.jacobian(x.inner().as_slice(), t);
        // Column-major storage of the dense matrix.
        let data = y.inner_mut().as_mut_slice();
        for (c, col) in data.chunks_exact_mut(NSTATES).enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                *v = j[r][c];
            }
        }
    }
}

impl ConstantOp for ValveInit<'_, '_> {
    fn call_inplace(&self, _t: f64, y: &mut V) {
        y.inner_mut().as_mut_slice().copy_from_slice(&self.0.init);
    }
}

impl Op for ValveEquations<'_> {
    type T = f64;
    type V = V;
    type M = M;
    type C = NalgebraContext;
    fn context(&self) -> &NalgebraContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        NSTATES
    }
    fn nout(&self) -> usize {
        NSTATES
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl<'e, 'a> OdeEquationsRef<'e> for ValveEquations<'a> {
    type Mass = ParameterisedOp<'e, UnitCallable<M>>;
    type Rhs = ValveRhs<'e, 'a>;
    type Root = ParameterisedOp<'e, UnitCallable<M>>;
    type Init = ValveInit<'e, 'a>;
    type Out = ParameterisedOp<'e, UnitCallable<M>>;
    type Reset = ParameterisedOp<'e, UnitCallable<M>>;
}

impl<'a> OdeEquations for ValveEquations<'a> {
    fn rhs(&self) -> ValveRhs<'_, 'a> {
        ValveRhs(self)
    }
    fn mass(&self) -> Option<ParameterisedOp<'_, UnitCallable<M>>> {
        None
    }
    fn init(&self) -> ValveInit<'_, 'a> {
        ValveInit(self)
    }
    fn set_params(&mut self, p: &V) {
        self.params.copy_from(p);
    }
    fn get_params(&self, p: &mut V) {
        p.copy_from(&self.params);
    }
}
