//! Bandwidth figures of a frequency response: the −3 dB crossing relative to the
//! low-frequency gain and the −90° crossing, interpolated between points or refined by
//! further simulations.

use super::sine::{SteppedSine, sine_point};
use super::{Bandwidth, BodePoint, MINUS_3DB, log_frequencies};
use crate::ValveError;
use crate::model::ValveModel;
use crate::simulate::SolverStats;
use rayon::prelude::*;
use std::cell::Cell;

/// First index where `v` crosses `level` downwards.
fn first_crossing(v: &[f64], level: f64) -> Option<usize> {
    (1..v.len()).find(|&k| v[k - 1] >= level && v[k] < level)
}

/// The one interpolation rule of a crossing between sampled points: the first
/// frequency where `v` falls through `level` (from `>= level` to `< level`), linear in
/// `v` against log-frequency. The −3 dB crossing is taken on the magnitude ratio re the
/// first point against [`MINUS_3DB`], wherever it is read (bandwidths, figures).
pub fn crossing(f: &[f64], v: &[f64], level: f64) -> Option<f64> {
    let k = first_crossing(v, level)?;
    let (a, b) = (f[k - 1].ln(), f[k].ln());
    let s = (level - v[k - 1]) / (v[k] - v[k - 1]);
    Some((a + s * (b - a)).exp())
}

/// [`crossing`], or an error naming the range searched.
fn interpolate_crossing(f: &[f64], v: &[f64], level: f64, what: &str) -> Result<f64, ValveError> {
    crossing(f, v, level).ok_or_else(|| ValveError::Response {
        message: format!(
            "no {what} crossing between {} and {} Hz",
            f.first().copied().unwrap_or(0.0),
            f.last().copied().unwrap_or(0.0)
        ),
    })
}

/// The phases of `points` (with the delay) with the pure delay `delay` s removed:
/// `φ + 360 f τ`, the valve's own phase lag.
pub fn phase_without_delay(points: &[BodePoint], delay: f64) -> Vec<f64> {
    points
        .iter()
        .map(|p| p.phase_deg + 360.0 * p.frequency_hz * delay)
        .collect()
}

/// The −90° crossing of the valve's own phase lag (`delay` s removed), interpolated
/// between `points`; `None` when it does not cross within them.
pub fn phase_90_without_delay(points: &[BodePoint], delay: f64) -> Option<f64> {
    let f: Vec<f64> = points.iter().map(|p| p.frequency_hz).collect();
    crossing(&f, &phase_without_delay(points, delay), -90.0)
}

/// Bandwidth figures read from a response (phases with the pure delay `delay` s) by
/// interpolation between its points.
pub fn bandwidth_interpolated(points: &[BodePoint], delay: f64) -> Result<Bandwidth, ValveError> {
    let f: Vec<f64> = points.iter().map(|p| p.frequency_hz).collect();
    let g0 = points.first().map(|p| p.magnitude).unwrap_or(f64::NAN);
    let mag: Vec<f64> = points.iter().map(|p| p.magnitude / g0).collect();
    let ph: Vec<f64> = points.iter().map(|p| p.phase_deg).collect();
    Ok(Bandwidth {
        low_frequency_gain: g0,
        bandwidth_3db_hz: interpolate_crossing(&f, &mag, MINUS_3DB, "-3 dB")?,
        phase_90_hz: interpolate_crossing(&f, &ph, -90.0, "-90 degree")?,
        phase_90_without_delay_hz: phase_90_without_delay(points, delay),
    })
}

/// Root of `g` in `[a, b]` (sign change) by the Illinois false-position method on
/// log-frequency, to `tol` Hz: it stops when the bracket is narrower than `tol` or the
/// estimate moved by less than `tol` since the last evaluated point (the iterates converge
/// superlinearly, each correction bounding the remaining error from above).
fn refine(
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
    tol: f64,
    g: &dyn Fn(f64) -> Result<f64, ValveError>,
) -> Result<f64, ValveError> {
    let mut side = 0;
    for _ in 0..REFINE_ITERATIONS {
        let (la, lb) = (a.ln(), b.ln());
        let c = (lb - gb * (lb - la) / (gb - ga)).exp();
        if (b - a).abs() < tol || (c - b).abs() < tol {
            return Ok(c);
        }
        let gc = g(c)?;
        if gc * gb < 0.0 {
            a = b;
            ga = gb;
            side = 0;
        } else if side == 1 {
            ga *= 0.5;
        } else {
            side = 1;
        }
        b = c;
        gb = gc;
        if gc.abs() < 1e-9 {
            return Ok(c);
        }
    }
    Err(ValveError::Response {
        message: format!(
            "the crossing did not converge to {tol} Hz in {REFINE_ITERATIONS} refinements: last bracket [{a}, {b}] Hz"
        ),
    })
}

/// Most refinements of one crossing (the Illinois iterates converge superlinearly: a
/// crossing takes 4–8).
const REFINE_ITERATIONS: usize = 40;

/// Stepped-sine bandwidth: a coarse sweep, then each crossing refined with further
/// simulations to `tol_hz`.
pub fn bandwidth_stepped(
    model: &ValveModel,
    cfg: &SteppedSine,
    points: &[BodePoint],
    tol_hz: f64,
) -> Result<Bandwidth, ValveError> {
    let tau = model.params().drive.delay;
    let coarse = bandwidth_interpolated(points, tau)?;
    let g0 = coarse.low_frequency_gain;
    let f: Vec<f64> = points.iter().map(|p| p.frequency_hz).collect();
    let mag: Vec<f64> = points.iter().map(|p| p.magnitude / g0).collect();
    let ph: Vec<f64> = points.iter().map(|p| p.phase_deg).collect();
    let km = first_crossing(&mag, MINUS_3DB).unwrap_or(1);
    let kp = first_crossing(&ph, -90.0).unwrap_or(1);
    let gm = |x: f64| sine_point(model, cfg, x).map(|(g, _, _)| g / g0 - MINUS_3DB);
    // The phase at the crossing is near -90 deg: choose the branch closest to the
    // coarse phase there.
    let gp = |x: f64| {
        sine_point(model, cfg, x).map(|(_, p, _)| {
            let mut d = p.to_degrees() - 360.0 * x * tau;
            while d > 0.0 {
                d -= 360.0;
            }
            while d < -270.0 {
                d += 360.0;
            }
            d + 90.0
        })
    };
    // The valve's own lag (the delay left out), refined the same way where it crosses.
    let own = phase_without_delay(points, tau);
    let ko = first_crossing(&own, -90.0);
    let go = |x: f64| {
        sine_point(model, cfg, x).map(|(_, p, _)| {
            let mut d = p.to_degrees();
            while d > 0.0 {
                d -= 360.0;
            }
            while d < -270.0 {
                d += 360.0;
            }
            d + 90.0
        })
    };
    let (bw, (p90, p90_own)) = rayon::join(
        || {
            refine(
                f[km - 1],
                f[km],
                mag[km - 1] - MINUS_3DB,
                mag[km] - MINUS_3DB,
                tol_hz,
                &gm,
            )
        },
        || {
            rayon::join(
                || {
                    refine(
                        f[kp - 1],
                        f[kp],
                        ph[kp - 1] + 90.0,
                        ph[kp] + 90.0,
                        tol_hz,
                        &gp,
                    )
                },
                || {
                    ko.map(|k| {
                        refine(
                            f[k - 1],
                            f[k],
                            own[k - 1] + 90.0,
                            own[k] + 90.0,
                            tol_hz,
                            &go,
                        )
                    })
                    .transpose()
                },
            )
        },
    );
    Ok(Bandwidth {
        low_frequency_gain: g0,
        bandwidth_3db_hz: bw?,
        phase_90_hz: p90?,
        phase_90_without_delay_hz: p90_own?,
    })
}

/// Only the −3 dB bandwidth by stepped sine (a coarse sweep of `points` frequencies from
/// 1 Hz to 1 kHz, then the crossing refined by further simulations to `tol_hz`): for sweeps
/// over designs whose phase need not reach −90° below 1 kHz. The coarse sweep stops at its
/// first point below −3 dB, which fixes the first crossing.
pub fn bandwidth_3db_stepped(
    model: &ValveModel,
    cfg: &SteppedSine,
    points: usize,
    tol_hz: f64,
) -> Result<f64, ValveError> {
    bandwidth_3db_stepped_with_stats(model, cfg, points, tol_hz).map(|r| r.0)
}

/// [`bandwidth_3db_stepped`] with the integrator statistics summed over its simulations.
pub fn bandwidth_3db_stepped_with_stats(
    model: &ValveModel,
    cfg: &SteppedSine,
    points: usize,
    tol_hz: f64,
) -> Result<(f64, SolverStats), ValveError> {
    bandwidth_3db(
        model,
        cfg,
        points,
        tol_hz,
        rayon::current_num_threads().max(1),
    )
}

/// [`bandwidth_3db_stepped_with_stats`] of several valves (e.g. the designs of a trade-off
/// grid), in parallel over the valves, each valve's frequencies one after the other (so
/// no frequency past a valve's first point below −3 dB is simulated). `progress` is
/// called once per finished valve. The results are in the order of `models`, each
/// bandwidth the same, bit for bit, as [`bandwidth_3db_stepped`] of that valve (the
/// statistics count the simulations made, which are fewer).
pub fn bandwidths_3db_stepped(
    models: &[ValveModel],
    cfg: &SteppedSine,
    points: usize,
    tol_hz: f64,
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<(f64, SolverStats), ValveError>> {
    models
        .par_iter()
        .map(|m| {
            let r = bandwidth_3db(m, cfg, points, tol_hz, 1);
            progress();
            r
        })
        .collect()
}

/// Widest bracket a guided search grows to: from the guess by this factor at each side.
const NEAR_SPAN: f64 = 8.0;

/// The −3 dB bandwidth found from a guess (e.g. the linearisation's): the reference gain
/// at 1 Hz as [`bandwidth_3db_stepped`] takes it, then a bracket grown geometrically from
/// the guess (a first step of 5 %, each further one twice the last in log-frequency, at
/// most ×[`NEAR_SPAN`] each way, within 1 Hz to 1 kHz) and
/// refined to `tol_hz` by the same false-position iteration. Each frequency fits one
/// settled period (the sweep fits two; the 1 Hz reference settles one period, the sweep
/// three), which gives the same gain to the integrator's tolerance. It simulates 4 to 8 sines
/// where the coarse sweep simulates 9 to 16, so a Monte-Carlo study affords it per
/// sample. It finds the crossing next to the guess: where the gain crosses −3 dB more
/// than once (a resonance peak above −3 dB after a dip), that may not be the first one,
/// which [`bandwidth_3db_stepped`] reports; the two agree wherever the gain falls through
/// −3 dB once.
pub fn bandwidth_3db_near(
    model: &ValveModel,
    cfg: &SteppedSine,
    guess_hz: f64,
    tol_hz: f64,
) -> Result<(f64, SolverStats), ValveError> {
    if !(guess_hz.is_finite() && guess_hz > 0.0) {
        return Err(ValveError::BadInput {
            message: format!("bandwidth guess {guess_hz} Hz must be finite and > 0"),
        });
    }
    let stats = Cell::new(SolverStats::default());
    // One fitted period per frequency: the fit of the fundamental over a whole period of
    // the settled (periodic) response is the fit over two, to the integrator's tolerance.
    let one_period = SteppedSine {
        measure_cycles: 1.0,
        ..*cfg
    };
    let point = |x: f64| {
        sine_point(model, &one_period, x).map(|(g, _, st)| {
            let mut s = stats.get();
            s += st;
            stats.set(s);
            g
        })
    };
    // The 1 Hz reference also settles for one period only: the valve's slowest time
    // constant is milliseconds (the settling floor `min_settle` is 10 of them), so the
    // two further periods the sweep settles there change its gain only by the
    // integrator's tolerance, and they are the longest simulation of the search.
    let reference = SteppedSine {
        settle_cycles: 0.0,
        ..one_period
    };
    let g0 = sine_point(model, &reference, 1.0).map(|(g, _, st)| {
        stats.set(st);
        g
    })?;
    let level = |x: f64| point(x).map(|g| g / g0 - MINUS_3DB);
    let (lo_end, hi_end) = (
        (guess_hz / NEAR_SPAN).max(1.0),
        (guess_hz * NEAR_SPAN).min(1000.0),
    );
    let mut a = guess_hz.clamp(lo_end, hi_end);
    let mut ga = level(a)?;
    // Above the level: step up in frequency; below it: step down. The first step is
    // 5 % (a good guess is bracketed at once, and the bracket is narrow); each further
    // step doubles the last in log-frequency.
    let mut step = 1.05f64.ln();
    let up = ga > 0.0;
    loop {
        let b = (a * if up { step.exp() } else { (-step).exp() }).clamp(lo_end, hi_end);
        if (b - a).abs() <= f64::EPSILON * a {
            return Err(ValveError::Response {
                message: format!(
                    "no -3 dB crossing between {lo_end:.4} and {hi_end:.4} Hz (within x{NEAR_SPAN} of the guess {guess_hz:.4} Hz; the gain there is {:.3} of the 1 Hz gain)",
                    ga + MINUS_3DB
                ),
            });
        }
        let gb = level(b)?;
        if ga * gb <= 0.0 {
            let (lo, hi, glo, ghi) = if a < b {
                (a, b, ga, gb)
            } else {
                (b, a, gb, ga)
            };
            let bw = refine(lo, hi, glo, ghi, tol_hz, &level)?;
            return Ok((bw, stats.get()));
        }
        a = b;
        ga = gb;
        step *= 2.0;
    }
}

/// The −3 dB bandwidth with the coarse sweep simulated `batch` frequencies at a time.
fn bandwidth_3db(
    model: &ValveModel,
    cfg: &SteppedSine,
    points: usize,
    tol_hz: f64,
    batch: usize,
) -> Result<(f64, SolverStats), ValveError> {
    let f = log_frequencies(1.0, 1000.0, points.max(8));
    // The coarse sweep in increasing frequency, `batch` points at a time, up to the first
    // point below -3 dB: the points above it cannot change the first crossing, and they
    // are the most expensive (many steps per second).
    let mut mag: Vec<f64> = Vec::with_capacity(f.len());
    let mut sweep_stats = SolverStats::default();
    let mut g0 = f64::NAN;
    let mut found = None;
    for chunk in f.chunks(batch.max(1)) {
        let raw: Vec<(f64, f64, SolverStats)> = chunk
            .par_iter()
            .map(|&x| sine_point(model, cfg, x))
            .collect::<Result<_, _>>()?;
        for (g, _, st) in raw {
            sweep_stats += st;
            if mag.is_empty() {
                g0 = g;
            }
            mag.push(g / g0);
        }
        found = first_crossing(&mag, MINUS_3DB);
        if found.is_some() {
            break;
        }
    }
    let stats = Cell::new(sweep_stats);
    let k = found.ok_or_else(|| ValveError::Response {
        message: format!(
            "no -3 dB crossing between 1 and 1000 Hz (gain at 1 kHz is {:.3} of the 1 Hz gain)",
            mag[mag.len() - 1]
        ),
    })?;
    let gm = |x: f64| {
        sine_point(model, cfg, x).map(|(g, _, st)| {
            let mut s = stats.get();
            s += st;
            stats.set(s);
            g / g0 - MINUS_3DB
        })
    };
    let bw = refine(
        f[k - 1],
        f[k],
        mag[k - 1] - MINUS_3DB,
        mag[k] - MINUS_3DB,
        tol_hz,
        &gm,
    )?;
    Ok((bw, stats.get()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::stepped_sine;
    use phsv_params::{Source, load};
    use std::cell::Cell;

    /// On a first-order roll-off (the reduced model's shape, -3 dB at 47.3 Hz) bracketed
    /// by two coarse points the refined crossing is within a tenth of `tol` of the exact
    /// one, after at most three evaluations.
    #[test]
    fn refine_meets_its_tolerance_in_few_evaluations() {
        let f0 = 47.3;
        let exact = f0 * (1.0 / (MINUS_3DB * MINUS_3DB) - 1.0).sqrt();
        let calls = Cell::new(0);
        let g = |f: f64| {
            calls.set(calls.get() + 1);
            Ok(1.0 / (1.0 + (f / f0).powi(2)).sqrt() - MINUS_3DB)
        };
        let (a, b) = (39.8107, 63.0957);
        let root = refine(a, b, g(a).unwrap(), g(b).unwrap(), 0.05, &g).unwrap();
        assert!((root - exact).abs() < 0.1 * 0.05, "{root} vs {exact}");
        assert!(calls.get() - 2 <= 3, "{} evaluations", calls.get() - 2);
    }

    /// The batched bandwidths are those of the valves one by one, bit for bit, in order.
    #[test]
    fn batched_bandwidths_are_the_single_ones() {
        let p = load(&Source::Default, &[]).unwrap();
        let models: Vec<ValveModel> = [0.9, 1.0, 1.3]
            .iter()
            .map(|s| {
                let mut q = p.clone();
                q.operating.supply_pressure *= s;
                ValveModel::new(&q).unwrap()
            })
            .collect();
        let cfg = SteppedSine::new(30.0);
        let batch = bandwidths_3db_stepped(&models, &cfg, 16, 0.05, &|| {});
        for (m, b) in models.iter().zip(batch) {
            let single = bandwidth_3db_stepped(m, &cfg, 16, 0.05).unwrap();
            assert_eq!(b.unwrap().0.to_bits(), single.to_bits());
        }
    }

    /// Stopping the coarse sweep at its first point below -3 dB gives the bandwidth of the
    /// whole sweep exactly (the same first crossing, refined by the same simulations), for
    /// the base valve and a softer, slower design.
    #[test]
    fn early_stop_gives_the_full_sweeps_bandwidth() {
        for sets in [
            vec![],
            vec!["bimorph.free_length=0.04", "deflector.guide_length=0.012"],
        ] {
            let m = ValveModel::new(&load(&Source::Default, &sets).unwrap()).unwrap();
            let cfg = SteppedSine::new(30.0);
            let f = log_frequencies(1.0, 1000.0, 16);
            let pts = stepped_sine(&m, &cfg, &f, &|| {}).unwrap();
            let g0 = pts[0].magnitude;
            let mag: Vec<f64> = pts.iter().map(|p| p.magnitude / g0).collect();
            let k = first_crossing(&mag, MINUS_3DB).unwrap();
            let gm = |x: f64| sine_point(&m, &cfg, x).map(|(g, _, _)| g / g0 - MINUS_3DB);
            let full = refine(
                f[k - 1],
                f[k],
                mag[k - 1] - MINUS_3DB,
                mag[k] - MINUS_3DB,
                0.05,
                &gm,
            )
            .unwrap();
            let (early, _) = bandwidth_3db_stepped_with_stats(&m, &cfg, 16, 0.05).unwrap();
            assert_eq!(early.to_bits(), full.to_bits(), "{early} vs {full} Hz");
        }
    }

    /// The guided search finds the coarse sweep's crossing to within both tolerances,
    /// from the linearisation's guess and from guesses 40 % off on either side, at 70 and
    /// 140 bar, with fewer sine simulations than the sweep (the statistics count them).
    #[test]
    fn guided_search_finds_the_sweeps_crossing_with_fewer_simulations() {
        for (bar, volts) in [(140.0, 30.0), (70.0, 22.5)] {
            let set = format!("operating.supply_pressure={}", bar * 1e5);
            let m = ValveModel::new(&load(&Source::Default, &[set.as_str()]).unwrap()).unwrap();
            let cfg = SteppedSine::new(volts);
            let (swept, st_sweep) = bandwidth_3db_stepped_with_stats(&m, &cfg, 16, 1e-3).unwrap();
            let linear = crate::linear::analyse(&m)
                .unwrap()
                .bandwidth
                .bandwidth_3db_hz;
            for (k, guess) in [linear, 0.6 * swept, 1.4 * swept].into_iter().enumerate() {
                let (near, st) = bandwidth_3db_near(&m, &cfg, guess, 1e-3).unwrap();
                assert!(
                    (near - swept).abs() < 2e-3,
                    "{bar} bar: guess {guess} Hz gives {near} Hz, the sweep {swept} Hz"
                );
                if k == 0 {
                    assert!(st.steps < st_sweep.steps, "{st:?} vs {st_sweep:?}");
                }
            }
        }
    }

    /// Crossings interpolate linearly against log-frequency: half way down a decade is
    /// its geometric middle; no fall through the level is no crossing.
    #[test]
    fn crossings_interpolate_in_log_frequency() {
        let f = [10.0, 100.0];
        let c = crossing(&f, &[0.0, -6.0], -3.0).unwrap();
        assert!((c - 10f64.powf(1.5)).abs() < 1e-9);
        assert!(crossing(&f, &[0.0, -1.0], -3.0).is_none());
    }
}
