//! Hysteresis operators that are linear in their weights: the bases of the
//! Prandtl–Ishlinskii and Preisach models, stepped sample by sample.
//!
//! **Play operator** of threshold `r` (backlash): `w_k = max(v_k − r, min(v_k + r,
//! w_{k−1}))`. The Prandtl–Ishlinskii model is `y = Σ w_i F_{r_i}[v] + Σ p_j s^j + y0`
//! with thresholds `r_i` on a uniform grid from 0 (the play of threshold 0 is the input
//! itself) to just under half the input range, non-negative weights for `i >= 1` (times
//! one overall sign), an optional polynomial in the centred, scaled input `s` and an
//! offset. Its memory wipes out: a larger excursion erases the smaller ones inside it, so
//! nested minor loops close where they began (Bouc–Wen's minor loops do not).
//!
//! The **generalised** Prandtl–Ishlinskii model (Al Janaideh, Rakheja & Su 2009, with one
//! envelope for both branches) runs the plays on an envelope of the input, `γ(v) = v +
//! a (v − c)²/s` over the fitted range (`c`, `s` its centre and half-width; continued
//! linearly with its edge slopes beyond), `|a| ≤ 0.45` so that `γ` is strictly
//! increasing: the loop is wider at one end of the range than at the other (an
//! asymmetric loop), which the classical model's symmetric plays cannot give. The
//! envelope keeps the range's half-width (`γ(c ± s) = c ± s + a s`), so the same
//! threshold grid serves.
//!
//! **Preisach model**, discretised in hysteron-weight form: relays `R_ab` (up when
//! `v >= a`, down when `v <= b`, `a >= b`) on a fine grid of thresholds, grouped into the
//! cells of a coarse `K × K` triangular grid; each cell's column is the mean state of its
//! relays (a density uniform within the cell), with a non-negative weight. Plus a free
//! linear term and the offset. The relays with `a = b` are the reversible part.
//! Beyond the grid the model has a defined, reversible extension: above its top the
//! relays of the top coarse row continue at that row's density (each top-row cell's
//! column grows past +1 with the slope it had at the edge on the ascending major
//! branch), below its bottom the bottom column's likewise; so the output leaves the
//! fitted range along the major loop's edge slopes instead of flattening to the linear
//! term alone. Inside the grid nothing changes. The grid spans the fit data's input
//! range; predictions beyond it are extrapolations, and are reported as such.
//!
//! Both start from the state an input resting at `v(0)` after a decaying oscillation
//! would leave (plays at `v(0)`; relays up where `a + b < 2 v(0)`), the counterpart of
//! the Bouc–Wen `n(0) = 0`.

use serde::{Deserialize, Serialize};

/// The operator basis and its resolution (fixed from the fit data's input range).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Basis {
    /// Play operators.
    PrandtlIshlinskii {
        /// Thresholds `r_i` (input units), `r_0 = 0`.
        thresholds: Vec<f64>,
        /// Centre of the polynomial term (input units).
        centre: f64,
        /// Scale of the polynomial term (input units).
        scale: f64,
        /// Polynomial degree (0 or 1: none; 2, 3: terms `s^2 .. s^degree`).
        degree: usize,
        /// Envelope curvature `a` of the generalised model (`None`: the classical one):
        /// the plays act on `γ(v) = v + a (v − centre)² / scale` (module docs).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        envelope: Option<f64>,
    },
    /// Relays grouped into coarse cells.
    Preisach {
        /// Lowest threshold (input units).
        lower: f64,
        /// Highest threshold (input units).
        upper: f64,
        /// Coarse levels `K`.
        levels: usize,
        /// Fine relays per coarse level.
        sub: usize,
    },
}

/// The largest envelope curvature `|a|` allowed: `γ' = 1 ± 2a` at the range's ends stays
/// at least 0.1, so `γ` is strictly increasing and the model invertible.
pub const MAX_ENVELOPE: f64 = 0.45;

/// The envelope `γ(v) = v + a (v − c)² / s` on `[c − s, c + s]`, continued linearly with
/// its edge slopes beyond.
#[inline]
fn envelope(a: Option<f64>, c: f64, s: f64, v: f64) -> f64 {
    let Some(a) = a else {
        return v;
    };
    let x = (v - c) / s;
    if x > 1.0 {
        c + s + a * s + (1.0 + 2.0 * a) * (v - c - s)
    } else if x < -1.0 {
        c - s + a * s + (1.0 - 2.0 * a) * (v - c + s)
    } else {
        v + a * s * x * x
    }
}

/// The operators' memory while stepping.
#[derive(Debug, Clone)]
pub enum State {
    /// Play outputs.
    Plays(Vec<f64>),
    /// For each fine `a`-index, the number of its relays (lowest `b` first) that are up.
    Relays(Vec<usize>),
}

impl Basis {
    /// A Prandtl–Ishlinskii basis of `n` plays over an input range `[lo, hi]`.
    pub fn prandtl_ishlinskii(lo: f64, hi: f64, n: usize, degree: usize) -> Self {
        let half = 0.5 * (hi - lo);
        let n = n.max(1);
        Basis::PrandtlIshlinskii {
            thresholds: (0..n).map(|i| half * i as f64 / n as f64).collect(),
            centre: 0.5 * (hi + lo),
            scale: half.max(f64::MIN_POSITIVE),
            degree,
            envelope: None,
        }
    }

    /// A generalised Prandtl–Ishlinskii basis: [`Self::prandtl_ishlinskii`] with the plays
    /// on the envelope of curvature `a` (clamped to ±[`MAX_ENVELOPE`]).
    pub fn generalised(lo: f64, hi: f64, n: usize, degree: usize, a: f64) -> Self {
        let mut b = Self::prandtl_ishlinskii(lo, hi, n, degree);
        if let Basis::PrandtlIshlinskii { envelope, .. } = &mut b {
            *envelope = Some(a.clamp(-MAX_ENVELOPE, MAX_ENVELOPE));
        }
        b
    }

    /// A Preisach basis of `levels` coarse levels over `[lo, hi]`, 8 relays a level.
    pub fn preisach(lo: f64, hi: f64, levels: usize) -> Self {
        let pad = 1e-9 * (hi - lo);
        Basis::Preisach {
            lower: lo - pad,
            upper: hi + pad,
            levels: levels.max(1),
            sub: 8,
        }
    }

    /// Number of columns (operator columns, the linear/polynomial terms, then the offset).
    pub fn columns(&self) -> usize {
        match self {
            Basis::PrandtlIshlinskii {
                thresholds, degree, ..
            } => thresholds.len() + degree.saturating_sub(1) + 1,
            Basis::Preisach { levels, .. } => levels * (levels + 1) / 2 + 2,
        }
    }

    /// Which columns carry a sign-constrained weight (the hysteretic operators).
    pub fn constrained(&self) -> Vec<bool> {
        let m = self.columns();
        match self {
            Basis::PrandtlIshlinskii { thresholds, .. } => {
                (0..m).map(|k| k >= 1 && k < thresholds.len()).collect()
            }
            Basis::Preisach { levels, .. } => {
                let cells = levels * (levels + 1) / 2;
                (0..m).map(|k| k < cells).collect()
            }
        }
    }

    /// Names of the weights, in column order.
    pub fn names(&self) -> Vec<String> {
        match self {
            Basis::PrandtlIshlinskii {
                thresholds, degree, ..
            } => {
                let mut v: Vec<String> = (0..thresholds.len()).map(|i| format!("w{i}")).collect();
                for j in 2..=*degree {
                    v.push(format!("p{j}"));
                }
                v.push("offset".into());
                v
            }
            Basis::Preisach { levels, .. } => {
                let mut v = vec![];
                for i in 0..*levels {
                    for j in 0..=i {
                        v.push(format!("mu_{i}_{j}"));
                    }
                }
                v.push("linear".into());
                v.push("offset".into());
                v
            }
        }
    }

    fn fine(&self) -> (f64, f64, usize) {
        match self {
            Basis::Preisach {
                lower,
                upper,
                levels,
                sub,
            } => {
                let nf = levels * sub;
                (*lower, (upper - lower) / nf as f64, nf)
            }
            Basis::PrandtlIshlinskii { .. } => (0.0, 1.0, 0),
        }
    }

    /// The state at rest at `v0` (module docs).
    pub fn start(&self, v0: f64) -> State {
        match self {
            Basis::PrandtlIshlinskii {
                thresholds,
                centre,
                scale,
                envelope: a,
                ..
            } => State::Plays(vec![envelope(*a, *centre, *scale, v0); thresholds.len()]),
            Basis::Preisach { .. } => {
                let (lo, h, nf) = self.fine();
                // Fine thresholds at cell midpoints: a_i = lo + (i + 1/2) h.
                let up = (0..nf)
                    .map(|a| {
                        let aa = lo + (a as f64 + 0.5) * h;
                        // b <= a with a_a + b_b < 2 v0.
                        let bmax = (2.0 * v0 - aa - lo) / h - 0.5;
                        if bmax <= 0.0 {
                            0
                        } else {
                            (bmax.ceil() as usize).min(a + 1)
                        }
                    })
                    .collect();
                State::Relays(up)
            }
        }
    }

    /// Advance the state to input `v` and write the row of features (length
    /// [`Self::columns`]).
    pub fn step(&self, state: &mut State, v: f64, row: &mut [f64]) {
        match (self, state) {
            (
                Basis::PrandtlIshlinskii {
                    thresholds,
                    centre,
                    scale,
                    degree,
                    envelope: a,
                },
                State::Plays(w),
            ) => {
                let g = envelope(*a, *centre, *scale, v);
                for (i, (&r, wi)) in thresholds.iter().zip(w.iter_mut()).enumerate() {
                    *wi = (g - r).max((g + r).min(*wi));
                    row[i] = *wi;
                }
                let s = (v - centre) / scale;
                let mut p = s;
                let n = thresholds.len();
                for j in 2..=*degree {
                    p *= s;
                    row[n + j - 2] = p;
                }
                let m = row.len();
                row[m - 1] = 1.0;
            }
            (Basis::Preisach { levels, sub, .. }, State::Relays(up)) => {
                let (lo, h, nf) = self.fine();
                // Up-switch: every relay with a_a <= v; down-switch: every relay with
                // b_b >= v.
                let x = (v - lo) / h - 0.5;
                if x >= 0.0 {
                    let amax = (x.floor() as usize).min(nf - 1);
                    for (a, u) in up.iter_mut().enumerate().take(amax + 1) {
                        *u = a + 1;
                    }
                }
                let bmin = if x < 0.0 { 0 } else { x.ceil() as usize };
                if bmin < nf {
                    for u in up.iter_mut().skip(bmin) {
                        *u = (*u).min(bmin);
                    }
                }
                // Cell means: cell (I, J), J <= I, holds relays a in I's fine range and
                // b in J's with b <= a.
                let k = *levels;
                let s = *sub;
                let cells = k * (k + 1) / 2;
                row[..cells].iter_mut().for_each(|c| *c = 0.0);
                for (a, &u) in up.iter().enumerate() {
                    let ci = a / s;
                    let base = ci * (ci + 1) / 2;
                    for cj in 0..=ci {
                        let b0 = cj * s;
                        let b1 = ((cj + 1) * s).min(a + 1);
                        if b1 <= b0 {
                            continue;
                        }
                        let n_up = u.clamp(b0, b1) - b0;
                        let n_all = b1 - b0;
                        row[base + cj] += 2.0 * n_up as f64 - n_all as f64;
                    }
                }
                for ci in 0..k {
                    for cj in 0..=ci {
                        let count = if ci == cj { s * (s + 1) / 2 } else { s * s };
                        row[ci * (ci + 1) / 2 + cj] /= count as f64;
                    }
                }
                // Beyond the grid (module docs): the top row's relays continue at their
                // level's density above `upper`, the bottom column's below `lower`, so
                // each such cell's column keeps the slope it had at the edge on the major
                // branch (2/c off the diagonal, 4/c on it, c the coarse cell width).
                let c = h * s as f64;
                let (lower, upper) = (lo, lo + h * nf as f64);
                if v > upper {
                    let top = (k - 1) * k / 2;
                    for cj in 0..k {
                        let slope = if cj == k - 1 { 4.0 } else { 2.0 } / c;
                        row[top + cj] += slope * (v - upper);
                    }
                } else if v < lower {
                    for ci in 0..k {
                        let slope = if ci == 0 { 4.0 } else { 2.0 } / c;
                        row[ci * (ci + 1) / 2] -= slope * (lower - v);
                    }
                }
                row[cells] = v;
                row[cells + 1] = 1.0;
            }
            // A state from another basis: start afresh at this input.
            (b, st) => {
                *st = b.start(v);
                b.step(st, v, row);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(b: &Basis, v: &[f64]) -> Vec<Vec<f64>> {
        let mut st = b.start(v[0]);
        v.iter()
            .map(|&x| {
                let mut r = vec![0.0; b.columns()];
                b.step(&mut st, x, &mut r);
                r
            })
            .collect()
    }

    /// Wiping out: after a large excursion and back, a nested minor loop leaves every
    /// operator exactly where the large excursion left it once the input exceeds the
    /// minor loop's extremes again.
    #[test]
    fn wiping_out_memory() {
        for b in [
            Basis::prandtl_ishlinskii(-1.0, 1.0, 12, 3),
            Basis::preisach(-1.0, 1.0, 6),
        ] {
            let a: Vec<f64> = vec![0.0, 1.0, -1.0, 0.6];
            let with_minor: Vec<f64> = vec![0.0, 1.0, -1.0, 0.2, -0.3, 0.2, 0.6];
            let ra = rows(&b, &a);
            let rb = rows(&b, &with_minor);
            let (x, y) = (ra.last().unwrap(), rb.last().unwrap());
            for (p, q) in x.iter().zip(y) {
                assert!((p - q).abs() < 1e-12, "{b:?}");
            }
        }
    }

    /// Beyond the grid, a Preisach output continues at the density of its edge row
    /// (column): its slope outside is `2/c` times the top row's off-diagonal weights plus
    /// `4/c` times its diagonal one, plus the linear term, close to the slope over the
    /// last fine relay inside (the diagonal cell's last fine row holds `s` of its
    /// `s(s+1)/2` relays: 8/9 of the continuum edge value at 8 relays a level); inside
    /// the grid the columns stay in [−1, 1]; the extension is reversible.
    #[test]
    fn preisach_extends_at_the_edge_density() {
        let b = Basis::preisach(0.0, 1.0, 4);
        let (m, k, c) = (b.columns(), 4usize, 0.25);
        let w: Vec<f64> = (0..m).map(|j| 0.1 + 0.07 * (j % 5) as f64).collect();
        let out = |v: &[f64]| -> Vec<f64> {
            rows(&b, v)
                .iter()
                .map(|r| r.iter().zip(&w).map(|(a, x)| a * x).sum())
                .collect()
        };
        let top = (k - 1) * k / 2;
        let linear = w[m - 2];
        let expect_up = (0..k)
            .map(|j| w[top + j] * if j == k - 1 { 4.0 } else { 2.0 } / c)
            .sum::<f64>()
            + linear;
        let h = c / 8.0;
        let up = out(&[0.0, 1.0 - h, 1.0, 1.2]);
        let outside = (up[3] - up[2]) / 0.2;
        assert!(
            (outside - expect_up).abs() < 1e-7 * expect_up,
            "{outside} vs {expect_up}"
        );
        let inside = (up[2] - up[1]) / h;
        assert!(
            (inside - outside).abs() < 0.12 * outside,
            "{inside} vs {outside}"
        );
        let expect_dn = (0..k)
            .map(|i| w[i * (i + 1) / 2] * if i == 0 { 4.0 } else { 2.0 } / c)
            .sum::<f64>()
            + linear;
        let dn = out(&[1.0, 0.0, -0.3]);
        let outside = (dn[1] - dn[2]) / 0.3;
        assert!(
            (outside - expect_dn).abs() < 1e-7 * expect_dn,
            "{outside} vs {expect_dn}"
        );
        let rev = out(&[0.0, 1.0, 1.5, 1.0]);
        assert!((rev[1] - rev[3]).abs() < 1e-12);
    }

    /// The generalised model's envelope keeps the range's half-width (`γ(c ± s) = c ± s +
    /// a s`), is continuous with a continuous slope at the range's ends, strictly
    /// increasing at the largest curvature, and the play of threshold 0 follows it.
    #[test]
    fn envelope_is_increasing_and_smooth() {
        let (c, s) = (1.0, 2.0);
        for a in [-MAX_ENVELOPE, 0.2, MAX_ENVELOPE] {
            let g = |v: f64| envelope(Some(a), c, s, v);
            assert!((g(c + s) - (c + s + a * s)).abs() < 1e-12);
            assert!((g(c - s) - (c - s + a * s)).abs() < 1e-12);
            let d = 1e-7;
            for edge in [c - s, c + s] {
                let inside = if edge > c {
                    (g(edge) - g(edge - d)) / d
                } else {
                    (g(edge + d) - g(edge)) / d
                };
                let outside = if edge > c {
                    (g(edge + d) - g(edge)) / d
                } else {
                    (g(edge) - g(edge - d)) / d
                };
                assert!(
                    (inside - outside).abs() < 1e-5,
                    "a {a}: {inside} vs {outside}"
                );
            }
            let vs: Vec<f64> = (0..=200)
                .map(|k| c - 2.0 * s + 4.0 * s * k as f64 / 200.0)
                .collect();
            assert!(
                vs.windows(2)
                    .all(|w| g(w[1]) - g(w[0]) >= 0.1 * (w[1] - w[0]) - 1e-12)
            );
            let b = Basis::generalised(c - s, c + s, 4, 0, a);
            for (r, &v) in rows(&b, &vs).iter().zip(&vs) {
                assert!((r[0] - g(v)).abs() < 1e-12);
            }
        }
    }

    /// A play of threshold 0 is the input; a Preisach cell's mean state lies in [−1, 1]
    /// and is +1 (−1) everywhere after the input passes the top (bottom).
    #[test]
    fn operator_limits() {
        let b = Basis::prandtl_ishlinskii(0.0, 2.0, 4, 0);
        let v = [0.3, 1.7, 0.2];
        for (r, &x) in rows(&b, &v).iter().zip(&v) {
            assert!((r[0] - x).abs() < 1e-15);
        }
        let p = Basis::preisach(0.0, 1.0, 5);
        let cells = 15;
        let rs = rows(&p, &[0.5, 1.0]);
        assert!(rs[1][..cells].iter().all(|c| (c - 1.0).abs() < 1e-12));
        let rs = rows(&p, &[0.5, 0.0]);
        assert!(rs[1][..cells].iter().all(|c| (c + 1.0).abs() < 1e-12));
        let rs = rows(&p, &[0.5, 0.7, 0.4]);
        assert!(
            rs.iter()
                .flat_map(|r| &r[..cells])
                .all(|c| c.abs() <= 1.0 + 1e-12)
        );
    }
}
