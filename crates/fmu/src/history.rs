//! The demand seen through the amplifier delay: `V(t − τ)` from the values the master
//! set at its communication points.
//!
//! Values are knots `(t_k, V_k)` joined linearly (so `dV/dt`, which the Bouc–Wen state
//! of Eq 64 needs, is finite) and held after the last knot; before the first knot the
//! demand is 0 V (the valve starts at rest at null, like `phsv simulate`), so a non-zero
//! first value is a step. During a step from `t_k` the integrator uses `V(s − τ)` only
//! for `s − τ ≤ t_k` when it runs ahead of the communication point, so a later knot
//! never changes what it already used; when a step is longer than the delay, the held
//! value is used past `t_k` and recorded as a knot before the next value, for the same
//! reason.

/// Demand knots.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    t: Vec<f64>,
    v: Vec<f64>,
    /// Whether leading knots the integrator can no longer reach were forgotten (then the
    /// first knot is no jump and before it the first value holds).
    forgot: bool,
    /// The interval of the last evaluation: the integrator's times move little from one
    /// evaluation to the next, so the search starts there.
    hint: std::cell::Cell<usize>,
}

/// Knots forgotten at once (amortises the shift of the remaining ones).
const FORGET_BATCH: usize = 2048;

impl History {
    /// No knots yet (demand 0 V).
    pub fn new() -> Self {
        Self::default()
    }

    /// Set the demand at communication time `t` (replacing a value set at the same time).
    /// `used_until` is the latest time whose demand the integrator has already used.
    pub fn set(&mut self, t: f64, value: f64, used_until: f64) {
        if let (Some(&lt), Some(&lv)) = (self.t.last(), self.v.last()) {
            if t <= lt {
                // Same communication point: the latest value wins.
                if let Some(last) = self.v.last_mut() {
                    *last = value;
                }
                return;
            }
            if used_until > lt && used_until < t {
                self.t.push(used_until);
                self.v.push(lv);
            }
        }
        self.t.push(t);
        self.v.push(value);
        // Knots the integrator can no longer reach are not needed: every later evaluation
        // is at or after `used_until` (the integrator's time minus the delay), so the knots
        // before the last one at or below it go. Only those: a communication step far
        // below the delay keeps the whole delay's worth of knots (dropping a fixed count
        // lost the demand of a 50 ms delay at 10 µs steps).
        let reachable = self
            .t
            .partition_point(|&a| a <= used_until)
            .saturating_sub(1);
        if reachable >= FORGET_BATCH {
            self.t.drain(..reachable);
            self.v.drain(..reachable);
            self.forgot = true;
        }
    }

    /// `(V, dV/dt)` at `s` (already shifted by the delay); NaN at a time that is not a
    /// number (a failing step's, which the integrator then refuses).
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let n = self.t.len();
        if s.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        if n == 0 {
            return (0.0, 0.0);
        }
        if s < self.t[0] {
            return if self.forgot {
                (self.v[0], 0.0)
            } else {
                (0.0, 0.0)
            };
        }
        if s >= self.t[n - 1] {
            return (self.v[n - 1], 0.0);
        }
        let h = self.hint.get();
        let k = if h + 1 < n && self.t[h] <= s && s < self.t[h + 1] {
            h
        } else if h + 2 < n && self.t[h + 1] <= s && s < self.t[h + 2] {
            h + 1
        } else {
            self.t.partition_point(|&a| a <= s).saturating_sub(1)
        };
        self.hint.set(k);
        let slope = (self.v[k + 1] - self.v[k]) / (self.t[k + 1] - self.t[k]);
        (self.v[k] + slope * (s - self.t[k]), slope)
    }

    /// The one jump of the demand: at the first knot, if its value is not 0 V.
    pub fn jump(&self) -> Option<f64> {
        if self.forgot {
            return None;
        }
        match (self.t.first(), self.v.first()) {
            (Some(&t), Some(&v)) if v != 0.0 => Some(t),
            _ => None,
        }
    }

    /// Knots in `(from, to)` where the slope changes (kinks of the demand), in order.
    pub fn kinks(&self, from: f64, to: f64) -> Vec<f64> {
        let n = self.t.len();
        let lo = self.t.partition_point(|&a| a <= from);
        (lo.max(1)..n)
            .take_while(|&k| self.t[k] < to)
            .filter(|&k| {
                let before = (self.v[k] - self.v[k - 1]) / (self.t[k] - self.t[k - 1]);
                let after = if k + 1 < n {
                    (self.v[k + 1] - self.v[k]) / (self.t[k + 1] - self.t[k])
                } else {
                    0.0
                };
                (after - before).abs() > 1e-12 * (before.abs() + after.abs())
            })
            .map(|k| self.t[k])
            .collect()
    }

    /// Time of the latest knot.
    pub fn last_time(&self) -> Option<f64> {
        self.t.last().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_between_knots_held_after_and_zero_before() {
        let mut h = History::new();
        h.set(0.0, 1.0, f64::NEG_INFINITY);
        h.set(1.0, 3.0, -1.0);
        assert_eq!(h.eval(-0.1), (0.0, 0.0));
        assert_eq!(h.eval(0.5), (2.0, 2.0));
        assert_eq!(h.eval(2.0), (3.0, 0.0));
        assert_eq!(h.jump(), Some(0.0));
    }

    /// Communication steps far below the delay: every knot the delay still reaches is
    /// kept, whatever their number (a fixed cap of 4096 knots lost a 50 ms delay at
    /// 10 µs steps and gave 0 V).
    #[test]
    fn knots_within_the_delay_are_kept_however_many() {
        let (h_step, delay) = (1e-5, 0.05);
        let mut h = History::new();
        let mut k = 0u32;
        loop {
            let t = f64::from(k) * h_step;
            // A ramp of 1 V/ms that starts at 0.
            h.set(t, 1e3 * t, t - h_step - delay);
            if t > 0.2 {
                break;
            }
            k += 1;
        }
        let now = f64::from(k) * h_step;
        let (v, dv) = h.eval(now - delay);
        assert!((v - 1e3 * (now - delay)).abs() < 1e-9, "{v}");
        assert!((dv - 1e3).abs() < 1e-6, "{dv}");
        assert!(h.t.len() < 2 * FORGET_BATCH + (delay / h_step) as usize + 4);
        assert_eq!(h.jump(), None);
    }

    #[test]
    fn a_held_stretch_already_used_stays_held() {
        let mut h = History::new();
        h.set(0.0, 1.0, f64::NEG_INFINITY);
        // The integrator used the held value 1 V up to 0.6 s before the next knot at 1 s.
        h.set(1.0, 3.0, 0.6);
        assert_eq!(h.eval(0.5), (1.0, 0.0));
        let (v, dv) = h.eval(0.8);
        assert!(
            (v - 2.0).abs() < 1e-12 && (dv - 5.0).abs() < 1e-12,
            "{v} {dv}"
        );
    }
}
