//! The HDF5 grid file: one schema for a single run, a shard and a checkpoint.
//!
//! Datasets (each with a `units` attribute): `length_ratio` [nx], `stiffness_ratio` [ny],
//! `rows` [m] (the row indices held), `bandwidth_hz` [m, nx],
//! `bandwidth_no_flow_force_hz` [m, nx], `stroke` [m, nx] (m), optional
//! `nonlinear_bandwidth_hz` [m, nx], and the scalars `guide_ratio`, `amplitude` (V) and
//! `supply_pressure` (Pa); root attributes `parameters` (the resolved parameter set as
//! TOML), `parameters_fnv1a64` (its hash), `shard` (`I/N`) and `content`. A merged file
//! holds every row and is identical, bit for bit, to the file of a single run.
//!
//! Provenance is what keeps runs apart: a checkpoint resumes, and shards merge, only when
//! their parameters, grid and shard agree.

use crate::{GridData, Shard, SweepError};
use ndarray::Array2;
use phsv_io::h5;
use std::path::Path;

/// A grid file in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct GridFile {
    /// `L_r` values (columns).
    pub length_ratios: Vec<f64>,
    /// `k_r` values (all rows of the grid, held or not).
    pub stiffness_ratios: Vec<f64>,
    /// `L_dr`.
    pub guide_ratio: f64,
    /// Demand amplitude, V.
    pub amplitude: f64,
    /// Supply pressure of the base valve, Pa.
    pub supply_pressure: f64,
    /// The resolved parameter set of the base valve (TOML).
    pub parameters: String,
    /// The shard these rows belong to ([`Shard::WHOLE`] for a whole or merged grid).
    pub shard: Shard,
    /// The rows held.
    pub data: GridData,
}

/// FNV-1a, 64 bits: a stable fingerprint of a parameter set (not a security hash).
pub fn fnv1a64(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn flat(a: &Array2<f64>) -> Vec<f64> {
    a.iter().copied().collect()
}

impl GridFile {
    /// The file's bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, SweepError> {
        let mut w = h5::Writer::new();
        let d = &self.data;
        w.attr("", "content", "phsv tradeoff grid (Eqs 138, 140)");
        w.attr("", "parameters", &self.parameters);
        w.attr(
            "",
            "parameters_fnv1a64",
            &format!("{:016x}", fnv1a64(&self.parameters)),
        );
        w.attr("", "shard", &self.shard.to_string());
        w.vector("length_ratio", &self.length_ratios, "1");
        w.vector("stiffness_ratio", &self.stiffness_ratios, "1");
        w.vector("guide_ratio", &[self.guide_ratio], "1");
        w.vector("amplitude", &[self.amplitude], "V");
        w.vector("supply_pressure", &[self.supply_pressure], "Pa");
        w.vector(
            "rows",
            &d.index.iter().map(|&r| r as f64).collect::<Vec<_>>(),
            "1",
        );
        let shape = [d.index.len(), self.length_ratios.len()];
        w.dataset("bandwidth_hz", &flat(&d.bandwidth_hz), &shape, "Hz");
        w.dataset(
            "bandwidth_no_flow_force_hz",
            &flat(&d.bandwidth_no_flow_force_hz),
            &shape,
            "Hz",
        );
        w.dataset("stroke", &flat(&d.stroke_m), &shape, "m");
        if let Some(nl) = &d.nonlinear_bandwidth_hz {
            w.dataset("nonlinear_bandwidth_hz", &flat(nl), &shape, "Hz");
        }
        Ok(w.to_bytes()?)
    }

    /// Write the file atomically.
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        Ok(phsv_io::atomic::write(path, &self.to_bytes()?)?)
    }

    /// Write the file atomically and flushed to disk, whatever
    /// [`phsv_io::atomic::set_flush_to_disk`] says: a run's result, before the checkpoint
    /// it replaces is removed.
    pub fn write_durable(&self, path: &Path) -> Result<(), SweepError> {
        Ok(phsv_io::atomic::write_durable(path, &self.to_bytes()?)?)
    }

    /// Read and check a grid file: every dataset present with the right size, row
    /// indices whole numbers inside the grid, each once.
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let name = path.display().to_string();
        let bad = |message: String| SweepError::BadFile {
            path: name.clone(),
            message,
        };
        let r = h5::Reader::open(path)?;
        if r.root_attr("content").as_deref() != Some("phsv tradeoff grid (Eqs 138, 140)") {
            return Err(bad(
                "not a phsv trade-off grid file (no `content` attribute naming it)".into(),
            ));
        }
        let parameters = r.root_attr("parameters").ok_or_else(|| {
            bad("has no `parameters` attribute (written by an older phsv?): its rows cannot be matched to a run".into())
        })?;
        let shard: Shard = r
            .root_attr("shard")
            .ok_or_else(|| bad("has no `shard` attribute".into()))?
            .parse()
            .map_err(|e| bad(format!("`shard` attribute: {e}")))?;
        let v = |n: &str| r.read(n).map(|x| x.0);
        let lr = v("length_ratio")?;
        let kr = v("stiffness_ratio")?;
        let scalar = |n: &str| -> Result<f64, SweepError> {
            let x = v(n)?;
            match x.as_slice() {
                [s] => Ok(*s),
                _ => Err(bad(format!("`{n}` holds {} values, expected 1", x.len()))),
            }
        };
        let (guide_ratio, amplitude, supply_pressure) = (
            scalar("guide_ratio")?,
            scalar("amplitude")?,
            scalar("supply_pressure")?,
        );
        if lr.is_empty() || kr.is_empty() {
            return Err(bad(format!(
                "empty grid axes (length_ratio {} values, stiffness_ratio {})",
                lr.len(),
                kr.len()
            )));
        }
        let raw = v("rows")?;
        let mut index = Vec::with_capacity(raw.len());
        for (k, &x) in raw.iter().enumerate() {
            if !(x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < kr.len() as f64) {
                return Err(bad(format!(
                    "`rows`[{k}] = {x} is not a row of this grid (whole numbers 0..{})",
                    kr.len()
                )));
            }
            index.push(x as usize);
        }
        if let Some(k) = (1..index.len()).find(|&k| index[k] <= index[k - 1]) {
            return Err(bad(format!(
                "`rows` not strictly increasing at {k} ({} after {}): duplicated or unsorted rows",
                index[k],
                index[k - 1]
            )));
        }
        let nx = lr.len();
        let grid = |n: &str| -> Result<Array2<f64>, SweepError> {
            let d = v(n)?;
            if d.len() != index.len() * nx {
                return Err(bad(format!(
                    "`{n}` holds {} values for {} rows x {nx}",
                    d.len(),
                    index.len()
                )));
            }
            Array2::from_shape_vec((index.len(), nx), d).map_err(|e| bad(format!("`{n}`: {e}")))
        };
        // Every value is checked, not only the indices: a row edited to NaN, infinity or a
        // negative bandwidth is no result of this program and must not be resumed or merged.
        let checked = |n: &str, positive: bool| -> Result<Array2<f64>, SweepError> {
            let a = grid(n)?;
            for ((k, j), &x) in a.indexed_iter() {
                if !(x.is_finite() && (!positive || x > 0.0)) {
                    return Err(bad(format!(
                        "`{n}`[row {}, column {j}] = {x}: a {} is finite{}; the file was not written whole by phsv tradeoff",
                        index[k],
                        if positive { "bandwidth" } else { "stroke" },
                        if positive { " and > 0 Hz" } else { "" }
                    )));
                }
            }
            Ok(a)
        };
        let nonlinear = if r
            .datasets("")?
            .iter()
            .any(|d| d == "nonlinear_bandwidth_hz")
        {
            Some(checked("nonlinear_bandwidth_hz", true)?)
        } else {
            None
        };
        Ok(Self {
            data: GridData {
                bandwidth_hz: checked("bandwidth_hz", true)?,
                bandwidth_no_flow_force_hz: checked("bandwidth_no_flow_force_hz", true)?,
                stroke_m: checked("stroke", false)?,
                nonlinear_bandwidth_hz: nonlinear,
                index,
            },
            length_ratios: lr,
            stiffness_ratios: kr,
            guide_ratio,
            amplitude,
            supply_pressure,
            parameters,
            shard,
        })
    }

    /// Whether `other` is a file of the same grid (parameters, axes, scalars, columns);
    /// the error says what differs.
    pub fn same_grid(&self, other: &GridFile) -> Result<(), String> {
        if self.parameters != other.parameters {
            let (a, b) = (&self.parameters, &other.parameters);
            let differ = a
                .lines()
                .zip(b.lines())
                .find(|(x, y)| x != y)
                .map(|(x, y)| format!(" (first difference: `{x}` vs `{y}`)"))
                .unwrap_or_default();
            return Err(format!(
                "made with other parameters (fingerprints {:016x} vs {:016x}){differ}",
                fnv1a64(a),
                fnv1a64(b)
            ));
        }
        if self.length_ratios != other.length_ratios {
            return Err("the L_r axis differs".into());
        }
        if self.stiffness_ratios != other.stiffness_ratios {
            return Err("the k_r axis differs".into());
        }
        let bits = |a: f64, b: f64| a.to_bits() == b.to_bits();
        if !bits(self.guide_ratio, other.guide_ratio) {
            return Err(format!(
                "L_dr {} vs {}",
                self.guide_ratio, other.guide_ratio
            ));
        }
        if !bits(self.amplitude, other.amplitude) {
            return Err(format!(
                "amplitude {} vs {} V",
                self.amplitude, other.amplitude
            ));
        }
        if !bits(self.supply_pressure, other.supply_pressure) {
            return Err(format!(
                "supply pressure {} vs {} Pa",
                self.supply_pressure, other.supply_pressure
            ));
        }
        if self.data.nonlinear_bandwidth_hz.is_some() != other.data.nonlinear_bandwidth_hz.is_some()
        {
            return Err("one has the nonlinear column, the other not".into());
        }
        Ok(())
    }
}
