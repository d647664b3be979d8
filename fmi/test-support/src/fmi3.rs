//! An FMI 3.0 importer for the C-ABI tests: the layer's generic FMI 3.0 functions for the model
//! `M` under test, a recording `logMessage` and an `intermediateUpdate` callback that records
//! each update and answers by a policy. Messages land in the same [`Log`] as FMI 2.0's.

use crate::fmi2::{ERROR, Log, Message, OK};
use fmi_layer::Model;
use fmi_layer::fmi3::{self as f3, Fmi3Instance};
use fmi_sys::fmi3::{Fmi3IntermediateUpdateCallback, Fmi3LogMessageCallback};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::marker::PhantomData;
use std::ptr::null;
use std::sync::Mutex;

/// How the importer answers an intermediate update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Answer {
    Continue,
    /// Ask for an early return at the update's time.
    ReturnEarly,
}

/// What the callbacks see: the log, the updates (time, canReturnEarly) and the answer.
pub struct Importer {
    pub log: Log,
    pub updates: Mutex<Vec<(f64, bool)>>,
    pub answer: Mutex<Answer>,
    /// Run at each update, after it was recorded: whatever the test calls from inside.
    pub inside: Mutex<Option<Box<dyn FnMut() + Send>>>,
}

impl Importer {
    pub fn new(answer: Answer) -> Importer {
        Importer {
            log: Log::default(),
            updates: Mutex::new(Vec::new()),
            answer: Mutex::new(answer),
            inside: Mutex::new(None),
        }
    }
}

pub unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the `Importer` given at instantiation; the strings are the FMU's.
    unsafe {
        let text = |s: *const c_char| {
            if s.is_null() {
                "(NULL)".to_string()
            } else {
                CStr::from_ptr(s).to_string_lossy().into_owned()
            }
        };
        if let Some(importer) = (env as *const Importer).as_ref() {
            importer.log.0.lock().unwrap().push(Message {
                instance: String::new(),
                status,
                category: text(category),
                text: text(message),
                literal_format: true,
            });
        }
    }
}

pub unsafe extern "C" fn intermediate_update<M: Model>(
    env: *mut c_void,
    time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _step_finished: u8,
    can_return_early: u8,
    early_return_requested: *mut u8,
    early_return_time: *mut f64,
) {
    // SAFETY: env is the `Importer`; the two outputs are the FMU's.
    unsafe {
        let importer = &*(env as *const Importer);
        importer
            .updates
            .lock()
            .unwrap()
            .push((time, can_return_early != 0));
        // Taken out while it runs: a call it makes may log through this importer.
        let inside = importer.inside.lock().unwrap().take();
        if let Some(mut inside) = inside {
            inside();
            *importer.inside.lock().unwrap() = Some(inside);
        }
        if *importer.answer.lock().unwrap() == Answer::ReturnEarly {
            *early_return_requested = 1;
            *early_return_time = time;
        }
    }
}

/// One FMI 3.0 Co-Simulation instance of model `M` and its importer; freed on drop.
pub struct Fmu3<M: Model> {
    pub c: Fmi3Instance,
    pub importer: Box<Importer>,
    _model: PhantomData<M>,
}

/// What `fmi3DoStep` returned through its output arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub status: c_int,
    pub event_handling_needed: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

impl<M: Model> Fmu3<M> {
    /// Instantiated with the given flags; `answer` None: no intermediateUpdate callback.
    pub fn new(event_mode_used: bool, early_return_allowed: bool, answer: Option<Answer>) -> Self {
        let importer = Box::new(Importer::new(answer.unwrap_or(Answer::Continue)));
        let c =
            unsafe { instantiate::<M>(&importer, event_mode_used, early_return_allowed, answer) };
        assert!(!c.is_null(), "{:?}", importer.log.0.lock().unwrap());
        Fmu3 {
            c,
            importer,
            _model: PhantomData,
        }
    }

    /// The instance `c` the test instantiated with `importer` as its environment.
    pub fn adopt(c: Fmi3Instance, importer: Box<Importer>) -> Self {
        Fmu3 {
            c,
            importer,
            _model: PhantomData,
        }
    }

    /// Instantiated and initialized with `inputs` (the Real inputs in XML order), in step mode.
    pub fn running(inputs: &[f64], early_return_allowed: bool, answer: Option<Answer>) -> Self {
        let fmu = Self::new(false, early_return_allowed, answer);
        let input_vrs: Vec<u32> = M::description()
            .real_inputs()
            .map(|v| v.value_reference)
            .collect();
        unsafe {
            fmu.ok(f3::fmi3EnterInitializationMode::<M>(
                fmu.c, 0, 0.0, 0.0, 0, 0.0,
            ));
            fmu.ok(fmu.set(&input_vrs, inputs));
            fmu.ok(f3::fmi3ExitInitializationMode::<M>(fmu.c));
        }
        fmu
    }

    /// fmi3SetDebugLogging with these categories.
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> c_int {
        let categories: Vec<_> = categories.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            f3::fmi3SetDebugLogging::<M>(self.c, on.into(), categories.len(), categories.as_ptr())
        }
    }

    pub fn ok(&self, status: c_int) {
        assert_eq!(status, OK, "messages: {:#?}", self.messages());
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) -> c_int {
        unsafe {
            f3::fmi3SetFloat64::<M>(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut values = vec![f64::NAN; vrs.len()];
        self.ok(unsafe {
            f3::fmi3GetFloat64::<M>(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                vrs.len(),
            )
        });
        values
    }

    pub fn step(&self, t: f64, h: f64) -> Step {
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let status = unsafe {
            f3::fmi3DoStep::<M>(
                self.c,
                t,
                h,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert!(status != OK || terminate == 0);
        Step {
            status,
            event_handling_needed: event == 1,
            early_return: early == 1,
            last_successful_time: last,
        }
    }

    pub fn messages(&self) -> Vec<Message> {
        self.importer.log.0.lock().unwrap().clone()
    }

    pub fn take_messages(&self) -> Vec<Message> {
        std::mem::take(&mut *self.importer.log.0.lock().unwrap())
    }

    pub fn updates(&self) -> Vec<(f64, bool)> {
        self.importer.updates.lock().unwrap().clone()
    }

    /// The state now, serialized (and the state freed).
    pub fn serialized(&self) -> Vec<u8> {
        let mut s = std::ptr::null_mut();
        let mut size = 0;
        unsafe {
            self.ok(f3::fmi3GetFMUState::<M>(self.c, &mut s));
            self.ok(f3::fmi3SerializedFMUStateSize::<M>(self.c, s, &mut size));
            let mut bytes = vec![0u8; size];
            self.ok(f3::fmi3SerializeFMUState::<M>(
                self.c,
                s,
                bytes.as_mut_ptr(),
                size,
            ));
            self.ok(f3::fmi3FreeFMUState::<M>(self.c, &mut s));
            bytes
        }
    }
}

impl<M: Model> Drop for Fmu3<M> {
    fn drop(&mut self) {
        unsafe { f3::fmi3FreeInstance::<M>(self.c) };
    }
}

/// `fmi3InstantiateCoSimulation` with `importer` as the environment.
pub unsafe fn instantiate<M: Model>(
    importer: &Importer,
    event_mode_used: bool,
    early_return_allowed: bool,
    answer: Option<Answer>,
) -> Fmi3Instance {
    let token = CString::new(M::description().guid).unwrap();
    unsafe {
        f3::fmi3InstantiateCoSimulation::<M>(
            c"robust3".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            event_mode_used as u8,
            early_return_allowed as u8,
            null(),
            0,
            importer as *const Importer as *mut c_void,
            Some(log_message as Fmi3LogMessageCallback),
            answer.map(|_| intermediate_update::<M> as Fmi3IntermediateUpdateCallback),
        )
    }
}

/// The last error message, which must name the FMI 3.0 function `function` and hold `words`.
pub fn assert_refused<M: Model>(fmu: &Fmu3<M>, status: c_int, function: &str, words: &[&str]) {
    let messages = fmu.take_messages();
    assert_eq!(status, ERROR, "{function}: status; messages {messages:#?}");
    let m = messages
        .iter()
        .rev()
        .find(|m| m.status == ERROR)
        .unwrap_or_else(|| panic!("{function}: refused without a message"));
    assert_eq!(m.category, "logStatusError", "{m:?}");
    assert!(m.text.starts_with(&format!("{function}: ")), "{m:?}");
    for w in words {
        assert!(m.text.contains(w), "{function}: {w:?} not in {:?}", m.text);
    }
}
