//! The FMI 2.0 Co-Simulation C ABI, generic over the model. All `unsafe` of the layer lives
//! here: raw pointers from the importer are checked and turned into slices and strings, every
//! function runs under `catch_unwind` so that no panic crosses into the host, and messages reach
//! the importer's logger with a literal "%s" format. [`export_fmi2!`](crate::export_fmi2)
//! emits the `extern "C"` symbols of one model, each calling the function of the same name here.

#![allow(non_snake_case, clippy::missing_safety_doc)]

mod calls;

pub use calls::{Call, CallSequence};

use crate::abi::{self, States, input_slice, output_slice, text};
use crate::description::ModelDescription;
use crate::guard::{self, Needs};
use crate::instance::{FunctionNames, Instance};
use crate::log::{Category, Logger, Silent, Status};
use crate::model::Model;
use std::ffi::{CStr, CString, c_char, c_int, c_void};

use fmi_sys::fmi2::{
    FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_LAST_SUCCESSFUL_TIME, FMI2_TERMINATED, FMI2_TRUE,
    Fmi2CallbackLogger as LoggerCallback,
};
pub use fmi_sys::fmi2::{
    Fmi2Boolean, Fmi2CallbackFunctions as CallbackFunctions, Fmi2Component, Fmi2Status, Fmi2String,
    Fmi2ValueReference,
};

fn status_code(status: Status) -> Fmi2Status {
    status as Fmi2Status
}

/// Forwards messages to the importer's logger callback.
#[derive(Clone)]
struct CallbackLogger {
    callback: LoggerCallback,
    environment: *mut c_void,
    instance_name: CString,
}

// The environment pointer is the importer's, handed back untouched; an instance is used by one
// thread at a time as the standard requires.
unsafe impl Send for CallbackLogger {}

impl Logger for CallbackLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the callback is the importer's logger; "%s" consumes exactly one string.
        unsafe {
            (self.callback)(
                self.environment,
                self.instance_name.as_ptr(),
                status_code(status),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// FMI 2.0's names of the instance's operations.
pub const NAMES: FunctionNames = FunctionNames {
    prefix: "fmi2",
    get_real: "GetReal",
    get_integer: "GetInteger",
    set_real: "SetReal",
    setup_experiment: "SetupExperiment",
    set_fmu_state: "SetFMUstate",
    set_input_derivatives: "SetRealInputDerivatives",
    get_output_derivatives: "GetRealOutputDerivatives",
    last_successful_time: "fmi2LastSuccessfulTime",
};

/// FMI 2.0's part of a component: nothing beyond the shared parts.
pub(crate) struct Fmi2;

impl guard::Abi for Fmi2 {
    const MAGIC: u64 = 0x4252_414b_4547_524e;
    const PREFIX: &'static str = "fmi2";
    const FMU_STATE_FLAGS: [&'static str; 2] = ["canGetAndSetFMUstate", "canSerializeFMUstate"];
}

/// Runs `body` on the instance behind `c` once the call sequence allows `call` (through the
/// shared guard: pointer and model checks, re-entrancy, deferred free, panics).
#[inline]
unsafe fn with_instance<M: Model>(
    c: Fmi2Component,
    call: Call,
    name: &str,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Fmi2Status {
    unsafe { with_states::<M>(c, call, name, |instance, _| body(instance)) }
}

/// [`with_instance`], with the instance's FMU states.
#[inline]
unsafe fn with_states<M: Model>(
    c: Fmi2Component,
    call: Call,
    name: &str,
    body: impl FnOnce(&mut Instance<M>, &mut States<M>) -> Status,
) -> Fmi2Status {
    let status = unsafe {
        guard::call::<M, Fmi2>(
            c,
            name,
            needs(call),
            |parts| parts.instance.check(call, name),
            |parts| body(&mut parts.instance, &mut parts.states),
        )
    };
    status_code(status)
}

/// The optional capability `call` needs.
#[inline]
fn needs(call: Call) -> Needs {
    match call {
        Call::GetFmuState | Call::SetFmuState | Call::FreeFmuState => Needs::FmuState,
        Call::SerializedFmuStateSize | Call::SerializeFmuState | Call::DeserializeFmuState => {
            Needs::SerializedFmuState
        }
        _ => Needs::Nothing,
    }
}

/// The local path of a `file:` URI (`file:///abs`, `file:/abs`, `file://localhost/abs`),
/// percent-decoded.
fn resource_path(uri: &str) -> Result<std::path::PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("{uri:?} is not a file: URI"))?;
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let slash = authority_and_path
                .find('/')
                .unwrap_or(authority_and_path.len());
            let (host, path) = authority_and_path.split_at(slash);
            if !(host.is_empty() || host == "localhost") {
                return Err(format!("{uri:?} names a remote host"));
            }
            path
        }
        None => rest,
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("{uri:?} has a bad percent escape"))?;
            decoded.push(hex);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let path = String::from_utf8(decoded).map_err(|_| format!("{uri:?} decodes to non-UTF-8"))?;
    Ok(std::path::PathBuf::from(path))
}

macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(status) => return status,
        }
    };
}

pub fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

pub fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn fmi2Instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    fmu_guid: Fmi2String,
    fmu_resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guard::instantiate(|| {
        // SAFETY: the importer passes a valid callbacks struct or NULL.
        let functions = unsafe { functions.as_ref() }?;
        // A name that is not UTF-8 is taken as it reads, invalid bytes replaced (it only
        // labels log messages).
        let name = if instance_name.is_null() {
            Default::default()
        } else {
            unsafe { CStr::from_ptr(instance_name) }.to_string_lossy()
        };
        let guard = functions.logger.map(|callback| CallbackLogger {
            callback,
            environment: functions.component_environment,
            instance_name: CString::new(if name.is_empty() { "?" } else { &*name })
                .unwrap_or_default(),
        });
        let logger: Box<dyn Logger> = match &guard {
            Some(logger) => Box::new(logger.clone()),
            None => Box::new(Silent),
        };
        let md: &ModelDescription = M::description();
        let request = guard::Request {
            function: "Instantiate",
            instance_name: &name,
            empty_name: "instanceName is NULL or empty",
            refusal: (fmu_type != FMI2_CO_SIMULATION).then(|| {
                format!(
                    "fmuType {fmu_type} is not fmi2CoSimulation ({FMI2_CO_SIMULATION}): {} supports Co-Simulation only",
                    md.model_identifier
                )
            }),
            token: (unsafe { text(fmu_guid) }, "fmuGUID"),
        };
        let guard = guard.map(|logger| Box::new(logger) as Box<dyn Logger>);
        guard::make::<M, Fmi2>(
            &NAMES,
            (logger, guard),
            logging_on != FMI2_FALSE,
            request,
            |instance| {
                // The model needs no resources; a location that is not a file URI is only worth a
                // note.
                if !fmu_resource_location.is_null()
                    && let Err(e) = unsafe { text(fmu_resource_location) }
                        .ok_or_else(|| "is not UTF-8".to_string())
                        .and_then(resource_path)
                {
                    instance.log(
                        Status::Warning,
                        Category::StatusWarning,
                        &format!(
                            "fmi2Instantiate: fmuResourceLocation {e}; the model needs no resources"
                        ),
                    );
                }
                Fmi2
            },
        )
    })
}

/// Frees the instance; called from inside the logger while another call on the instance runs,
/// the free is deferred to the end of that call (the importer gave the instance up either way).
pub unsafe fn fmi2FreeInstance<M: Model>(c: Fmi2Component) {
    unsafe { guard::free::<M, Fmi2>(c, "FreeInstance") }
}

pub unsafe fn fmi2SetDebugLogging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    const NAME: &str = "SetDebugLogging";
    unsafe {
        with_instance::<M>(c, Call::SetDebugLogging, NAME, |instance| {
            abi::set_debug_logging(
                instance,
                NAME,
                logging_on != FMI2_FALSE,
                categories,
                n_categories,
            )
        })
    }
}

pub unsafe fn fmi2SetupExperiment<M: Model>(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, Call::SetupExperiment, "SetupExperiment", |instance| {
            instance.setup_experiment(
                start_time,
                (stop_time_defined != FMI2_FALSE).then_some(stop_time),
            )
        })
    }
}

pub unsafe fn fmi2EnterInitializationMode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(
            c,
            Call::EnterInitializationMode,
            "EnterInitializationMode",
            |instance| instance.enter_initialization(),
        )
    }
}

pub unsafe fn fmi2ExitInitializationMode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(
            c,
            Call::ExitInitializationMode,
            "ExitInitializationMode",
            |instance| instance.exit_initialization(),
        )
    }
}

pub unsafe fn fmi2Terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, Call::Terminate, "Terminate", |instance| {
            instance.terminate()
        })
    }
}

pub unsafe fn fmi2Reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_instance::<M>(c, Call::Reset, "Reset", |instance| instance.reset()) }
}

/// The getters' common part: checked arrays `vr[0..nvr]` and `value[0..nvr]`, then `get`.
#[inline]
unsafe fn get_values<T, M: Model>(
    c: Fmi2Component,
    call: Call,
    name: &str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, call, name, |instance| {
            let vrs = try_status!(input_slice(instance, name, "vr[]", vr, nvr));
            let values = try_status!(output_slice(instance, name, "value[]", value, nvr));
            get(instance, vrs, values)
        })
    }
}

pub unsafe fn fmi2GetReal<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        get_values::<_, M>(
            c,
            Call::GetReal,
            "GetReal",
            vr,
            nvr,
            value,
            Instance::<M>::get_real,
        )
    }
}

pub unsafe fn fmi2GetInteger<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe {
        get_values::<_, M>(
            c,
            Call::GetInteger,
            "GetInteger",
            vr,
            nvr,
            value,
            Instance::<M>::get_integer,
        )
    }
}

pub unsafe fn fmi2GetBoolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        get_values::<_, M>(
            c,
            Call::GetBoolean,
            "GetBoolean",
            vr,
            nvr,
            value,
            |instance, vrs, values| {
                // fmi2Boolean is a C int: convert one value at a time, without allocating.
                for (vr, value) in vrs.iter().zip(values.iter_mut()) {
                    let mut b = [false];
                    let status = instance.get_boolean(std::slice::from_ref(vr), &mut b);
                    if status != Status::Ok {
                        return status;
                    }
                    *value = if b[0] { FMI2_TRUE } else { FMI2_FALSE };
                }
                Status::Ok
            },
        )
    }
}

pub unsafe fn fmi2GetString<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    unsafe {
        get_values::<_, M>(
            c,
            Call::GetString,
            "GetString",
            vr,
            nvr,
            value,
            |instance, vrs, _| match vrs.first() {
                None => Status::Ok,
                Some(vr) => instance.refuse(
                    "GetString",
                    &format!("no String variable has value reference {vr}"),
                ),
            },
        )
    }
}

pub unsafe fn fmi2SetReal<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    const NAME: &str = "SetReal";
    unsafe {
        with_instance::<M>(c, Call::SetReal, NAME, |instance| {
            let vrs = try_status!(input_slice(instance, NAME, "vr[]", vr, nvr));
            let values = try_status!(input_slice(instance, NAME, "value[]", value, nvr));
            instance.set_real(vrs, values)
        })
    }
}

/// The setters of types that have no settable variable: each checks its arguments and refuses
/// the first value reference by name.
macro_rules! refusing_setter {
    ($fn:ident, $call:ident, $name:literal, $kind:literal, $ty:ty) => {
        pub unsafe fn $fn<M: Model>(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> Fmi2Status {
            unsafe {
                with_instance::<M>(c, Call::$call, $name, |instance| {
                    let vrs = try_status!(input_slice(instance, $name, "vr[]", vr, nvr));
                    let _ = try_status!(input_slice(instance, $name, "value[]", value, nvr));
                    instance.refuse_set($name, $kind, vrs)
                })
            }
        }
    };
}

refusing_setter!(fmi2SetInteger, SetInteger, "SetInteger", "Integer", c_int);
refusing_setter!(
    fmi2SetBoolean,
    SetBoolean,
    "SetBoolean",
    "Boolean",
    Fmi2Boolean
);
refusing_setter!(fmi2SetString, SetString, "SetString", "String", Fmi2String);

/// Functions of capabilities the layer does not provide: they check the call sequence, then
/// refuse with the reason.
macro_rules! undeclared {
    ($fn:ident($($arg:ident: $ty:ty),*), $call:ident, $name:literal, $reason:literal) => {
        pub unsafe fn $fn<M: Model>(c: Fmi2Component, $($arg: $ty),*) -> Fmi2Status {
            $(let _ = $arg;)*
            unsafe { with_instance::<M>(c, Call::$call, $name, |instance| instance.refuse($name, $reason)) }
        }
    };
}

undeclared!(fmi2GetDirectionalDerivative(_unknowns: *const Fmi2ValueReference, _n_unknowns: usize,
    _knowns: *const Fmi2ValueReference, _n_knowns: usize, _dv_known: *const f64, _dv_unknown: *mut f64),
    GetDirectionalDerivative, "GetDirectionalDerivative",
    "providesDirectionalDerivative is false in the modelDescription");
undeclared!(
    fmi2CancelStep(),
    CancelStep,
    "CancelStep",
    "fmi2DoStep is synchronous: there is no step in progress to cancel"
);

pub unsafe fn fmi2DoStep<M: Model>(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, Call::DoStep, "DoStep", |instance| {
            instance.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// Status queries: `kind` selects what is asked; only some kinds have an answer for a
/// synchronous slave, the others get fmi2Discard.
unsafe fn status_query<T, M: Model>(
    c: Fmi2Component,
    name: &str,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>) -> Option<T>,
    unanswerable: &str,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, Call::GetStatus, name, |instance| {
            let Some(slot) = value.as_mut() else {
                return instance.refuse(name, "value is NULL");
            };
            match answer(instance) {
                Some(v) => {
                    *slot = v;
                    Status::Ok
                }
                None => {
                    instance.log(
                        Status::Discard,
                        Category::StatusWarning,
                        &format!("fmi2{name}: {unanswerable}"),
                    );
                    Status::Discard
                }
            }
        })
    }
}

const SYNCHRONOUS: &str =
    "this status kind is not provided: fmi2DoStep is synchronous and never returns fmi2Pending";

pub unsafe fn fmi2GetStatus<M: Model>(
    c: Fmi2Component,
    _kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    unsafe { status_query::<_, M>(c, "GetStatus", value, |_| None, SYNCHRONOUS) }
}

pub unsafe fn fmi2GetRealStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        status_query::<_, M>(
            c,
            "GetRealStatus",
            value,
            |instance| (kind == FMI2_LAST_SUCCESSFUL_TIME).then(|| instance.last_successful_time()),
            "only fmi2LastSuccessfulTime is provided",
        )
    }
}

pub unsafe fn fmi2GetIntegerStatus<M: Model>(
    c: Fmi2Component,
    _kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe {
        status_query::<_, M>(
            c,
            "GetIntegerStatus",
            value,
            |_| None,
            "no Integer status kind is defined",
        )
    }
}

pub unsafe fn fmi2GetBooleanStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        status_query::<_, M>(
            c,
            "GetBooleanStatus",
            value,
            // The slave never asks to end the simulation by itself.
            |_| (kind == FMI2_TERMINATED).then_some(FMI2_FALSE),
            "only fmi2Terminated is provided",
        )
    }
}

pub unsafe fn fmi2GetStringStatus<M: Model>(
    c: Fmi2Component,
    _kind: c_int,
    value: *mut Fmi2String,
) -> Fmi2Status {
    unsafe { status_query::<_, M>(c, "GetStringStatus", value, |_| None, SYNCHRONOUS) }
}

pub unsafe fn fmi2GetFMUstate<M: Model>(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    const NAME: &str = "GetFMUstate";
    unsafe {
        with_states::<M>(c, Call::GetFmuState, NAME, |instance, states| {
            abi::get_state(instance, states, NAME, state)
        })
    }
}

pub unsafe fn fmi2SetFMUstate<M: Model>(c: Fmi2Component, state: *mut c_void) -> Fmi2Status {
    const NAME: &str = "SetFMUstate";
    unsafe {
        with_states::<M>(c, Call::SetFmuState, NAME, |instance, states| {
            abi::set_state(instance, states, NAME, state)
        })
    }
}

pub unsafe fn fmi2FreeFMUstate<M: Model>(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    const NAME: &str = "FreeFMUstate";
    unsafe {
        with_states::<M>(c, Call::FreeFmuState, NAME, |instance, states| {
            abi::free_state(instance, states, NAME, state)
        })
    }
}

pub unsafe fn fmi2SerializedFMUstateSize<M: Model>(
    c: Fmi2Component,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi2Status {
    const NAME: &str = "SerializedFMUstateSize";
    unsafe {
        with_states::<M>(c, Call::SerializedFmuStateSize, NAME, |instance, states| {
            abi::serialized_size(instance, states, NAME, state, size)
        })
    }
}

pub unsafe fn fmi2SerializeFMUstate<M: Model>(
    c: Fmi2Component,
    state: *mut c_void,
    bytes: *mut c_char,
    size: usize,
) -> Fmi2Status {
    const NAME: &str = "SerializeFMUstate";
    unsafe {
        with_states::<M>(c, Call::SerializeFmuState, NAME, |instance, states| {
            abi::serialize_state(instance, states, NAME, state, bytes as *mut u8, size)
        })
    }
}

pub unsafe fn fmi2DeSerializeFMUstate<M: Model>(
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi2Status {
    const NAME: &str = "DeSerializeFMUstate";
    unsafe {
        with_states::<M>(c, Call::DeserializeFmuState, NAME, |instance, states| {
            abi::deserialize_state(instance, states, NAME, bytes as *const u8, size, state)
        })
    }
}

pub unsafe fn fmi2SetRealInputDerivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const c_int,
    value: *const f64,
) -> Fmi2Status {
    const NAME: &str = "SetRealInputDerivatives";
    unsafe {
        with_instance::<M>(c, Call::SetRealInputDerivatives, NAME, |instance| {
            let vrs = try_status!(input_slice(instance, NAME, "vr[]", vr, nvr));
            let orders = try_status!(input_slice(instance, NAME, "order[]", order, nvr));
            let values = try_status!(input_slice(instance, NAME, "value[]", value, nvr));
            instance.set_input_derivatives(vrs, orders, values)
        })
    }
}

pub unsafe fn fmi2GetRealOutputDerivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const c_int,
    value: *mut f64,
) -> Fmi2Status {
    const NAME: &str = "GetRealOutputDerivatives";
    unsafe {
        with_instance::<M>(c, Call::GetRealOutputDerivatives, NAME, |instance| {
            let vrs = try_status!(input_slice(instance, NAME, "vr[]", vr, nvr));
            let orders = try_status!(input_slice(instance, NAME, "order[]", order, nvr));
            let values = try_status!(output_slice(instance, NAME, "value[]", value, nvr));
            instance.get_output_derivatives(vrs, orders, values)
        })
    }
}

/// Emits the FMI 2.0 Co-Simulation `extern "C"` symbols for model type `$model` (a
/// [`Model`](crate::model::Model)), each calling this module's function of the same name: put
/// it, once, in the model's cdylib. The `unsafe` it expands to is this crate's, so the model's
/// crate can keep `#![forbid(unsafe_code)]`.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        use ::std::ffi::{c_char, c_int, c_void};
        pub use $crate::fmi2::{
            CallbackFunctions, Fmi2Boolean, Fmi2Component, Fmi2Status, Fmi2String,
            Fmi2ValueReference,
        };

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
            $crate::fmi2::fmi2GetTypesPlatform()
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const c_char {
            $crate::fmi2::fmi2GetVersion()
        }

        $crate::c_symbols! { fmi2, $model;
            fn fmi2Instantiate(name: Fmi2String, fmu_type: c_int, guid: Fmi2String,
                resources: Fmi2String, functions: *const CallbackFunctions, visible: Fmi2Boolean,
                logging_on: Fmi2Boolean) -> Fmi2Component;
            fn fmi2FreeInstance(c: Fmi2Component);
            fn fmi2SetDebugLogging(c: Fmi2Component, logging_on: Fmi2Boolean, n: usize,
                categories: *const Fmi2String) -> Fmi2Status;
            fn fmi2SetupExperiment(c: Fmi2Component, tolerance_defined: Fmi2Boolean,
                tolerance: f64, start: f64, stop_defined: Fmi2Boolean, stop: f64) -> Fmi2Status;
            fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status;
            fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status;
            fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status;
            fn fmi2Reset(c: Fmi2Component) -> Fmi2Status;
            fn fmi2GetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *mut f64) -> Fmi2Status;
            fn fmi2GetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *mut c_int) -> Fmi2Status;
            fn fmi2GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *mut Fmi2Boolean) -> Fmi2Status;
            fn fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *mut Fmi2String) -> Fmi2Status;
            fn fmi2SetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *const f64) -> Fmi2Status;
            fn fmi2SetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *const c_int) -> Fmi2Status;
            fn fmi2SetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *const Fmi2Boolean) -> Fmi2Status;
            fn fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize,
                value: *const Fmi2String) -> Fmi2Status;
            fn fmi2DoStep(c: Fmi2Component, t: f64, h: f64, no_set_prior: Fmi2Boolean)
                -> Fmi2Status;
            fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status;
            fn fmi2GetStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Status) -> Fmi2Status;
            fn fmi2GetRealStatus(c: Fmi2Component, kind: c_int, value: *mut f64) -> Fmi2Status;
            fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, value: *mut c_int)
                -> Fmi2Status;
            fn fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Boolean)
                -> Fmi2Status;
            fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2String)
                -> Fmi2Status;
            fn fmi2GetFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status;
            fn fmi2SetFMUstate(c: Fmi2Component, state: *mut c_void) -> Fmi2Status;
            fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status;
            fn fmi2SerializedFMUstateSize(c: Fmi2Component, state: *mut c_void, size: *mut usize)
                -> Fmi2Status;
            fn fmi2SerializeFMUstate(c: Fmi2Component, state: *mut c_void, bytes: *mut c_char,
                size: usize) -> Fmi2Status;
            fn fmi2DeSerializeFMUstate(c: Fmi2Component, bytes: *const c_char, size: usize,
                state: *mut *mut c_void) -> Fmi2Status;
            fn fmi2SetRealInputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference,
                nvr: usize, order: *const c_int, value: *const f64) -> Fmi2Status;
            fn fmi2GetRealOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference,
                nvr: usize, order: *const c_int, value: *mut f64) -> Fmi2Status;
            fn fmi2GetDirectionalDerivative(c: Fmi2Component, unknowns: *const Fmi2ValueReference,
                n_unknowns: usize, knowns: *const Fmi2ValueReference, n_knowns: usize,
                dv_known: *const f64, dv_unknown: *mut f64) -> Fmi2Status;
        }
    };
}

#[cfg(test)]
mod tests {
    use super::resource_path;
    use std::path::PathBuf;

    #[test]
    fn resource_locations_in_every_file_uri_form() {
        // RFC 8089 forms that importers send (FMI 2.0 section 2.1.5 asks for a file URI).
        for uri in [
            "file:///tmp/a%20b/",
            "file:/tmp/a%20b/",
            "file://localhost/tmp/a%20b/",
        ] {
            assert_eq!(resource_path(uri), Ok(PathBuf::from("/tmp/a b/")), "{uri}");
        }
        assert_eq!(
            resource_path("file:///opt/fmu/resources"),
            Ok(PathBuf::from("/opt/fmu/resources"))
        );
        assert!(resource_path("http://example.org/x").is_err());
        assert!(resource_path("file://server/share").is_err());
        assert!(resource_path("file:///tmp/%zz").is_err());
    }
}
