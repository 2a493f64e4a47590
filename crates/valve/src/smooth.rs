//! C1 regularisations that keep the orifice equations (Eqs 67–73) differentiable.
//!
//! * [`clip`]: the orifice width `max(w, 0)`, rounded over `|w| < eps` by the quadratic
//!   `(w + eps)^2 / (4 eps)`; exact outside that band. At 30 V the deflector travel exceeds
//!   `x0`, so the inlet orifices do close (THESIS-NOTES).
//! * [`ssqrt`]: the signed square root `sign(dp) sqrt(|dp|)` (flow reverses with the
//!   pressure difference), replaced for `|dp| < p_t` by the odd cubic
//!   `sqrt(p_t) (5 s - s^3) / 4`, `s = dp / p_t`, which matches value and slope at `p_t`.
//!   Its slope at zero, `1.25 / sqrt(p_t)`, is finite, so the Jacobian stays finite.
//!
//! Each returns the value and its derivative.

/// Smooth `max(w, 0)` with half-width `eps`: `(value, d value / d w)`.
#[inline]
pub fn clip(w: f64, eps: f64) -> (f64, f64) {
    if w >= eps {
        (w, 1.0)
    } else if w <= -eps {
        (0.0, 0.0)
    } else {
        let a = w + eps;
        (a * a / (4.0 * eps), a / (2.0 * eps))
    }
}

/// Signed square root with a laminar-like cubic below `p_t`: `(value, d value / d dp)`.
#[inline]
pub fn ssqrt(dp: f64, p_t: f64) -> (f64, f64) {
    let a = dp.abs();
    if a >= p_t {
        let r = a.sqrt();
        (dp.signum() * r, 0.5 / r)
    } else {
        let s = dp / p_t;
        let r = p_t.sqrt();
        (r * (1.25 * s - 0.25 * s * s * s), (1.25 - 0.75 * s * s) / r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_with_continuous_slope_at_the_joins() {
        let (eps, pt) = (1e-7, 1e3);
        // (function, band, largest slope)
        type Smooth = fn(f64, f64) -> (f64, f64);
        let cases: [(Smooth, f64, f64); 2] = [(clip, eps, 1.0), (ssqrt, pt, 1.25 / pt.sqrt())];
        for (f, x, smax) in cases {
            for j in [x, -x] {
                let h = 1e-9 * x;
                let (a, da) = f(j - h, x);
                let (b, db) = f(j + h, x);
                assert!((a - b).abs() < 1e-6 * smax * x, "value jump at {j}");
                assert!(
                    (da - db).abs() < 1e-6 * smax,
                    "slope jump at {j}: {da} vs {db}"
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for &(w, e) in &[(3e-8, 1e-7), (-5e-8, 1e-7), (2e-5, 1e-7)] {
            let h = 1e-12;
            let fd = (clip(w + h, e).0 - clip(w - h, e).0) / (2.0 * h);
            assert!((fd - clip(w, e).1).abs() < 1e-5);
        }
        for &(d, p) in &[(300.0f64, 1e3f64), (-700.0, 1e3), (5e6, 1e3), (-2e5, 1e3)] {
            let h = 1e-6 * f64::max(d.abs(), p);
            let fd = (ssqrt(d + h, p).0 - ssqrt(d - h, p).0) / (2.0 * h);
            assert!((fd - ssqrt(d, p).1).abs() < 1e-6 * ssqrt(d, p).1.abs());
        }
    }

    #[test]
    fn exact_outside_the_bands() {
        assert_eq!(clip(2e-5, 1e-7).0.to_bits(), 2e-5f64.to_bits());
        assert_eq!(clip(-2e-5, 1e-7).0.to_bits(), 0.0f64.to_bits());
        assert!((ssqrt(-4e6, 1e3).0 + 2000.0).abs() < 1e-9);
    }
}
