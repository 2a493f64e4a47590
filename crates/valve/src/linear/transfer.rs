//! Poles, zeros and the frequency response of a [`StateSpace`] model (Eqs 130–131).

use super::StateSpace;
use crate::ValveError;
use crate::response::BodePoint;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// A factored transfer function: gain, zeros, poles.
pub type Zpk = (f64, Vec<Complex<f64>>, Vec<Complex<f64>>);

/// Diagonal similarity `D^-1 A D` (powers of two) equalising row and column norms
/// (Parlett–Reinsch balancing): the eigenvalues are unchanged, their accuracy is not.
fn balance(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = a.clone();
    let n = m.nrows();
    loop {
        let mut done = true;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&k| k != i).map(|k| m[(k, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&k| k != i).map(|k| m[(i, k)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                f *= 2.0;
                cc *= 2.0;
                rr /= 2.0;
            }
            while cc > rr * 2.0 {
                f /= 2.0;
                cc /= 2.0;
                rr *= 2.0;
            }
            if (cc + rr) < 0.95 * (c + r) {
                done = false;
                for k in 0..n {
                    m[(i, k)] /= f;
                    m[(k, i)] *= f;
                }
            }
        }
        if done {
            return m;
        }
    }
}

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    v
}

/// Roots of a polynomial `c[0] + c[1] z + ... + c[n] z^n` (companion matrix).
fn poly_roots(c: &[f64]) -> Result<Vec<Complex<f64>>, ValveError> {
    let mut c = c.to_vec();
    while c.len() > 1
        && c.last()
            .is_some_and(|v| v.abs() <= 1e-12 * c.iter().fold(0.0f64, |m, x| m.max(x.abs())))
    {
        c.pop();
    }
    let n = c.len() - 1;
    if n == 0 {
        return Ok(vec![]);
    }
    let lead = c[n];
    let comp = DMatrix::from_fn(n, n, |r, col| {
        if r == 0 {
            -c[n - 1 - col] / lead
        } else if r == col + 1 {
            1.0
        } else {
            0.0
        }
    });
    eigenvalues(comp, "numerator companion matrix")
}

/// Largest number of QR sweeps of the eigen-solver before it gives up (a 6×6 matrix
/// needs a few dozen).
const MAX_SCHUR_ITERATIONS: usize = 10_000;

/// Eigenvalues of a real matrix by an iteration-limited Schur decomposition; refuses a
/// matrix with non-finite entries (which would make the unlimited solver spin).
fn eigenvalues(m: DMatrix<f64>, what: &str) -> Result<Vec<Complex<f64>>, ValveError> {
    if let Some((k, v)) = m.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ValveError::Response {
            message: format!(
                "{what}: entry ({}, {}) = {v} is not finite",
                k % m.nrows(),
                k / m.nrows()
            ),
        });
    }
    let n = m.nrows();
    nalgebra::linalg::Schur::try_new(m, f64::EPSILON, MAX_SCHUR_ITERATIONS)
        .map(|s| s.complex_eigenvalues().iter().copied().collect())
        .ok_or_else(|| ValveError::Response {
            message: format!(
                "{what} ({n}x{n}): the eigenvalues did not converge in {MAX_SCHUR_ITERATIONS} iterations"
            ),
        })
}

impl StateSpace {
    /// Poles: the eigenvalues of `A` (balanced first: its entries span 1e-5 to 1e11 in
    /// SI units), slowest first.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ValveError> {
        if self.a.iter().any(|v| !v.is_finite()) {
            // Balancing would not terminate on an infinite row norm.
            return eigenvalues(self.a.clone(), "state matrix A");
        }
        Ok(sorted(eigenvalues(balance(&self.a), "state matrix A")?))
    }

    /// `H(s) = C (s I - A)^{-1} B` without the delay.
    pub fn transfer(&self, s: Complex<f64>) -> Result<Complex<f64>, ValveError> {
        let n = self.a.nrows();
        let m = DMatrix::from_fn(n, n, |r, c| {
            let v = Complex::new(-self.a[(r, c)], 0.0);
            if r == c { v + s } else { v }
        });
        let b = DVector::from_fn(n, |r, _| Complex::new(self.b[r], 0.0));
        let x = m.lu().solve(&b).ok_or_else(|| ValveError::Response {
            message: format!("s = {s} is a pole of the linear model"),
        })?;
        Ok((0..n).map(|r| x[r] * self.c[r]).sum())
    }

    /// Frequency response with the delay at `f` Hz: (magnitude m/V, phase degrees, not
    /// unwrapped).
    pub fn response(&self, f: f64) -> Result<(f64, f64), ValveError> {
        let w = 2.0 * PI * f;
        let h = self.transfer(Complex::new(0.0, w))? * Complex::new(0.0, -w * self.delay).exp();
        Ok((h.norm(), h.arg().to_degrees()))
    }

    /// DC gain `-C A^{-1} B`, m/V; refused when it is not a finite, non-zero number (a
    /// model without a static response has no bandwidth to report).
    pub fn dc_gain(&self) -> Result<f64, ValveError> {
        let g = self.transfer(Complex::new(0.0, 0.0))?.re;
        if !(g.is_finite() && g != 0.0) {
            return Err(ValveError::Response {
                message: format!(
                    "the linear model's DC gain is {g:e} m/V: it has no static response from demand to spool, so no gain or bandwidth can be given (check the parameters that scale the first stage's flows and stiffness)"
                ),
            });
        }
        Ok(g)
    }

    /// The transfer function as `K N(s)/D(s)` with monic `N` and `D` (Eq 131's form):
    /// `(gain K, zeros, poles)`. Zeros come from the numerator `H(s) D(s)` sampled on a
    /// circle and inverted by a discrete Fourier transform.
    pub fn zpk(&self) -> Result<Zpk, ValveError> {
        let poles = self.poles()?;
        let n = poles.len();
        // Scale s = r z so the coefficients stay comparable.
        let r = poles.iter().map(|p| p.norm().max(1e-9).ln()).sum::<f64>() / n as f64;
        let r = r.exp();
        let mut coeff = vec![Complex::new(0.0, 0.0); n];
        for k in 0..n {
            let z = Complex::from_polar(1.0, 2.0 * PI * k as f64 / n as f64);
            let s = z * r;
            let den: Complex<f64> = poles.iter().map(|p| s - p).product();
            let num = self.transfer(s)? * den;
            for (j, cj) in coeff.iter_mut().enumerate() {
                *cj += num * Complex::from_polar(1.0, -2.0 * PI * (j * k) as f64 / n as f64)
                    / n as f64;
            }
        }
        // coeff[j] multiplies z^j = (s/r)^j.
        let cz: Vec<f64> = coeff.iter().map(|c| c.re).collect();
        let mut deg = n - 1;
        let big = cz.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        while deg > 0 && cz[deg].abs() <= 1e-9 * big {
            deg -= 1;
        }
        let zeros: Vec<Complex<f64>> = poly_roots(&cz[..=deg])?
            .into_iter()
            .map(|z| z * r)
            .collect();
        let gain = cz[deg] / r.powi(deg as i32);
        Ok((gain, sorted(zeros), poles))
    }

    /// Frequency response at `frequencies` (Hz): magnitude (m/V) and the phase with the
    /// delay, continuous from DC.
    pub fn bode_points(&self, frequencies: &[f64]) -> Result<Vec<BodePoint>, ValveError> {
        frequencies
            .iter()
            .map(|&f| {
                Ok(BodePoint {
                    frequency_hz: f,
                    magnitude: self.response(f)?.0,
                    phase_deg: self.unwrapped_phase(f)?,
                })
            })
            .collect()
    }

    /// −3 dB bandwidth (relative to the 1 Hz gain) and the −90° frequencies with and
    /// without the delay, by bisection on the exact frequency response between 1 Hz and
    /// 10 kHz.
    pub fn bandwidth(&self) -> Result<crate::response::Bandwidth, ValveError> {
        let (_, zeros, poles) = self.zpk()?;
        let negative = self.dc_gain()? < 0.0;
        let phase = |f: f64| Ok(self.phase_of(&zeros, &poles, negative, f) + 90.0);
        let own =
            |f: f64| Ok(self.phase_of(&zeros, &poles, negative, f) + 360.0 * f * self.delay + 90.0);
        Ok(crate::response::Bandwidth {
            low_frequency_gain: self.response(1.0)?.0,
            bandwidth_3db_hz: self.bandwidth_3db_hz()?,
            phase_90_hz: bisect(&phase, 1.0, 1e4)?,
            phase_90_without_delay_hz: bisect(&own, 1.0, 1e4).ok(),
        })
    }

    /// Only the −3 dB bandwidth (relative to the 1 Hz gain), by bisection on the exact
    /// magnitude between 1 Hz and 10 kHz: no factorisation, a few hundred transfer
    /// evaluations (e.g. the guess of a nonlinear bandwidth search).
    pub fn bandwidth_3db_hz(&self) -> Result<f64, ValveError> {
        let g0 = self.response(1.0)?.0;
        let level = 10f64.powf(-3.0 / 20.0);
        let mag = |f: f64| self.response(f).map(|r| r.0 / g0 - level);
        bisect(&mag, 1.0, 1e4)
    }

    /// Phase with the delay, continuous from DC, degrees: `H(jw) = H(0) prod(1 - jw/z) /
    /// prod(1 - jw/p)`, and each factor's argument is continuous in `w` (the ray
    /// `1 - jw/q` never crosses the negative real axis for a non-imaginary `q`).
    pub fn unwrapped_phase(&self, f: f64) -> Result<f64, ValveError> {
        let (_, zeros, poles) = self.zpk()?;
        Ok(self.phase_of(&zeros, &poles, self.dc_gain()? < 0.0, f))
    }

    /// [`Self::unwrapped_phase`] from the factored form (computed once by the caller).
    fn phase_of(
        &self,
        zeros: &[Complex<f64>],
        poles: &[Complex<f64>],
        negative: bool,
        f: f64,
    ) -> f64 {
        let w = 2.0 * PI * f;
        let jw = Complex::new(0.0, w);
        let one = Complex::new(1.0, 0.0);
        let mut ph = if negative { 180.0 } else { 0.0 };
        for z in zeros {
            ph += (one - jw / z).arg().to_degrees();
        }
        for p in poles {
            ph -= (one - jw / p).arg().to_degrees();
        }
        ph - 360.0 * f * self.delay
    }
}

/// First sign change of `g` on a 200-point log grid over `[a, b]`, then bisection.
fn bisect(g: &dyn Fn(f64) -> Result<f64, ValveError>, a: f64, b: f64) -> Result<f64, ValveError> {
    let grid: Vec<f64> = (0..=200)
        .map(|k| a * (b / a).powf(k as f64 / 200.0))
        .collect();
    let mut prev = g(a)?;
    let mut bracket = None;
    for w in grid.windows(2) {
        let v = g(w[1])?;
        if prev * v <= 0.0 {
            bracket = Some((w[0], w[1], prev));
            break;
        }
        prev = v;
    }
    let (mut lo, mut hi, mut glo) = bracket.ok_or_else(|| ValveError::Response {
        message: format!("no crossing between {a} and {b} Hz"),
    })?;
    while hi - lo > 1e-9 * hi {
        let c = (lo * hi).sqrt();
        let gc = g(c)?;
        if glo * gc <= 0.0 {
            hi = c;
        } else {
            lo = c;
            glo = gc;
        }
    }
    Ok((lo * hi).sqrt())
}
