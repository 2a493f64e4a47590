//! Rectangular tables `v(x, p)` over a deflector-displacement axis `x` and a
//! supply-pressure axis `p`, with bilinear or monotone piecewise-cubic interpolation.
//!
//! * Bilinear: exact at the nodes and on data linear in each axis.
//! * Monotone cubic: Fritsch–Carlson (PCHIP) Hermite cubic along `x` — slopes are the
//!   weighted harmonic mean of the neighbouring secants, zero at a local extremum, so the
//!   interpolant never overshoots monotone data — and linear along `p`.
//!
//! Outside the grid the [`Extrapolation`] policy applies: `error` (default) refuses the
//! query naming the axis, the value and the range; `clamp` holds the edge value; `linear`
//! continues with the edge slope.

use crate::JetError;
use phsv_params::{Extrapolation, Interpolation};

/// A table over a rectangular grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2 {
    /// Name used in messages (usually the file path).
    pub name: String,
    /// Name of the first axis with unit (e.g. `x_d_m`).
    pub x_name: String,
    /// Name of the second axis with unit (e.g. `p_s_pa`).
    pub p_name: String,
    /// Name of the value with unit (e.g. `force_n`).
    pub value_name: String,
    /// First axis, strictly increasing.
    pub x: Vec<f64>,
    /// Second axis, strictly increasing.
    pub p: Vec<f64>,
    /// Values, `values[ip * x.len() + ix]`.
    pub values: Vec<f64>,
    /// Interpolation scheme.
    pub interpolation: Interpolation,
    /// Extrapolation policy.
    pub extrapolation: Extrapolation,
    /// PCHIP slopes `dv/dx` at the nodes, same layout as `values`.
    slopes: Vec<f64>,
}

fn strictly_increasing(name: &str, axis: &str, v: &[f64]) -> Result<(), JetError> {
    if v.is_empty() {
        return Err(JetError::BadTable {
            table: name.into(),
            message: format!("axis {axis} is empty"),
        });
    }
    if let Some(k) = v.iter().position(|a| !a.is_finite()) {
        return Err(JetError::BadTable {
            table: name.into(),
            message: format!("axis {axis} value {k} is {} (must be finite)", v[k]),
        });
    }
    for k in 1..v.len() {
        if v[k] <= v[k - 1] {
            let what = if v[k].to_bits() == v[k - 1].to_bits() {
                "duplicate"
            } else {
                "decreasing"
            };
            return Err(JetError::BadTable {
                table: name.into(),
                message: format!(
                    "axis {axis} is not strictly increasing: {what} value {} after {} (position {k})",
                    v[k],
                    v[k - 1]
                ),
            });
        }
    }
    Ok(())
}

/// PCHIP node slopes of one row (Fritsch–Carlson with Moler's end conditions).
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let h: Vec<f64> = (0..n - 1).map(|k| x[k + 1] - x[k]).collect();
    let del: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![del[0], del[0]];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        if del[k - 1] * del[k] > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if s * d0 <= 0.0 {
            0.0
        } else if d0 * d1 < 0.0 && s.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            s
        }
    };
    d[0] = end(h[0], h[1], del[0], del[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
    d
}

impl Table2 {
    /// Build and check a table: axes strictly increasing and finite, `values` of
    /// `x.len() * p.len()` finite numbers.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        names: [&str; 3],
        x: Vec<f64>,
        p: Vec<f64>,
        values: Vec<f64>,
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Result<Self, JetError> {
        let name = name.into();
        strictly_increasing(&name, names[0], &x)?;
        strictly_increasing(&name, names[1], &p)?;
        if x.len() < 2 {
            return Err(JetError::BadTable {
                table: name,
                message: format!("axis {} needs at least 2 values, has {}", names[0], x.len()),
            });
        }
        if values.len() != x.len() * p.len() {
            return Err(JetError::BadTable {
                table: name,
                message: format!(
                    "ragged grid: {} values for {} x {} nodes",
                    values.len(),
                    x.len(),
                    p.len()
                ),
            });
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(JetError::BadTable {
                table: name,
                message: format!(
                    "{} at {} = {}, {} = {} is {} (must be finite)",
                    names[2],
                    names[0],
                    x[k % x.len()],
                    names[1],
                    p[k / x.len()],
                    values[k]
                ),
            });
        }
        let nx = x.len();
        let mut slopes = Vec::with_capacity(values.len());
        for row in values.chunks(nx) {
            slopes.extend(pchip_slopes(&x, row));
        }
        Ok(Self {
            name,
            x_name: names[0].into(),
            p_name: names[1].into(),
            value_name: names[2].into(),
            x,
            p,
            values,
            interpolation,
            extrapolation,
            slopes,
        })
    }

    /// Locate `v` on `axis`: interval index and whether it lies outside (then clamped or
    /// extrapolated according to the policy).
    fn locate(&self, axis: &[f64], axis_name: &str, v: f64) -> Result<(usize, f64), JetError> {
        if !v.is_finite() {
            return Err(JetError::NotFinite {
                table: self.name.clone(),
                axis: axis_name.into(),
                value: v,
            });
        }
        let (lo, hi) = (axis[0], axis[axis.len() - 1]);
        let v = if v < lo || v > hi {
            match self.extrapolation {
                Extrapolation::Error => {
                    return Err(JetError::OutOfRange {
                        table: self.name.clone(),
                        axis: axis_name.into(),
                        value: v,
                        min: lo,
                        max: hi,
                    });
                }
                Extrapolation::Clamp => v.clamp(lo, hi),
                Extrapolation::Linear => v,
            }
        } else {
            v
        };
        if axis.len() == 1 {
            return Ok((0, v));
        }
        let k = axis.partition_point(|&a| a <= v).clamp(1, axis.len() - 1) - 1;
        Ok((k, v))
    }

    /// Value and `d/dx` on row `ip` at `x` in interval `k`.
    fn row(&self, ip: usize, k: usize, x: f64) -> (f64, f64) {
        let nx = self.x.len();
        let (x0, x1) = (self.x[k], self.x[k + 1]);
        let (y0, y1) = (self.values[ip * nx + k], self.values[ip * nx + k + 1]);
        let h = x1 - x0;
        match self.interpolation {
            Interpolation::Bilinear => {
                let s = (y1 - y0) / h;
                (y0 + s * (x - x0), s)
            }
            Interpolation::MonotoneCubic => {
                let (d0, d1) = (self.slopes[ip * nx + k], self.slopes[ip * nx + k + 1]);
                if x < x0 {
                    return (y0 + d0 * (x - x0), d0);
                }
                if x > x1 {
                    return (y1 + d1 * (x - x1), d1);
                }
                let t = (x - x0) / h;
                let (t2, t3) = (t * t, t * t * t);
                let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
                let h10 = t3 - 2.0 * t2 + t;
                let h01 = -2.0 * t3 + 3.0 * t2;
                let h11 = t3 - t2;
                let v = h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1;
                let dh00 = (6.0 * t2 - 6.0 * t) / h;
                let dh10 = 3.0 * t2 - 4.0 * t + 1.0;
                let dh01 = (-6.0 * t2 + 6.0 * t) / h;
                let dh11 = 3.0 * t2 - 2.0 * t;
                (v, dh00 * y0 + dh10 * d0 + dh01 * y1 + dh11 * d1)
            }
        }
    }

    /// Value and `dv/dx` at `(x, p)`.
    pub fn eval(&self, x: f64, p: f64) -> Result<(f64, f64), JetError> {
        let (kx, x) = self.locate(&self.x, &self.x_name, x)?;
        if self.p.len() == 1 {
            self.locate(&self.p, &self.p_name, p)?;
            return Ok(self.row(0, kx, x));
        }
        let (kp, p) = self.locate(&self.p, &self.p_name, p)?;
        let w = (p - self.p[kp]) / (self.p[kp + 1] - self.p[kp]);
        if self.interpolation == Interpolation::MonotoneCubic
            && x >= self.x[kx]
            && x <= self.x[kx + 1]
        {
            // Inside the interval: blend the two rows' nodes and slopes first (the
            // interpolant is linear in them), then evaluate one Hermite cubic.
            let nx = self.x.len();
            let (i0, i1) = (kp * nx + kx, (kp + 1) * nx + kx);
            let lerp = |a: f64, b: f64| a + w * (b - a);
            let (y0, y1) = (
                lerp(self.values[i0], self.values[i1]),
                lerp(self.values[i0 + 1], self.values[i1 + 1]),
            );
            let (d0, d1) = (
                lerp(self.slopes[i0], self.slopes[i1]),
                lerp(self.slopes[i0 + 1], self.slopes[i1 + 1]),
            );
            let h = self.x[kx + 1] - self.x[kx];
            let t = (x - self.x[kx]) / h;
            let (t2, t3) = (t * t, t * t * t);
            let v = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
                + (t3 - 2.0 * t2 + t) * h * d0
                + (-2.0 * t3 + 3.0 * t2) * y1
                + (t3 - t2) * h * d1;
            let dv = ((6.0 * t2 - 6.0 * t) * (y0 - y1)) / h
                + (3.0 * t2 - 4.0 * t + 1.0) * d0
                + (3.0 * t2 - 2.0 * t) * d1;
            return Ok((v, dv));
        }
        let (a, da) = self.row(kp, kx, x);
        let (b, db) = self.row(kp + 1, kx, x);
        Ok((a + w * (b - a), da + w * (db - da)))
    }

    /// The value on the grid node `(ix, ip)`.
    pub fn node(&self, ix: usize, ip: usize) -> f64 {
        self.values[ip * self.x.len() + ix]
    }
}
