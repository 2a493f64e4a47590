//! One OpenFOAM case of the first stage: the files, generated deterministically from a
//! parameter set, CFD settings, a deflector displacement and a supply pressure.
//!
//! Boundary conditions (incompressible, kinematic pressure relative to the return):
//!
//! | patch | p | U | k, omega |
//! |---|---|---|---|
//! | `inlet` (nozzle) | total pressure `(P_s - P_r)/rho` | pressure-inlet-outlet | intensity, mixing length |
//! | `return` (chambers at ±X) | `0` (the return pressure) | pressure-inlet-outlet | inlet-outlet |
//! | walls (deflector, nozzle, receivers) | zero gradient | no slip | wall functions (low-Re capable) |
//! | `frontAndBack` | empty (2-D) | | |
//!
//! Function objects record, every iteration, the force on the `deflector` patch
//! (pressure and viscous, `rho = fluid.density`), the flow through the inlet, the return
//! and each receiver (face zones across the receiver outlets, oriented into the loop),
//! and the pressure range (a cavitation check: absolute pressure `P_r + rho p`).

use crate::CfdError;
use crate::dicts::{control_dict, fv_schemes, fv_solution, transport, turbulence};
use crate::fields::fields;
use crate::foam::{block_mesh_dict, header, num};
use crate::geometry::{Section, Widths};
use crate::mesh::{BlockMesh, block_mesh};
use crate::settings::{CfdSettings, Mode, Turbulence};
use phsv_params::ValveParams;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Everything a case is made from (stored in the case as `phsv-case.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseSpec {
    /// Deflector displacement `x_d`, m.
    pub x_d_m: f64,
    /// Supply pressure `P_s`, Pa.
    pub p_s_pa: f64,
    /// Return pressure `P_r`, Pa.
    pub p_r_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Port depth `d`, m.
    pub port_depth_m: f64,
    /// Jet width `J_w`, m.
    pub jet_width_m: f64,
    /// Slot width `S_w`, m.
    pub slot_width_m: f64,
    /// Receiver width `R_w`, m.
    pub receiver_width_m: f64,
    /// The CFD settings.
    pub settings: CfdSettings,
}

impl CaseSpec {
    /// The case of a parameter set at `x_d` (m) and supply pressure `p_s` (Pa); the
    /// return pressure and fluid come from the parameter set.
    pub fn new(p: &ValveParams, s: &CfdSettings, x_d: f64, p_s: f64) -> Result<Self, CfdError> {
        let p_r = p.operating.return_pressure;
        if !(p_s.is_finite() && p_s > p_r) {
            return Err(CfdError::Setting {
                key: "p_s".into(),
                value: p_s.to_string(),
                allowed: format!("the supply pressure must exceed the return pressure {p_r} Pa"),
            });
        }
        s.validate()?;
        let spec = Self {
            x_d_m: x_d,
            p_s_pa: p_s,
            p_r_pa: p_r,
            density_kg_m3: s.density_kg_m3.unwrap_or(p.fluid.density),
            port_depth_m: p.first_stage.port_depth,
            jet_width_m: p.first_stage.jet_width,
            slot_width_m: p.first_stage.slot_width,
            receiver_width_m: p.first_stage.receiver_width,
            settings: s.clone(),
        };
        spec.section()?;
        Ok(spec)
    }

    /// The section (geometry) of this case.
    pub fn section(&self) -> Result<Section, CfdError> {
        let w = Widths {
            jet: self.jet_width_m,
            slot: self.slot_width_m,
            receiver: self.receiver_width_m,
            depth: self.port_depth_m,
        };
        Section::from_widths(w, &self.settings, self.x_d_m)
    }

    /// Ideal jet velocity `sqrt(2 (P_s - P_r) / rho)`, m/s.
    pub fn jet_velocity(&self) -> f64 {
        (2.0 * (self.p_s_pa - self.p_r_pa) / self.density_kg_m3).sqrt()
    }

    /// Jet Reynolds number `U J_w rho / mu`.
    pub fn reynolds(&self) -> f64 {
        self.jet_velocity() * self.jet_width_m * self.density_kg_m3 / self.settings.viscosity_pa_s
    }

    /// Whether the case ends with a time-resolved run (in the `transient/` sub-case).
    pub fn is_transient(&self) -> bool {
        self.settings.solver.mode == Mode::Transient
    }

    /// The application whose outputs are the result: `simpleFoam` or `pimpleFoam`.
    pub fn application(&self) -> &'static str {
        if self.is_transient() {
            "pimpleFoam"
        } else {
            "simpleFoam"
        }
    }

    /// The folder (relative to the case) of the run whose outputs are the result.
    pub fn result_dir(&self) -> &'static str {
        if self.is_transient() {
            TRANSIENT_DIR
        } else {
            "."
        }
    }

    /// The steps of one run, in order: (application, log file, folder relative to the
    /// case). `Allrun` runs exactly these.
    pub fn steps(&self) -> Vec<Step> {
        let n = self.settings.solver.processes;
        let mut v = vec![
            Step::new("blockMesh", "."),
            Step::new("topoSet", "."),
            Step::new("checkMesh", "."),
        ];
        let mut solve = |app: &'static str, dir: &'static str| {
            if n > 1 {
                v.push(Step::new("decomposePar", dir));
            }
            v.push(Step {
                processes: n,
                ..Step::new(app, dir)
            });
            if n > 1 {
                v.push(Step::new("reconstructPar", dir));
            }
        };
        solve("simpleFoam", ".");
        if self.is_transient() {
            solve("pimpleFoam", TRANSIENT_DIR);
        }
        v
    }
}

/// The sub-case of the time-resolved run (mesh and start fields from the steady run).
pub const TRANSIENT_DIR: &str = "transient";

/// One OpenFOAM application run of a case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Step {
    /// Application.
    pub app: &'static str,
    /// Folder it runs in, relative to the case.
    pub dir: &'static str,
    /// MPI processes it runs on (`mpirun -np N app -parallel`); 1: serial.
    pub processes: u32,
}

impl Step {
    fn new(app: &'static str, dir: &'static str) -> Self {
        Self {
            app,
            dir,
            processes: 1,
        }
    }
    /// Its log file, relative to the case: `log.APP` (a decomposition or reconstruction
    /// of the time-resolved sub-case: `log.APP.transient`).
    pub fn log(&self) -> String {
        let utility = matches!(self.app, "decomposePar" | "reconstructPar");
        if utility && self.dir != "." {
            format!("log.{}.{}", self.app, self.dir)
        } else {
            format!("log.{}", self.app)
        }
    }
    /// The command line.
    fn command(&self) -> String {
        match self.app {
            "decomposePar" => "decomposePar -force".into(),
            "reconstructPar" => "reconstructPar -latestTime".into(),
            app if self.processes > 1 => format!("mpirun -np {} {app} -parallel", self.processes),
            app => app.into(),
        }
    }
}

/// The files of a case: (path relative to the case folder, contents), sorted by path.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseFiles {
    /// The spec it was made from.
    pub spec: CaseSpec,
    /// The mesh topology.
    pub mesh: BlockMesh,
    /// Files.
    pub files: Vec<(String, String)>,
}

impl CaseFiles {
    /// FNV-1a hash of every file's path and contents: the identity of the case.
    pub fn fingerprint(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for (path, text) in &self.files {
            for b in path.bytes().chain([0]).chain(text.bytes()).chain([0]) {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
        format!("{h:016x}")
    }
}

/// Generate the case files.
pub fn generate(spec: &CaseSpec) -> Result<CaseFiles, CfdError> {
    let sec = spec.section()?;
    let mesh = block_mesh(&sec, &spec.settings.mesh)?;
    let json = serde_json::to_string_pretty(spec).map_err(|e| CfdError::Settings {
        origin: "phsv-case.json".into(),
        message: e.to_string(),
    })?;
    let mut files = vec![
        ("phsv-case.json".to_string(), json + "\n"),
        ("system/blockMeshDict".to_string(), block_mesh_dict(&mesh)),
        (
            "system/topoSetDict".to_string(),
            topo_set(&sec, &spec.settings),
        ),
        ("system/controlDict".to_string(), control_dict(spec, false)),
        ("system/fvSchemes".to_string(), fv_schemes(false)),
        ("system/fvSolution".to_string(), fv_solution(spec, false)),
        ("constant/transportProperties".to_string(), transport(spec)),
        (
            "constant/turbulenceProperties".to_string(),
            turbulence(spec),
        ),
        ("Allrun".to_string(), allrun(spec)),
    ];
    files.extend(fields(spec));
    if spec.settings.solver.processes > 1 {
        let dict = decompose_par_dict(spec.settings.solver.processes);
        files.push(("system/decomposeParDict".to_string(), dict.clone()));
        if spec.is_transient() {
            files.push((format!("{TRANSIENT_DIR}/system/decomposeParDict"), dict));
        }
    }
    if spec.is_transient() {
        let t = |f: &str| format!("{TRANSIENT_DIR}/{f}");
        files.extend([
            (t("system/controlDict"), control_dict(spec, true)),
            (t("system/fvSchemes"), fv_schemes(true)),
            (t("system/fvSolution"), fv_solution(spec, true)),
            (t("constant/transportProperties"), transport(spec)),
            (t("constant/turbulenceProperties"), turbulence(spec)),
        ]);
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(CaseFiles {
        spec: spec.clone(),
        mesh,
        files,
    })
}

fn allrun(spec: &CaseSpec) -> String {
    let mut s = String::from(
        "#!/bin/sh\n# One OpenFOAM run of this case (phsv cfd). Needs the OpenFOAM environment,\n# e.g. `. /usr/share/openfoam/etc/bashrc` (Debian) or your cluster's module.\ncd \"${0%/*}\" || exit 1\nset -e\n",
    );
    let mut started = false;
    for step in spec.steps() {
        if step.dir == TRANSIENT_DIR && !started {
            started = true;
            // Start the time-resolved run from the steady run's last written state.
            let fields = match spec.settings.turbulence {
                Turbulence::KOmegaSst => "U p k omega nut",
                Turbulence::Laminar => "U p",
            };
            let _ = write!(
                s,
                "latest=$(ls -d [0-9]* | sort -g | tail -n 1)\nmkdir -p {d}/constant {d}/0\nrm -rf {d}/constant/polyMesh\ncp -r constant/polyMesh {d}/constant/\nfor f in {fields}; do cp \"$latest/$f\" {d}/0/; done\n",
                d = step.dir,
            );
        }
        if step.dir == TRANSIENT_DIR {
            let _ = writeln!(
                s,
                "(cd {} && {} > ../{} 2>&1)",
                step.dir,
                step.command(),
                step.log()
            );
        } else {
            let _ = writeln!(s, "{} > {} 2>&1", step.command(), step.log());
        }
    }
    s
}

/// `system/decomposeParDict`: `n` subdomains side by side across the deflector's travel
/// (`simple`: equal cell counts by position; it needs no graph-partitioning library,
/// which not every OpenFOAM build has — Debian's has no Scotch decomposition).
fn decompose_par_dict(n: u32) -> String {
    format!(
        "{}numberOfSubdomains {n};\n\nmethod simple;\n\nsimpleCoeffs\n{{\n    n ({n} 1 1);\n    delta 0.001;\n}}\n\ncoeffs\n{{\n    n ({n} 1 1);\n}}\n",
        header("dictionary", "system", "decomposeParDict")
    )
}

fn topo_set(sec: &Section, s: &CfdSettings) -> String {
    let lv = sec.levels();
    // A quarter of the thinnest cell: the box holds the faces of the outlet plane only
    // (the side faces of the cells above and below have their centres half a cell away).
    let thinnest = if s.mesh.wall_cell_m > 0.0 {
        s.mesh.wall_cell_m.min(s.mesh.cell_size_m)
    } else {
        s.mesh.cell_size_m
    };
    let e = thinnest / (4.0 * f64::from(s.mesh.refinement));
    let (sp, ro, y) = (
        sec.splitter_width / 2.0,
        sec.receiver_outer(),
        lv.receiver_bottom,
    );
    let mut t = header("dictionary", "system", "topoSetDict");
    t.push_str(
        "// The receiver outlets (into the loop), as face zones oriented along -y.\nactions\n(\n",
    );
    for (name, lo, hi) in [("receiverA", sp, ro), ("receiverB", -ro, -sp)] {
        let _ = write!(
            t,
            "    {{\n        name {name}Faces;\n        type faceSet;\n        action new;\n        source boxToFace;\n        box ({} {} -1) ({} {} 1);\n    }}\n    {{\n        name {name};\n        type faceZoneSet;\n        action new;\n        source setAndNormalToFaceZone;\n        faceSet {name}Faces;\n        normal (0 -1 0);\n    }}\n",
            num(lo - e),
            num(y - e),
            num(hi + e),
            num(y + e)
        );
    }
    t.push_str(");\n");
    t
}
