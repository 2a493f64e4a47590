//! A grid of cases over deflector displacement × supply pressure: one folder (one
//! OpenFOAM run) per case, run locally by a pool of workers — or anywhere, e.g. as the
//! tasks of a cluster job array running each folder's `Allrun` — and collected into
//! the jet table. Resumable: a finished case (its `phsv-result.json` matching its
//! files) is never run again.

use crate::CfdError;
use crate::case::{CaseFiles, CaseSpec, generate};
use crate::result::{CaseResult, assess_case};
use crate::run::{OpenFoam, Origin, SPEC_FILE, finished, run_case, store};
use crate::settings::CfdSettings;
use crate::study::MeshStudy;
use phsv_params::ValveParams;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Folder name of a case: `ps140.0bar_xd+025.00um` (sorts by pressure, then x_d).
pub fn case_name(x_d: f64, p_s: f64) -> String {
    format!(
        "ps{:05.1}bar_xd{:+07.2}um",
        p_s / phsv_params::BAR,
        x_d * 1e6
    )
}

/// Most cases one sweep plans (each is generated in memory before any runs).
pub const MAX_CASES: usize = 10_000;

/// One planned case.
#[derive(Debug, Clone)]
pub struct Planned {
    /// Its folder.
    pub dir: PathBuf,
    /// Its files.
    pub case: CaseFiles,
}

/// Plan the grid `x_d × p_s` in `out`: every case generated (and checked) before any
/// is run.
pub fn plan(
    p: &ValveParams,
    s: &CfdSettings,
    x_d: &[f64],
    p_s: &[f64],
    out: &Path,
) -> Result<Vec<Planned>, CfdError> {
    let n = x_d.len().saturating_mul(p_s.len());
    if n == 0 || n > MAX_CASES {
        return Err(CfdError::Setting {
            key: "--x-d × --pressures".into(),
            value: format!("{} × {} = {n} cases", x_d.len(), p_s.len()),
            allowed: format!("between 1 and {MAX_CASES} cases"),
        });
    }
    let mut v = Vec::with_capacity(n);
    for &ps in p_s {
        for &x in x_d {
            let spec = CaseSpec::new(p, s, x, ps)?;
            v.push(Planned {
                dir: out.join(case_name(x, ps)),
                case: generate(&spec)?,
            });
        }
    }
    Ok(v)
}

/// The cases found in a sweep folder: folder and result (or why there is none).
pub type Collected = Vec<(PathBuf, Result<CaseResult, CfdError>)>;

/// What happened to one case.
#[derive(Debug)]
pub struct Outcome {
    /// Index in the plan.
    pub index: usize,
    /// Its folder.
    pub dir: PathBuf,
    /// The result (converged or not), or the error that stopped the run.
    pub result: Result<(CaseResult, Origin), CfdError>,
}

/// Progress of a sweep, for a progress bar.
#[derive(Debug, Clone, Copy)]
pub enum Event<'a> {
    /// A case started (index, folder).
    Started(usize, &'a Path),
    /// A case finished (index, converged or not; `None`: it failed to run).
    Finished(usize, Option<&'a CaseResult>, Origin),
}

/// Run the planned cases with `jobs` workers. Every case runs (a failure or a
/// non-converged case does not stop the others); outcomes in plan order.
pub fn run_all(
    of: &OpenFoam,
    planned: &[Planned],
    jobs: usize,
    on: &(dyn Fn(Event) + Sync),
) -> Vec<Outcome> {
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<Outcome>> = Mutex::new(Vec::with_capacity(planned.len()));
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, planned.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(pl) = planned.get(i) else { break };
                    on(Event::Started(i, &pl.dir));
                    let result = run_case(of, &pl.dir, &pl.case);
                    match &result {
                        Ok((r, how)) => on(Event::Finished(i, Some(r), *how)),
                        Err(_) => on(Event::Finished(i, None, Origin::Ran)),
                    }
                    let o = Outcome {
                        index: i,
                        dir: pl.dir.clone(),
                        result,
                    };
                    if let Ok(mut d) = done.lock() {
                        d.push(o);
                    }
                }
            });
        }
    });
    let mut v = done.into_inner().unwrap_or_else(|e| e.into_inner());
    v.sort_by_key(|o| o.index);
    v
}

/// The results in a sweep folder: every case folder (one holding `phsv-case.json`)
/// with its stored result, or — for a case run elsewhere with `Allrun` — its outputs
/// parsed and assessed now (and the result stored). Folders whose run has not
/// finished are listed as errors. With other [`Tolerances`], every finished case is
/// judged again from its outputs with them (the stored results are left as they are;
/// each result records the tolerances it was judged with).
pub fn collect(out: &Path, t: Tolerances) -> Result<Collected, CfdError> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(out)
        .map_err(|e| CfdError::file(out, e))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.join(SPEC_FILE).is_file())
        .collect();
    dirs.sort();
    let mut v = Vec::new();
    for d in dirs {
        let r = collect_one(&d).and_then(|r| rejudge(&d, &r, t));
        v.push((d, r));
    }
    Ok(v)
}

fn read_spec(dir: &Path) -> Result<CaseSpec, CfdError> {
    let text = std::fs::read_to_string(dir.join(SPEC_FILE)).map_err(|e| CfdError::file(dir, e))?;
    serde_json::from_str(&text).map_err(|e| CfdError::Parse {
        file: dir.join(SPEC_FILE),
        line: e.line(),
        message: e.to_string(),
    })
}

/// Convergence tolerances a finished case is judged again with (`None`: its settings').
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tolerances {
    /// `solver.monitor_tolerance` (the force's band, a fraction of the force scale).
    pub force: Option<f64>,
    /// The flows' band, a fraction of the supply flow.
    pub flow: Option<f64>,
    /// `solver.residual_tolerance` (steady: every field's last initial residual): for a
    /// SIMPLE run whose residual stalls orders of magnitude down while its monitors are
    /// flat. The run itself stops at the settings' tolerance, so changing it there
    /// would make another case.
    pub residual: Option<f64>,
}

/// Judge a finished case in `dir` again with other tolerances (`r` itself when `t`
/// changes none).
pub fn rejudge(dir: &Path, r: &CaseResult, t: Tolerances) -> Result<CaseResult, CfdError> {
    if t == Tolerances::default() {
        return Ok(r.clone());
    }
    let mut spec = read_spec(dir)?;
    if let Some(v) = t.force {
        spec.settings.solver.monitor_tolerance = v;
    }
    if let Some(v) = t.residual {
        spec.settings.solver.residual_tolerance = v;
    }
    spec.settings.validate().map_err(|e| match e {
        CfdError::Setting {
            key,
            value,
            allowed,
        } => CfdError::Setting {
            key: match key.as_str() {
                "solver.monitor_tolerance" => "--monitor-tolerance".into(),
                "solver.residual_tolerance" => "--residual-tolerance".into(),
                _ => key,
            },
            value,
            allowed,
        },
        other => other,
    })?;
    let flow_tolerance = t.flow;
    if let Some(t) = flow_tolerance
        && !(t.is_finite() && t > 0.0 && t <= 1.0)
    {
        return Err(CfdError::Setting {
            key: "--flow-tolerance".into(),
            value: t.to_string(),
            allowed: "must be finite, > 0 and <= 1 (a fraction of the supply flow)".into(),
        });
    }
    crate::result::assess_with(dir, &spec, &r.fingerprint, r.wall_time_s, flow_tolerance)
}

fn collect_one(dir: &Path) -> Result<CaseResult, CfdError> {
    let spec = read_spec(dir)?;
    let case = generate(&spec)?;
    let fp = case.fingerprint();
    if let Some(r) = finished(dir, &fp) {
        return Ok(r);
    }
    for (rel, text) in &case.files {
        let on_disk = std::fs::read_to_string(dir.join(rel)).unwrap_or_default();
        if &on_disk != text {
            return Err(CfdError::Foreign {
                path: dir.join(rel),
                message: "differs from the case its phsv-case.json describes (edited by hand, or written by another phsv version): not collected".into(),
            });
        }
    }
    let r = assess_case(dir, &spec, &fp, None)?;
    store(dir, &r)?;
    Ok(r)
}

/// Plan the three cases of a mesh study at `x_d`, `p_s` with refinements `levels`
/// (coarse to fine) in `out/refinement-N`.
pub fn plan_study(
    p: &ValveParams,
    s: &CfdSettings,
    x_d: f64,
    p_s: f64,
    levels: [u32; 3],
    out: &Path,
) -> Result<Vec<Planned>, CfdError> {
    if !(levels[0] < levels[1] && levels[1] < levels[2]) {
        return Err(CfdError::Setting {
            key: "refinements".into(),
            value: format!("{levels:?}"),
            allowed: "three increasing refinement levels, coarse to fine (e.g. 1,2,4)".into(),
        });
    }
    levels
        .iter()
        .map(|&r| {
            let mut s = s.clone();
            s.mesh.refinement = r;
            let spec = CaseSpec::new(p, &s, x_d, p_s)?;
            Ok(Planned {
                dir: out.join(format!("refinement-{r}")),
                case: generate(&spec)?,
            })
        })
        .collect()
}

/// The study from its three finished cases (coarse to fine). Cases that did not
/// converge make the study fail: an error estimate from them would mean nothing.
pub fn study(planned: &[Planned], results: &[CaseResult]) -> Result<MeshStudy, CfdError> {
    if planned.len() != 3 || results.len() != 3 {
        return Err(CfdError::Table {
            message: format!("a mesh study needs 3 finished cases, has {}", results.len()),
        });
    }
    if let Some(r) = results.iter().find(|r| !r.converged) {
        return Err(CfdError::Table {
            message: format!(
                "mesh study: the case with {} cells did not converge ({})",
                r.cells,
                r.not_converged_because.join("; ")
            ),
        });
    }
    let h = [0, 1, 2].map(|k| planned[k].case.mesh.cell_size());
    let f = [0, 1, 2].map(|k| results[k].force_n);
    let q = [0, 1, 2].map(|k| results[k].recovery_1);
    let part = |name: &str, v: [f64; 3]| crate::study::richardson(name, h, v).ok();
    let spec = &planned[0].case.spec;
    let per_bar = spec.x_d_m * spec.p_s_pa / phsv_params::BAR;
    Ok(MeshStudy {
        force_pressure: part(
            "force_pressure_n",
            [0, 1, 2].map(|k| results[k].force_pressure_n),
        ),
        force_viscous: part(
            "force_viscous_n",
            [0, 1, 2].map(|k| results[k].force_viscous_n),
        ),
        stiffness_per_bar: (per_bar != 0.0)
            .then(|| part("k_ff_per_bar_n_m", f.map(|x| x / per_bar)))
            .flatten(),
        refinements: [0, 1, 2].map(|k| planned[k].case.spec.settings.mesh.refinement),
        cells: [0, 1, 2].map(|k| results[k].cells),
        results: results.to_vec(),
        force: crate::study::richardson("force_n", h, f)?,
        recovery: crate::study::richardson("recovery_1", h, q)?,
    })
}
