//! What a CFD engineer checks beside the force: the statistical error of a time average
//! (batch means), the transit time of the slowest path through the section, the wall
//! resolution (y+) and the cavitation region.

use crate::CfdError;
use crate::parse::function_object_file;
use std::path::{Path, PathBuf};

/// Batches of the batch-means estimate (Law & Kelton: 10 to 30 batches of a stationary
/// record; with fewer than 10 samples per batch no estimate is made).
pub const BATCHES: usize = 10;

/// Standard error of the time-weighted mean of `v` over `t >= t0` by batch means: the
/// window cut into [`BATCHES`] equal-time batches, `SE = sd(batch means) / sqrt(B)`
/// (valid when a batch is longer than the record's correlation time, so the batch means
/// are nearly independent). `None` when the window holds fewer than 10 samples per batch.
pub fn batch_means_error(t: &[f64], v: &[f64], t0: f64) -> Option<f64> {
    let pts: Vec<(f64, f64, f64)> = t
        .windows(2)
        .zip(&v[1..])
        .filter(|(w, _)| w[0] >= t0)
        .map(|(w, &x)| (w[0], w[1] - w[0], x))
        .collect();
    if pts.len() < 10 * BATCHES {
        return None;
    }
    let (start, end) = (pts[0].0, pts[pts.len() - 1].0 + pts[pts.len() - 1].1);
    let span = end - start;
    if span.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let mut sum = [0.0; BATCHES];
    let mut wsum = [0.0; BATCHES];
    for &(ti, dt, x) in &pts {
        let b = (((ti - start) / span) * BATCHES as f64) as usize;
        let b = b.min(BATCHES - 1);
        sum[b] += dt * x;
        wsum[b] += dt;
    }
    if wsum.iter().any(|w| *w <= 0.0) {
        return None;
    }
    let means: Vec<f64> = sum.iter().zip(&wsum).map(|(s, w)| s / w).collect();
    let m = means.iter().sum::<f64>() / BATCHES as f64;
    let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (BATCHES - 1) as f64;
    Some((var / BATCHES as f64).sqrt())
}

/// The latest numbered time folder of `dir` holding `field`.
fn latest_with(dir: &Path, field: &str) -> Option<PathBuf> {
    let mut best: Option<(f64, PathBuf)> = None;
    for e in std::fs::read_dir(dir).ok()?.flatten() {
        let name = e.file_name();
        let Some(t) = name.to_str().and_then(|s| s.parse::<f64>().ok()) else {
            continue;
        };
        if t > 0.0 && e.path().join(field).is_file() && best.as_ref().is_none_or(|b| t > b.0) {
            best = Some((t, e.path()));
        }
    }
    best.map(|b| b.1.join(field))
}

/// The internal values of an ASCII `volScalarField` file (`uniform X` gives `[X]`).
pub fn parse_scalar_field(text: &str, file: &Path) -> Result<Vec<f64>, CfdError> {
    let err = |message: String| CfdError::Parse {
        file: file.to_path_buf(),
        line: 0,
        message,
    };
    let at = text
        .find("internalField")
        .ok_or_else(|| err("no internalField".into()))?;
    let rest = &text[at + "internalField".len()..];
    let rest = rest.trim_start();
    if let Some(u) = rest.strip_prefix("uniform") {
        let v = u.trim_start().split(';').next().unwrap_or("").trim();
        return v
            .parse::<f64>()
            .map(|x| vec![x])
            .map_err(|_| err(format!("uniform value `{v}` is not a number")));
    }
    let open = rest
        .find('(')
        .ok_or_else(|| err("no list of values after internalField".into()))?;
    let n: usize = rest[..open]
        .split_whitespace()
        .last()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| err("no value count before the list".into()))?;
    if n > 100_000_000 {
        return Err(err(format!(
            "{n} values: more than any case this crate writes"
        )));
    }
    let body = &rest[open + 1..];
    let close = body
        .find(')')
        .ok_or_else(|| err("the list of values is not closed".into()))?;
    let vals: Vec<f64> = body[..close]
        .split_whitespace()
        .map(|s| s.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| err(format!("a value is not a number: {e}")))?;
    if vals.len() != n {
        return Err(err(format!(
            "{} values where the count says {n}",
            vals.len()
        )));
    }
    Ok(vals)
}

/// The cavitation region of a finished run in `dir`: the fraction of the section's area
/// where the absolute pressure `P_r + rho p` (the window mean `pMean` of a time-resolved
/// run, else the last `p`) is below `p_vapour`. `None` when the fields were not written
/// (a case made before they were).
pub fn cavitating_fraction(
    dir: &Path,
    p_r: f64,
    rho: f64,
    p_vapour: f64,
) -> Result<Option<f64>, CfdError> {
    let Some(pf) = latest_with(dir, "pMean").or_else(|| latest_with(dir, "p")) else {
        return Ok(None);
    };
    let Some(vf) = latest_with(dir, "V") else {
        return Ok(None);
    };
    let read = |f: &Path| -> Result<Vec<f64>, CfdError> {
        let t = std::fs::read_to_string(f).map_err(|e| CfdError::file(f, e))?;
        parse_scalar_field(&t, f)
    };
    let (p, v) = (read(&pf)?, read(&vf)?);
    if p.len() != v.len() && p.len() != 1 {
        return Err(CfdError::Parse {
            file: pf,
            line: 0,
            message: format!(
                "{} pressures for {} cell volumes ({})",
                p.len(),
                v.len(),
                vf.display()
            ),
        });
    }
    let total: f64 = v.iter().sum();
    let below: f64 = v
        .iter()
        .enumerate()
        .filter(|(i, _)| p_r + rho * p[(*i).min(p.len() - 1)] < p_vapour)
        .map(|(_, v)| v)
        .sum();
    Ok((total > 0.0).then(|| below / total))
}

/// y+ of the first cells on the `deflector` patch at the last written time: (largest,
/// area-weighted mean), from the `yPlus` function object. `None` when it was not run.
pub fn deflector_y_plus(dir: &Path) -> Result<Option<(f64, f64)>, CfdError> {
    let Ok(f) = function_object_file(dir, "yPlus", "yPlus.dat") else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(&f).map_err(|e| CfdError::file(&f, e))?;
    // Rows: time, patch, min, max, average.
    let last = text
        .lines()
        .rev()
        .filter(|l| !l.trim_start().starts_with('#'))
        .find_map(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            (c.len() >= 5 && c[1] == "deflector")
                .then(|| (c[3].parse::<f64>(), c[4].parse::<f64>()))
        });
    match last {
        Some((Ok(max), Ok(mean))) => Ok(Some((max, mean))),
        Some(_) => Err(CfdError::Parse {
            file: f,
            line: 0,
            message: "a y+ value of the deflector patch is not a number".into(),
        }),
        None => Ok(None),
    }
}
