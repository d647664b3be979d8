//! An importer's side of the FMI 2.0 C ABI for an FMU built on fmi-layer and linked into the
//! test: the FMU's exports as a table of function pointers ([`Fmi2Functions`], filled by
//! [`fmi2_exports!`](crate::fmi2_exports)), the callbacks with a recording logger, one instance
//! as an importer holds it, the FMU-state checksum, and a call of every export that takes a
//! component.

use fmi_sys::fmi2::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::marker::PhantomData;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

pub const OK: c_int = FMI2_OK;
pub const WARNING: c_int = FMI2_WARNING;
pub const DISCARD: c_int = FMI2_DISCARD;
pub const ERROR: c_int = FMI2_ERROR;
pub const FATAL: c_int = FMI2_FATAL;

// ------------------------------------------------------------------------------------------
// The FMU: its exports and the facts of its modelDescription.xml the importer needs.

/// The FMI 2.0 Co-Simulation functions of one FMU.
#[derive(Clone, Copy)]
pub struct Fmi2Functions {
    pub get_types_platform: Fmi2GetTypesPlatformFn,
    pub get_version: Fmi2GetVersionFn,
    pub set_debug_logging: Fmi2SetDebugLoggingFn,
    pub instantiate: Fmi2InstantiateFn,
    pub free_instance: Fmi2FreeInstanceFn,
    pub setup_experiment: Fmi2SetupExperimentFn,
    pub enter_initialization_mode: Fmi2EnterInitializationModeFn,
    pub exit_initialization_mode: Fmi2ExitInitializationModeFn,
    pub terminate: Fmi2TerminateFn,
    pub reset: Fmi2ResetFn,
    pub get_real: Fmi2GetRealFn,
    pub get_integer: Fmi2GetIntegerFn,
    pub get_boolean: Fmi2GetBooleanFn,
    pub get_string: Fmi2GetStringFn,
    pub set_real: Fmi2SetRealFn,
    pub set_integer: Fmi2SetIntegerFn,
    pub set_boolean: Fmi2SetBooleanFn,
    pub set_string: Fmi2SetStringFn,
    pub get_fmu_state: Fmi2GetFmuStateFn,
    pub set_fmu_state: Fmi2SetFmuStateFn,
    pub free_fmu_state: Fmi2FreeFmuStateFn,
    pub serialized_fmu_state_size: Fmi2SerializedFmuStateSizeFn,
    pub serialize_fmu_state: Fmi2SerializeFmuStateFn,
    pub de_serialize_fmu_state: Fmi2DeSerializeFmuStateFn,
    pub get_directional_derivative: Fmi2GetDirectionalDerivativeFn,
    pub set_real_input_derivatives: Fmi2SetRealInputDerivativesFn,
    pub get_real_output_derivatives: Fmi2GetRealOutputDerivativesFn,
    pub do_step: Fmi2DoStepFn,
    pub cancel_step: Fmi2CancelStepFn,
    pub get_status: Fmi2GetStatusFn,
    pub get_real_status: Fmi2GetRealStatusFn,
    pub get_integer_status: Fmi2GetIntegerStatusFn,
    pub get_boolean_status: Fmi2GetBooleanStatusFn,
    pub get_string_status: Fmi2GetStringStatusFn,
}

/// An FMU under test: its exports and what the importer reads from its modelDescription.xml.
pub trait Fmi2Exports: 'static {
    const FUNCTIONS: Fmi2Functions;
    const GUID: &'static str;
    /// The Real inputs, in XML order ([`Fmu::running`] sets them).
    const INPUTS: &'static [u32];
}

/// Declares `$name`, an [`Fmi2Exports`] of the `fmi2*` functions exported by module `$module`
/// (the module an `fmi_layer::export_fmi2!` expanded in), with the given GUID and Real inputs.
#[macro_export]
macro_rules! fmi2_exports {
    ($name:ident: $($module:ident)::+, guid = $guid:expr, inputs = $inputs:expr $(,)?) => {
        /// The FMU under test, through its exported symbols.
        pub struct $name;

        impl $crate::fmi2::Fmi2Exports for $name {
            const FUNCTIONS: $crate::fmi2::Fmi2Functions = $crate::fmi2::Fmi2Functions {
                get_types_platform: $($module)::+::fmi2GetTypesPlatform,
                get_version: $($module)::+::fmi2GetVersion,
                set_debug_logging: $($module)::+::fmi2SetDebugLogging,
                instantiate: $($module)::+::fmi2Instantiate,
                free_instance: $($module)::+::fmi2FreeInstance,
                setup_experiment: $($module)::+::fmi2SetupExperiment,
                enter_initialization_mode: $($module)::+::fmi2EnterInitializationMode,
                exit_initialization_mode: $($module)::+::fmi2ExitInitializationMode,
                terminate: $($module)::+::fmi2Terminate,
                reset: $($module)::+::fmi2Reset,
                get_real: $($module)::+::fmi2GetReal,
                get_integer: $($module)::+::fmi2GetInteger,
                get_boolean: $($module)::+::fmi2GetBoolean,
                get_string: $($module)::+::fmi2GetString,
                set_real: $($module)::+::fmi2SetReal,
                set_integer: $($module)::+::fmi2SetInteger,
                set_boolean: $($module)::+::fmi2SetBoolean,
                set_string: $($module)::+::fmi2SetString,
                get_fmu_state: $($module)::+::fmi2GetFMUstate,
                set_fmu_state: $($module)::+::fmi2SetFMUstate,
                free_fmu_state: $($module)::+::fmi2FreeFMUstate,
                serialized_fmu_state_size: $($module)::+::fmi2SerializedFMUstateSize,
                serialize_fmu_state: $($module)::+::fmi2SerializeFMUstate,
                de_serialize_fmu_state: $($module)::+::fmi2DeSerializeFMUstate,
                get_directional_derivative: $($module)::+::fmi2GetDirectionalDerivative,
                set_real_input_derivatives: $($module)::+::fmi2SetRealInputDerivatives,
                get_real_output_derivatives: $($module)::+::fmi2GetRealOutputDerivatives,
                do_step: $($module)::+::fmi2DoStep,
                cancel_step: $($module)::+::fmi2CancelStep,
                get_status: $($module)::+::fmi2GetStatus,
                get_real_status: $($module)::+::fmi2GetRealStatus,
                get_integer_status: $($module)::+::fmi2GetIntegerStatus,
                get_boolean_status: $($module)::+::fmi2GetBooleanStatus,
                get_string_status: $($module)::+::fmi2GetStringStatus,
            };
            const GUID: &'static str = $guid;
            const INPUTS: &'static [u32] = $inputs;
        }
    };
}

// ------------------------------------------------------------------------------------------
// Callbacks and a recording logger.

/// One message as the FMU sent it.
#[derive(Clone, Debug)]
pub struct Message {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub text: String,
    /// The format string was exactly "%s" (the text came as its one argument).
    pub literal_format: bool,
}

#[derive(Default)]
pub struct Log(pub Mutex<Vec<Message>>);

/// The recording loggers' type: the first variadic argument as a sixth parameter (the FMU
/// always passes the format "%s" and one string; checked).
pub type LoggerFn = Fmi2CallbackLoggerOneArgument;

/// `logger` as the variadic `fmi2CallbackLogger` the FMU calls (see [`LoggerFn`]).
pub fn variadic(logger: LoggerFn) -> Fmi2CallbackLogger {
    // SAFETY: the two types differ only in the variadic part, which `LoggerFn` receives as its
    // sixth parameter, in the register a variadic caller puts it on these platforms.
    unsafe { std::mem::transmute::<LoggerFn, Fmi2CallbackLogger>(logger) }
}

unsafe fn lossy(s: *const c_char) -> String {
    if s.is_null() {
        "(NULL)".into()
    } else {
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// The message of one logger call; `env` is the `Log` given at instantiation.
unsafe fn keep(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    // SAFETY: env is the `Log` given at instantiation; strings are the FMU's C strings.
    unsafe {
        let literal_format = !format.is_null() && CStr::from_ptr(format) == c"%s";
        let text = if literal_format {
            lossy(arg)
        } else {
            lossy(format)
        };
        let message = Message {
            instance: lossy(instance),
            status,
            category: lossy(category),
            text,
            literal_format,
        };
        if let Some(log) = (env as *const Log).as_ref() {
            log.0
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(message);
        }
    }
}

/// Records every message, noting whether its format was "%s".
pub unsafe extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    unsafe { keep(env, instance, status, category, format, arg) }
}

/// Records every message, and fails the test (aborting) on a format other than "%s".
pub unsafe extern "C" fn record_strict(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    unsafe {
        assert!(
            !format.is_null() && CStr::from_ptr(format) == c"%s",
            "the FMU must log with the format \"%s\""
        );
        keep(env, instance, status, category, format, arg)
    }
}

/// The `fmi2CallbackFunctions` an importer passes to `fmi2Instantiate`.
pub mod callbacks {
    use super::*;

    /// A recording logger and the C library's memory functions.
    pub fn recording(log: &Log) -> Box<Fmi2CallbackFunctions> {
        Box::new(Fmi2CallbackFunctions {
            logger: Some(variadic(record)),
            allocate_memory: Some(libc_calloc),
            free_memory: Some(libc_free),
            step_finished: None,
            component_environment: log as *const Log as *mut c_void,
        })
    }

    /// A logger that accepts only "%s" formats, and no memory functions.
    pub fn recording_strict(log: &Log) -> Box<Fmi2CallbackFunctions> {
        Box::new(Fmi2CallbackFunctions {
            logger: Some(variadic(record_strict)),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: log as *const Log as *mut c_void,
        })
    }

    pub fn without_logger() -> Box<Fmi2CallbackFunctions> {
        Box::new(Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: null_mut(),
        })
    }
}

unsafe extern "C" fn libc_calloc(n: usize, size: usize) -> *mut c_void {
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn libc_free(p: *mut c_void) {
    unsafe { libc::free(p) }
}

mod libc {
    use std::ffi::c_void;
    unsafe extern "C" {
        pub fn calloc(n: usize, size: usize) -> *mut c_void;
        pub fn free(p: *mut c_void);
    }
}

// ------------------------------------------------------------------------------------------
// FMU-state bytes: the format's CRC, so that mutated states can get past the checksum.

pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = (crc >> 1) ^ (0xEDB8_8320 & (crc & 1).wrapping_neg());
        }
    }
    !crc
}

/// Rewrites the trailing CRC-32 of a serialized state after its other bytes were changed.
pub fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() >= 16 {
        let n = bytes.len() - 4;
        let crc = crc32(&bytes[..n]);
        bytes[n..].copy_from_slice(&crc.to_le_bytes());
    }
}

// ------------------------------------------------------------------------------------------
// An importer's instance.

/// The FMU's GUID as a C string.
pub fn guid<E: Fmi2Exports>() -> CString {
    CString::new(E::GUID).unwrap()
}

/// One instance (named "robust") of the FMU `E` and its log; freed on drop.
pub struct Fmu<E: Fmi2Exports> {
    pub c: Fmi2Component,
    pub log: Box<Log>,
    _callbacks: Box<Fmi2CallbackFunctions>,
    _fmu: PhantomData<E>,
}

impl<E: Fmi2Exports> Fmu<E> {
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        Self::with_resource(Some(c"file:///tmp/"))
    }

    pub fn with_resource(resource: Option<&CStr>) -> Self {
        Self::named(c"robust", resource)
    }

    /// Instantiated as `name`, with logging off until [`Fmu::set_debug_logging`].
    pub fn named(name: &CStr, resource: Option<&CStr>) -> Self {
        let log = Box::<Log>::default();
        let callbacks = callbacks::recording_strict(&log);
        let c = unsafe {
            (E::FUNCTIONS.instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid::<E>().as_ptr(),
                resource.map_or(null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate: {:?}", log.0.lock().unwrap());
        Fmu {
            c,
            log,
            _callbacks: callbacks,
            _fmu: PhantomData,
        }
    }

    /// Instantiated, set up (start 0, no stop time) and initialized with `inputs` (the Real
    /// inputs in XML order).
    pub fn running<const N: usize>(inputs: [f64; N]) -> Self {
        Self::running_with(inputs, &[])
    }

    pub fn running_with<const N: usize>(inputs: [f64; N], parameters: &[(u32, f64)]) -> Self {
        let fmu = Self::new();
        fmu.ok(fmu.setup());
        for &(vr, value) in parameters {
            fmu.ok(fmu.set(&[vr], &[value]));
        }
        fmu.ok(unsafe { (E::FUNCTIONS.enter_initialization_mode)(fmu.c) });
        let s = fmu.set(E::INPUTS, &inputs);
        assert!(s == OK || s == WARNING, "{s}: {:?}", fmu.messages());
        fmu.ok(unsafe { (E::FUNCTIONS.exit_initialization_mode)(fmu.c) });
        fmu
    }

    /// fmi2SetDebugLogging with these categories.
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> c_int {
        let categories: Vec<_> = categories.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            (E::FUNCTIONS.set_debug_logging)(
                self.c,
                on.into(),
                categories.len(),
                categories.as_ptr(),
            )
        }
    }

    pub fn setup(&self) -> c_int {
        unsafe { (E::FUNCTIONS.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }

    pub fn ok(&self, status: c_int) {
        assert_eq!(status, OK, "messages: {:#?}", self.messages());
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { (E::FUNCTIONS.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut values = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            (E::FUNCTIONS.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.ok(s);
        values
    }

    pub fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { (E::FUNCTIONS.do_step)(self.c, t, h, 1) }
    }

    pub fn messages(&self) -> Vec<Message> {
        self.log.0.lock().unwrap().clone()
    }

    pub fn take_messages(&self) -> Vec<Message> {
        std::mem::take(&mut *self.log.0.lock().unwrap())
    }

    /// The state now, serialized (and the state freed).
    pub fn serialized(&self) -> Vec<u8> {
        let mut s = null_mut();
        let mut size = 0;
        unsafe {
            self.ok((E::FUNCTIONS.get_fmu_state)(self.c, &mut s));
            self.ok((E::FUNCTIONS.serialized_fmu_state_size)(
                self.c, s, &mut size,
            ));
            let mut bytes = vec![0u8; size];
            self.ok((E::FUNCTIONS.serialize_fmu_state)(
                self.c,
                s,
                bytes.as_mut_ptr() as *mut c_char,
                size,
            ));
            self.ok((E::FUNCTIONS.free_fmu_state)(self.c, &mut s));
            bytes
        }
    }

    /// `bytes` deserialized into a new FMU state of this instance: the status and the state.
    pub fn deserialize(&self, bytes: &[u8]) -> (c_int, *mut c_void) {
        let mut s = null_mut();
        let status = unsafe {
            (E::FUNCTIONS.de_serialize_fmu_state)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut s,
            )
        };
        (status, s)
    }
}

impl<E: Fmi2Exports> Drop for Fmu<E> {
    fn drop(&mut self) {
        unsafe { (E::FUNCTIONS.free_instance)(self.c) };
    }
}

/// The last message, which must explain a refusal: status, logStatusError, and `words` in it.
pub fn assert_refused<E: Fmi2Exports>(fmu: &Fmu<E>, status: c_int, what: &str, words: &[&str]) {
    let messages = fmu.take_messages();
    assert_eq!(status, ERROR, "{what}: status; messages {messages:#?}");
    let m = messages
        .iter()
        .rev()
        .find(|m| m.status == ERROR)
        .unwrap_or_else(|| panic!("{what}: refused without a message"));
    assert_eq!(m.category, "logStatusError", "{what}: {m:?}");
    assert_eq!(m.instance, "robust", "{what}: {m:?}");
    assert!(m.text.starts_with("fmi2"), "{what}: {m:?}");
    for w in words {
        assert!(m.text.contains(w), "{what}: {w:?} not in {:?}", m.text);
    }
}

/// Every export that takes a component, called with `c`; returns (name, status).
pub unsafe fn call_every_export<E: Fmi2Exports>(c: Fmi2Component) -> Vec<(&'static str, c_int)> {
    let vr = [1u32];
    let mut real = [0.0f64];
    let mut int = [0 as c_int];
    let mut string = [null::<c_char>()];
    let order = [1 as c_int];
    let mut state: *mut c_void = null_mut();
    let mut size = 0usize;
    let mut bytes = [0 as c_char; 64];
    let names = [c"logAll".as_ptr()];
    unsafe {
        vec![
            (
                "SetDebugLogging",
                (E::FUNCTIONS.set_debug_logging)(c, 1, 1, names.as_ptr()),
            ),
            (
                "SetupExperiment",
                (E::FUNCTIONS.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "EnterInitializationMode",
                (E::FUNCTIONS.enter_initialization_mode)(c),
            ),
            (
                "ExitInitializationMode",
                (E::FUNCTIONS.exit_initialization_mode)(c),
            ),
            ("Terminate", (E::FUNCTIONS.terminate)(c)),
            ("Reset", (E::FUNCTIONS.reset)(c)),
            (
                "GetReal",
                (E::FUNCTIONS.get_real)(c, vr.as_ptr(), 1, real.as_mut_ptr()),
            ),
            (
                "GetInteger",
                (E::FUNCTIONS.get_integer)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            ),
            (
                "GetBoolean",
                (E::FUNCTIONS.get_boolean)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            ),
            (
                "GetString",
                (E::FUNCTIONS.get_string)(c, vr.as_ptr(), 1, string.as_mut_ptr()),
            ),
            (
                "SetReal",
                (E::FUNCTIONS.set_real)(c, vr.as_ptr(), 1, real.as_ptr()),
            ),
            (
                "SetInteger",
                (E::FUNCTIONS.set_integer)(c, vr.as_ptr(), 1, int.as_ptr()),
            ),
            (
                "SetBoolean",
                (E::FUNCTIONS.set_boolean)(c, vr.as_ptr(), 1, int.as_ptr()),
            ),
            (
                "SetString",
                (E::FUNCTIONS.set_string)(c, vr.as_ptr(), 1, string.as_ptr()),
            ),
            ("GetFMUstate", (E::FUNCTIONS.get_fmu_state)(c, &mut state)),
            ("SetFMUstate", (E::FUNCTIONS.set_fmu_state)(c, state)),
            ("FreeFMUstate", (E::FUNCTIONS.free_fmu_state)(c, &mut state)),
            (
                "SerializedFMUstateSize",
                (E::FUNCTIONS.serialized_fmu_state_size)(c, state, &mut size),
            ),
            (
                "SerializeFMUstate",
                (E::FUNCTIONS.serialize_fmu_state)(c, state, bytes.as_mut_ptr(), bytes.len()),
            ),
            (
                "DeSerializeFMUstate",
                (E::FUNCTIONS.de_serialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut state),
            ),
            (
                "GetDirectionalDerivative",
                (E::FUNCTIONS.get_directional_derivative)(
                    c,
                    vr.as_ptr(),
                    1,
                    vr.as_ptr(),
                    1,
                    real.as_ptr(),
                    real.as_mut_ptr(),
                ),
            ),
            (
                "SetRealInputDerivatives",
                (E::FUNCTIONS.set_real_input_derivatives)(
                    c,
                    vr.as_ptr(),
                    1,
                    order.as_ptr(),
                    real.as_ptr(),
                ),
            ),
            (
                "GetRealOutputDerivatives",
                (E::FUNCTIONS.get_real_output_derivatives)(
                    c,
                    vr.as_ptr(),
                    1,
                    order.as_ptr(),
                    real.as_mut_ptr(),
                ),
            ),
            ("DoStep", (E::FUNCTIONS.do_step)(c, 0.0, 1e-4, 1)),
            ("CancelStep", (E::FUNCTIONS.cancel_step)(c)),
            (
                "GetStatus",
                (E::FUNCTIONS.get_status)(c, 0, int.as_mut_ptr()),
            ),
            (
                "GetRealStatus",
                (E::FUNCTIONS.get_real_status)(c, 2, real.as_mut_ptr()),
            ),
            (
                "GetIntegerStatus",
                (E::FUNCTIONS.get_integer_status)(c, 0, int.as_mut_ptr()),
            ),
            (
                "GetBooleanStatus",
                (E::FUNCTIONS.get_boolean_status)(c, 3, int.as_mut_ptr()),
            ),
            (
                "GetStringStatus",
                (E::FUNCTIONS.get_string_status)(c, 0, string.as_mut_ptr()),
            ),
        ]
    }
}

/// Every export that takes a component refuses NULL and a foreign block as large as an
/// instance (`instance_size` bytes: readable, but not one of ours), without writing to it.
pub fn refuses_null_and_foreign_components<E: Fmi2Exports>(instance_size: usize) {
    let foreign = vec![0u64; instance_size / 8 + 64];
    for (what, c) in [
        ("NULL", null_mut()),
        ("foreign", foreign.as_ptr() as Fmi2Component),
    ] {
        let results = unsafe { call_every_export::<E>(c) };
        assert_eq!(results.len(), 30);
        for (name, status) in results {
            assert_eq!(status, ERROR, "fmi2{name} with a {what} component");
        }
        unsafe { (E::FUNCTIONS.free_instance)(c) }; // ignored
    }
    assert!(
        foreign.iter().all(|&w| w == 0),
        "the foreign block was written"
    );
}
