//! The cases of a sweep or mesh study for another engine: written with their list
//! ([`write_cases`]: every case folder and `cases.txt`, one folder per line relative to
//! the output folder — what the Python package's `phsv.cfd.run_cases` runs on a Dask
//! cluster), or as a Slurm job array ([`write_job_array`]: the same and
//! `slurm/phsv-cfd.sbatch`, `sbatch`-ready: `--array=0-(N-1)`, task `i` running line
//! `i + 1`'s `Allrun` on `solver.processes` MPI ranks (one core each), memory from the
//! largest mesh, the wall time asked
//! for, logs in `slurm/`). `phsv cfd collect` (or the same `mesh-study` command again)
//! tabulates the folders once they have run.

use crate::CfdError;
use crate::run::{write_atomic, write_case};
use crate::sweep::Planned;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Resources of each array task.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmOptions {
    /// Wall-time limit of one task, `HH:MM:SS` or `D-HH:MM:SS`.
    pub time: String,
    /// Partition (`#SBATCH --partition`), if any.
    pub partition: Option<String>,
    /// Account (`#SBATCH --account`), if any.
    pub account: Option<String>,
}

/// Memory of one task, MiB: OpenFOAM's incompressible solvers keep about 4 kB per cell
/// of a 2-D mesh (fields, matrices, GAMG levels), plus 512 MiB for the process.
pub fn memory_mib(cells: usize) -> usize {
    512 + cells.div_ceil(256)
}

fn check_time(t: &str) -> Result<(), CfdError> {
    let (days, hms) = match t.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, t),
    };
    let parts: Vec<&str> = hms.split(':').collect();
    let num = |s: &str, max: u32| {
        s.len() <= 2 && !s.is_empty() && s.parse::<u32>().is_ok_and(|v| v <= max)
    };
    let ok = days.is_none_or(|d| d.parse::<u32>().is_ok_and(|v| v <= 365))
        && parts.len() == 3
        && num(parts[0], if days.is_some() { 23 } else { 99 })
        && num(parts[1], 59)
        && num(parts[2], 59)
        && t != "00:00:00";
    if ok {
        Ok(())
    } else {
        Err(CfdError::Setting {
            key: "--slurm-time".into(),
            value: t.into(),
            allowed: "a wall time HH:MM:SS or D-HH:MM:SS (Slurm's --time), above zero".into(),
        })
    }
}

fn check_name(key: &str, v: &str) -> Result<(), CfdError> {
    if !v.is_empty()
        && v.len() <= 64
        && v.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    {
        Ok(())
    } else {
        Err(CfdError::Setting {
            key: key.into(),
            value: v.into(),
            allowed: "1 to 64 letters, digits, `_`, `-` or `.`".into(),
        })
    }
}

/// The case list of an output folder.
pub const CASE_LIST: &str = "cases.txt";

/// Write the planned cases and their list (`out/cases.txt`) into `out`; the list's path.
pub fn write_cases(planned: &[Planned], out: &Path) -> Result<PathBuf, CfdError> {
    let mut list = String::new();
    for pl in planned {
        write_case(&pl.dir, &pl.case)?;
        let rel = pl.dir.strip_prefix(out).unwrap_or(&pl.dir);
        let rel = rel.to_str().ok_or_else(|| CfdError::Setting {
            key: "--out".into(),
            value: pl.dir.display().to_string(),
            allowed: "a folder name in UTF-8 (the case list holds it)".into(),
        })?;
        let _ = writeln!(list, "{rel}");
    }
    let path = out.join(CASE_LIST);
    write_atomic(&path, list.as_bytes())?;
    Ok(path)
}

/// Write the planned cases, their list and the job array into `out`; the job script's path.
pub fn write_job_array(
    planned: &[Planned],
    out: &Path,
    o: &SlurmOptions,
) -> Result<PathBuf, CfdError> {
    check_time(&o.time)?;
    for (k, v) in [
        ("--slurm-partition", &o.partition),
        ("--slurm-account", &o.account),
    ] {
        if let Some(v) = v {
            check_name(k, v)?;
        }
    }
    write_cases(planned, out)?;
    // Absolute, so the array can be submitted from any folder.
    let out = &out.canonicalize().map_err(|e| CfdError::file(out, e))?;
    let cells = planned
        .iter()
        .map(|p| p.case.mesh.cells())
        .max()
        .unwrap_or(0);
    let ranks = planned
        .iter()
        .map(|p| p.case.spec.settings.solver.processes)
        .max()
        .unwrap_or(1);
    let n = planned.len();
    let mut s = format!(
        "#!/bin/bash\n# phsv cfd: {n} OpenFOAM cases, one per array task (submit from anywhere:\n#   sbatch {}\n# then `phsv cfd collect --out {}`, or the mesh-study command again).\n#SBATCH --job-name=phsv-cfd\n#SBATCH --array=0-{}\n#SBATCH --ntasks={}\n#SBATCH --cpus-per-task=1\n#SBATCH --mem={}M\n#SBATCH --time={}\n#SBATCH --output={}/slurm/%A_%a.out\n",
        out.join("slurm/phsv-cfd.sbatch").display(),
        out.display(),
        n.saturating_sub(1),
        ranks,
        memory_mib(cells),
        o.time,
        out.display()
    );
    if let Some(p) = &o.partition {
        let _ = writeln!(s, "#SBATCH --partition={p}");
    }
    if let Some(a) = &o.account {
        let _ = writeln!(s, "#SBATCH --account={a}");
    }
    s.push_str(
        "set -eu\n# The output folder (PHSV_CFD_ROOT overrides it when the folder has moved).\nroot=\"${PHSV_CFD_ROOT:-",
    );
    s.push_str(&out.display().to_string().replace('"', "\\\""));
    s.push_str(
        "}\"\ncd \"$root\"\n# OpenFOAM: an environment the cluster provides (module load ...) or its bashrc.\nif [ -n \"${PHSV_OPENFOAM_BASHRC:-}\" ]; then set +u; . \"$PHSV_OPENFOAM_BASHRC\"; set -u; fi\ncommand -v simpleFoam >/dev/null || { echo \"no OpenFOAM in the environment (load its module or set PHSV_OPENFOAM_BASHRC)\" >&2; exit 2; }\ncase_dir=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" cases.txt)\n[ -n \"$case_dir\" ] || { echo \"task $SLURM_ARRAY_TASK_ID: no such line in cases.txt\" >&2; exit 2; }\n# A case with its result is finished: not run again.\nif [ -f \"$case_dir/phsv-result.json\" ]; then exit 0; fi\nsh \"./$case_dir/Allrun\"\n",
    );
    let script = out.join("slurm/phsv-cfd.sbatch");
    write_atomic(&script, s.as_bytes())?;
    Ok(script)
}
