//! Bouc–Wen models and their integration.
//!
//! **Thesis form** (Eqs 64–65 in the quasi-static limit, the actuator's own dynamics
//! far above the loop frequency): `y = d_v V − n + y0` with
//! `dn/dt = alpha d_v dV/dt − beta |dV/dt| n − gamma dV/dt |n|`. The model is
//! rate-independent, so along a sample interval where the input moves linearly by `dV`
//! it is the linear ODE `dn/dV = a − b n` with `a = alpha d_v`,
//! `b = beta sign(dV) + gamma sign(n)`, solved exactly (exponential), and split where
//! `n` changes sign. No step-size error at all.
//!
//! **General form** (the Bouc–Wen benchmark of Noël & Schoukens):
//! `m y'' + c y' + k y + z = u`, `z' = alpha y' − beta (gamma |y'| |z|^(nu−1) z +
//! delta y' |z|^nu)`, integrated with classical fourth-order Runge–Kutta on `substeps`
//! sub-steps per sample, the input interpolated by cubic Hermite (Catmull–Rom) between
//! samples or band-limited (FFT) for periodic inputs.

use serde::{Deserialize, Serialize};

/// Thesis-form parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thesis {
    /// `d_v`: displacement per volt (output unit per input unit).
    pub d_v: f64,
    /// `alpha`.
    pub alpha: f64,
    /// `beta`, per input unit.
    pub beta: f64,
    /// `gamma`, per input unit.
    pub gamma: f64,
    /// Output offset `y0`.
    pub offset: f64,
}

impl Thesis {
    /// Parameter names in vector order.
    pub const NAMES: [&'static str; 5] = ["d_v", "alpha", "beta", "gamma", "offset"];

    /// From a parameter vector in [`Self::NAMES`] order.
    pub fn from_vec(p: &[f64]) -> Self {
        Self {
            d_v: p[0],
            alpha: p[1],
            beta: p[2],
            gamma: p[3],
            offset: p[4],
        }
    }

    /// As a vector in [`Self::NAMES`] order.
    pub fn to_vec(&self) -> Vec<f64> {
        vec![self.d_v, self.alpha, self.beta, self.gamma, self.offset]
    }

    /// The hysteresis state over an input sequence, from `n = 0`.
    pub fn hysteresis(&self, v: &[f64]) -> Vec<f64> {
        let a = self.alpha * self.d_v;
        let mut n = 0.0f64;
        let mut out = Vec::with_capacity(v.len());
        out.push(0.0);
        for w in v.windows(2) {
            let mut dv = w[1] - w[0];
            // Integrate dn/dV = a - b n exactly, splitting where n crosses zero.
            let s = dv.signum();
            for _ in 0..3 {
                if dv == 0.0 {
                    break;
                }
                let sn = if n > 0.0 {
                    1.0
                } else if n < 0.0 {
                    -1.0
                } else {
                    (a * s).signum()
                };
                let b = self.beta * s + self.gamma * sn;
                // n(dV) = a/b + (n0 - a/b) exp(-b dV), or n0 + a dV when b = 0.
                let next = |d: f64| {
                    if b.abs() < 1e-300 {
                        n + a * d
                    } else {
                        a / b + (n - a / b) * (-b * d).exp()
                    }
                };
                let n1 = next(dv);
                if n != 0.0 && n1.signum() != n.signum() {
                    // Crossing: n(d*) = 0 -> d* = ln((n0 - a/b)/(-a/b)) / b, or -n0/a.
                    let d = if b.abs() < 1e-300 {
                        -n / a
                    } else {
                        ((n - a / b) / (-a / b)).ln() / b
                    };
                    if d.is_finite() && d.abs() < dv.abs() && d * dv > 0.0 {
                        n = 0.0;
                        dv -= d;
                        continue;
                    }
                }
                n = n1;
                break;
            }
            out.push(n);
        }
        out
    }

    /// Output `y = d_v V − n + y0` over an input sequence.
    pub fn simulate(&self, v: &[f64]) -> Vec<f64> {
        let n = self.hysteresis(v);
        v.iter()
            .zip(n)
            .map(|(vi, ni)| self.d_v * vi - ni + self.offset)
            .collect()
    }
}

/// General Bouc–Wen oscillator parameters (SI in the benchmark).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct General {
    /// Mass `m`.
    pub m: f64,
    /// Damping `c`.
    pub c: f64,
    /// Stiffness `k`.
    pub k: f64,
    /// `alpha`.
    pub alpha: f64,
    /// `beta`.
    pub beta: f64,
    /// `gamma`.
    pub gamma: f64,
    /// `delta`.
    pub delta: f64,
    /// Exponent `nu`.
    pub nu: f64,
}

impl General {
    /// Parameter names in vector order.
    pub const NAMES: [&'static str; 8] = ["m", "c", "k", "alpha", "beta", "gamma", "delta", "nu"];

    /// The benchmark's true parameters (Noël & Schoukens 2016).
    pub fn benchmark() -> Self {
        Self {
            m: 2.0,
            c: 10.0,
            k: 5e4,
            alpha: 5e4,
            beta: 1e3,
            gamma: 0.8,
            delta: -1.1,
            nu: 1.0,
        }
    }

    /// From a parameter vector in [`Self::NAMES`] order.
    pub fn from_vec(p: &[f64]) -> Self {
        Self {
            m: p[0],
            c: p[1],
            k: p[2],
            alpha: p[3],
            beta: p[4],
            gamma: p[5],
            delta: p[6],
            nu: p[7],
        }
    }

    /// As a vector in [`Self::NAMES`] order.
    pub fn to_vec(&self) -> Vec<f64> {
        vec![
            self.m, self.c, self.k, self.alpha, self.beta, self.gamma, self.delta, self.nu,
        ]
    }

    fn deriv(&self, s: [f64; 3], u: f64) -> [f64; 3] {
        let [y, v, z] = s;
        let az = z.abs();
        let pow = if (self.nu - 1.0).abs() < 1e-15 {
            az
        } else {
            az.powf(self.nu)
        };
        let pow1z = if (self.nu - 1.0).abs() < 1e-15 {
            z
        } else if az > 0.0 {
            az.powf(self.nu - 1.0) * z
        } else {
            0.0
        };
        [
            v,
            (u - self.c * v - self.k * y - z) / self.m,
            self.alpha * v - self.beta * (self.gamma * v.abs() * pow1z + self.delta * v * pow),
        ]
    }

    /// Integrate from `initial` on an input given at every step point *and* step
    /// midpoint (`u2[2i]` at step `i`, `u2[2i+1]` half a step later), step `h`; returns
    /// the displacement at every step point and the final state.
    pub fn simulate_fine(&self, u2: &[f64], h: f64, initial: [f64; 3]) -> (Vec<f64>, [f64; 3]) {
        let mut s = initial;
        let steps = (u2.len().saturating_sub(1)) / 2;
        let mut out = Vec::with_capacity(steps + 1);
        out.push(s[0]);
        for i in 0..steps {
            let (u0, um, u1) = (u2[2 * i], u2[2 * i + 1], u2[2 * i + 2]);
            let k1 = self.deriv(s, u0);
            let k2 = self.deriv(add(s, k1, 0.5 * h), um);
            let k3 = self.deriv(add(s, k2, 0.5 * h), um);
            let k4 = self.deriv(add(s, k3, h), u1);
            for j in 0..3 {
                s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            out.push(s[0]);
        }
        (out, s)
    }

    /// Simulate from rest on samples `u` at step `dt` with `substeps` Runge–Kutta steps
    /// per sample (input interpolated by Catmull–Rom); output at the samples.
    pub fn simulate(&self, u: &[f64], dt: f64, substeps: usize) -> Vec<f64> {
        self.simulate_substeps(u, dt, substeps)
            .into_iter()
            .step_by(substeps)
            .collect()
    }

    /// Like [`Self::simulate`] but returning the response at every sub-step (for a
    /// decimation filter to follow).
    pub fn simulate_substeps(&self, u: &[f64], dt: f64, substeps: usize) -> Vec<f64> {
        let fine = upsample_cubic(u, 2 * substeps);
        self.simulate_fine(&fine, dt / substeps as f64, [0.0; 3]).0
    }

    /// Periodic steady state under one period `u` (band-limited up-sampling by FFT), after
    /// `warmup` periods from rest; the response of the last period at every sub-step.
    pub fn periodic_substeps(
        &self,
        u: &[f64],
        dt: f64,
        substeps: usize,
        warmup: usize,
    ) -> Vec<f64> {
        let mut fine = upsample_periodic(u, 2 * substeps);
        let n = fine.len();
        fine.push(fine[0]);
        let h = dt / substeps as f64;
        let mut s = [0.0; 3];
        for _ in 0..warmup {
            s = self.simulate_fine(&fine, h, s).1;
        }
        let (y, _) = self.simulate_fine(&fine, h, s);
        y[..n / 2].to_vec()
    }

    /// Periodic steady state at the samples (sub-step responses sampled).
    pub fn simulate_periodic(
        &self,
        u: &[f64],
        dt: f64,
        substeps: usize,
        warmup: usize,
    ) -> Vec<f64> {
        self.periodic_substeps(u, dt, substeps, warmup)
            .into_iter()
            .step_by(substeps)
            .collect()
    }
}

/// The FIR low-pass of a decimation by `r`: a Hamming-windowed sinc of order 30 with
/// cut-off at the new Nyquist frequency, unit gain at DC (the `fir1(30, 1/r)` design).
pub fn decimation_fir(r: usize) -> Vec<f64> {
    let n = 30usize;
    let wn = 1.0 / r as f64;
    let pi = std::f64::consts::PI;
    let mut h: Vec<f64> = (0..=n)
        .map(|k| {
            let x = k as f64 - n as f64 / 2.0;
            let sinc = if x == 0.0 {
                wn
            } else {
                (pi * wn * x).sin() / (pi * x)
            };
            sinc * (0.54 - 0.46 * (2.0 * pi * k as f64 / n as f64).cos())
        })
        .collect();
    let s: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= s);
    h
}

/// Decimate by the prime factors of `factor` in turn, each stage a linear-phase FIR
/// ([`decimation_fir`]) centred on the kept samples (zero phase). `periodic` data wrap
/// around; otherwise the ends are extended by odd reflection about the end samples.
pub fn decimate(y: &[f64], factor: usize, periodic: bool) -> Vec<f64> {
    let mut primes = vec![];
    let mut f = factor.max(1);
    let mut p = 2;
    while f > 1 {
        while f.is_multiple_of(p) {
            primes.push(p);
            f /= p;
        }
        p += 1;
    }
    let mut x = y.to_vec();
    for r in primes {
        let h = decimation_fir(r);
        let half = (h.len() / 2) as isize;
        let n = x.len() as isize;
        let at = |i: isize| -> f64 {
            if periodic {
                x[i.rem_euclid(n) as usize]
            } else if i < 0 {
                2.0 * x[0] - x[(-i).min(n - 1) as usize]
            } else if i >= n {
                2.0 * x[(n - 1) as usize] - x[(2 * (n - 1) - i).max(0) as usize]
            } else {
                x[i as usize]
            }
        };
        let out: Vec<f64> = (0..n)
            .step_by(r)
            .map(|c| {
                h.iter()
                    .enumerate()
                    .map(|(j, hj)| hj * at(c + half - j as isize))
                    .sum()
            })
            .collect();
        x = out;
    }
    x
}

impl General {
    /// The benchmark generator's pipeline: integrate at `substeps` × the sample rate,
    /// then decimate through the FIR chain. `periodic` for a one-period steady state.
    pub fn simulate_decimated(
        &self,
        u: &[f64],
        dt: f64,
        substeps: usize,
        periodic: bool,
    ) -> Vec<f64> {
        if periodic {
            decimate(&self.periodic_substeps(u, dt, substeps, 8), substeps, true)
        } else {
            // Band-limited input between samples: the even extension of the record is
            // periodic and continuous, so its FFT up-sampling has no wrap-around jump.
            let n = u.len();
            let mut ext = u.to_vec();
            ext.extend(u.iter().rev());
            let fine = upsample_periodic(&ext, 2 * substeps);
            let fine = &fine[..(n - 1) * 2 * substeps + 1];
            let (y, _) = self.simulate_fine(fine, dt / substeps as f64, [0.0; 3]);
            let mut d = decimate(&y, substeps, false);
            d.truncate(u.len());
            d
        }
    }
}

fn add(s: [f64; 3], k: [f64; 3], h: f64) -> [f64; 3] {
    [s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2]]
}

/// Catmull–Rom up-sampling by `factor` (the samples themselves are kept).
pub fn upsample_cubic(u: &[f64], factor: usize) -> Vec<f64> {
    let n = u.len();
    if n < 2 || factor <= 1 {
        return u.to_vec();
    }
    let at = |k: isize| u[k.clamp(0, n as isize - 1) as usize];
    let mut out = Vec::with_capacity((n - 1) * factor + 1);
    for i in 0..n - 1 {
        let (p0, p1, p2, p3) = (
            at(i as isize - 1),
            at(i as isize),
            at(i as isize + 1),
            at(i as isize + 2),
        );
        for j in 0..factor {
            let t = j as f64 / factor as f64;
            let t2 = t * t;
            let t3 = t2 * t;
            out.push(
                0.5 * (2.0 * p1
                    + (-p0 + p2) * t
                    + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                    + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3),
            );
        }
    }
    out.push(u[n - 1]);
    out
}

/// One period of a random-phase multisine as the benchmark defines it: all lines of the
/// `n`-point period (at `fs`) from `fmin` to `fmax` with unit amplitude and uniformly
/// random phases (seeded), scaled to RMS `rms`.
pub fn multisine(n: usize, fs: f64, fmin: f64, fmax: f64, rms: f64, seed: u64) -> Vec<f64> {
    let df = fs / n as f64;
    let mut s = seed
        .wrapping_mul(2862933555777941757)
        .wrapping_add(3037000493);
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / (1u64 << 53) as f64
    };
    let lines: Vec<(f64, f64)> = (1..n / 2)
        .filter(|&k| {
            let f = k as f64 * df;
            f >= (fmin / df).floor() * df && f <= (fmax / df).ceil() * df
        })
        .map(|k| (k as f64 * df, 2.0 * std::f64::consts::PI * rnd()))
        .collect();
    let u: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            lines
                .iter()
                .map(|(f, ph)| (2.0 * std::f64::consts::PI * f * t + ph).cos())
                .sum::<f64>()
        })
        .collect();
    let r = (u.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    u.iter().map(|x| x * rms / r).collect()
}

/// Band-limited up-sampling of one period by zero-padding its spectrum.
pub fn upsample_periodic(u: &[f64], factor: usize) -> Vec<f64> {
    use realfft::RealFftPlanner;
    let n = u.len();
    if n < 4 || factor <= 1 {
        return u.to_vec();
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n * factor);
    let mut input = u.to_vec();
    let mut spec = fwd.make_output_vec();
    if fwd.process(&mut input, &mut spec).is_err() {
        return upsample_cubic(u, factor);
    }
    let mut big = inv.make_input_vec();
    let half = n / 2;
    for (k, v) in spec.iter().enumerate().take(half) {
        big[k] = *v;
    }
    if n.is_multiple_of(2) {
        // Split the Nyquist bin evenly (it is real).
        big[half] = spec[half] * 0.5;
    }
    let mut out = inv.make_output_vec();
    if inv.process(&mut big, &mut out).is_err() {
        return upsample_cubic(u, factor);
    }
    out.iter().map(|x| x / n as f64).collect()
}
