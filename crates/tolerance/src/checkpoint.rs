//! Resumable studies, as the trade-off grid's checkpoints are: after every chunk the
//! samples done so far go to a [`Checkpoint`]; a run that finds them there skips them.
//! The file sink writes `NAME.partial.txt` whole and atomically, one sample per line
//! with every number as the hexadecimal bits of its `f64` (so a resumed study is the
//! same, bit for bit, as an uninterrupted one), under a first line that fingerprints
//! the study (specification, parameters, outputs, seed): a checkpoint of another study
//! is refused, not mixed in.
//!
//! The same line format carries samples between processes (the Python package's Dask
//! tasks return their samples as these lines).

use crate::ToleranceError;
use crate::evaluate::Sample;
use phsv_valve::SolverStats;
use std::path::{Path, PathBuf};

/// Where a study's finished samples are kept between chunks.
pub trait Checkpoint {
    /// The samples saved so far (none for a fresh study).
    fn load(&mut self) -> Result<Vec<Sample>, ToleranceError>;
    /// Save every sample done so far.
    fn save(&mut self, samples: &[Sample]) -> Result<(), ToleranceError>;
}

/// No checkpoint: nothing is kept.
#[derive(Debug, Default)]
pub struct NoCheckpoint;

impl Checkpoint for NoCheckpoint {
    fn load(&mut self) -> Result<Vec<Sample>, ToleranceError> {
        Ok(Vec::new())
    }
    fn save(&mut self, _: &[Sample]) -> Result<(), ToleranceError> {
        Ok(())
    }
}

/// A checkpoint file, fingerprinted.
#[derive(Debug)]
pub struct FileCheckpoint {
    path: PathBuf,
    fingerprint: String,
}

impl FileCheckpoint {
    /// The checkpoint at `path` of the study with `fingerprint` (see [`fingerprint`]).
    pub fn new(path: &Path, fingerprint: String) -> Self {
        Self {
            path: path.to_path_buf(),
            fingerprint,
        }
    }

    /// Remove the file (after the study's results are written).
    pub fn remove(&self) -> std::io::Result<()> {
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        }
    }
}

fn bad(path: &Path, message: String) -> ToleranceError {
    ToleranceError::Checkpoint {
        file: path.display().to_string(),
        message,
    }
}

impl Checkpoint for FileCheckpoint {
    fn load(&mut self) -> Result<Vec<Sample>, ToleranceError> {
        let text = match std::fs::read_to_string(&self.path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => return Err(bad(&self.path, format!("cannot read it: {e}"))),
        };
        let mut lines = text.lines();
        let head = lines.next().unwrap_or_default();
        if head != format!("phsv-tolerance-checkpoint {}", self.fingerprint) {
            return Err(bad(
                &self.path,
                "belongs to another study (its specification, parameters, outputs or seed differ); remove it to start afresh".into(),
            ));
        }
        lines
            .enumerate()
            .map(|(k, l)| from_line(l).map_err(|m| bad(&self.path, format!("line {}: {m}", k + 2))))
            .collect()
    }

    fn save(&mut self, samples: &[Sample]) -> Result<(), ToleranceError> {
        let mut s = format!("phsv-tolerance-checkpoint {}\n", self.fingerprint);
        for x in samples {
            s.push_str(&to_line(x));
            s.push('\n');
        }
        phsv_io::atomic::write_durable(&self.path, s.as_bytes())
            .map_err(|e| bad(&self.path, e.to_string()))
    }
}

/// FNV-1a (64 bit) of the study's description: a checkpoint's identity.
pub fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0u8)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

fn hex(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{:016x}", x.to_bits()))
        .collect::<Vec<_>>()
        .join(",")
}

fn unhex(s: &str) -> Result<Vec<f64>, String> {
    if s.is_empty() {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|h| {
            u64::from_str_radix(h, 16)
                .map(f64::from_bits)
                .map_err(|_| format!("`{h}` is not the hexadecimal bits of a number"))
        })
        .collect()
}

/// One sample as a line: `index TAB values TAB outputs TAB statistics TAB failure`.
pub fn to_line(s: &Sample) -> String {
    let st = s.stats;
    format!(
        "{}\t{}\t{}\t{},{},{},{},{},{}\t{}",
        s.index,
        hex(&s.values),
        hex(&s.outputs),
        st.steps,
        st.error_test_failures,
        st.newton_iterations,
        st.jacobian_setups,
        st.rhs_evaluations,
        st.jacobian_evaluations,
        s.failure
            .as_deref()
            .map(|f| f.replace(['\t', '\n', '\r'], " "))
            .unwrap_or_default()
    )
}

/// A sample from its line.
pub fn from_line(l: &str) -> Result<Sample, String> {
    let f: Vec<&str> = l.splitn(5, '\t').collect();
    if f.len() != 5 {
        return Err(format!("{} fields; a sample line has 5", f.len()));
    }
    let index = f[0]
        .parse()
        .map_err(|_| format!("index `{}` is not a whole number", f[0]))?;
    let n: Vec<usize> = f[3]
        .split(',')
        .map(|x| {
            x.parse()
                .map_err(|_| format!("statistic `{x}` is not a count"))
        })
        .collect::<Result<_, _>>()?;
    if n.len() != 6 {
        return Err(format!("{} statistics; a sample has 6", n.len()));
    }
    Ok(Sample {
        index,
        values: unhex(f[1])?,
        outputs: unhex(f[2])?,
        failure: (!f[4].is_empty()).then(|| f[4].to_string()),
        stats: SolverStats {
            steps: n[0],
            error_test_failures: n[1],
            newton_iterations: n[2],
            jacobian_setups: n[3],
            rhs_evaluations: n[4],
            jacobian_evaluations: n[5],
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample survives its line bit for bit, NaN outputs and failure text included.
    #[test]
    fn lines_round_trip() {
        let s = Sample {
            index: 42,
            values: vec![1.4e-4, -0.0, 3.0f64.sqrt()],
            outputs: vec![f64::NAN, 21.25],
            failure: Some("unstable at x: a pole".into()),
            stats: SolverStats {
                steps: 1,
                error_test_failures: 2,
                newton_iterations: 3,
                jacobian_setups: 4,
                rhs_evaluations: 5,
                jacobian_evaluations: 6,
            },
        };
        let back = from_line(&to_line(&s)).unwrap();
        assert_eq!(back.index, 42);
        assert_eq!(back.failure, s.failure);
        assert_eq!(back.stats, s.stats);
        for (a, b) in back
            .values
            .iter()
            .chain(&back.outputs)
            .zip(s.values.iter().chain(&s.outputs))
        {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(from_line("1\tzz\t\t0,0,0,0,0,0\t").is_err());
    }
}
