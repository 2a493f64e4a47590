//! Wall-resolved meshes (inflation layers), the statistics of a time average, the
//! cavitation region, y+ and the Slurm job array (issue 29).

use phsv_cfd::diagnostics::{batch_means_error, cavitating_fraction, parse_scalar_field};
use phsv_cfd::mesh::Grading;
use phsv_cfd::settings::CfdSettings;
use phsv_cfd::slurm::{SlurmOptions, memory_mib, write_job_array};
use phsv_cfd::sweep::{Planned, plan_study};
use phsv_cfd::{CaseSpec, CfdError, generate};
use phsv_params::ValveParams;
use std::path::Path;

fn settings(file: &str) -> CfdSettings {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/cfd")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    CfdSettings::load(Some((&text, file)), &[]).unwrap()
}

fn hlp32(refinement: u32) -> CaseSpec {
    let mut s = settings("wall-resolved-hlp32.toml");
    s.mesh.refinement = refinement;
    CaseSpec::new(&ValveParams::default(), &s, 10e-6, 70e5).unwrap()
}

/// Every block edge starts and ends with cells of about the wall cell (the smallest
/// cell of every direction at most `wall_cell_m`), neighbours grow by at most the ratio
/// asked for inside the inflation layers and by at most 1.5 where they meet the core,
/// and refinement r divides the first cell by r and keeps every segment's expansion:
/// a geometrically similar family, as a mesh study needs. Cell counts pinned.
#[test]
fn inflation_layers_resolve_the_walls_and_refine_similarly() {
    let spec1 = hlp32(1);
    let m1 = generate(&spec1).unwrap().mesh;
    let wall = spec1.settings.mesh.wall_cell_m;
    let q = spec1.settings.mesh.wall_growth;
    let width = |b: &phsv_cfd::mesh::Block, dir: usize| {
        let c = b.corners.map(|i| m1.vertices[i]);
        match dir {
            0 => (c[1][0] - c[0][0]).max(c[2][0] - c[3][0]),
            _ => c[3][1] - c[0][1],
        }
    };
    for b in &m1.blocks {
        for dir in 0..2 {
            let w = width(b, dir);
            let cells = b.grading[dir].widths(w);
            assert_eq!(cells.len(), b.cells[dir]);
            let total: f64 = cells.iter().sum();
            assert!(((total - w) / w).abs() < 1e-9, "cells cover the edge");
            let first = cells[0].min(cells[cells.len() - 1]);
            assert!(
                first <= 1.02 * wall,
                "first cell {first:e} m of an edge of {w:e} m"
            );
            for k in 1..cells.len() {
                let r = cells[k] / cells[k - 1];
                let limit = q.max(1.5) * 1.0001;
                assert!(
                    r <= limit && r >= 1.0 / limit,
                    "growth {r} between neighbours"
                );
            }
            // Inside each segment the growth is the geometric ratio, at most q.
            for sg in &b.grading[dir].0 {
                if sg.cells > 1 {
                    let qs = sg.expansion.powf(1.0 / (sg.cells - 1) as f64);
                    assert!(qs <= q * 1.0001 && qs >= 1.0 / (q * 1.0001), "{qs}");
                }
            }
        }
    }
    let m2 = generate(&hlp32(2)).unwrap().mesh;
    let m3 = generate(&hlp32(3)).unwrap().mesh;
    for (m, r) in [(&m2, 2usize), (&m3, 3)] {
        assert_eq!(m.blocks.len(), m1.blocks.len());
        for (a, b) in m1.blocks.iter().zip(&m.blocks) {
            for dir in 0..2 {
                let (ga, gb): (&Grading, &Grading) = (&a.grading[dir], &b.grading[dir]);
                assert_eq!(ga.0.len(), gb.0.len());
                for (sa, sb) in ga.0.iter().zip(&gb.0) {
                    assert_eq!(sb.cells, r * sa.cells);
                    assert_eq!(sb.expansion.to_bits(), sa.expansion.to_bits());
                }
            }
        }
        assert_eq!(m.cells(), r * r * m1.cells());
    }
    assert_eq!(m1.cells(), 10_316);
    // The blockMeshDict writes the segments as blockMesh's multi-grading.
    let dict = &generate(&spec1).unwrap().files;
    let bm = &dict
        .iter()
        .find(|f| f.0 == "system/blockMeshDict")
        .unwrap()
        .1;
    assert!(bm.contains("simpleGrading (("), "multi-grading written");
}

/// Without inflation layers the mesh is the one the published map was made on: the
/// dictionary of the default case is unchanged by the new keys (uniform cells, outer
/// columns graded 4:1).
#[test]
fn no_wall_cell_is_the_uniform_mesh() {
    let mut s = CfdSettings::default();
    s.mesh.refinement = 1;
    let spec = CaseSpec::new(&ValveParams::default(), &s, 0.0, 140e5).unwrap();
    let case = generate(&spec).unwrap();
    let bm = &case
        .files
        .iter()
        .find(|f| f.0 == "system/blockMeshDict")
        .unwrap()
        .1;
    assert!(!bm.contains("simpleGrading (("));
    assert!(bm.contains("simpleGrading (4e0 1 1)"));
    assert!(bm.contains("simpleGrading (1e0 1 1)"));
}

/// Wall cells at or above the core size, a growth ratio of 1 or beyond 1.5, a density
/// and a vapour pressure out of range: refused naming the key.
#[test]
fn wall_resolution_settings_are_checked() {
    for (o, key) in [
        ("mesh.wall_cell_m=1e-5", "mesh.wall_cell_m"),
        ("mesh.wall_cell_m=-1e-7", "mesh.wall_cell_m"),
        ("mesh.wall_growth=1", "mesh.wall_growth"),
        ("mesh.wall_growth=2", "mesh.wall_growth"),
        ("density_kg_m3=5", "density_kg_m3"),
        ("vapour_pressure_pa=-1", "vapour_pressure_pa"),
        ("solver.force_tolerance=2", "solver.force_tolerance"),
        (
            "solver.min_window_transits=nan",
            "solver.min_window_transits",
        ),
    ] {
        match CfdSettings::load(None, &[o]) {
            Err(CfdError::Setting { key: k, .. }) => assert_eq!(k, key, "{o}"),
            Err(CfdError::Settings { .. }) if o.ends_with("nan") => {}
            other => panic!("{o}: {other:?}"),
        }
    }
}

/// Batch means on a record whose statistics are known: white noise of standard
/// deviation 1 sampled 10 000 times has a standard error of the mean of 0.01 (within
/// 40 %: the estimate from 10 batches has 9 degrees of freedom); a strongly correlated
/// record (AR(1), phi = 0.99) has an error about sqrt((1+phi)/(1-phi)) ≈ 14 times that
/// of white noise of the same variance, which batch means see and a naive sd/sqrt(n)
/// does not.
#[test]
fn batch_means_see_correlation() {
    let n = 10_000;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * 1e-8).collect();
    // A deterministic pseudo-random sequence (xorshift), mapped to ~N(0,1) by the sum of 12.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uni = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let white: Vec<f64> = (0..=n)
        .map(|_| (0..12).map(|_| uni()).sum::<f64>() - 6.0)
        .collect();
    let se = batch_means_error(&t, &white, 0.0).unwrap();
    assert!((se - 0.01).abs() < 0.004, "white noise: {se}");
    let phi: f64 = 0.99;
    let mut x = 0.0;
    let ar: Vec<f64> = white
        .iter()
        .map(|e| {
            x = phi * x + (1.0 - phi * phi).sqrt() * e;
            x
        })
        .collect();
    let se_ar = batch_means_error(&t, &ar, 0.0).unwrap();
    assert!(se_ar > 5.0 * se, "correlated: {se_ar} vs white {se}");
    // Too few samples per batch: no estimate rather than a number.
    assert_eq!(batch_means_error(&t[..50], &white[..50], 0.0), None);
}

/// The scalar-field reader takes both forms OpenFOAM writes and refuses a count that
/// does not match its list.
#[test]
fn scalar_fields_are_read_or_refused() {
    let f = Path::new("p");
    let list =
        "internalField   nonuniform List<scalar> \n3\n(\n1.5\n-2e5\n3\n)\n;\nboundaryField {}";
    assert_eq!(parse_scalar_field(list, f).unwrap(), vec![1.5, -2e5, 3.0]);
    assert_eq!(
        parse_scalar_field("internalField uniform 7;", f).unwrap(),
        vec![7.0]
    );
    let bad = "internalField nonuniform List<scalar> 4\n(\n1\n2\n)\n;";
    assert!(matches!(
        parse_scalar_field(bad, f),
        Err(CfdError::Parse { .. })
    ));
    let nan = "internalField nonuniform List<scalar> 1\n(\nabc\n)\n;";
    assert!(matches!(
        parse_scalar_field(nan, f),
        Err(CfdError::Parse { .. })
    ));
}

/// The cavitating area: the cells whose absolute pressure `P_r + rho p` is below the
/// vapour pressure, weighted by their volume; the window mean `pMean` is preferred to
/// the last `p`.
#[test]
fn cavitating_region_is_the_volume_below_vapour_pressure() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path().join("1234");
    std::fs::create_dir_all(&t).unwrap();
    let field = |vals: &[f64]| {
        format!(
            "FoamFile {{}}\ninternalField nonuniform List<scalar> {}\n(\n{}\n)\n;\n",
            vals.len(),
            vals.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        )
    };
    // P_r = 5 bar, rho = 1000: kinematic p = -600 m^2/s^2 is 5e5 - 6e5 = -1 bar absolute.
    std::fs::write(t.join("V"), field(&[1.0, 2.0, 3.0, 4.0])).unwrap();
    std::fs::write(t.join("p"), field(&[0.0, -600.0, 100.0, -499.0])).unwrap();
    let f = cavitating_fraction(d.path(), 5e5, 1000.0, 100.0)
        .unwrap()
        .unwrap();
    assert!((f - 0.2).abs() < 1e-12, "{f}");
    std::fs::write(t.join("pMean"), field(&[-600.0, -600.0, 0.0, 0.0])).unwrap();
    let f = cavitating_fraction(d.path(), 5e5, 1000.0, 100.0)
        .unwrap()
        .unwrap();
    assert!((f - 0.3).abs() < 1e-12, "{f}");
    // Fields not written: no figure rather than zero.
    let e = tempfile::tempdir().unwrap();
    assert_eq!(
        cavitating_fraction(e.path(), 5e5, 1000.0, 100.0).unwrap(),
        None
    );
}

fn study_cases(out: &Path) -> Vec<Planned> {
    let s = settings("wall-resolved-hlp32.toml");
    plan_study(&ValveParams::default(), &s, 10e-6, 70e5, [1, 2, 3], out).unwrap()
}

/// The job array runs one case per task: the array range, the memory of the largest
/// mesh, the time asked for, and one case folder per line of `cases.txt`.
#[test]
fn slurm_job_array_lists_every_case() {
    let d = tempfile::tempdir().unwrap();
    let planned = study_cases(d.path());
    let o = SlurmOptions {
        time: "1-12:00:00".into(),
        partition: Some("cpu".into()),
        account: None,
    };
    let script = write_job_array(&planned, d.path(), &o).unwrap();
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-2\n"), "{text}");
    assert!(text.contains("#SBATCH --time=1-12:00:00\n"));
    assert!(text.contains("#SBATCH --partition=cpu\n"));
    assert!(!text.contains("--account"));
    let biggest = planned.iter().map(|p| p.case.mesh.cells()).max().unwrap();
    assert!(text.contains(&format!("#SBATCH --mem={}M\n", memory_mib(biggest))));
    let list = std::fs::read_to_string(d.path().join("cases.txt")).unwrap();
    let lines: Vec<&str> = list.lines().collect();
    assert_eq!(lines.len(), 3);
    for (l, p) in lines.iter().zip(&planned) {
        assert!(d.path().join(l).join("Allrun").is_file());
        assert_eq!(d.path().join(l), p.dir);
    }
}

/// Times and names Slurm would reject are refused before anything is written.
#[test]
fn slurm_options_are_checked() {
    for (time, part, key) in [
        ("12h", None, "--slurm-time"),
        ("00:00:00", None, "--slurm-time"),
        ("1:60:00", None, "--slurm-time"),
        ("12:00:00", Some("a b"), "--slurm-partition"),
    ] {
        let d = tempfile::tempdir().unwrap();
        let planned = study_cases(d.path());
        let o = SlurmOptions {
            time: time.into(),
            partition: part.map(String::from),
            account: None,
        };
        match write_job_array(&planned, d.path(), &o) {
            Err(CfdError::Setting { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{time}: {other:?}"),
        }
        assert!(!d.path().join("slurm").exists());
        assert!(!d.path().join("cases.txt").exists());
    }
}

/// `solver.processes = N` runs each solver on N MPI ranks: the case decomposes, runs
/// `mpirun -np N … -parallel` and reconstructs, for the SIMPLE start and the
/// time-resolved run alike, with a decomposition every OpenFOAM build has; the job array
/// asks for N tasks. One process is the serial case, with no trace of MPI (and the same
/// files, so cases written before the key existed keep their fingerprint).
#[test]
fn mpi_ranks_decompose_run_and_reconstruct() {
    let p = ValveParams::default();
    let serial =
        generate(&CaseSpec::new(&p, &CfdSettings::default(), 10e-6, 70e5).unwrap()).unwrap();
    let allrun =
        |c: &phsv_cfd::CaseFiles| c.files.iter().find(|f| f.0 == "Allrun").unwrap().1.clone();
    assert!(!allrun(&serial).contains("mpirun"));
    assert!(
        !serial
            .files
            .iter()
            .any(|f| f.0.ends_with("decomposeParDict"))
    );
    let spec_json = &serial
        .files
        .iter()
        .find(|f| f.0 == "phsv-case.json")
        .unwrap()
        .1;
    assert!(!spec_json.contains("processes"));
    let par = CfdSettings::load(None, &["solver.processes=4"]).unwrap();
    let case = generate(&CaseSpec::new(&p, &par, 10e-6, 70e5).unwrap()).unwrap();
    let a = allrun(&case);
    for line in [
        "decomposePar -force > log.decomposePar 2>&1",
        "mpirun -np 4 simpleFoam -parallel > log.simpleFoam 2>&1",
        "reconstructPar -latestTime > log.reconstructPar 2>&1",
        "(cd transient && decomposePar -force > ../log.decomposePar.transient 2>&1)",
        "(cd transient && mpirun -np 4 pimpleFoam -parallel > ../log.pimpleFoam 2>&1)",
        "(cd transient && reconstructPar -latestTime > ../log.reconstructPar.transient 2>&1)",
    ] {
        assert!(a.contains(line), "{line}\n{a}");
    }
    for f in [
        "system/decomposeParDict",
        "transient/system/decomposeParDict",
    ] {
        let d = &case.files.iter().find(|x| x.0 == f).unwrap().1;
        assert!(d.contains("numberOfSubdomains 4;") && d.contains("method simple;"));
    }
    let d = tempfile::tempdir().unwrap();
    let planned = vec![Planned {
        dir: d.path().join("case"),
        case,
    }];
    let o = SlurmOptions {
        time: "12:00:00".into(),
        partition: None,
        account: None,
    };
    let text = std::fs::read_to_string(write_job_array(&planned, d.path(), &o).unwrap()).unwrap();
    assert!(text.contains("#SBATCH --ntasks=4\n"));
    assert!(matches!(
        CfdSettings::load(None, &["solver.processes=0"]),
        Err(CfdError::Setting { .. })
    ));
}
