//! `phsv tradeoff` (one design, or a grid like Figs 5.2–5.5, shardable and resumable),
//! `phsv optimize` (design search and Pareto front) and `phsv merge` (shards into one).
//!
//! Grid files (HDF5, every dataset with a `units` attribute): `length_ratio` [nx],
//! `stiffness_ratio` [ny], `rows` [m] (the k_r rows held), `bandwidth_hz` [m, nx],
//! `bandwidth_no_flow_force_hz` [m, nx], `stroke` [m, nx] (m), optional
//! `nonlinear_bandwidth_hz` [m, nx], and the scalars `guide_ratio`, `amplitude` (V),
//! `supply_pressure` (Pa). A shard holds some rows; a merged file holds them all and is
//! identical to the file of a single run.

use crate::cmd::valve::model;
use crate::common::{Common, print_json, progress_bar, write_atomic};
use crate::plot::{self, Axes, Series};
use anyhow::{Context, Result, bail};
use phsv_io::h5;
use phsv_params::{BAR, ValveParams};
use phsv_valve::design::{self, Bounds, Optimum};
use phsv_valve::tradeoff::{Design, Grid, TradeoffBase};
use rayon::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The §5.4 design points (L_r, k_r, L_dr, label), marked on the figures.
const THESIS_POINTS: [(f64, f64, f64, &str); 4] = [
    (0.934, 56.0, 0.7, "double thickness"),
    (1.3, 14.0, 0.7, "side by side"),
    (1.556, 6.98, 0.7, "Mark-2"),
    (2.1, 28.0, 1.4, "optimum (5.6)"),
];

/// Arguments of `phsv tradeoff`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// L_r = L_b / L_f of the design (default: the parameter set's).
    #[arg(long)]
    pub length_ratio: Option<f64>,
    /// k_r = E_b I_b / (E_f I_f) (default: the parameter set's).
    #[arg(long)]
    pub stiffness_ratio: Option<f64>,
    /// L_dr = L_d / L_f (default: the parameter set's).
    #[arg(long)]
    pub guide_ratio: Option<f64>,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// Evaluate a grid over L_r x k_r instead of one design.
    #[arg(long)]
    pub grid: bool,
    /// L_r range of the grid.
    #[arg(long, value_delimiter = ',', default_values_t = [0.5, 6.0])]
    pub lr_range: Vec<f64>,
    /// k_r range of the grid.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 60.0])]
    pub kr_range: Vec<f64>,
    /// Grid columns (L_r values).
    #[arg(long, default_value_t = 200)]
    pub nx: usize,
    /// Grid rows (k_r values).
    #[arg(long, default_value_t = 200)]
    pub ny: usize,
    /// Compute only shard I of N (`I/N`, I from 0) and write it as a shard file.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Also measure every grid point's bandwidth with the nonlinear model (stepped sine).
    #[arg(long)]
    pub nonlinear: bool,
    /// Grid output file (HDF5); default `OUT/tradeoff.h5` or `OUT/tradeoff-shard-I-of-N.h5`.
    #[arg(long)]
    pub output: Option<PathBuf>,
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .with_context(|| format!("--shard {s}: expected I/N, e.g. 0/4"))?;
    let (i, n): (usize, usize) = (
        i.trim()
            .parse()
            .with_context(|| format!("--shard {s}: I is not a number"))?,
        n.trim()
            .parse()
            .with_context(|| format!("--shard {s}: N is not a number"))?,
    );
    if n == 0 || i >= n {
        bail!("--shard {s}: need 0 <= I < N");
    }
    Ok((i, n))
}

/// Nonlinear −3 dB bandwidth of a ratio design (stepped sine, 16 frequencies, refined).
fn nonlinear_bandwidth(base: &ValveParams, d: &Design, amplitude: f64) -> Result<f64> {
    let p = design::design_params(base, d)?;
    let m = model(&p)?;
    Ok(phsv_valve::response::bandwidth_3db_stepped(
        &m,
        &phsv_valve::response::SteppedSine::new(amplitude),
        16,
        0.05,
    )?)
}

/// Rows of a grid: (row index, bandwidth with flow force, without, stroke, nonlinear).
struct Rows {
    index: Vec<usize>,
    bw: Vec<Vec<f64>>,
    bw0: Vec<Vec<f64>>,
    stroke: Vec<Vec<f64>>,
    nonlinear: Option<Vec<Vec<f64>>>,
}

fn write_grid(path: &Path, g: &Grid, amplitude: f64, supply: f64, rows: &Rows) -> Result<()> {
    let mut w = h5::Writer::new();
    w.attr("", "content", "phsv tradeoff grid (Eqs 138, 140)");
    w.vector("length_ratio", &g.length_ratios, "1");
    w.vector("stiffness_ratio", &g.stiffness_ratios, "1");
    w.vector("guide_ratio", &[g.guide_ratio], "1");
    w.vector("amplitude", &[amplitude], "V");
    w.vector("supply_pressure", &[supply], "Pa");
    w.vector(
        "rows",
        &rows.index.iter().map(|&r| r as f64).collect::<Vec<_>>(),
        "1",
    );
    let m = rows.index.len();
    let nx = g.length_ratios.len();
    let flat = |v: &Vec<Vec<f64>>| v.iter().flatten().copied().collect::<Vec<f64>>();
    w.dataset("bandwidth_hz", &flat(&rows.bw), &[m, nx], "Hz");
    w.dataset(
        "bandwidth_no_flow_force_hz",
        &flat(&rows.bw0),
        &[m, nx],
        "Hz",
    );
    w.dataset("stroke", &flat(&rows.stroke), &[m, nx], "m");
    if let Some(nl) = &rows.nonlinear {
        w.dataset("nonlinear_bandwidth_hz", &flat(nl), &[m, nx], "Hz");
    }
    write_atomic(path, &w.to_bytes()?)
}

/// A grid file read back.
struct GridFile {
    lr: Vec<f64>,
    kr: Vec<f64>,
    scalars: [f64; 3],
    rows: Rows,
}

fn read_grid(path: &Path) -> Result<GridFile> {
    let r = h5::Reader::open(path)?;
    let v = |n: &str| {
        r.read(n)
            .map(|x| x.0)
            .with_context(|| format!("{}: reading {n}", path.display()))
    };
    let lr = v("length_ratio")?;
    let kr = v("stiffness_ratio")?;
    let scal = |n: &str| -> Result<f64> {
        v(n)?
            .first()
            .copied()
            .with_context(|| format!("{}: {n} is empty", path.display()))
    };
    let scalars = [
        scal("guide_ratio")?,
        scal("amplitude")?,
        scal("supply_pressure")?,
    ];
    let index: Vec<usize> = v("rows")?.iter().map(|&x| x as usize).collect();
    let nx = lr.len();
    let rows2 = |n: &str| -> Result<Vec<Vec<f64>>> {
        let d = v(n)?;
        if d.len() != index.len() * nx {
            bail!(
                "{}: {n} holds {} values for {} rows x {nx}",
                path.display(),
                d.len(),
                index.len()
            );
        }
        Ok(d.chunks(nx.max(1)).map(<[f64]>::to_vec).collect())
    };
    let nonlinear = if r
        .datasets("")?
        .iter()
        .any(|d| d == "nonlinear_bandwidth_hz")
    {
        Some(rows2("nonlinear_bandwidth_hz")?)
    } else {
        None
    };
    Ok(GridFile {
        rows: Rows {
            bw: rows2("bandwidth_hz")?,
            bw0: rows2("bandwidth_no_flow_force_hz")?,
            stroke: rows2("stroke")?,
            nonlinear,
            index,
        },
        lr,
        kr,
        scalars,
    })
}

fn contour_figure(
    title: &str,
    g: &Grid,
    bw: &[Vec<f64>],
    stroke: &[Vec<f64>],
    current: (f64, f64),
) -> Result<String> {
    let mm: Vec<Vec<f64>> = stroke
        .iter()
        .map(|r| r.iter().map(|s| s * 1e3).collect())
        .collect();
    let mut markers = vec![(current.0, current.1, "this design".to_string())];
    for (lr, kr, ldr, label) in THESIS_POINTS {
        if (ldr - g.guide_ratio).abs() < 1e-6 {
            markers.push((lr, kr, label.to_string()));
        }
    }
    plot::heatmap(
        &Axes {
            title: title.into(),
            x_label: "length ratio L_r = L_b / L_f".into(),
            y_label: "stiffness ratio k_r = E_b I_b / (E_f I_f)".into(),
            log_x: false,
        },
        "bandwidth (Hz)",
        &g.length_ratios,
        &g.stiffness_ratios,
        bw,
        Some((&mm, &[0.1, 0.2, 0.37, 0.5, 1.0, 1.7], "mm")),
        &markers,
    )
}

/// Run `phsv tradeoff`.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let m = model(&p)?;
    let base = TradeoffBase::of(&m, a.amplitude, true)?;
    let base0 = TradeoffBase::of(&m, a.amplitude, false)?;
    let ldr = a.guide_ratio.unwrap_or(p.guide_ratio());
    if !a.grid {
        let (lr, kr) = (
            a.length_ratio.unwrap_or(p.length_ratio()),
            a.stiffness_ratio.unwrap_or(p.stiffness_ratio()),
        );
        let d = base.evaluate(lr, kr, ldr)?;
        let d0 = base0.evaluate(lr, kr, ldr)?;
        let q = design::design_params(&p, &d)?;
        let mut v = json!({
            "length_ratio": lr, "stiffness_ratio": kr, "guide_ratio": ldr,
            "amplitude": a.amplitude, "supply_pressure": p.operating.supply_pressure,
            "bandwidth_hz": d.bandwidth_hz, "stroke": d.stroke,
            "bandwidth_no_flow_force_hz": d0.bandwidth_hz,
            "dimensions": { "bimorph_free_length": q.bimorph.free_length, "guide_length": q.deflector.guide_length, "bimorph_width": q.bimorph.width },
        });
        if a.nonlinear {
            v["nonlinear_bandwidth_hz"] = json!(nonlinear_bandwidth(&p, &d, a.amplitude)?);
        }
        if a.common.json {
            return print_json(&v);
        }
        println!(
            "design L_r = {lr:.4}, k_r = {kr:.3}, L_dr = {ldr:.3} at {:.0} bar, {} V:",
            p.operating.supply_pressure / BAR,
            a.amplitude
        );
        println!(
            "  bandwidth {:.2} Hz (without flow force {:.2} Hz), stroke {:.4} mm",
            d.bandwidth_hz,
            d0.bandwidth_hz,
            d.stroke * 1e3
        );
        println!(
            "  dimensions: L_b = {:.3} mm, L_d = {:.3} mm, bimorph width {:.3} mm (h, n_l, wire unchanged)",
            q.bimorph.free_length * 1e3,
            q.deflector.guide_length * 1e3,
            q.bimorph.width * 1e3
        );
        if let Some(nl) = v.get("nonlinear_bandwidth_hz") {
            println!("  nonlinear model: {nl:.2} Hz");
        }
        return Ok(());
    }
    if a.lr_range.len() != 2 || a.kr_range.len() != 2 {
        bail!("--lr-range and --kr-range take MIN,MAX");
    }
    let g = Grid::linear(
        (a.lr_range[0], a.lr_range[1]),
        (a.kr_range[0], a.kr_range[1]),
        a.nx.max(2),
        a.ny.max(2),
        ldr,
    );
    let (si, sn) = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    let rows = g.shard_rows(si, sn);
    let out = a.output.clone().unwrap_or_else(|| {
        if sn > 1 {
            a.common.out.join(format!("tradeoff-shard-{si}-of-{sn}.h5"))
        } else {
            a.common.out.join("tradeoff.h5")
        }
    });
    let partial = out.with_extension("partial.h5");
    // Resume: rows already in the checkpoint are kept.
    let mut done = Rows {
        index: vec![],
        bw: vec![],
        bw0: vec![],
        stroke: vec![],
        nonlinear: a.nonlinear.then(Vec::new),
    };
    if partial.exists() {
        let f = read_grid(&partial)?;
        if f.lr == g.length_ratios
            && f.kr == g.stiffness_ratios
            && f.scalars == [ldr, a.amplitude, p.operating.supply_pressure]
            && f.rows.nonlinear.is_some() == a.nonlinear
        {
            if !a.common.json {
                eprintln!(
                    "resuming from {} ({} rows done)",
                    partial.display(),
                    f.rows.index.len()
                );
            }
            done = f.rows;
        }
    }
    let todo: Vec<usize> = rows.clone().filter(|r| !done.index.contains(r)).collect();
    let pb = progress_bar(
        todo.len() as u64,
        if a.nonlinear {
            "trade-off + nonlinear"
        } else {
            "trade-off grid"
        },
        a.common.progress(),
    );
    let chunk = (todo.len() / 20).max(1);
    for block in todo.chunks(chunk) {
        let computed: Vec<_> = block
            .par_iter()
            .map(|&iy| -> Result<_> {
                let kr = g.stiffness_ratios[iy];
                let row: Vec<Design> = g
                    .length_ratios
                    .iter()
                    .map(|&lr| base.evaluate(lr, kr, ldr))
                    .collect::<Result<_, _>>()?;
                let row0: Vec<f64> = g
                    .length_ratios
                    .iter()
                    .map(|&lr| base0.evaluate(lr, kr, ldr).map(|d| d.bandwidth_hz))
                    .collect::<Result<_, _>>()?;
                let nl = if a.nonlinear {
                    Some(
                        row.iter()
                            .map(|d| nonlinear_bandwidth(&p, d, a.amplitude))
                            .collect::<Result<Vec<f64>>>()?,
                    )
                } else {
                    None
                };
                pb.inc(1);
                Ok((iy, row, row0, nl))
            })
            .collect::<Result<_>>()?;
        for (iy, row, row0, nl) in computed {
            done.index.push(iy);
            done.bw.push(row.iter().map(|d| d.bandwidth_hz).collect());
            done.stroke.push(row.iter().map(|d| d.stroke).collect());
            done.bw0.push(row0);
            if let (Some(v), Some(n)) = (done.nonlinear.as_mut(), nl) {
                v.push(n);
            }
        }
        write_grid(
            &partial,
            &g,
            a.amplitude,
            p.operating.supply_pressure,
            &sorted(&done),
        )?;
    }
    pb.finish_and_clear();
    let done = sorted(&done);
    write_grid(&out, &g, a.amplitude, p.operating.supply_pressure, &done)?;
    std::fs::remove_file(&partial).ok();
    let mut figures = vec![];
    if sn == 1 {
        let cur = (p.length_ratio(), p.stiffness_ratio());
        let f1 = a.common.out.join("tradeoff.svg");
        write_atomic(
            &f1,
            contour_figure(
                &format!(
                    "Bandwidth and stroke (mm), L_dr = {ldr:.2}, {:.0} bar, {} V",
                    p.operating.supply_pressure / BAR,
                    a.amplitude
                ),
                &g,
                &done.bw,
                &done.stroke,
                cur,
            )?
            .as_bytes(),
        )?;
        let f2 = a.common.out.join("tradeoff-no-flow-force.svg");
        write_atomic(
            &f2,
            contour_figure(
                &format!("Without flow force (Fig 5.3), L_dr = {ldr:.2}"),
                &g,
                &done.bw0,
                &done.stroke,
                cur,
            )?
            .as_bytes(),
        )?;
        figures = vec![f1, f2];
    }
    if a.common.json {
        return print_json(
            &json!({"output": out, "rows": done.index.len(), "columns": g.length_ratios.len(), "shard": format!("{si}/{sn}"), "figures": figures}),
        );
    }
    println!(
        "wrote {} ({} of {} rows x {} columns)",
        out.display(),
        done.index.len(),
        g.rows(),
        g.length_ratios.len()
    );
    for f in figures {
        println!("figure: {}", f.display());
    }
    Ok(())
}

fn sorted(r: &Rows) -> Rows {
    let mut order: Vec<usize> = (0..r.index.len()).collect();
    order.sort_by_key(|&k| r.index[k]);
    let pick = |v: &Vec<Vec<f64>>| order.iter().map(|&k| v[k].clone()).collect();
    Rows {
        index: order.iter().map(|&k| r.index[k]).collect(),
        bw: pick(&r.bw),
        bw0: pick(&r.bw0),
        stroke: pick(&r.stroke),
        nonlinear: r.nonlinear.as_ref().map(pick),
    }
}

/// Arguments of `phsv merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Output file (HDF5).
    pub output: PathBuf,
    /// Shard files written by `phsv tradeoff --grid --shard I/N`.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Print a JSON summary.
    #[arg(long)]
    pub json: bool,
}

/// Run `phsv merge`.
pub fn run_merge(a: &MergeArgs) -> Result<()> {
    let files: Vec<GridFile> = a
        .inputs
        .iter()
        .map(|p| read_grid(p))
        .collect::<Result<_>>()?;
    let first = &files[0];
    let mut all = Rows {
        index: vec![],
        bw: vec![],
        bw0: vec![],
        stroke: vec![],
        nonlinear: first.rows.nonlinear.as_ref().map(|_| vec![]),
    };
    for (f, path) in files.iter().zip(&a.inputs) {
        if f.lr != first.lr
            || f.kr != first.kr
            || f.scalars != first.scalars
            || f.rows.nonlinear.is_some() != first.rows.nonlinear.is_some()
        {
            bail!(
                "{} is not a shard of the same grid as {} (axes, L_dr, amplitude, pressure or nonlinear column differ)",
                path.display(),
                a.inputs[0].display()
            );
        }
        for (k, &iy) in f.rows.index.iter().enumerate() {
            if all.index.contains(&iy) {
                bail!(
                    "row {iy} (k_r = {}) appears in more than one shard ({})",
                    f.kr[iy],
                    path.display()
                );
            }
            all.index.push(iy);
            all.bw.push(f.rows.bw[k].clone());
            all.bw0.push(f.rows.bw0[k].clone());
            all.stroke.push(f.rows.stroke[k].clone());
            if let (Some(v), Some(n)) = (all.nonlinear.as_mut(), &f.rows.nonlinear) {
                v.push(n[k].clone());
            }
        }
    }
    let missing: Vec<usize> = (0..first.kr.len())
        .filter(|r| !all.index.contains(r))
        .collect();
    if !missing.is_empty() {
        bail!(
            "{} rows missing from the shards (first: row {}); merge needs every shard",
            missing.len(),
            missing[0]
        );
    }
    let g = Grid {
        length_ratios: first.lr.clone(),
        stiffness_ratios: first.kr.clone(),
        guide_ratio: first.scalars[0],
    };
    write_grid(
        &a.output,
        &g,
        first.scalars[1],
        first.scalars[2],
        &sorted(&all),
    )?;
    if a.json {
        return print_json(
            &json!({"output": a.output, "shards": a.inputs.len(), "rows": g.rows()}),
        );
    }
    println!(
        "merged {} shards into {} ({} rows)",
        a.inputs.len(),
        a.output.display(),
        g.rows()
    );
    Ok(())
}

/// Arguments of `phsv optimize`.
#[derive(Debug, clap::Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub common: Common,
    /// Required stroke, m.
    #[arg(long, default_value_t = 0.5e-3)]
    pub stroke: f64,
    /// Target bandwidth, Hz (reported as met or not).
    #[arg(long, default_value_t = 60.0)]
    pub bandwidth: f64,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// L_r bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [0.3, 3.0])]
    pub lr_bounds: Vec<f64>,
    /// k_r bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 60.0])]
    pub kr_bounds: Vec<f64>,
    /// L_dr bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [0.1, 1.5])]
    pub ldr_bounds: Vec<f64>,
    /// Points on the Pareto front (0: none).
    #[arg(long, default_value_t = 24)]
    pub pareto: usize,
    /// Re-check the optimum with the nonlinear model.
    #[arg(long)]
    pub nonlinear: bool,
}

fn design_json(o: &Optimum) -> serde_json::Value {
    json!({
        "length_ratio": o.design.length_ratio, "stiffness_ratio": o.design.stiffness_ratio, "guide_ratio": o.design.guide_ratio,
        "bandwidth_hz": o.design.bandwidth_hz, "stroke": o.design.stroke, "feasible": o.feasible, "evaluations": o.evaluations,
    })
}

/// Run `phsv optimize`.
pub fn run_optimize(a: &OptimizeArgs) -> Result<()> {
    let p = a.common.params()?;
    let m = model(&p)?;
    let base = TradeoffBase::of(&m, a.amplitude, true)?;
    let pair = |v: &[f64], name: &str| -> Result<(f64, f64)> {
        if v.len() != 2 {
            bail!("--{name} takes MIN,MAX")
        } else {
            Ok((v[0], v[1]))
        }
    };
    let bounds = Bounds {
        length_ratio: pair(&a.lr_bounds, "lr-bounds")?,
        stiffness_ratio: pair(&a.kr_bounds, "kr-bounds")?,
        guide_ratio: pair(&a.ldr_bounds, "ldr-bounds")?,
    };
    let best = design::maximise_bandwidth(&base, bounds, a.stroke, 42)?;
    let q = design::design_params(&p, &best.design)?;
    let pb = progress_bar(a.pareto as u64, "Pareto front", a.common.progress());
    let front = if a.pareto > 0 {
        design::pareto_front(&base, bounds, (0.1e-3, 2.0e-3), a.pareto, &|| pb.inc(1))?
    } else {
        vec![]
    };
    pb.finish_and_clear();
    let nonlinear = if a.nonlinear {
        Some(nonlinear_bandwidth(&p, &best.design, a.amplitude)?)
    } else {
        None
    };
    let thesis: Vec<(Design, &str)> = THESIS_POINTS
        .iter()
        .map(|&(lr, kr, ldr, l)| base.evaluate(lr, kr, ldr).map(|d| (d, l)))
        .collect::<Result<_, _>>()?;
    let mut series = vec![Series::line(
        "Pareto front (max bandwidth at stroke)",
        front
            .iter()
            .map(|o| (o.design.stroke * 1e3, o.design.bandwidth_hz))
            .collect(),
    )];
    series.push(Series::points(
        "section 5.4 designs",
        thesis
            .iter()
            .map(|(d, _)| (d.stroke * 1e3, d.bandwidth_hz))
            .collect(),
    ));
    series.push(Series::points(
        "optimum",
        vec![(best.design.stroke * 1e3, best.design.bandwidth_hz)],
    ));
    let path = a.common.out.join("pareto.svg");
    write_atomic(
        &path,
        plot::line_chart(
            &Axes {
                title: format!(
                    "Bandwidth vs stroke, {:.0} bar, {} V",
                    p.operating.supply_pressure / BAR,
                    a.amplitude
                ),
                x_label: "stroke (mm)".into(),
                y_label: "bandwidth (Hz)".into(),
                log_x: false,
            },
            &series,
        )?
        .as_bytes(),
    )?;
    let meets = best.feasible && best.design.bandwidth_hz >= a.bandwidth;
    if a.common.json {
        return print_json(&json!({
            "optimum": design_json(&best),
            "meets_targets": meets,
            "targets": {"bandwidth_hz": a.bandwidth, "stroke": a.stroke},
            "dimensions": { "bimorph_free_length": q.bimorph.free_length, "guide_length": q.deflector.guide_length, "bimorph_width": q.bimorph.width },
            "nonlinear_bandwidth_hz": nonlinear,
            "pareto": front.iter().map(design_json).collect::<Vec<_>>(),
            "figure": path,
        }));
    }
    println!(
        "largest bandwidth with stroke >= {:.3} mm (L_r in {:?}, k_r in {:?}, L_dr in {:?}):",
        a.stroke * 1e3,
        bounds.length_ratio,
        bounds.stiffness_ratio,
        bounds.guide_ratio
    );
    println!(
        "  L_r = {:.4}, k_r = {:.3}, L_dr = {:.4} -> {:.2} Hz, {:.4} mm ({} evaluations)",
        best.design.length_ratio,
        best.design.stiffness_ratio,
        best.design.guide_ratio,
        best.design.bandwidth_hz,
        best.design.stroke * 1e3,
        best.evaluations
    );
    println!(
        "  dimensions: L_b = {:.2} mm, L_d = {:.2} mm, bimorph width {:.2} mm",
        q.bimorph.free_length * 1e3,
        q.deflector.guide_length * 1e3,
        q.bimorph.width * 1e3
    );
    println!(
        "  targets {} Hz at {} mm: {}",
        a.bandwidth,
        a.stroke * 1e3,
        if meets { "met" } else { "NOT met" }
    );
    if let Some(nl) = nonlinear {
        println!(
            "  nonlinear re-check: {nl:.2} Hz ({:+.1} % from the reduced model)",
            100.0 * (nl - best.design.bandwidth_hz) / best.design.bandwidth_hz
        );
    }
    println!("figure: {}", path.display());
    Ok(())
}
