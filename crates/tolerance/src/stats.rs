//! Statistics of a study's outputs: percentiles with their Monte-Carlo standard errors,
//! standardized regression coefficients with R², and first-order and total Sobol indices
//! of a quadratic surrogate.
//!
//! * **Percentiles** interpolate the sorted sample linearly (NumPy's default, "type 7").
//!   Their standard error is distribution-free, from the order statistics: the `p`
//!   quantile of `n` draws lies between the order statistics `n p ∓ √(n p (1 − p))` with
//!   about 68 % probability, and half that interval is the error. It is the plain
//!   Monte-Carlo error; a scrambled Sobol sample is at least as accurate, so the figure
//!   is conservative.
//! * **Sensitivity.** The outputs are regressed on the standardized inputs: linearly
//!   (standardized regression coefficients, SRC, with R²) and on a full quadratic
//!   (squares and pairwise products), which is the surrogate whose variance is split by
//!   the Saltelli (2010) first-order and Jansen (1999) total-effect estimators on
//!   `2^16` fresh draws of the inputs. The indices are those of the surrogate: its R² says
//!   how much of the output's variance it carries (as for the polynomial-chaos Sobol
//!   indices of UQLab or OpenTURNS). With fewer samples than twice the quadratic's terms
//!   the surrogate is the linear fit.

use crate::distribution::Distribution;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

/// Percent levels reported.
pub const PERCENT_LEVELS: [f64; 9] = [1.0, 5.0, 10.0, 25.0, 50.0, 75.0, 90.0, 95.0, 99.0];

/// Draws of the surrogate for its Sobol indices.
pub const SURROGATE_DRAWS: usize = 1 << 16;

/// One percentile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentile {
    /// Level, % (e.g. 5).
    pub percent: f64,
    /// Value, SI.
    pub value: f64,
    /// Monte-Carlo standard error of the value, SI.
    pub standard_error: f64,
}

/// The `p` quantile (0..1) of sorted values by linear interpolation.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let k = h.floor() as usize;
    let frac = h - k as f64;
    if k + 1 < n {
        sorted[k] + frac * (sorted[k + 1] - sorted[k])
    } else {
        sorted[n - 1]
    }
}

/// The percentiles of `values` (finite ones; sorted inside).
pub fn percentiles(values: &[f64]) -> Vec<Percentile> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    PERCENT_LEVELS
        .iter()
        .map(|&pc| {
            let p = pc / 100.0;
            let half = (n * p * (1.0 - p)).sqrt();
            let at = |k: f64| quantile_sorted(&v, (k / (n - 1.0).max(1.0)).clamp(0.0, 1.0));
            let centre = p * (n - 1.0);
            Percentile {
                percent: pc,
                value: quantile_sorted(&v, p),
                standard_error: 0.5 * (at(centre + half) - at(centre - half)),
            }
        })
        .collect()
}

/// Where `value` lies among `values`: the share below it (ties count half), %, and its
/// binomial standard error, %.
pub fn percentile_of(values: &[f64], value: f64) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len() as f64;
    let below = v.iter().filter(|&&x| x < value).count() as f64;
    let ties = v.iter().filter(|&&x| x.total_cmp(&value).is_eq()).count() as f64;
    let p = (below + 0.5 * ties) / n;
    (100.0 * p, 100.0 * (p * (1.0 - p) / n).sqrt())
}

/// One parameter's sensitivity indices for one output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indices {
    /// First-order Sobol index of the surrogate.
    pub sobol_first: f64,
    /// Total-effect Sobol index of the surrogate.
    pub sobol_total: f64,
    /// Standardized regression coefficient (signed: + when the output grows with the
    /// parameter).
    pub src: f64,
}

/// The fits behind the indices of one output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Surrogate {
    /// R² of the linear regression (the SRCs).
    pub r2_linear: f64,
    /// R² of the surrogate the Sobol indices are computed on.
    pub r2_surrogate: f64,
    /// Terms of that surrogate (1 + d for linear, 1 + 2d + d(d−1)/2 for quadratic).
    pub terms: usize,
    /// Samples fitted.
    pub samples: usize,
}

/// Standardization of each input: mean and standard deviation over the samples.
fn standardize(x: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let d = x.first().map_or(0, Vec::len);
    let n = x.len() as f64;
    (0..d)
        .map(|j| {
            let m = x.iter().map(|r| r[j]).sum::<f64>() / n;
            let s = (x.iter().map(|r| (r[j] - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            (m, if s > 0.0 { s } else { 1.0 })
        })
        .collect()
}

fn features(z: &[f64], quadratic: bool, out: &mut Vec<f64>) {
    out.clear();
    out.push(1.0);
    out.extend_from_slice(z);
    if quadratic {
        for j in 0..z.len() {
            for k in j..z.len() {
                out.push(z[j] * z[k]);
            }
        }
    }
}

fn terms(d: usize, quadratic: bool) -> usize {
    if quadratic {
        1 + d + d * (d + 1) / 2
    } else {
        1 + d
    }
}

/// Least squares of `y` on the features of standardized `x`: (coefficients, R²).
fn fit(z: &[Vec<f64>], y: &[f64], quadratic: bool) -> Option<(Vec<f64>, f64)> {
    let m = terms(z.first()?.len(), quadratic);
    let mut a = DMatrix::<f64>::zeros(z.len(), m);
    let mut row = Vec::with_capacity(m);
    for (i, zi) in z.iter().enumerate() {
        features(zi, quadratic, &mut row);
        for (k, f) in row.iter().enumerate() {
            a[(i, k)] = *f;
        }
    }
    let b = DVector::from_column_slice(y);
    let svd = a.clone().svd(true, true);
    let c = svd.solve(&b, 1e-12).ok()?;
    let fitted = &a * &c;
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = y
        .iter()
        .zip(fitted.iter())
        .map(|(v, f)| (v - f).powi(2))
        .sum();
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    Some((c.iter().copied().collect(), r2))
}

/// Draws of the inputs for the surrogate's Sobol estimators: `(A, B)`, each
/// [`SURROGATE_DRAWS`] rows of the inputs in their SI units (shared by every output).
fn draws(dists: &[Distribution], seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x0005_eed5_0b01_u64);
    let mut draw = || -> Vec<f64> {
        dists
            .iter()
            .map(|dist| {
                let u: f64 = rng.random::<f64>().clamp(f64::EPSILON, 1.0 - f64::EPSILON);
                dist.quantile(u)
            })
            .collect()
    };
    let mut a = Vec::with_capacity(SURROGATE_DRAWS);
    let mut b = Vec::with_capacity(SURROGATE_DRAWS);
    for _ in 0..SURROGATE_DRAWS {
        a.push(draw());
        b.push(draw());
    }
    (a, b)
}

/// Sensitivity of each output (`ys[k][i]` of inputs `x[i]`, feasible samples only) to
/// each input, with its fits; `None` for an output with fewer than `d + 2` samples or a
/// constant value. The outputs are computed in parallel; the result does not depend on
/// the thread count.
pub fn sensitivities(
    x: &[Vec<f64>],
    ys: &[Vec<f64>],
    dists: &[Distribution],
    seed: u64,
) -> Vec<Option<(Vec<Indices>, Surrogate)>> {
    use rayon::prelude::*;
    let (a, b) = draws(dists, seed);
    ys.par_iter()
        .map(|y| sensitivity_on(x, y, dists.len(), &a, &b))
        .collect()
}

/// [`sensitivities`] of one output.
pub fn sensitivity(
    x: &[Vec<f64>],
    y: &[f64],
    dists: &[Distribution],
    seed: u64,
) -> Option<(Vec<Indices>, Surrogate)> {
    let (a, b) = draws(dists, seed);
    sensitivity_on(x, y, dists.len(), &a, &b)
}

fn sensitivity_on(
    x: &[Vec<f64>],
    y: &[f64],
    d: usize,
    draws_a: &[Vec<f64>],
    draws_b: &[Vec<f64>],
) -> Option<(Vec<Indices>, Surrogate)> {
    let n = x.len();
    if n < d + 2 || y.len() != n {
        return None;
    }
    let my = y.iter().sum::<f64>() / n as f64;
    let sy = (y.iter().map(|v| (v - my).powi(2)).sum::<f64>() / (n as f64 - 1.0)).sqrt();
    if sy.is_nan() || sy <= 0.0 {
        return None;
    }
    let st = standardize(x);
    let zs = |r: &[f64]| -> Vec<f64> { r.iter().zip(&st).map(|(v, (m, s))| (v - m) / s).collect() };
    let z: Vec<Vec<f64>> = x.iter().map(|r| zs(r)).collect();
    let (lin, r2_linear) = fit(&z, y, false)?;
    let quadratic = n >= 2 * terms(d, true);
    let (coef, r2_surrogate) = if quadratic {
        fit(&z, y, true)?
    } else {
        (lin.clone(), r2_linear)
    };
    // Saltelli (first order) and Jansen (total) estimators on the surrogate. The first
    // order's `f(B) (f(A_B^i) − f(A))` is taken with `f(B)` less the intercept: any
    // constant leaves it unbiased (`f(A_B^i)` and `f(A)` share their distribution), and
    // one near the mean removes the variance the mean brings (a 30 Hz mean over a 1 Hz
    // spread left first-order indices 0.05 off, some above their totals).
    let centre = coef[0];
    let mut row = Vec::new();
    let mut eval = |z: &[f64]| {
        features(z, quadratic, &mut row);
        row.iter().zip(&coef).map(|(f, c)| f * c).sum::<f64>()
    };
    let (mut first, mut total) = (vec![0.0; d], vec![0.0; d]);
    let (mut sum, mut sum2) = (0.0, 0.0);
    let mut ab = vec![0.0; d];
    for (ra, rb) in draws_a.iter().zip(draws_b) {
        let (za, zb) = (zs(ra), zs(rb));
        let (fa, fb) = (eval(&za), eval(&zb));
        sum += fa + fb;
        sum2 += fa * fa + fb * fb;
        for j in 0..d {
            ab.copy_from_slice(&za);
            ab[j] = zb[j];
            let fab = eval(&ab);
            first[j] += (fb - centre) * (fab - fa);
            total[j] += 0.5 * (fa - fab).powi(2);
        }
    }
    let m = draws_a.len() as f64;
    let mean = sum / (2.0 * m);
    let var = sum2 / (2.0 * m) - mean * mean;
    let indices = (0..d)
        .map(|j| Indices {
            sobol_first: if var > 0.0 { first[j] / m / var } else { 0.0 },
            sobol_total: if var > 0.0 { total[j] / m / var } else { 0.0 },
            src: lin[1 + j] / sy,
        })
        .collect();
    Some((
        indices,
        Surrogate {
            r2_linear,
            r2_surrogate,
            terms: terms(d, quadratic),
            samples: n,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Percentiles of 0..=100 are the levels themselves; the error of the median of a
    /// uniform sample is near its asymptotic value `1 / (2 f √n)` = 0.5/√n of the range.
    #[test]
    fn percentiles_and_their_errors() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let p = percentiles(&v);
        for q in &p {
            assert!((q.value - q.percent).abs() < 1e-12, "{q:?}");
        }
        let n = 10_001;
        let u: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        let med = percentiles(&u)[4];
        let asymptotic = 0.5 / (n as f64).sqrt();
        assert!(
            (med.standard_error / asymptotic - 1.0).abs() < 0.02,
            "{med:?}"
        );
        // 50 of the 101 values below 50, one tie: (50 + 0.5) / 101 = 1/2.
        assert!((percentile_of(&v, 50.0).0 - 50.0).abs() < 1e-12);
    }

    /// On the Ishigami-like additive-plus-interaction function `y = x1 + 2 x2 + x1 x3`
    /// of independent uniforms on [-1, 1] the indices are known in closed form: Var =
    /// 1/3 + 4/3 + 1/9 = 16/9; S1 = 3/16, S2 = 12/16, S3 = 0; ST1 = (1/3 + 1/9)/(16/9) =
    /// 1/4, ST3 = 1/16. The quadratic surrogate is exact here (R² = 1), so the estimates
    /// carry only the 2^16-draw error (< 0.01).
    #[test]
    fn sobol_indices_of_a_known_function() {
        let s = crate::sobol::Sobol::scrambled(3, 3);
        let dist = Distribution::Uniform {
            low: -1.0,
            high: 1.0,
        };
        let x: Vec<Vec<f64>> = (0..512)
            .map(|i| s.point(i).iter().map(|&u| dist.quantile(u)).collect())
            .collect();
        // On a 30-unit mean, as a bandwidth's over its spread (without the centring of
        // the first-order estimator S2 came out 0.92 here).
        let y: Vec<f64> = x
            .iter()
            .map(|r| 30.0 + r[0] + 2.0 * r[1] + r[0] * r[2])
            .collect();
        let (ix, fit) = sensitivity(&x, &y, &[dist; 3], 1).unwrap();
        assert!(fit.r2_surrogate > 1.0 - 1e-12, "{fit:?}");
        let near = |a: f64, b: f64| (a - b).abs() < 0.01;
        assert!(near(ix[0].sobol_first, 3.0 / 16.0), "{ix:?}");
        assert!(near(ix[1].sobol_first, 12.0 / 16.0), "{ix:?}");
        assert!(near(ix[2].sobol_first, 0.0), "{ix:?}");
        assert!(near(ix[0].sobol_total, 0.25), "{ix:?}");
        assert!(near(ix[1].sobol_total, 0.75), "{ix:?}");
        assert!(near(ix[2].sobol_total, 1.0 / 16.0), "{ix:?}");
        assert!(ix[1].src > ix[0].src && ix[0].src > 0.0);
    }
}
