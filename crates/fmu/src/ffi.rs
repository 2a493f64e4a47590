//! The C functions of FMI 2.0 Co-Simulation, typed by [`crate::fmi2`] (the standard's
//! headers, declared in Rust; each function is checked against its `fmi2…TYPE` at
//! compile time). Every function catches panics and null pointers: a host never crashes
//! because of this library. Errors go to the host's logger with the instance name and
//! return `fmi2Error`.

// Each function is documented by the FMI 2.0 standard (section 2.1 and 4.2).
#![allow(non_snake_case, missing_docs, clippy::missing_safety_doc)]

use crate::fmi2::*;
use crate::instance::Instance;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// What a `fmi2Component` points to.
struct Component {
    instance: Instance,
    name: CString,
    logger: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    debug: bool,
}

fn log_to(
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    message: &str,
) {
    let Some(f) = logger else {
        return;
    };
    let category: &CStr = if status == OK {
        c"logAll"
    } else {
        c"logStatusError"
    };
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the host gave this logger for this purpose; "%s" with one C string is the
    // only use of the variadic arguments.
    unsafe {
        f(
            env,
            name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        )
    };
}

impl Component {
    fn log(&self, status: fmi2Status, message: &str) {
        if status != OK || self.debug {
            log_to(self.logger, self.environment, &self.name, status, message);
        }
    }
}

thread_local! {
    /// Whether this thread is inside one of this library's FMI functions.
    static IN_CALL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// The message of the last panic caught inside one.
    static LAST_PANIC: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Run `f` with panics caught and kept quiet: a panic inside an FMI call is reported to
/// the host's logger (by the caller), never printed with a backtrace on the host's
/// stderr. Panics elsewhere in the host process go to the hook it had.
fn quietly<R>(f: impl FnOnce() -> R) -> std::thread::Result<R> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CALL.with(std::cell::Cell::get) {
                let text = info.to_string();
                LAST_PANIC.with(|p| *p.borrow_mut() = Some(text));
            } else {
                previous(info);
            }
        }));
    });
    let outer = IN_CALL.with(|c| c.replace(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    IN_CALL.with(|c| c.set(outer));
    r
}

/// The message of the panic [`quietly`] caught last on this thread.
fn last_panic() -> String {
    LAST_PANIC
        .with(|p| p.borrow_mut().take())
        .unwrap_or_else(|| "no message".into())
}

/// Run `f` on the component behind `c`, turning errors and panics into a logged
/// `fmi2Error`.
fn with(
    c: fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Component) -> Result<(), crate::FmuError>,
) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one this library returned from fmi2Instantiate
    // and has not freed (the FMI contract).
    let comp = unsafe { &mut *(c as *mut Component) };
    match quietly(|| f(comp)) {
        Ok(Ok(())) => OK,
        Ok(Err(e)) => {
            comp.log(ERROR, &format!("{call}: {e}"));
            ERROR
        }
        Err(_) => {
            let why = last_panic();
            comp.log(
                ERROR,
                &format!(
                    "{call}: internal error (panic caught: {why}); the instance state is kept"
                ),
            );
            ERROR
        }
    }
}

/// A C string, or `None`.
unsafe fn text<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the host passes NUL-terminated strings (FMI contract).
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// percent-decoded.
pub fn uri_to_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = rest
        .strip_prefix("//localhost")
        .or_else(|| rest.strip_prefix("//"))
        .unwrap_or(rest);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(std::path::PathBuf::from(String::from_utf8(out).ok()?))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = quietly(|| {
        // SAFETY: the host passes its callbacks or null.
        let (logger, environment) = match unsafe { functions.as_ref() } {
            Some(f) => (f.logger, f.componentEnvironment),
            None => (None, std::ptr::null_mut()),
        };
        // SAFETY: host strings.
        let name = unsafe { text(instanceName) }
            .unwrap_or("phsv_valve")
            .to_string();
        let cname = CString::new(name.clone()).unwrap_or_default();
        let fail = |m: String| {
            log_to(
                logger,
                environment,
                &cname,
                ERROR,
                &format!("fmi2Instantiate: {m}"),
            );
            std::ptr::null_mut()
        };
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail(
                "this FMU is Co-Simulation only (fmuType must be fmi2CoSimulation)".into(),
            );
        }
        // SAFETY: host strings.
        let Some(guid) = (unsafe { text(fmuGUID) }) else {
            return fail("no GUID given".into());
        };
        // SAFETY: host strings.
        let Some(location) = (unsafe { text(fmuResourceLocation) }) else {
            return fail("no resource location given".into());
        };
        let Some(resources) = uri_to_path(location) else {
            return fail(format!("resource location `{location}` is not a file: URI"));
        };
        match Instance::new(&resources, guid) {
            Ok(instance) => Box::into_raw(Box::new(Component {
                instance,
                name: cname.clone(),
                logger,
                environment,
                debug: loggingOn != 0,
            })) as fmi2Component,
            Err(e) => fail(e.to_string()),
        }
    });
    r.unwrap_or(std::ptr::null_mut())
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        let _ = quietly(|| {
            // SAFETY: the pointer came from fmi2Instantiate and is freed once.
            drop(unsafe { Box::from_raw(c as *mut Component) });
        });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    _nCategories: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    with(c, "fmi2SetDebugLogging", |comp| {
        comp.debug = loggingOn != 0;
        Ok(())
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    with(c, "fmi2SetupExperiment", |comp| {
        comp.instance.setup(startTime)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2EnterInitializationMode", |comp| {
        comp.instance.enter_initialization()
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2ExitInitializationMode", |comp| {
        comp.instance.exit_initialization()
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2Terminate", |comp| {
        if let Some((st, restarts)) = comp.instance.solver_statistics() {
            comp.log(
                OK,
                &format!(
                    "integrator: {} steps, {} error-test failures, {} Newton iterations, {} Jacobian setups, {restarts} returns to a communication point",
                    st.steps, st.error_test_failures, st.newton_iterations, st.jacobian_setups
                ),
            );
        }
        comp.instance.terminate()
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2Reset", |comp| comp.instance.reset())
}

/// Slices of `n` values at host pointers (empty when `n = 0`).
unsafe fn slices<'a, A, B>(a: *const A, b: *mut B, n: usize) -> Option<(&'a [A], &'a mut [B])> {
    if n == 0 {
        return Some((&[], &mut []));
    }
    if a.is_null() || b.is_null() {
        return None;
    }
    // SAFETY: the host passes arrays of n elements (FMI contract).
    Some(unsafe {
        (
            std::slice::from_raw_parts(a, n),
            std::slice::from_raw_parts_mut(b, n),
        )
    })
}

fn null_arrays() -> crate::FmuError {
    crate::FmuError::Inputs {
        message: "null value-reference or value array".into(),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with(c, "fmi2GetReal", |comp| {
        // SAFETY: host arrays.
        let (r, v) = unsafe { slices(vr, value, nvr) }.ok_or_else(null_arrays)?;
        comp.instance.get_real(r, v)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with(c, "fmi2SetReal", |comp| {
        // SAFETY: host arrays.
        let (r, v) = unsafe { slices(vr, value as *mut fmi2Real, nvr) }.ok_or_else(null_arrays)?;
        comp.instance.set_real(r, v)
    })
}

fn no_such(kind: &str, n: usize) -> Result<(), crate::FmuError> {
    if n == 0 {
        Ok(())
    } else {
        Err(crate::FmuError::Inputs {
            message: format!("this FMU has no {kind} variables"),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with(c, "fmi2GetInteger", |_| no_such("Integer", nvr))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Integer,
) -> fmi2Status {
    with(c, "fmi2SetInteger", |_| no_such("Integer", nvr))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2GetBoolean", |_| no_such("Boolean", nvr))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2SetBoolean", |_| no_such("Boolean", nvr))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    with(c, "fmi2GetString", |_| no_such("String", nvr))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    with(c, "fmi2SetString", |_| no_such("String", nvr))
}

fn unsupported(what: &str) -> Result<(), crate::FmuError> {
    Err(crate::FmuError::Unsupported {
        what: what.to_string(),
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, _s: *mut fmi2FMUstate) -> fmi2Status {
    with(c, "fmi2GetFMUstate", |_| {
        unsupported("FMU states (canGetAndSetFMUstate = false)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, _s: fmi2FMUstate) -> fmi2Status {
    with(c, "fmi2SetFMUstate", |_| {
        unsupported("FMU states (canGetAndSetFMUstate = false)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, _s: *mut fmi2FMUstate) -> fmi2Status {
    with(c, "fmi2FreeFMUstate", |_| {
        unsupported("FMU states (canGetAndSetFMUstate = false)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    _s: fmi2FMUstate,
    _size: *mut usize,
) -> fmi2Status {
    with(c, "fmi2SerializedFMUstateSize", |_| {
        unsupported("FMU state serialisation")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    _s: fmi2FMUstate,
    _bytes: *mut fmi2Byte,
    _size: usize,
) -> fmi2Status {
    with(c, "fmi2SerializeFMUstate", |_| {
        unsupported("FMU state serialisation")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    _bytes: *const fmi2Byte,
    _size: usize,
    _s: *mut fmi2FMUstate,
) -> fmi2Status {
    with(c, "fmi2DeSerializeFMUstate", |_| {
        unsupported("FMU state serialisation")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vu: *const fmi2ValueReference,
    _nu: usize,
    _vk: *const fmi2ValueReference,
    _nk: usize,
    _dv: *const fmi2Real,
    _dd: *mut fmi2Real,
) -> fmi2Status {
    with(c, "fmi2GetDirectionalDerivative", |_| {
        unsupported("directional derivatives (phsv linear --export gives the linear model)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    with(c, "fmi2SetRealInputDerivatives", |_| {
        unsupported("input derivatives (canInterpolateInputs = false)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with(c, "fmi2GetRealOutputDerivatives", |_| {
        unsupported("output derivatives (maxOutputDerivativeOrder = 0)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2DoStep", |comp| {
        comp.instance
            .do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2CancelStep", |_| {
        unsupported("asynchronous steps (fmi2DoStep never returns fmi2Pending)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    with(c, "fmi2GetStatus", |_| {
        unsupported("fmi2GetStatus (no asynchronous steps)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with(c, "fmi2GetRealStatus", |comp| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime || value.is_null() {
            return unsupported("fmi2GetRealStatus other than fmi2LastSuccessfulTime");
        }
        // SAFETY: non-null host pointer.
        unsafe { *value = comp.instance.time() };
        Ok(())
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with(c, "fmi2GetIntegerStatus", |_| {
        unsupported("fmi2GetIntegerStatus")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2GetBooleanStatus", |_| {
        if s == fmi2StatusKind_fmi2Terminated && !value.is_null() {
            // SAFETY: non-null host pointer.
            unsafe { *value = 0 };
            return Ok(());
        }
        unsupported("fmi2GetBooleanStatus other than fmi2Terminated")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    with(c, "fmi2GetStringStatus", |_| {
        unsupported("fmi2GetStringStatus")
    })
}

// Every function has the type the standard's headers give it.
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);

#[cfg(test)]
mod tests {
    use super::uri_to_path;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(
            uri_to_path("file:///tmp/a%20b/resources").unwrap(),
            std::path::PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(
            uri_to_path("file:/tmp/x").unwrap(),
            std::path::PathBuf::from("/tmp/x")
        );
        assert_eq!(
            uri_to_path("file://localhost/tmp/x").unwrap(),
            std::path::PathBuf::from("/tmp/x")
        );
        assert!(uri_to_path("http://x").is_none());
        assert!(uri_to_path("file:///bad%zz").is_none());
    }
}

#[cfg(test)]
mod quiet_tests {
    use super::{last_panic, quietly};

    /// A panic inside an FMI call is caught, its message kept for the host's logger,
    /// and nothing is printed (issue 30 P1: a backtrace reached the host's stderr).
    #[test]
    fn panics_in_calls_are_caught_and_kept_for_the_logger() {
        let r = quietly(|| -> u32 { panic!("min > max") });
        assert!(r.is_err());
        assert!(last_panic().contains("min > max"));
        assert_eq!(quietly(|| 7).unwrap(), 7);
    }
}
