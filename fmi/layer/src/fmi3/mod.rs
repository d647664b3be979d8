//! The FMI 3.0 Co-Simulation C ABI, generic over the model, beside [`fmi2`](crate::fmi2) on the
//! same instance and model trait. Raw pointers are checked and turned into slices, every
//! function runs under `catch_unwind`, messages reach the importer's `logMessage` callback as
//! one plain string (FMI 3.0 has no format string). [`export_fmi3!`](crate::export_fmi3) emits
//! the `extern "C"` symbols of one model.
//!
//! Beyond FMI 2.0: at each event inside `fmi3DoStep` (a stick-slip switch) the importer's
//! `intermediateUpdate` callback is called with the event's time; with `earlyReturnAllowed` the
//! FMU returns there when asked (or at every event with `eventModeUsed`), see [`step`].
//! The independent variable `time` has value reference [`TIME_VALUE_REFERENCE`].

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

mod calls;
pub mod step;

pub use calls::{Call, State};

use crate::abi::{self, input_slice, output_slice, text, try_status};
use crate::guard::{self, Needs};
use crate::instance::{FunctionNames, Instance};
use crate::log::{Category, Logger, Silent, Status};
use crate::model::Model;
use std::ffi::{CString, c_char, c_int};
use std::panic::catch_unwind;

pub use fmi_sys::fmi3::{
    Fmi3Binary, Fmi3Boolean, Fmi3Clock, Fmi3ClockUpdateCallback as ClockUpdateCallback,
    Fmi3FmuState, Fmi3Instance, Fmi3InstanceEnvironment,
    Fmi3IntermediateUpdateCallback as IntermediateUpdateCallback,
    Fmi3LockPreemptionCallback as PreemptionCallback, Fmi3LogMessageCallback as LogMessageCallback,
    Fmi3Status, Fmi3String, Fmi3ValueReference,
};

/// The value reference of the independent variable `time` in the FMI 3.0 modelDescription.xml
/// (FMI 3.0 requires one; FMI 2.0 has none). No model variable may use it.
pub const TIME_VALUE_REFERENCE: u32 = 0;

use fmi_sys::fmi3::{FMI3_FALSE as FALSE, FMI3_TRUE as TRUE};

/// Forwards messages to the importer's `logMessage` callback.
struct CallbackLogger {
    callback: LogMessageCallback,
    environment: Fmi3InstanceEnvironment,
}

// The environment pointer is the importer's, handed back untouched; an instance is used by one
// thread at a time as the standard requires.
unsafe impl Send for CallbackLogger {}

/// FMI 3.0's names of the instance's operations.
pub const NAMES: FunctionNames = FunctionNames {
    prefix: "fmi3",
    get_real: "GetFloat64",
    get_integer: "GetInt32",
    set_real: "SetFloat64",
    setup_experiment: "EnterInitializationMode",
    set_fmu_state: "SetFMUState",
    // FMI 3.0 Co-Simulation has no input derivatives: never reported.
    set_input_derivatives: "SetFloat64",
    get_output_derivatives: "GetOutputDerivatives",
    last_successful_time: "lastSuccessfulTime",
};

impl Logger for CallbackLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer's callback; both strings live until it returns.
        unsafe {
            (self.callback)(
                self.environment,
                status as Fmi3Status,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// FMI 3.0's part of a component: the importer's choices at instantiation, event mode, the
/// intermediate-update callback, and what its steps reuse (`P`: the model's state payload).
pub(crate) struct Fmi3<P> {
    event_mode_used: bool,
    early_return_allowed: bool,
    event_mode: bool,
    intermediate_update: Option<IntermediateUpdateCallback>,
    environment: Fmi3InstanceEnvironment,
    scratch: step::Scratch<P>,
}

// The environment pointer is the importer's, handed back untouched.
unsafe impl<P: Send> Send for Fmi3<P> {}

impl<P: Send + 'static> guard::Abi for Fmi3<P> {
    const MAGIC: u64 = 0x4247_464d_4933_4353;
    const PREFIX: &'static str = "fmi3";
    const FMU_STATE_FLAGS: [&'static str; 2] = ["canGetAndSetFMUState", "canSerializeFMUState"];
}

type Component<M> = guard::Parts<M, Fmi3<<M as Model>::Payload>>;

fn state_of<M: Model>(component: &Component<M>) -> State {
    State::of(component.instance.phase(), component.abi.event_mode)
}

/// Runs `body` on the component behind `c` once the state machine allows `call` (through the
/// shared guard: pointer and model checks, re-entrancy, deferred free, panics).
unsafe fn with_component<M: Model>(
    c: Fmi3Instance,
    call: Call,
    name: &str,
    body: impl FnOnce(&mut Component<M>) -> Status,
) -> Fmi3Status {
    let status = unsafe {
        guard::call::<M, Fmi3<M::Payload>>(
            c,
            name,
            needs(call),
            |component| {
                let state = state_of(component);
                let instance = &component.instance;
                if !call.allowed_in(state) {
                    Err(if state == State::Fatal {
                        instance.refuse(name, "the instance failed fatally and can only be freed")
                    } else {
                        instance.refuse(name, &format!("not allowed in {state:?}"))
                    })
                } else {
                    Ok(())
                }
            },
            body,
        )
    };
    status as Fmi3Status
}

/// The optional capability `call` needs.
fn needs(call: Call) -> Needs {
    match call {
        Call::FmuState => Needs::FmuState,
        Call::SerializedFmuState => Needs::SerializedFmuState,
        _ => Needs::Nothing,
    }
}

/// `nValues` must match `nValueReferences`: every variable is a scalar.
fn scalars<M: Model>(instance: &Instance<M>, name: &str, nvr: usize, nv: usize) -> Status {
    if nvr == nv {
        Status::Ok
    } else {
        instance.refuse(
            name,
            &format!(
                "nValues {nv} differs from nValueReferences {nvr}: every variable is a scalar"
            ),
        )
    }
}

pub fn fmi3GetVersion<M: Model>() -> *const c_char {
    c"3.0".as_ptr()
}

/// Logs `message` about `call` through `log_message` when there is no instance to do it.
unsafe fn log_without_instance(
    log_message: Option<LogMessageCallback>,
    environment: Fmi3InstanceEnvironment,
    call: &str,
    message: &str,
) {
    if let Some(callback) = log_message {
        let logger = CallbackLogger {
            callback,
            environment,
        };
        logger.log(
            Status::Error,
            Category::StatusError.name(),
            &format!("fmi3{call}: {message}"),
        );
    }
}

pub unsafe fn fmi3InstantiateCoSimulation<M: Model>(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    n_required_intermediate_variables: usize,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessageCallback>,
    intermediate_update: Option<IntermediateUpdateCallback>,
) -> Fmi3Instance {
    guard::instantiate(|| {
        let logger = |callback| {
            Box::new(CallbackLogger {
                callback,
                environment,
            }) as Box<dyn Logger>
        };
        let guard = log_message.map(logger);
        let logger = log_message.map_or(Box::new(Silent) as Box<dyn Logger>, logger);
        let request = guard::Request {
            function: "InstantiateCoSimulation",
            instance_name: unsafe { text(instance_name) }.unwrap_or(""),
            empty_name: "instanceName is NULL, empty or not UTF-8",
            refusal: (n_required_intermediate_variables > 0).then(|| {
                format!(
                    "{n_required_intermediate_variables} requiredIntermediateVariables: no variable has intermediateUpdate=\"true\""
                )
            }),
            token: (unsafe { text(instantiation_token) }, "instantiationToken"),
        };
        guard::make::<M, Fmi3<M::Payload>>(
            &NAMES,
            (logger, guard),
            logging_on != FALSE,
            request,
            |_| Fmi3 {
                event_mode_used: event_mode_used != FALSE,
                early_return_allowed: early_return_allowed != FALSE,
                event_mode: false,
                intermediate_update,
                environment,
                scratch: step::Scratch::default(),
            },
        )
    })
}

const CO_SIMULATION_ONLY: &str = "this FMU supports Co-Simulation only";

pub unsafe fn fmi3InstantiateModelExchange<M: Model>(
    _instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessageCallback>,
) -> Fmi3Instance {
    let _ = catch_unwind(|| unsafe {
        log_without_instance(
            log_message,
            environment,
            "InstantiateModelExchange",
            CO_SIMULATION_ONLY,
        )
    });
    std::ptr::null_mut()
}

pub unsafe fn fmi3InstantiateScheduledExecution<M: Model>(
    _instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    environment: Fmi3InstanceEnvironment,
    log_message: Option<LogMessageCallback>,
    _clock_update: Option<ClockUpdateCallback>,
    _lock_preemption: Option<PreemptionCallback>,
    _unlock_preemption: Option<PreemptionCallback>,
) -> Fmi3Instance {
    let _ = catch_unwind(|| unsafe {
        log_without_instance(
            log_message,
            environment,
            "InstantiateScheduledExecution",
            CO_SIMULATION_ONLY,
        )
    });
    std::ptr::null_mut()
}

/// Frees the instance; from inside a call on it (the importer's logger or intermediate-update
/// callback) the free is deferred until that call returns.
pub unsafe fn fmi3FreeInstance<M: Model>(c: Fmi3Instance) {
    unsafe { guard::free::<M, Fmi3<M::Payload>>(c, "FreeInstance") }
}

pub unsafe fn fmi3SetDebugLogging<M: Model>(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n_categories: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    const NAME: &str = "SetDebugLogging";
    unsafe {
        with_component::<M>(c, Call::SetDebugLogging, NAME, |component| {
            abi::set_debug_logging(
                &mut component.instance,
                NAME,
                logging_on != FALSE,
                categories,
                n_categories,
            )
        })
    }
}

pub unsafe fn fmi3EnterInitializationMode<M: Model>(
    c: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> Fmi3Status {
    unsafe {
        with_component::<M>(
            c,
            Call::EnterInitializationMode,
            "EnterInitializationMode",
            |component| {
                let instance = &mut component.instance;
                let stop = (stop_time_defined != FALSE).then_some(stop_time);
                match instance.setup_experiment(start_time, stop) {
                    Status::Ok => instance.enter_initialization(),
                    refused => refused,
                }
            },
        )
    }
}

pub unsafe fn fmi3ExitInitializationMode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe {
        with_component::<M>(
            c,
            Call::ExitInitializationMode,
            "ExitInitializationMode",
            |component| {
                let status = component.instance.exit_initialization();
                // FMI 3.0 section 4.2: initialization ends in event mode when the importer uses it.
                component.abi.event_mode = status == Status::Ok && component.abi.event_mode_used;
                status
            },
        )
    }
}

pub unsafe fn fmi3EnterEventMode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    const NAME: &str = "EnterEventMode";
    unsafe {
        with_component::<M>(c, Call::EnterEventMode, NAME, |component| {
            if !component.abi.event_mode_used {
                return component.instance.refuse(
                    NAME,
                    "eventModeUsed was false in fmi3InstantiateCoSimulation",
                );
            }
            component.abi.event_mode = true;
            Status::Ok
        })
    }
}

pub unsafe fn fmi3EnterStepMode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe {
        with_component::<M>(c, Call::EnterStepMode, "EnterStepMode", |component| {
            component.abi.event_mode = false;
            Status::Ok
        })
    }
}

/// The switch was handled inside the step: event mode has nothing left to update.
pub unsafe fn fmi3UpdateDiscreteStates<M: Model>(
    c: Fmi3Instance,
    discrete_states_need_update: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    nominals_of_continuous_states_changed: *mut Fmi3Boolean,
    values_of_continuous_states_changed: *mut Fmi3Boolean,
    next_event_time_defined: *mut Fmi3Boolean,
    next_event_time: *mut f64,
) -> Fmi3Status {
    const NAME: &str = "UpdateDiscreteStates";
    unsafe {
        with_component::<M>(c, Call::UpdateDiscreteStates, NAME, |component| {
            let flags = [
                discrete_states_need_update,
                terminate_simulation,
                nominals_of_continuous_states_changed,
                values_of_continuous_states_changed,
                next_event_time_defined,
            ];
            if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
                return component
                    .instance
                    .refuse(NAME, "an output argument is NULL");
            }
            for p in flags {
                *p = FALSE;
            }
            *next_event_time = 0.0;
            Status::Ok
        })
    }
}

pub unsafe fn fmi3Terminate<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe {
        with_component::<M>(c, Call::Terminate, "Terminate", |component| {
            component.abi.event_mode = false;
            component.instance.terminate()
        })
    }
}

pub unsafe fn fmi3Reset<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe {
        with_component::<M>(c, Call::Reset, "Reset", |component| {
            component.abi.event_mode = false;
            component.instance.reset()
        })
    }
}

/// The getters' common part: checked arrays `vr[0..nvr]` and `value[0..nv]`, then `get`.
unsafe fn get_values<T, M: Model>(
    c: Fmi3Instance,
    name: &str,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    nv: usize,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> Fmi3Status {
    unsafe {
        with_component::<M>(c, Call::Get, name, |component| {
            let instance = &mut component.instance;
            try_status!(match scalars(instance, name, nvr, nv) {
                Status::Ok => Ok(()),
                refused => Err(refused),
            });
            let vrs = try_status!(input_slice(instance, name, "valueReferences[]", vr, nvr));
            let values = try_status!(output_slice(instance, name, "values[]", value, nvr));
            get(instance, vrs, values)
        })
    }
}

/// Whether value reference `vr` is FMI 3.0's `time` (no model variable has it).
fn is_time<M: Model>(vr: u32) -> bool {
    vr == TIME_VALUE_REFERENCE && M::description().variable(vr).is_none()
}

pub unsafe fn fmi3GetFloat64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut f64,
    nv: usize,
) -> Fmi3Status {
    unsafe {
        get_values::<_, M>(
            c,
            "GetFloat64",
            vr,
            nvr,
            value,
            nv,
            |instance, vrs, values| {
                // In order, as fmi2GetReal reads them: runs of model variables go to the
                // instance whole, `time` is answered here, and nothing is read past the first
                // unknown reference (the count is the importer's word, the array may be
                // shorter).
                let d = M::description();
                let mut run = 0;
                let mut k = 0;
                while k < vrs.len() {
                    let vr = vrs[k];
                    if d.variable(vr).is_some() {
                        k += 1;
                        continue;
                    }
                    let status = instance.get_real(&vrs[run..k], &mut values[run..k]);
                    if status != Status::Ok {
                        return status;
                    }
                    if !is_time::<M>(vr) {
                        // The instance refuses it by name.
                        return instance.get_real(&vrs[k..=k], &mut values[k..=k]);
                    }
                    values[k] = instance.time();
                    k += 1;
                    run = k;
                }
                instance.get_real(&vrs[run..], &mut values[run..])
            },
        )
    }
}

pub unsafe fn fmi3GetInt32<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut i32,
    nv: usize,
) -> Fmi3Status {
    unsafe {
        get_values::<_, M>(
            c,
            "GetInt32",
            vr,
            nvr,
            value,
            nv,
            Instance::<M>::get_integer,
        )
    }
}

pub unsafe fn fmi3GetBoolean<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut Fmi3Boolean,
    nv: usize,
) -> Fmi3Status {
    unsafe {
        get_values::<_, M>(
            c,
            "GetBoolean",
            vr,
            nvr,
            value,
            nv,
            |instance, vrs, values| abi::get_booleans(instance, vrs, values, (TRUE, FALSE)),
        )
    }
}

/// Getters of types the FMU has no variable of: argument checks, then the first value
/// reference refused by name.
macro_rules! empty_getter {
    ($fn:ident, $name:literal, $kind:literal, $ty:ty) => {
        pub unsafe fn $fn<M: Model>(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            value: *mut $ty,
            nv: usize,
        ) -> Fmi3Status {
            unsafe {
                get_values::<_, M>(c, $name, vr, nvr, value, nv, |instance, vrs, _| {
                    match vrs.first() {
                        None => Status::Ok,
                        Some(vr) => instance.refuse(
                            $name,
                            &format!("no {} variable has value reference {vr}", $kind),
                        ),
                    }
                })
            }
        }
    };
}

empty_getter!(fmi3GetFloat32, "GetFloat32", "Float32", f32);
empty_getter!(fmi3GetInt8, "GetInt8", "Int8", i8);
empty_getter!(fmi3GetUInt8, "GetUInt8", "UInt8", u8);
empty_getter!(fmi3GetInt16, "GetInt16", "Int16", i16);
empty_getter!(fmi3GetUInt16, "GetUInt16", "UInt16", u16);
empty_getter!(fmi3GetUInt32, "GetUInt32", "UInt32", u32);
empty_getter!(fmi3GetInt64, "GetInt64", "Int64", i64);
empty_getter!(fmi3GetUInt64, "GetUInt64", "UInt64", u64);
empty_getter!(fmi3GetString, "GetString", "String", Fmi3String);

pub unsafe fn fmi3GetBinary<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value_sizes: *mut usize,
    value: *mut Fmi3Binary,
    nv: usize,
) -> Fmi3Status {
    let _ = value_sizes;
    unsafe { fmi3GetBinaryValues::<M>(c, vr, nvr, value, nv) }
}
empty_getter!(fmi3GetBinaryValues, "GetBinary", "Binary", Fmi3Binary);

pub unsafe fn fmi3GetClock<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut Fmi3Clock,
) -> Fmi3Status {
    unsafe { fmi3GetClockValues::<M>(c, vr, nvr, value, nvr) }
}
empty_getter!(fmi3GetClockValues, "GetClock", "Clock", Fmi3Clock);

pub unsafe fn fmi3SetFloat64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const f64,
    nv: usize,
) -> Fmi3Status {
    const NAME: &str = "SetFloat64";
    unsafe {
        with_component::<M>(c, Call::Set, NAME, |component| {
            let instance = &mut component.instance;
            try_status!(match scalars(instance, NAME, nvr, nv) {
                Status::Ok => Ok(()),
                refused => Err(refused),
            });
            let vrs = try_status!(input_slice(instance, NAME, "valueReferences[]", vr, nvr));
            let values = try_status!(input_slice(instance, NAME, "values[]", value, nvr));
            instance.set_real(vrs, values)
        })
    }
}

/// Setters of types without a settable variable: argument checks, then the first value
/// reference refused by name.
macro_rules! refusing_setter {
    ($fn:ident, $name:literal, $kind:literal, $ty:ty) => {
        pub unsafe fn $fn<M: Model>(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            value: *const $ty,
            nv: usize,
        ) -> Fmi3Status {
            unsafe {
                with_component::<M>(c, Call::Set, $name, |component| {
                    let instance = &component.instance;
                    try_status!(match scalars(instance, $name, nvr, nv) {
                        Status::Ok => Ok(()),
                        refused => Err(refused),
                    });
                    let vrs =
                        try_status!(input_slice(instance, $name, "valueReferences[]", vr, nvr));
                    let _ = try_status!(input_slice(instance, $name, "values[]", value, nvr));
                    instance.refuse_set($name, $kind, vrs)
                })
            }
        }
    };
}

refusing_setter!(fmi3SetFloat32, "SetFloat32", "Float32", f32);
refusing_setter!(fmi3SetInt8, "SetInt8", "Int8", i8);
refusing_setter!(fmi3SetUInt8, "SetUInt8", "UInt8", u8);
refusing_setter!(fmi3SetInt16, "SetInt16", "Int16", i16);
refusing_setter!(fmi3SetUInt16, "SetUInt16", "UInt16", u16);
refusing_setter!(fmi3SetInt32, "SetInt32", "Int32", i32);
refusing_setter!(fmi3SetUInt32, "SetUInt32", "UInt32", u32);
refusing_setter!(fmi3SetInt64, "SetInt64", "Int64", i64);
refusing_setter!(fmi3SetUInt64, "SetUInt64", "UInt64", u64);
refusing_setter!(fmi3SetBoolean, "SetBoolean", "Boolean", Fmi3Boolean);
refusing_setter!(fmi3SetString, "SetString", "String", Fmi3String);
refusing_setter!(fmi3SetBinaryValues, "SetBinary", "Binary", Fmi3Binary);
refusing_setter!(fmi3SetClockValues, "SetClock", "Clock", Fmi3Clock);

pub unsafe fn fmi3SetBinary<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value_sizes: *const usize,
    value: *const Fmi3Binary,
    nv: usize,
) -> Fmi3Status {
    let _ = value_sizes;
    unsafe { fmi3SetBinaryValues::<M>(c, vr, nvr, value, nv) }
}

pub unsafe fn fmi3SetClock<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const Fmi3Clock,
) -> Fmi3Status {
    unsafe { fmi3SetClockValues::<M>(c, vr, nvr, value, nvr) }
}

pub unsafe fn fmi3GetFMUState<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    const NAME: &str = "GetFMUState";
    unsafe {
        with_component::<M>(c, Call::FmuState, NAME, |component| {
            abi::get_state(&component.instance, &mut component.states, NAME, state)
        })
    }
}

pub unsafe fn fmi3SetFMUState<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    const NAME: &str = "SetFMUState";
    unsafe {
        with_component::<M>(c, Call::FmuState, NAME, |component| {
            abi::set_state(&mut component.instance, &component.states, NAME, state)
        })
    }
}

pub unsafe fn fmi3FreeFMUState<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    const NAME: &str = "FreeFMUState";
    unsafe {
        with_component::<M>(c, Call::FmuState, NAME, |component| {
            abi::free_state(&component.instance, &mut component.states, NAME, state)
        })
    }
}

pub unsafe fn fmi3SerializedFMUStateSize<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    const NAME: &str = "SerializedFMUStateSize";
    unsafe {
        with_component::<M>(c, Call::SerializedFmuState, NAME, |component| {
            abi::serialized_size(&component.instance, &component.states, NAME, state, size)
        })
    }
}

pub unsafe fn fmi3SerializeFMUState<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    const NAME: &str = "SerializeFMUState";
    unsafe {
        with_component::<M>(c, Call::SerializedFmuState, NAME, |component| {
            abi::serialize_state(
                &component.instance,
                &component.states,
                NAME,
                state,
                bytes,
                size,
            )
        })
    }
}

pub unsafe fn fmi3DeserializeFMUState<M: Model>(
    c: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    const NAME: &str = "DeserializeFMUState";
    unsafe {
        with_component::<M>(c, Call::SerializedFmuState, NAME, |component| {
            abi::deserialize_state(
                &component.instance,
                &mut component.states,
                NAME,
                bytes,
                size,
                state,
            )
        })
    }
}

pub unsafe fn fmi3GetOutputDerivatives<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    order: *const i32,
    value: *mut f64,
    nv: usize,
) -> Fmi3Status {
    const NAME: &str = "GetOutputDerivatives";
    unsafe {
        with_component::<M>(c, Call::GetOutputDerivatives, NAME, |component| {
            let instance = &mut component.instance;
            try_status!(match scalars(instance, NAME, nvr, nv) {
                Status::Ok => Ok(()),
                refused => Err(refused),
            });
            let vrs = try_status!(input_slice(instance, NAME, "valueReferences[]", vr, nvr));
            let orders = try_status!(input_slice(instance, NAME, "orders[]", order, nvr));
            let values = try_status!(output_slice(instance, NAME, "values[]", value, nvr));
            instance.get_output_derivatives(vrs, orders, values)
        })
    }
}

pub unsafe fn fmi3DoStep<M: Model>(
    c: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    const NAME: &str = "DoStep";
    unsafe {
        with_component::<M>(c, Call::DoStep, NAME, |component| {
            let (Some(event_handling_needed), Some(terminate), Some(early), Some(last)) = (
                event_handling_needed.as_mut(),
                terminate_simulation.as_mut(),
                early_return.as_mut(),
                last_successful_time.as_mut(),
            ) else {
                return component.instance.refuse(
                    NAME,
                    "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL",
                );
            };
            let instance = &mut component.instance;
            let Fmi3 {
                event_mode_used,
                early_return_allowed,
                intermediate_update,
                environment,
                scratch,
                ..
            } = &mut component.abi;
            let (t, h) = (current_communication_point, communication_step_size);
            let before = instance.time();
            // Rewinding needs FMU states; without them the FMU never returns early.
            let can_stop =
                *early_return_allowed && M::description().capabilities.can_get_and_set_fmu_state;
            let outcome = if intermediate_update.is_none() && !can_stop {
                // Nothing to tell anyone: exactly the FMI 2.0 step.
                step::Outcome {
                    status: instance.do_step(t, h),
                    early_return: false,
                    at_event: false,
                }
            } else {
                let (callback, environment) = (*intermediate_update, *environment);
                let mut ask = |time: f64| {
                    let mut requested = FALSE;
                    let mut early_return_time = time;
                    if let Some(callback) = callback {
                        // SAFETY: the importer's callback with its environment; both outputs
                        // live across the call.
                        callback(
                            environment,
                            time,
                            FALSE,
                            FALSE,
                            TRUE,
                            if can_stop { TRUE } else { FALSE },
                            &mut requested,
                            &mut early_return_time,
                        );
                    }
                    step::Answer {
                        early_return_requested: requested != FALSE,
                        early_return_time,
                    }
                };
                step::step(
                    instance,
                    t,
                    h,
                    &mut ask,
                    scratch,
                    (can_stop, *event_mode_used),
                )
            };
            *event_handling_needed = if outcome.at_event && *event_mode_used {
                TRUE
            } else {
                FALSE
            };
            *terminate = FALSE;
            *early = if outcome.early_return { TRUE } else { FALSE };
            *last = last_time_in_importer_frame(t, h, before, instance.time(), &outcome);
            outcome.status
        })
    }
}

/// `lastSuccessfulTime` in the importer's frame: the point it passed plus the time the FMU
/// advanced from its own `before` to `after` (the two clocks agree up to the rounding of a
/// master that adds up its steps, so the FMU's own time could lie before the point passed).
/// A completed step ends at `t + h` exactly; a step that was refused (the point was not the
/// FMU's time) reports the FMU's time, from where the importer can go on.
fn last_time_in_importer_frame(
    t: f64,
    h: f64,
    before: f64,
    after: f64,
    outcome: &step::Outcome,
) -> f64 {
    if outcome.status > Status::Discard {
        after
    } else if outcome.status <= Status::Warning && !outcome.early_return {
        t + h
    } else {
        (t + (after - before)).clamp(t, t + h)
    }
}

/// Functions of capabilities the FMU does not have: they check the arguments' instance and the
/// state, then refuse with the reason.
macro_rules! unsupported {
    ($fn:ident($($arg:ident: $ty:ty),*), $name:literal, $reason:expr) => {
        pub unsafe fn $fn<M: Model>(c: Fmi3Instance, $($arg: $ty),*) -> Fmi3Status {
            $(let _ = $arg;)*
            unsafe {
                with_component::<M>(c, Call::Unsupported, $name, |component| {
                    component.instance.refuse($name, $reason)
                })
            }
        }
    };
}

const NO_CLOCKS: &str = "the FMU has no clocks";
const MODEL_EXCHANGE: &str = "a Model Exchange function: this FMU supports Co-Simulation only";

unsupported!(fmi3GetNumberOfVariableDependencies(_vr: Fmi3ValueReference, _n: *mut usize),
    "GetNumberOfVariableDependencies",
    "providesPerElementDependencies is false: the dependencies are in the modelDescription");
unsupported!(fmi3GetVariableDependencies(_dependent: Fmi3ValueReference,
    _element_indices_of_dependent: *mut usize, _independents: *mut Fmi3ValueReference,
    _element_indices_of_independents: *mut usize, _kinds: *mut c_int, _n: usize),
    "GetVariableDependencies",
    "providesPerElementDependencies is false: the dependencies are in the modelDescription");
unsupported!(fmi3GetDirectionalDerivative(_unknowns: *const Fmi3ValueReference,
    _n_unknowns: usize, _knowns: *const Fmi3ValueReference, _n_knowns: usize,
    _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize),
    "GetDirectionalDerivative", "providesDirectionalDerivatives is false in the modelDescription");
unsupported!(fmi3GetAdjointDerivative(_unknowns: *const Fmi3ValueReference,
    _n_unknowns: usize, _knowns: *const Fmi3ValueReference, _n_knowns: usize,
    _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize),
    "GetAdjointDerivative", "providesAdjointDerivatives is false in the modelDescription");
unsupported!(
    fmi3EnterConfigurationMode(),
    "EnterConfigurationMode",
    "the FMU has no structural parameters"
);
unsupported!(
    fmi3ExitConfigurationMode(),
    "ExitConfigurationMode",
    "the FMU has no structural parameters"
);
unsupported!(fmi3GetIntervalDecimal(_vr: *const Fmi3ValueReference, _nvr: usize,
    _intervals: *mut f64, _qualifiers: *mut c_int), "GetIntervalDecimal", NO_CLOCKS);
unsupported!(fmi3GetIntervalFraction(_vr: *const Fmi3ValueReference, _nvr: usize,
    _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut c_int),
    "GetIntervalFraction", NO_CLOCKS);
unsupported!(fmi3GetShiftDecimal(_vr: *const Fmi3ValueReference, _nvr: usize,
    _shifts: *mut f64), "GetShiftDecimal", NO_CLOCKS);
unsupported!(fmi3GetShiftFraction(_vr: *const Fmi3ValueReference, _nvr: usize,
    _counters: *mut u64, _resolutions: *mut u64), "GetShiftFraction", NO_CLOCKS);
unsupported!(fmi3SetIntervalDecimal(_vr: *const Fmi3ValueReference, _nvr: usize,
    _intervals: *const f64), "SetIntervalDecimal", NO_CLOCKS);
unsupported!(fmi3SetIntervalFraction(_vr: *const Fmi3ValueReference, _nvr: usize,
    _counters: *const u64, _resolutions: *const u64), "SetIntervalFraction", NO_CLOCKS);
unsupported!(fmi3SetShiftDecimal(_vr: *const Fmi3ValueReference, _nvr: usize,
    _shifts: *const f64), "SetShiftDecimal", NO_CLOCKS);
unsupported!(fmi3SetShiftFraction(_vr: *const Fmi3ValueReference, _nvr: usize,
    _counters: *const u64, _resolutions: *const u64), "SetShiftFraction", NO_CLOCKS);
unsupported!(
    fmi3EvaluateDiscreteStates(),
    "EvaluateDiscreteStates",
    "providesEvaluateDiscreteStates is false in the modelDescription"
);
unsupported!(
    fmi3EnterContinuousTimeMode(),
    "EnterContinuousTimeMode",
    MODEL_EXCHANGE
);
unsupported!(fmi3CompletedIntegratorStep(_no_set_fmu_state_prior: Fmi3Boolean,
    _enter_event_mode: *mut Fmi3Boolean, _terminate_simulation: *mut Fmi3Boolean),
    "CompletedIntegratorStep", MODEL_EXCHANGE);
unsupported!(fmi3SetTime(_time: f64), "SetTime", MODEL_EXCHANGE);
unsupported!(fmi3SetContinuousStates(_x: *const f64, _n: usize), "SetContinuousStates",
    MODEL_EXCHANGE);
unsupported!(fmi3GetContinuousStateDerivatives(_dx: *mut f64, _n: usize),
    "GetContinuousStateDerivatives", MODEL_EXCHANGE);
unsupported!(fmi3GetEventIndicators(_indicators: *mut f64, _n: usize), "GetEventIndicators",
    MODEL_EXCHANGE);
unsupported!(fmi3GetContinuousStates(_x: *mut f64, _n: usize), "GetContinuousStates",
    MODEL_EXCHANGE);
unsupported!(fmi3GetNominalsOfContinuousStates(_nominals: *mut f64, _n: usize),
    "GetNominalsOfContinuousStates", MODEL_EXCHANGE);
unsupported!(fmi3GetNumberOfEventIndicators(_n: *mut usize), "GetNumberOfEventIndicators",
    MODEL_EXCHANGE);
unsupported!(fmi3GetNumberOfContinuousStates(_n: *mut usize), "GetNumberOfContinuousStates",
    MODEL_EXCHANGE);
unsupported!(fmi3ActivateModelPartition(_clock: Fmi3ValueReference, _activation_time: f64),
    "ActivateModelPartition", "a Scheduled Execution function: this FMU supports Co-Simulation only");

/// Emits one `extern "C"` symbol per listed function, each calling the function of the same
/// name in the layer's module `$module` (`fmi2` or `fmi3`) for `$model`: both ABIs' exports are
/// such tables.
#[doc(hidden)]
#[macro_export]
macro_rules! c_symbols {
    ($module:ident, $model:ty; $(fn $name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::$module::$name::<$model>($($arg),*) }
            }
        )*
    };
}

/// Emits the FMI 3.0 `extern "C"` symbols (all of `fmi3Functions.h`: the Model Exchange and
/// Scheduled Execution ones refuse) for model type `$model`. Put it, once, in the model's FMI
/// 3.0 cdylib; the `unsafe` it expands to is this crate's.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        use $crate::fmi3::{
            ClockUpdateCallback as ClockUpdate, Fmi3Binary as Binary, Fmi3Boolean as Boolean,
            Fmi3Clock as Clock, Fmi3FmuState as FmuState, Fmi3Instance as Instance,
            Fmi3InstanceEnvironment as Environment, Fmi3Status as Status, Fmi3String as Text,
            Fmi3ValueReference as Vr, IntermediateUpdateCallback as IntermediateUpdate,
            LogMessageCallback as LogMessage, PreemptionCallback as Preemption,
        };
        use ::std::ffi::{c_char, c_int};

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3GetVersion() -> *const c_char {
            $crate::fmi3::fmi3GetVersion::<$model>()
        }

        $crate::c_symbols! { fmi3, $model;
            fn fmi3InstantiateModelExchange(name: Text, token: Text, resources: Text,
                visible: Boolean, logging_on: Boolean, env: Environment,
                log: Option<LogMessage>) -> Instance;
            fn fmi3InstantiateCoSimulation(name: Text, token: Text, resources: Text,
                visible: Boolean, logging_on: Boolean, event_mode_used: Boolean,
                early_return_allowed: Boolean, required: *const Vr, n_required: usize,
                env: Environment, log: Option<LogMessage>,
                intermediate_update: Option<IntermediateUpdate>) -> Instance;
            fn fmi3InstantiateScheduledExecution(name: Text, token: Text, resources: Text,
                visible: Boolean, logging_on: Boolean, env: Environment,
                log: Option<LogMessage>, clock_update: Option<ClockUpdate>,
                lock: Option<Preemption>, unlock: Option<Preemption>) -> Instance;
            fn fmi3FreeInstance(c: Instance);
            fn fmi3SetDebugLogging(c: Instance, logging_on: Boolean, n: usize,
                categories: *const Text) -> Status;
            fn fmi3EnterInitializationMode(c: Instance, tolerance_defined: Boolean,
                tolerance: f64, start: f64, stop_defined: Boolean, stop: f64) -> Status;
            fn fmi3ExitInitializationMode(c: Instance) -> Status;
            fn fmi3EnterEventMode(c: Instance) -> Status;
            fn fmi3Terminate(c: Instance) -> Status;
            fn fmi3Reset(c: Instance) -> Status;
            fn fmi3GetFloat32(c: Instance, vr: *const Vr, nvr: usize, v: *mut f32, n: usize) -> Status;
            fn fmi3GetFloat64(c: Instance, vr: *const Vr, nvr: usize, v: *mut f64, n: usize) -> Status;
            fn fmi3GetInt8(c: Instance, vr: *const Vr, nvr: usize, v: *mut i8, n: usize) -> Status;
            fn fmi3GetUInt8(c: Instance, vr: *const Vr, nvr: usize, v: *mut u8, n: usize) -> Status;
            fn fmi3GetInt16(c: Instance, vr: *const Vr, nvr: usize, v: *mut i16, n: usize) -> Status;
            fn fmi3GetUInt16(c: Instance, vr: *const Vr, nvr: usize, v: *mut u16, n: usize) -> Status;
            fn fmi3GetInt32(c: Instance, vr: *const Vr, nvr: usize, v: *mut i32, n: usize) -> Status;
            fn fmi3GetUInt32(c: Instance, vr: *const Vr, nvr: usize, v: *mut u32, n: usize) -> Status;
            fn fmi3GetInt64(c: Instance, vr: *const Vr, nvr: usize, v: *mut i64, n: usize) -> Status;
            fn fmi3GetUInt64(c: Instance, vr: *const Vr, nvr: usize, v: *mut u64, n: usize) -> Status;
            fn fmi3GetBoolean(c: Instance, vr: *const Vr, nvr: usize, v: *mut Boolean, n: usize) -> Status;
            fn fmi3GetString(c: Instance, vr: *const Vr, nvr: usize, v: *mut Text, n: usize) -> Status;
            fn fmi3GetBinary(c: Instance, vr: *const Vr, nvr: usize, sizes: *mut usize,
                v: *mut Binary, n: usize) -> Status;
            fn fmi3GetClock(c: Instance, vr: *const Vr, nvr: usize, v: *mut Clock) -> Status;
            fn fmi3SetFloat32(c: Instance, vr: *const Vr, nvr: usize, v: *const f32, n: usize) -> Status;
            fn fmi3SetFloat64(c: Instance, vr: *const Vr, nvr: usize, v: *const f64, n: usize) -> Status;
            fn fmi3SetInt8(c: Instance, vr: *const Vr, nvr: usize, v: *const i8, n: usize) -> Status;
            fn fmi3SetUInt8(c: Instance, vr: *const Vr, nvr: usize, v: *const u8, n: usize) -> Status;
            fn fmi3SetInt16(c: Instance, vr: *const Vr, nvr: usize, v: *const i16, n: usize) -> Status;
            fn fmi3SetUInt16(c: Instance, vr: *const Vr, nvr: usize, v: *const u16, n: usize) -> Status;
            fn fmi3SetInt32(c: Instance, vr: *const Vr, nvr: usize, v: *const i32, n: usize) -> Status;
            fn fmi3SetUInt32(c: Instance, vr: *const Vr, nvr: usize, v: *const u32, n: usize) -> Status;
            fn fmi3SetInt64(c: Instance, vr: *const Vr, nvr: usize, v: *const i64, n: usize) -> Status;
            fn fmi3SetUInt64(c: Instance, vr: *const Vr, nvr: usize, v: *const u64, n: usize) -> Status;
            fn fmi3SetBoolean(c: Instance, vr: *const Vr, nvr: usize, v: *const Boolean, n: usize) -> Status;
            fn fmi3SetString(c: Instance, vr: *const Vr, nvr: usize, v: *const Text, n: usize) -> Status;
            fn fmi3SetBinary(c: Instance, vr: *const Vr, nvr: usize, sizes: *const usize,
                v: *const Binary, n: usize) -> Status;
            fn fmi3SetClock(c: Instance, vr: *const Vr, nvr: usize, v: *const Clock) -> Status;
            fn fmi3GetNumberOfVariableDependencies(c: Instance, vr: Vr, n: *mut usize) -> Status;
            fn fmi3GetVariableDependencies(c: Instance, dependent: Vr, element: *mut usize,
                independents: *mut Vr, elements: *mut usize, kinds: *mut c_int, n: usize) -> Status;
            fn fmi3GetFMUState(c: Instance, state: *mut FmuState) -> Status;
            fn fmi3SetFMUState(c: Instance, state: FmuState) -> Status;
            fn fmi3FreeFMUState(c: Instance, state: *mut FmuState) -> Status;
            fn fmi3SerializedFMUStateSize(c: Instance, state: FmuState, size: *mut usize) -> Status;
            fn fmi3SerializeFMUState(c: Instance, state: FmuState, bytes: *mut u8,
                size: usize) -> Status;
            fn fmi3DeserializeFMUState(c: Instance, bytes: *const u8, size: usize,
                state: *mut FmuState) -> Status;
            fn fmi3GetDirectionalDerivative(c: Instance, unknowns: *const Vr, n_unknowns: usize,
                knowns: *const Vr, n_knowns: usize, seed: *const f64, n_seed: usize,
                sensitivity: *mut f64, n_sensitivity: usize) -> Status;
            fn fmi3GetAdjointDerivative(c: Instance, unknowns: *const Vr, n_unknowns: usize,
                knowns: *const Vr, n_knowns: usize, seed: *const f64, n_seed: usize,
                sensitivity: *mut f64, n_sensitivity: usize) -> Status;
            fn fmi3EnterConfigurationMode(c: Instance) -> Status;
            fn fmi3ExitConfigurationMode(c: Instance) -> Status;
            fn fmi3GetIntervalDecimal(c: Instance, vr: *const Vr, nvr: usize, intervals: *mut f64,
                qualifiers: *mut c_int) -> Status;
            fn fmi3GetIntervalFraction(c: Instance, vr: *const Vr, nvr: usize, counters: *mut u64,
                resolutions: *mut u64, qualifiers: *mut c_int) -> Status;
            fn fmi3GetShiftDecimal(c: Instance, vr: *const Vr, nvr: usize, shifts: *mut f64) -> Status;
            fn fmi3GetShiftFraction(c: Instance, vr: *const Vr, nvr: usize, counters: *mut u64,
                resolutions: *mut u64) -> Status;
            fn fmi3SetIntervalDecimal(c: Instance, vr: *const Vr, nvr: usize,
                intervals: *const f64) -> Status;
            fn fmi3SetIntervalFraction(c: Instance, vr: *const Vr, nvr: usize,
                counters: *const u64, resolutions: *const u64) -> Status;
            fn fmi3SetShiftDecimal(c: Instance, vr: *const Vr, nvr: usize, shifts: *const f64) -> Status;
            fn fmi3SetShiftFraction(c: Instance, vr: *const Vr, nvr: usize, counters: *const u64,
                resolutions: *const u64) -> Status;
            fn fmi3EvaluateDiscreteStates(c: Instance) -> Status;
            fn fmi3UpdateDiscreteStates(c: Instance, need_update: *mut Boolean,
                terminate: *mut Boolean, nominals_changed: *mut Boolean,
                values_changed: *mut Boolean, next_defined: *mut Boolean,
                next: *mut f64) -> Status;
            fn fmi3EnterContinuousTimeMode(c: Instance) -> Status;
            fn fmi3CompletedIntegratorStep(c: Instance, no_set_prior: Boolean,
                enter_event_mode: *mut Boolean, terminate: *mut Boolean) -> Status;
            fn fmi3SetTime(c: Instance, time: f64) -> Status;
            fn fmi3SetContinuousStates(c: Instance, x: *const f64, n: usize) -> Status;
            fn fmi3GetContinuousStateDerivatives(c: Instance, dx: *mut f64, n: usize) -> Status;
            fn fmi3GetEventIndicators(c: Instance, indicators: *mut f64, n: usize) -> Status;
            fn fmi3GetContinuousStates(c: Instance, x: *mut f64, n: usize) -> Status;
            fn fmi3GetNominalsOfContinuousStates(c: Instance, nominals: *mut f64, n: usize) -> Status;
            fn fmi3GetNumberOfEventIndicators(c: Instance, n: *mut usize) -> Status;
            fn fmi3GetNumberOfContinuousStates(c: Instance, n: *mut usize) -> Status;
            fn fmi3EnterStepMode(c: Instance) -> Status;
            fn fmi3GetOutputDerivatives(c: Instance, vr: *const Vr, nvr: usize, orders: *const i32,
                v: *mut f64, n: usize) -> Status;
            fn fmi3DoStep(c: Instance, t: f64, h: f64, no_set_prior: Boolean,
                event_handling_needed: *mut Boolean, terminate: *mut Boolean,
                early_return: *mut Boolean, last_successful_time: *mut f64) -> Status;
            fn fmi3ActivateModelPartition(c: Instance, clock: Vr, activation_time: f64) -> Status;
        }
    };
}
