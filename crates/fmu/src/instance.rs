//! One FMU instance as plain Rust: the parameters frozen into the FMU, the inputs, the
//! state machine of FMI 2.0 Co-Simulation and the integrator. The C functions of
//! [`crate::ffi`] only translate to and from it.

use crate::FmuError;
use crate::cosim::CoSim;
use crate::history::History;
use crate::variables::{self, FIRST_PARAMETER, INPUTS, OUTPUTS, Parameter};
use phsv_params::ValveParams;
use phsv_valve::{NSTATES, Ports, ValveModel, idx};
use std::path::{Path, PathBuf};

/// Name of the frozen parameter file in the FMU's `resources/`.
pub const PARAMETER_FILE: &str = "parameters.toml";

/// Where the instance is in the FMI 2.0 Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After `fmi2Instantiate` (parameters and inputs may be set).
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    StepMode,
    /// After `fmi2Terminate`.
    Terminated,
}

/// One instance of the valve FMU.
#[derive(Debug)]
pub struct Instance {
    frozen: String,
    resources: PathBuf,
    parameters: Vec<Parameter>,
    values: Vec<f64>,
    inputs: [f64; 5],
    start_time: f64,
    time: f64,
    phase: Phase,
    model: Option<ValveModel>,
    history: History,
    sim: Option<CoSim>,
    outputs: [f64; 6],
}

fn load(text: &str, origin: &str, overrides: &[String]) -> Result<ValveParams, FmuError> {
    let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
    Ok(phsv_params::load_str(text, origin, &refs)?)
}

impl Instance {
    /// An instance from the FMU's resources folder; `guid` must be the one
    /// `modelDescription.xml` was written with.
    pub fn new(resources: &Path, guid: &str) -> Result<Self, FmuError> {
        let path = resources.join(PARAMETER_FILE);
        let frozen = std::fs::read_to_string(&path).map_err(|e| FmuError::Resources {
            message: format!("cannot read {}: {e}", path.display()),
        })?;
        let expected = variables::guid(&frozen);
        if guid != expected {
            return Err(FmuError::Guid {
                given: guid.to_string(),
                expected,
            });
        }
        Self::from_text(frozen, resources)
    }

    /// An instance of a parameter text directly (tests, benchmarks).
    pub fn from_text(frozen: String, resources: &Path) -> Result<Self, FmuError> {
        let p = load(&frozen, "the FMU's parameters.toml", &[])?;
        let parameters = variables::parameters(&p)?;
        let values = parameters.iter().map(|q| q.start).collect();
        let mut me = Self {
            inputs: variables::input_starts(&p),
            frozen,
            resources: resources.to_path_buf(),
            parameters,
            values,
            start_time: 0.0,
            time: 0.0,
            phase: Phase::Instantiated,
            model: None,
            history: History::new(),
            sim: None,
            outputs: [0.0; 6],
        };
        me.build(&p)?;
        Ok(me)
    }

    fn build(&mut self, p: &ValveParams) -> Result<(), FmuError> {
        let model = ValveModel::from_params(p, &self.resources)?;
        if p.solver.method == phsv_params::SolverMethod::Bdf {
            return Err(FmuError::Parameters {
                message: "solver.method = \"bdf\": the FMU integrates with a one-step method that continues across communication points; use \"esdirk34\" (default) or \"tr-bdf2\"".into(),
            });
        }
        self.model = Some(model);
        Ok(())
    }

    /// The phase of the state machine.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Master time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// `fmi2SetupExperiment`: the start time.
    pub fn setup(&mut self, start_time: f64) -> Result<(), FmuError> {
        self.require(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start_time.is_finite() {
            return Err(FmuError::BadValue {
                name: "startTime".into(),
                value: start_time,
                allowed: "finite",
            });
        }
        self.start_time = start_time;
        self.time = start_time;
        Ok(())
    }

    fn require(&self, phases: &[Phase], what: &str) -> Result<(), FmuError> {
        if phases.contains(&self.phase) {
            Ok(())
        } else {
            Err(FmuError::Phase {
                call: what.to_string(),
                phase: format!("{:?}", self.phase),
            })
        }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), FmuError> {
        self.require(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    fn ports(&self) -> Ports {
        Ports {
            supply: self.inputs[1],
            ret: self.inputs[2],
            load: Some((self.inputs[3], self.inputs[4])),
        }
    }

    /// `fmi2ExitInitializationMode`: the parameters as set are validated and the valve
    /// is built, at rest at null.
    pub fn exit_initialization(&mut self) -> Result<(), FmuError> {
        self.require(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        let overrides: Vec<String> = self
            .parameters
            .iter()
            .zip(&self.values)
            .filter(|(q, v)| q.start.to_bits() != v.to_bits())
            .map(|(q, v)| format!("{}={v:?}", q.key))
            .collect();
        if !overrides.is_empty() {
            let p = load(&self.frozen, "the FMU's parameters.toml", &overrides)?;
            self.build(&p)?;
        }
        let ports = self.check_ports()?;
        let model = self.model.as_ref().ok_or(FmuError::NotBuilt)?;
        let sim = CoSim::new(model, self.time, ports);
        self.history = History::new();
        self.history
            .set(self.time, self.inputs[0], f64::NEG_INFINITY);
        self.sim = Some(sim);
        self.phase = Phase::StepMode;
        self.update_outputs(self.time)?;
        Ok(())
    }

    /// The physical range of input `vr`: `(lower, upper, description)`. Pressures as the
    /// parameter layer allows them (0 to 1e9 Pa); the demand as every command allows it
    /// (`phsv_valve::response::bode::check_demand`).
    fn input_range(&self, vr: u32) -> Option<(f64, f64, String)> {
        match vr {
            0 => {
                let rated = self.model.as_ref()?.params().second_stage.rated_voltage;
                let max = phsv_valve::response::bode::MAX_DEMAND_OVER_RATED * rated;
                Some((
                    -max,
                    max,
                    format!("±{max} V (ten times second_stage.rated_voltage = {rated} V)"),
                ))
            }
            1..=4 => Some((
                0.0,
                phsv_params::MAX_PRESSURE,
                format!(
                    "0..={:e} Pa (the parameters' pressure range)",
                    phsv_params::MAX_PRESSURE
                ),
            )),
            _ => None,
        }
    }

    fn check_ports(&self) -> Result<Ports, FmuError> {
        let ports = self.ports();
        if !(ports.supply > ports.ret && ports.ret >= 0.0) {
            return Err(FmuError::Inputs {
                message: format!(
                    "need supply_pressure > return_pressure >= 0, got supply_pressure = {} Pa, return_pressure = {} Pa",
                    ports.supply, ports.ret
                ),
            });
        }
        Ok(ports)
    }

    fn update_outputs(&mut self, t: f64) -> Result<(), FmuError> {
        let (Some(model), Some(sim)) = (&self.model, &self.sim) else {
            return Err(FmuError::NotBuilt);
        };
        let y = sim.state_at(t);
        self.outputs = outputs(model, &y, &self.ports());
        Ok(())
    }

    /// Set real variables by value reference; a NaN or an unknown reference is refused
    /// and nothing is changed.
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmuError> {
        self.require(
            &[Phase::Instantiated, Phase::Initialization, Phase::StepMode],
            "fmi2SetReal",
        )?;
        // Check all before changing any.
        for (&r, &v) in vr.iter().zip(values) {
            let name = self.name(r)?;
            if !v.is_finite() {
                return Err(FmuError::BadValue {
                    name,
                    value: v,
                    allowed: "finite",
                });
            }
            if r >= FIRST_PARAMETER && self.phase == Phase::StepMode {
                return Err(FmuError::Fixed { name });
            }
            if (10..16).contains(&r) {
                return Err(FmuError::NotSettable { name });
            }
            if let Some(allowed) = self.input_range(r)
                && !(allowed.0..=allowed.1).contains(&v)
            {
                return Err(FmuError::OutOfRange {
                    name,
                    value: v,
                    allowed: allowed.2,
                });
            }
        }
        let mut inputs = self.inputs;
        for (&r, &v) in vr.iter().zip(values) {
            if r < 5 {
                inputs[r as usize] = v;
            }
        }
        if !(inputs[1] > inputs[2] && inputs[2] >= 0.0) {
            return Err(FmuError::Inputs {
                message: format!(
                    "need supply_pressure > return_pressure >= 0, got supply_pressure = {} Pa, return_pressure = {} Pa; nothing was changed",
                    inputs[1], inputs[2]
                ),
            });
        }
        for (&r, &v) in vr.iter().zip(values) {
            match r {
                0 => {
                    self.inputs[0] = v;
                    if self.phase == Phase::StepMode {
                        let used = self
                            .sim
                            .as_ref()
                            .map_or(f64::NEG_INFINITY, |s| s.used_until());
                        self.history.set(self.time, v, used);
                    }
                }
                1..=4 => self.inputs[r as usize] = v,
                _ => self.values[(r - FIRST_PARAMETER) as usize] = v,
            }
        }
        if self.phase == Phase::StepMode {
            self.update_outputs(self.time)?;
        }
        Ok(())
    }

    /// The name of a value reference, or the error naming the unknown one.
    pub fn name(&self, vr: u32) -> Result<String, FmuError> {
        if let Some(i) = INPUTS.iter().find(|i| i.0 == vr) {
            return Ok(i.1.to_string());
        }
        if let Some(o) = OUTPUTS.iter().find(|o| o.0 == vr) {
            return Ok(o.1.to_string());
        }
        if vr >= FIRST_PARAMETER
            && let Some(q) = self.parameters.get((vr - FIRST_PARAMETER) as usize)
        {
            return Ok(q.key.to_string());
        }
        Err(FmuError::UnknownReference {
            vr,
            parameters: self.parameters.len(),
        })
    }

    /// Get real variables by value reference.
    pub fn get_real(&self, vr: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        for (&r, o) in vr.iter().zip(out.iter_mut()) {
            *o = match r {
                0..=4 => self.inputs[r as usize],
                10..=15 => self.outputs[(r - 10) as usize],
                _ if r >= FIRST_PARAMETER => {
                    self.name(r)?;
                    self.values[(r - FIRST_PARAMETER) as usize]
                }
                _ => {
                    self.name(r)?;
                    f64::NAN
                }
            };
        }
        Ok(())
    }

    /// `fmi2DoStep` from the master's time `t` by `h`; on failure the state at `t` is
    /// kept and the error says so.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        self.require(&[Phase::StepMode], "fmi2DoStep")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(FmuError::BadValue {
                name: "communicationStepSize".into(),
                value: h,
                allowed: "finite and > 0",
            });
        }
        if (t - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            return Err(FmuError::Time {
                given: t,
                expected: self.time,
            });
        }
        if self.time + h <= self.time {
            return Err(FmuError::NoAdvance {
                time: self.time,
                step: h,
            });
        }
        let ports = self.check_ports()?;
        let (Some(model), Some(sim)) = (&self.model, &mut self.sim) else {
            return Err(FmuError::NotBuilt);
        };
        sim.step(model, &self.history, ports, self.time, h)
            .map_err(|e| FmuError::Step {
                from: self.time,
                to: self.time + h,
                cause: e.to_string(),
            })?;
        self.time += h;
        self.update_outputs(self.time)?;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation (parameters at their frozen
    /// values, inputs at their start values).
    pub fn reset(&mut self) -> Result<(), FmuError> {
        let fresh = Self::from_text(self.frozen.clone(), &self.resources)?;
        *self = fresh;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        self.require(&[Phase::StepMode, Phase::Initialization], "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Integrator statistics and the number of returns to a communication point.
    pub fn solver_statistics(&self) -> Option<(phsv_valve::simulate::SolverStats, usize)> {
        self.sim.as_ref().map(|s| (s.stats(), s.restarts()))
    }
}

/// The outputs of a state at the given ports ([`OUTPUTS`] order).
pub fn outputs(model: &ValveModel, y: &[f64; NSTATES], ports: &Ports) -> [f64; 6] {
    let f = model.metering().flows(y[idx::XS], ports);
    [y[idx::XS], y[idx::XD], y[idx::PA], y[idx::PB], f.q_a, f.q_b]
}
