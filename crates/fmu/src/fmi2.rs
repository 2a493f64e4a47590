//! The FMI 2.0 C types and Co-Simulation function types, declared in Rust.
//!
//! Transcribed from the standard's headers `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h` (FMI 2.0.x, © MODELISAR consortium and Modelica Association
//! Project "FMI", BSD 2-Clause licence), with the names and layout those headers give
//! (enumerations as `c_int` constants named `TYPE_MEMBER`, function-pointer types as
//! `Option<unsafe extern "C" fn …>`, as C tools generate them). Declaring them here keeps
//! the build free of a C header parser (libclang): the list is short and has not changed
//! since FMI 2.0 was published in 2014. The functions of [`crate::ffi`] are checked against
//! these types at compile time, and `.ci/fmu.sh` runs the packaged FMU in FMPy, whose own
//! ctypes declarations of the same headers check the ABI at run time.

#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    missing_docs
)]

use std::ffi::{c_char, c_double, c_int, c_uint, c_void};

// fmi2TypesPlatform.h ("default" platform).
pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = c_double;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

// fmi2FunctionTypes.h: enumerations (C enums are `int`-sized on every FMI platform).
pub type fmi2Status = c_uint;
pub const fmi2Status_fmi2OK: fmi2Status = 0;
pub const fmi2Status_fmi2Warning: fmi2Status = 1;
pub const fmi2Status_fmi2Discard: fmi2Status = 2;
pub const fmi2Status_fmi2Error: fmi2Status = 3;
pub const fmi2Status_fmi2Fatal: fmi2Status = 4;
pub const fmi2Status_fmi2Pending: fmi2Status = 5;

pub type fmi2Type = c_uint;
pub const fmi2Type_fmi2ModelExchange: fmi2Type = 0;
pub const fmi2Type_fmi2CoSimulation: fmi2Type = 1;

pub type fmi2StatusKind = c_uint;
pub const fmi2StatusKind_fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2StatusKind_fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2StatusKind_fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2StatusKind_fmi2Terminated: fmi2StatusKind = 3;

// Callbacks given by the host.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// `fmi2CallbackFunctions` (packed to 8, as the header's `#pragma pack(push,8)`: on every
/// platform FMI supports that is the natural layout of five pointers).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// Function types: common functions.
pub type fmi2GetTypesPlatformTYPE = Option<unsafe extern "C" fn() -> *const c_char>;
pub type fmi2GetVersionTYPE = Option<unsafe extern "C" fn() -> *const c_char>;
pub type fmi2SetDebugLoggingTYPE = Option<
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
>;
pub type fmi2InstantiateTYPE = Option<
    unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
>;
pub type fmi2FreeInstanceTYPE = Option<unsafe extern "C" fn(fmi2Component)>;
pub type fmi2SetupExperimentTYPE = Option<
    unsafe extern "C" fn(
        fmi2Component,
        fmi2Boolean,
        fmi2Real,
        fmi2Real,
        fmi2Boolean,
        fmi2Real,
    ) -> fmi2Status,
>;
pub type fmi2EnterInitializationModeTYPE =
    Option<unsafe extern "C" fn(fmi2Component) -> fmi2Status>;
pub type fmi2ExitInitializationModeTYPE = Option<unsafe extern "C" fn(fmi2Component) -> fmi2Status>;
pub type fmi2TerminateTYPE = Option<unsafe extern "C" fn(fmi2Component) -> fmi2Status>;
pub type fmi2ResetTYPE = Option<unsafe extern "C" fn(fmi2Component) -> fmi2Status>;

// Getting and setting variable values.
type GetTYPE<T> = Option<
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status,
>;
type SetTYPE<T> = Option<
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status,
>;
pub type fmi2GetRealTYPE = GetTYPE<fmi2Real>;
pub type fmi2GetIntegerTYPE = GetTYPE<fmi2Integer>;
pub type fmi2GetBooleanTYPE = GetTYPE<fmi2Boolean>;
pub type fmi2GetStringTYPE = GetTYPE<fmi2String>;
pub type fmi2SetRealTYPE = SetTYPE<fmi2Real>;
pub type fmi2SetIntegerTYPE = SetTYPE<fmi2Integer>;
pub type fmi2SetBooleanTYPE = SetTYPE<fmi2Boolean>;
pub type fmi2SetStringTYPE = SetTYPE<fmi2String>;

// Getting and setting the internal FMU state.
pub type fmi2GetFMUstateTYPE =
    Option<unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status>;
pub type fmi2SetFMUstateTYPE =
    Option<unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status>;
pub type fmi2FreeFMUstateTYPE =
    Option<unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status>;
pub type fmi2SerializedFMUstateSizeTYPE =
    Option<unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status>;
pub type fmi2SerializeFMUstateTYPE =
    Option<unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status>;
pub type fmi2DeSerializeFMUstateTYPE = Option<
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status,
>;

// Getting partial derivatives.
pub type fmi2GetDirectionalDerivativeTYPE = Option<
    unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2ValueReference,
        usize,
        *const fmi2Real,
        *mut fmi2Real,
    ) -> fmi2Status,
>;

// Co-Simulation.
pub type fmi2SetRealInputDerivativesTYPE = Option<
    unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *const fmi2Real,
    ) -> fmi2Status,
>;
pub type fmi2GetRealOutputDerivativesTYPE = Option<
    unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *mut fmi2Real,
    ) -> fmi2Status,
>;
pub type fmi2DoStepTYPE =
    Option<unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status>;
pub type fmi2CancelStepTYPE = Option<unsafe extern "C" fn(fmi2Component) -> fmi2Status>;

// Inquiring the slave's status.
type StatusTYPE<T> =
    Option<unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status>;
pub type fmi2GetStatusTYPE = StatusTYPE<fmi2Status>;
pub type fmi2GetRealStatusTYPE = StatusTYPE<fmi2Real>;
pub type fmi2GetIntegerStatusTYPE = StatusTYPE<fmi2Integer>;
pub type fmi2GetBooleanStatusTYPE = StatusTYPE<fmi2Boolean>;
pub type fmi2GetStringStatusTYPE = StatusTYPE<fmi2String>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The callback struct is five pointers, in the header's order.
    #[test]
    fn callback_struct_layout_is_the_headers() {
        let p = std::mem::size_of::<*const c_void>();
        assert_eq!(std::mem::size_of::<fmi2CallbackFunctions>(), 5 * p);
        assert_eq!(std::mem::offset_of!(fmi2CallbackFunctions, logger), 0);
        assert_eq!(
            std::mem::offset_of!(fmi2CallbackFunctions, stepFinished),
            3 * p
        );
        assert_eq!(
            std::mem::offset_of!(fmi2CallbackFunctions, componentEnvironment),
            4 * p
        );
    }
}
