//! CFD settings: what the valve parameter set does not say — the turbulence model, the
//! viscosity, the parts of the 2-D section the thesis gives no dimension for, the mesh
//! and the solver controls. TOML with dotted `key=value` overrides, validated once.
//!
//! Geometry settings are ratios to the thesis's widths (Table 3-6), so the section
//! scales with the parameter set; the key names say what they are relative to.

use crate::CfdError;
use serde::{Deserialize, Serialize};
use toml::{Table, Value};

/// Turbulence treatment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Turbulence {
    /// Menter's k-omega SST RANS model (the default): the jet Reynolds number
    /// `Re = U J_w / nu` is about 1600-2300 at 70-140 bar with the thesis's CFD viscosity
    /// (Table 3-4), a transitional free jet that is turbulent once it impinges; SST
    /// integrates to the wall (y+ of a few cells at the default mesh) and stays robust in
    /// the separated groove flow. The thesis used k-epsilon (section 3.4.1.1).
    KOmegaSst,
    /// No turbulence model (a 2-D laminar jet at this Re is unsteady: use `mode = "transient"`).
    Laminar,
}

/// Steady (SIMPLE) or time-resolved (PIMPLE) solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `simpleFoam`: converged when the residuals and the monitored force and flows are
    /// steady over the last window of iterations.
    Steady,
    /// `simpleFoam` for `solver.start_iterations` to set up the mean flow, then
    /// `pimpleFoam` from that state (the default: the impinging jet is unsteady, and
    /// SIMPLE's iterations then oscillate without converging). The force and flows are
    /// time-averaged over the last `solver.average_fraction` of `solver.end_time_s`, with
    /// their fluctuation reported.
    Transient,
}

/// The 2-D section's dimensions the thesis does not give, as ratios (see [`crate::geometry`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Geometry {
    /// Length of the supply nozzle upstream of its exit, in jet widths `J_w`.
    pub nozzle_length_jet_widths: f64,
    /// Gap from the nozzle exit to the deflector's top face, in `J_w`.
    pub nozzle_gap_jet_widths: f64,
    /// Deflector plate thickness (height of the tapered slot), in slot widths `S_w`.
    pub deflector_thickness_slot_widths: f64,
    /// How far each side of the slot inlet reaches beyond the jet edge, in `x0` (Eq 68):
    /// the slot inlet is `J_w + 2 k x0` wide and tapers to `S_w` at its outlet.
    pub groove_inlet_overlap_x0: f64,
    /// Gap from the deflector's lower face to the receiver face, in `S_w`.
    pub receiver_gap_slot_widths: f64,
    /// Width of the deflector plate on each side of the slot inlet, in `R_w`: the plate
    /// then ends in the return chamber, which joins the gaps above and below it. `0`
    /// (the default): the plate reaches the return boundaries, so the spill from the
    /// nozzle-deflector gap and the flow under the plate leave separately.
    pub deflector_land_receiver_widths: f64,
    /// Length of each receiver channel, in receiver widths `R_w`.
    pub receiver_length_receiver_widths: f64,
    /// Height of the channel that loops the two receivers (Fig 3.8), in `R_w`.
    pub loop_height_receiver_widths: f64,
    /// Extent of the return chamber beyond each outer receiver edge, in `R_w`.
    pub return_margin_receiver_widths: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            nozzle_length_jet_widths: 2.0,
            nozzle_gap_jet_widths: 0.5,
            deflector_thickness_slot_widths: 2.0,
            groove_inlet_overlap_x0: 1.0,
            receiver_gap_slot_widths: 0.5,
            deflector_land_receiver_widths: 0.0,
            receiver_length_receiver_widths: 2.0,
            loop_height_receiver_widths: 1.0,
            return_margin_receiver_widths: 2.0,
        }
    }
}

/// Mesh settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mesh {
    /// Target cell size of the refinement-1 mesh, m (10 µm; the default refinement 2
    /// makes the production mesh of about 5 µm, the middle mesh of the study 1, 2, 4).
    pub cell_size_m: f64,
    /// Integer refinement: every block edge gets this many times the refinement-1 cells
    /// (so levels 1, 2, 4 are a systematic refinement with ratio 2).
    pub refinement: u32,
    /// Cell growth from the receivers out to the return boundaries (last over first).
    pub outer_grading: f64,
    /// Largest mesh accepted (refused before it is written).
    pub max_cells: usize,
    /// Height of the first cell at every wall and feature edge at refinement 1, m
    /// (inflation layers growing by `wall_growth` to `cell_size_m`; refinement `r` divides
    /// it by about `r`). `0` (the default): uniform cells, as the map of
    /// `data/tables/mark1-openfoam` was made. Wall-resolved (y+ < 1, no wall functions)
    /// needs about 0.8 µm with the thesis's fluid at 140 bar (see `data/cfd/`).
    pub wall_cell_m: f64,
    /// Largest ratio of neighbouring cells in the inflation layers (refinement 1).
    pub wall_growth: f64,
}

impl Default for Mesh {
    fn default() -> Self {
        Self {
            cell_size_m: 1e-5,
            refinement: 2,
            outer_grading: 4.0,
            max_cells: 2_000_000,
            wall_cell_m: 0.0,
            wall_growth: 1.15,
        }
    }
}

/// Solver controls and convergence criteria.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// `transient` (default) or `steady`.
    pub mode: Mode,
    /// Steady: most SIMPLE iterations.
    pub max_iterations: u32,
    /// Transient: SIMPLE iterations of the start-up before the time-resolved run.
    pub start_iterations: u32,
    /// Steady: every field's initial residual at the last iteration must be below this.
    pub residual_tolerance: f64,
    /// Steady: number of final iterations over which the monitors must be steady.
    pub window_iterations: u32,
    /// Band (max - min) of the force and the flows over the window (steady) or between
    /// the halves of the averaging window (transient), relative to the force scale
    /// `(P_s - P_r) S_w d` and the supply flow.
    pub monitor_tolerance: f64,
    /// Transient: simulated time, s.
    pub end_time_s: f64,
    /// Transient: the averaging window is the last `average_fraction` of the run.
    pub average_fraction: f64,
    /// Transient: largest Courant number of the adaptive time step.
    pub max_courant: f64,
    /// Band (steady) or drift between the window's halves (transient) of the force
    /// relative to the force itself; `0` (the default, as the map was judged): relative
    /// to the force scale with `monitor_tolerance` only.
    pub force_tolerance: f64,
    /// MPI processes of each run (`decomposePar`, `mpirun -np N … -parallel`,
    /// `reconstructPar`); 1 (the default): serial. A job array task asks for as many.
    #[serde(skip_serializing_if = "is_serial")]
    pub processes: u32,
    /// Transient: fewest transits of the slowest path (the loop or the return chambers,
    /// volume over mean flow) the averaging window must span; `0`: not required.
    pub min_window_transits: f64,
}

impl Default for Solver {
    fn default() -> Self {
        Self {
            mode: Mode::Transient,
            max_iterations: 4000,
            start_iterations: 1000,
            residual_tolerance: 1e-4,
            window_iterations: 300,
            monitor_tolerance: 2e-3,
            end_time_s: 4e-5,
            average_fraction: 0.75,
            max_courant: 0.8,
            force_tolerance: 0.0,
            processes: 1,
            min_window_transits: 0.0,
        }
    }
}

/// Everything about a CFD case that is not a valve parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CfdSettings {
    /// `k-omega-sst` (default) or `laminar`.
    pub turbulence: Turbulence,
    /// Dynamic viscosity, Pa s: 0.01, the phosphate ester of the thesis's CFD (Table 3-4).
    pub viscosity_pa_s: f64,
    /// Density, kg/m^3; absent: the parameter set's `fluid.density` (1004, Table 3-6).
    /// The test bench's HLP-32 mineral oil is about 860 kg/m^3 at 40 °C.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
    /// Absolute vapour (cavitation-onset) pressure of the fluid, Pa: below it a case's
    /// region is reported as cavitating. 100 Pa (the default) is the order of the vapour
    /// pressure of mineral oils and phosphate esters at 40 °C; dissolved air comes out
    /// at higher pressures (gaseous cavitation), so a larger value is the cautious one.
    pub vapour_pressure_pa: f64,
    /// Turbulence intensity at the supply inlet (fraction of the jet velocity).
    pub inlet_turbulence_intensity: f64,
    /// Turbulent mixing length at the supply inlet, in `J_w` (0.07 of a duct width).
    pub inlet_mixing_length_jet_widths: f64,
    /// The section's free dimensions.
    pub geometry: Geometry,
    /// Mesh.
    pub mesh: Mesh,
    /// Solver controls.
    pub solver: Solver,
}

impl Default for CfdSettings {
    fn default() -> Self {
        Self {
            turbulence: Turbulence::KOmegaSst,
            viscosity_pa_s: 0.01,
            density_kg_m3: None,
            vapour_pressure_pa: 100.0,
            inlet_turbulence_intensity: 0.05,
            inlet_mixing_length_jet_widths: 0.07,
            geometry: Geometry::default(),
            mesh: Mesh::default(),
            solver: Solver::default(),
        }
    }
}

/// One process: the key is left out of a case's `phsv-case.json`, so cases written before
/// it existed keep their fingerprint.
fn is_serial(n: &u32) -> bool {
    *n == 1
}

fn check(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), CfdError> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(())
    } else {
        Err(CfdError::Setting {
            key: key.into(),
            value: v.to_string(),
            allowed: format!("must be finite, > {lo:e} and <= {hi:e} ({unit})"),
        })
    }
}

fn check_int(key: &str, v: u64, lo: u64, hi: u64) -> Result<(), CfdError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(CfdError::Setting {
            key: key.into(),
            value: v.to_string(),
            allowed: format!("must be a whole number from {lo} to {hi}"),
        })
    }
}

impl CfdSettings {
    /// Check every setting once; errors name the dotted key.
    pub fn validate(&self) -> Result<(), CfdError> {
        check("viscosity_pa_s", self.viscosity_pa_s, 0.0, 10.0, "Pa s")?;
        if let Some(rho) = self.density_kg_m3 {
            check("density_kg_m3", rho, 100.0, 3000.0, "kg/m^3")?;
        }
        check(
            "inlet_turbulence_intensity",
            self.inlet_turbulence_intensity,
            0.0,
            0.5,
            "1",
        )?;
        check(
            "inlet_mixing_length_jet_widths",
            self.inlet_mixing_length_jet_widths,
            0.0,
            1.0,
            "1",
        )?;
        let g = &self.geometry;
        for (k, v) in [
            ("nozzle_length_jet_widths", g.nozzle_length_jet_widths),
            ("nozzle_gap_jet_widths", g.nozzle_gap_jet_widths),
            (
                "deflector_thickness_slot_widths",
                g.deflector_thickness_slot_widths,
            ),
            ("groove_inlet_overlap_x0", g.groove_inlet_overlap_x0),
            ("receiver_gap_slot_widths", g.receiver_gap_slot_widths),
            (
                "receiver_length_receiver_widths",
                g.receiver_length_receiver_widths,
            ),
            ("loop_height_receiver_widths", g.loop_height_receiver_widths),
            (
                "return_margin_receiver_widths",
                g.return_margin_receiver_widths,
            ),
        ] {
            check(&format!("geometry.{k}"), v, 0.0, 100.0, "1")?;
        }
        let land = g.deflector_land_receiver_widths;
        if !(land.is_finite() && (0.0..=100.0).contains(&land)) {
            return Err(CfdError::Setting {
                key: "geometry.deflector_land_receiver_widths".into(),
                value: land.to_string(),
                allowed:
                    "must be finite, >= 0 (0: the plate reaches the return boundaries) and <= 100"
                        .into(),
            });
        }
        check("mesh.cell_size_m", self.mesh.cell_size_m, 1e-8, 1e-3, "m")?;
        check_int("mesh.refinement", self.mesh.refinement.into(), 1, 16)?;
        check(
            "mesh.outer_grading",
            self.mesh.outer_grading,
            0.0,
            100.0,
            "1",
        )?;
        check_int("mesh.max_cells", self.mesh.max_cells as u64, 1, 100_000_000)?;
        let wall = self.mesh.wall_cell_m;
        if !(wall.is_finite() && (wall == 0.0 || (1e-9..self.mesh.cell_size_m).contains(&wall))) {
            return Err(CfdError::Setting {
                key: "mesh.wall_cell_m".into(),
                value: wall.to_string(),
                allowed: format!(
                    "must be 0 (uniform cells) or from 1e-9 m to below mesh.cell_size_m = {:e} m",
                    self.mesh.cell_size_m
                ),
            });
        }
        check("mesh.wall_growth", self.mesh.wall_growth, 1.0, 1.5, "1")?;
        let s = &self.solver;
        check_int(
            "solver.max_iterations",
            s.max_iterations.into(),
            10,
            1_000_000,
        )?;
        check_int(
            "solver.start_iterations",
            s.start_iterations.into(),
            1,
            1_000_000,
        )?;
        check_int(
            "solver.window_iterations",
            s.window_iterations.into(),
            2,
            u64::from(s.max_iterations),
        )?;
        check(
            "solver.residual_tolerance",
            s.residual_tolerance,
            0.0,
            1.0,
            "1",
        )?;
        check(
            "solver.monitor_tolerance",
            s.monitor_tolerance,
            0.0,
            1.0,
            "1",
        )?;
        check("solver.end_time_s", s.end_time_s, 0.0, 1.0, "s")?;
        check("solver.average_fraction", s.average_fraction, 0.0, 1.0, "1")?;
        check("solver.max_courant", s.max_courant, 0.0, 10.0, "1")?;
        check_int("solver.processes", s.processes.into(), 1, 1024)?;
        for (k, v, hi) in [
            ("solver.force_tolerance", s.force_tolerance, 1.0),
            ("solver.min_window_transits", s.min_window_transits, 1000.0),
        ] {
            if !(v.is_finite() && (0.0..=hi).contains(&v)) {
                return Err(CfdError::Setting {
                    key: k.into(),
                    value: v.to_string(),
                    allowed: format!("must be from 0 (not required) to {hi}"),
                });
            }
        }
        check(
            "vapour_pressure_pa",
            self.vapour_pressure_pa,
            0.0,
            1e6,
            "Pa",
        )?;
        Ok(())
    }

    /// Settings from an optional TOML file (merged over the defaults) and dotted
    /// `key=value` overrides, validated.
    pub fn load(text: Option<(&str, &str)>, overrides: &[&str]) -> Result<Self, CfdError> {
        let mut table = match text {
            Some((text, origin)) => text.parse::<Table>().map_err(|e| CfdError::Settings {
                origin: origin.into(),
                message: e.to_string().trim().to_string(),
            })?,
            None => Table::new(),
        };
        for o in overrides {
            let (path, value) = phsv_params::parse_override(o).map_err(|e| CfdError::Settings {
                origin: format!("--cfd-set {o}"),
                message: e.to_string(),
            })?;
            insert(&mut table, &path, value).map_err(|message| CfdError::Settings {
                origin: format!("--cfd-set {o}"),
                message,
            })?;
        }
        ints_to_floats(
            &mut table,
            &[
                "refinement",
                "max_cells",
                "max_iterations",
                "start_iterations",
                "window_iterations",
                "processes",
            ],
        );
        let s: Self = Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| CfdError::Settings {
                origin: text.map_or("--cfd-set".into(), |t| t.1.to_string()),
                message: e.message().to_string(),
            })?;
        s.validate()?;
        Ok(s)
    }
}

fn insert(table: &mut Table, path: &[String], value: Value) -> Result<(), String> {
    let Some((last, parents)) = path.split_last() else {
        return Err("empty key".into());
    };
    let mut cur = table;
    for seg in parents {
        let entry = cur
            .entry(seg.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        cur = match entry {
            Value::Table(t) => t,
            _ => return Err(format!("`{seg}` is a value, not a section")),
        };
    }
    cur.insert(last.clone(), value);
    Ok(())
}

/// Integers are accepted where a float is expected (`cell_size_m = 5` would be odd, but
/// `outer_grading = 4` is natural); the whole-number keys stay integers.
fn ints_to_floats(t: &mut Table, keep: &[&str]) {
    for (k, v) in t.iter_mut() {
        match v {
            Value::Integer(i) if !keep.contains(&k.as_str()) => *v = Value::Float(*i as f64),
            Value::Table(inner) => ints_to_floats(inner, keep),
            _ => {}
        }
    }
}
