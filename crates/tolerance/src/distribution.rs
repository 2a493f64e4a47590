//! The distributions of a tolerance: normal, uniform and truncated normal, drawn by the
//! inverse of their cumulative distribution from a uniform `u` in `(0, 1)` (so that a
//! quasi-random point maps to a quasi-random parameter set), with the log density a
//! "most probable combination" is ranked by.

use serde::Serialize;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// One parameter's distribution, in the parameter's SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Distribution {
    /// Normal about `mean` with standard deviation `sigma`.
    Normal {
        /// Mean (the nominal value).
        mean: f64,
        /// Standard deviation.
        sigma: f64,
    },
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal about `mean` with standard deviation `sigma`, truncated to `[low, high]`.
    TruncatedNormal {
        /// Mean of the untruncated normal (the nominal value).
        mean: f64,
        /// Standard deviation of the untruncated normal.
        sigma: f64,
        /// Lower truncation.
        low: f64,
        /// Upper truncation.
        high: f64,
    },
}

impl Distribution {
    /// The value at probability `u` in `(0, 1)`: `F^-1(u)`.
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Distribution::Normal { mean, sigma } => mean + sigma * normal_quantile(u),
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::TruncatedNormal {
                mean,
                sigma,
                low,
                high,
            } => {
                let (a, b) = ((low - mean) / sigma, (high - mean) / sigma);
                let (fa, fb) = (normal_cdf(a), normal_cdf(b));
                let z = normal_quantile(fa + u * (fb - fa)).clamp(a, b);
                mean + sigma * z
            }
        }
    }

    /// The log density at `x` up to a constant of the distribution (for ranking
    /// combinations): `-z^2/2` for the normals, 0 for the uniform; `-inf` outside a
    /// bounded support.
    pub fn log_density(&self, x: f64) -> f64 {
        match *self {
            Distribution::Normal { mean, sigma } => -0.5 * ((x - mean) / sigma).powi(2),
            Distribution::Uniform { low, high } => {
                if (low..=high).contains(&x) {
                    0.0
                } else {
                    f64::NEG_INFINITY
                }
            }
            Distribution::TruncatedNormal {
                mean,
                sigma,
                low,
                high,
            } => {
                if (low..=high).contains(&x) {
                    -0.5 * ((x - mean) / sigma).powi(2)
                } else {
                    f64::NEG_INFINITY
                }
            }
        }
    }

    /// The smallest and largest value a sample can take: `mean ± 6 sigma` for a normal
    /// (probability 2e-9 beyond), the ends otherwise.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Distribution::Normal { mean, sigma } => (mean - 6.0 * sigma, mean + 6.0 * sigma),
            Distribution::Uniform { low, high } => (low, high),
            Distribution::TruncatedNormal { low, high, .. } => (low, high),
        }
    }

    /// The centre a deviation is measured from: the normal's mean (the nominal value), or
    /// the uniform's midpoint (which need not be the nominal value: an adjustment that
    /// lands in `[low, high]` whatever the design's value).
    pub fn centre(&self) -> f64 {
        match *self {
            Distribution::Normal { mean, .. } | Distribution::TruncatedNormal { mean, .. } => mean,
            Distribution::Uniform { low, high } => 0.5 * (low + high),
        }
    }

    /// The spread a reader compares tolerances by: the standard deviation of the
    /// untruncated normal, or of the uniform (`(high − low) / √12`).
    pub fn scale(&self) -> f64 {
        match *self {
            Distribution::Normal { sigma, .. } | Distribution::TruncatedNormal { sigma, .. } => {
                sigma
            }
            Distribution::Uniform { low, high } => (high - low) / 12f64.sqrt(),
        }
    }
}

impl std::fmt::Display for Distribution {
    /// `normal(mean 1.4000e-4, sigma 1.6700e-6)`, `uniform(9.0000e-1, 1.0000e0)`, ... (SI).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Distribution::Normal { mean, sigma } => {
                write!(f, "normal(mean {mean:.4e}, sigma {sigma:.4e})")
            }
            Distribution::Uniform { low, high } => write!(f, "uniform({low:.4e}, {high:.4e})"),
            Distribution::TruncatedNormal {
                mean,
                sigma,
                low,
                high,
            } => write!(
                f,
                "normal(mean {mean:.4e}, sigma {sigma:.4e}) truncated to [{low:.4e}, {high:.4e}]"
            ),
        }
    }
}

/// `erfc(x)` to about 1e-15 relative: the series `erf(x) = 2/√π e^(−x²) Σ (2x²)^n x /
/// (2n+1)!!` (all terms positive) below 2.5, the continued fraction of `erfc` (modified
/// Lentz) above.
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.5 {
        let x2 = x * x;
        let (mut term, mut sum) = (x, x);
        let mut n = 0.0;
        while term > 1e-17 * sum {
            n += 1.0;
            term *= 2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
        }
        return 1.0 - 2.0 / PI.sqrt() * (-x2).exp() * sum;
    }
    // erfc(x) = e^(-x^2)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + 2/(x + ...))))).
    let tiny = 1e-300;
    let mut f = x;
    let (mut c, mut d) = (x, 0.0);
    for k in 1..200 {
        let a = k as f64 / 2.0;
        d = x + a * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = x + a / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / PI.sqrt() / f
}

/// The standard normal cumulative distribution `Φ(z)`.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z * FRAC_1_SQRT_2)
}

/// The standard normal quantile `Φ^-1(p)`: Acklam's rational approximation (1.15e-9
/// relative) polished by one Halley step on [`normal_cdf`] (to about 1e-15). `p` outside
/// `(0, 1)` gives `±inf`.
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let low = 0.02425;
    let x = if p < low {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - low {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erfc and Φ against tabulated values (Abramowitz & Stegun Table 7.1 and 26.1).
    #[test]
    fn erfc_and_cdf_match_tables() {
        let near = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs();
        assert!(near(erfc(0.5), 0.479_500_122_186_953_5, 1e-14));
        assert!(near(erfc(1.0), 0.157_299_207_050_285_13, 1e-14));
        assert!(near(erfc(2.0), 4.677_734_981_047_266e-3, 1e-13));
        assert!(near(erfc(3.0), 2.209_049_699_858_544e-5, 1e-12));
        assert!(near(erfc(5.0), 1.537_459_794_428_035e-12, 1e-12));
        assert!(near(normal_cdf(1.959_963_984_540_054), 0.975, 1e-14));
        assert!(near(normal_cdf(-1.0), 0.158_655_253_931_457_05, 1e-13));
    }

    /// The quantile inverts the cdf to 1e-12 over 1e-10 .. 1 − 1e-10.
    #[test]
    fn quantile_inverts_the_cdf() {
        for &p in &[1e-10, 1e-6, 0.001, 0.02425, 0.1, 0.5, 0.8, 0.975, 0.999_999] {
            let z = normal_quantile(p);
            assert!(
                (normal_cdf(z) - p).abs() <= 1e-12 * p.min(1.0 - p).max(1e-3),
                "p {p}: z {z}"
            );
        }
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-13);
    }

    /// Every draw of a truncated normal lies in its interval, its median is the mean
    /// for a symmetric truncation, and a uniform draws its ends at 0 and 1.
    #[test]
    fn draws_stay_in_their_support() {
        let t = Distribution::TruncatedNormal {
            mean: 1.0,
            sigma: 0.1,
            low: 0.9,
            high: 1.1,
        };
        for k in 1..100 {
            let x = t.quantile(k as f64 / 100.0);
            assert!((0.9..=1.1).contains(&x), "{x}");
        }
        assert!((t.quantile(0.5) - 1.0).abs() < 1e-15);
        let u = Distribution::Uniform {
            low: 2.0,
            high: 4.0,
        };
        assert_eq!(u.quantile(0.0).to_bits(), 2.0f64.to_bits());
        assert_eq!(u.quantile(0.25).to_bits(), 2.5f64.to_bits());
        assert!(u.log_density(5.0).is_infinite());
    }
}
