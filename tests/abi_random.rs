//! Random call sequences through the FMI 2.0 C ABI (`brakegroan::fmi2::*`), driven by a seeded
//! generator here and by libFuzzer in `fuzz/` (which includes this file as a module, so both
//! run the same driver and the same checks).
//!
//! The driver keeps up to three instances and their FMU states, and calls every export with
//! values that are mostly sensible and often not: NULL and foreign pointers where the standard
//! allows the importer to pass them, unknown and wrong-typed value references, non-finite and
//! extreme numbers, calls out of sequence, FMU-state bytes that are exact, truncated,
//! bit-flipped, random, or mutated with a recomputed checksum (which gets past the CRC into the
//! field checks). It never passes what the standard forbids outright (dangling or uninitialised
//! pointers, arrays shorter than `nvr`), since no FMU can defend against those.
//!
//! Checks after every call (a failed check panics, which libFuzzer reports as a crash):
//! - the status is an fmi2Status, and never fmi2Fatal (nothing here may make the FMU fail
//!   fatally: a Fatal means a panic was caught or an internal invariant broke);
//! - `fmi2Instantiate` returns an instance exactly when name, type, GUID and callbacks are valid;
//! - a non-OK status on a live instance with a logger comes with at least one message;
//! - every message is passed as ("%s", text) with the instance's name and a declared category,
//!   and messages of non-OK status name the function ("fmi2...");
//! - Real values read back are finite, Booleans are 0 or 1, the switch count is >= 0;
//! - a refused fmi2SetReal changes no stored value;
//! - a state serialized, deserialized and serialized again gives the same bytes; damaged bytes
//!   of a real state are refused and leave `*FMUstate` alone;
//! - equal seeds give equal traces (no dependence on uninitialised memory or addresses).
//!
//! Every input of this driver that broke a check has its reproducer in abi_robustness.rs
//! ("Findings").
//!
//! CI runs a bounded set of seeds (a few seconds in debug). For long runs:
//! `BRAKEGROAN_ABI_RANDOM_SECONDS=600 cargo test --release --test abi_random -- --nocapture`
//! (optionally `BRAKEGROAN_ABI_RANDOM_SEED=<first seed>`); it prints calls, sequences and timing.

#![allow(dead_code, clippy::missing_safety_doc)]

use brakegroan::model_description::vr;
use brakegroan::physics;
// Public for the fuzz targets, which include this file and use only part of it.
use brakegroan::fmi2::{self as fmi, CallbackFunctions, Fmi2Component};
use brakegroan::model_description as md;
use fmi_test_support::fmi2::callbacks;
#[allow(unused_imports)]
pub use fmi_test_support::fmi2::{
    DISCARD, ERROR, FATAL, Log, Message, OK, WARNING, crc32, fix_crc,
};
use std::ffi::{CStr, c_char, c_int, c_void};
use std::time::{Duration, Instant};

// Entropy (fuzzer bytes or a seeded generator) and FMU-state damage: shared with the
// model-generic driver.
pub use fmi_test_support::random::{Entropy, mutate_state};

/// The fields of a serialized state (format version 2, see fmi/layer/src/state.rs) that the
/// driver looks at; `None` if the bytes are too short.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    /// Phase code: 0 Instantiated, 1 InitializationMode, 2 StepComplete, 3 StepInProgress,
    /// 4 StepFailed, 5 StepCanceled, 6 Terminated, 7 Error, 8 Fatal.
    pub phase: u8,
    /// (value reference, value, derivative) of every settable Real.
    pub reals: Vec<(u32, f64, f64)>,
    pub has_motion: u8,
    /// Stick <-> slip transitions so far.
    pub transitions: u64,
    /// Steps of the clock's current step size.
    pub clock_steps: u64,
}

pub fn decode(bytes: &[u8]) -> Option<Decoded> {
    let mut at = 12;
    let guid = u16::from_le_bytes(bytes.get(at..at + 2)?.try_into().ok()?) as usize;
    at += 2 + guid;
    let phase = *bytes.get(at)?;
    let c = at + 1 + 8 + 9 + 16;
    let clock_steps = u64::from_le_bytes(bytes.get(c..c + 8)?.try_into().ok()?);
    at += 1 + 8 + 9 + 32;
    let n = u16::from_le_bytes(bytes.get(at..at + 2)?.try_into().ok()?) as usize;
    at += 2;
    let f = |k: usize| {
        bytes
            .get(k..k + 8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
    };
    let reals = (0..n)
        .map(|j| {
            let k = at + j * 20;
            Some((
                u32::from_le_bytes(bytes.get(k..k + 4)?.try_into().ok()?),
                f(k + 4)?,
                f(k + 12)?,
            ))
        })
        .collect::<Option<Vec<_>>>()?;
    let motion = at + n * 20;
    let has_motion = *bytes.get(motion)?;
    let t = motion + 1 + 64 + 1;
    let transitions = u64::from_le_bytes(bytes.get(t..t + 8)?.try_into().ok()?);
    Some(Decoded {
        phase,
        reals,
        has_motion,
        transitions,
        clock_steps,
    })
}

// ------------------------------------------------------------------------------------------
// Value pools.

pub const PARAMETERS: [u32; 15] = [
    vr::JD,
    vr::JR,
    vr::JB,
    vr::JT,
    vr::KD,
    vr::KB,
    vr::KT,
    vr::CD,
    vr::CB,
    vr::CT,
    vr::DD,
    vr::DT,
    vr::RB,
    vr::MU_S,
    vr::MU_K,
];
pub use md::group::{INPUTS, REAL_OUTPUTS};
/// Value references that name nothing, or something of another type.
pub const ODD_VRS: [u32; 8] = [
    0,
    4,
    99,
    vr::STICKING,
    vr::STICK_SLIP_TRANSITIONS,
    117,
    u32::MAX,
    1 << 31,
];

/// Any value reference, mostly real ones.
fn any_vr(e: &mut Entropy) -> u32 {
    match e.below(8) {
        0..=2 => e.pick(&INPUTS),
        3 | 4 => e.pick(&PARAMETERS),
        5 => e.pick(&REAL_OUTPUTS),
        6 => e.pick(&ODD_VRS),
        _ => e.u32() % 130,
    }
}

/// Input values: the paper's, zero, negative, huge, tiny, subnormal, non-finite.
fn input_value(e: &mut Entropy, vr: u32) -> f64 {
    let nominal = match vr {
        vr::BRAKE_NORMAL_FORCE => 1_081.666_666_666_666_7,
        vr::DRIVE_TORQUE | vr::SLOPE_TORQUE => 76.8,
        _ => 1.0,
    };
    match e.below(16) {
        0..=5 => nominal * (1.0 + (e.below(256) as f64 - 128.0) / 1024.0),
        6 => 0.0,
        7 => -nominal,
        8 => e.pick(&[1e12, -1e12, 1e9, -1e9, 1e15]),
        9 => e.pick(&[1e-300, -1e-300, 5e-324, f64::MIN_POSITIVE, -0.0]),
        10 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        // Near the overflow limit the accelerations overflow while the state is finite
        // (abi_robustness::near_overflow_inputs_never_step_ok_to_nan).
        11 => e.pick(&[f64::MAX, -f64::MAX, 1e300, 1e15]),
        _ => nominal * 2f64.powi(e.below(41) as i32 - 20),
    }
}

/// Parameter values: nominal within a decade either way (steps stay cheap), or outside physics.
fn parameter_value(e: &mut Entropy, vr: u32) -> f64 {
    let nominal = md::start_parameters()
        .named()
        .iter()
        .zip(PARAMETERS)
        .find(|(_, v)| *v == vr)
        .map_or(1.0, |((_, value), _)| *value);
    match e.below(12) {
        0..=5 => nominal * e.pick(&[0.1, 0.5, 0.9, 1.0, 1.0, 1.1, 2.0, 10.0]),
        6 => 0.0,
        7 => -nominal,
        8 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        9 => e.pick(&[0.4, 0.6, 0.3999999999999999, 0.6000000000000001]),
        10 => -0.0,
        _ => nominal * 2f64.powi(e.below(9) as i32 - 4),
    }
}

fn value_for(e: &mut Entropy, vr: u32) -> f64 {
    if PARAMETERS.contains(&vr) {
        parameter_value(e, vr)
    } else {
        input_value(e, vr)
    }
}

// The work of a step (also used by abi_random_fmi3.rs).
#[path = "common/pieces.rs"]
mod pieces;
// The fuzz targets that include this file do not all use them.
#[allow(unused_imports)]
pub use pieces::{MAX_PIECES, internal_pieces};

fn step_size(e: &mut Entropy) -> f64 {
    match e.below(16) {
        0..=7 => 1e-4,
        8 => 1e-3,
        9 => 1e-2,
        10 => e.pick(&[1e-12, 1e-9, 1e-6, 3.3e-5]),
        11 => e.pick(&[0.1, 0.25, 1.0]),
        12 => e.pick(&[0.0, -1e-4, -0.0]),
        13 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        _ => e.pick(&[2e-4, 5e-4, 7.3e-4]),
    }
}

// ------------------------------------------------------------------------------------------
// The driver.

pub struct Slot {
    pub c: Fmi2Component,
    pub log: Box<Log>,
    pub callbacks: Box<CallbackFunctions>,
    pub name: String,
    pub has_logger: bool,
    pub states: Vec<*mut c_void>,
    /// States whose bytes were mutated with the checksum recomputed (by address).
    pub crafted_states: std::collections::HashSet<usize>,
    /// Messages already checked.
    pub seen: usize,
}

/// What a run did.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub calls: u64,
    pub ok_calls: u64,
    pub steps_ok: u64,
    pub steps_refused: u64,
    pub steps_skipped: u64,
    pub deserialized_ok: u64,
    /// Restores of states whose bytes were mutated with the checksum recomputed.
    pub crafted_restores: u64,
    pub deserialized_refused: u64,
    pub instances: u64,
    pub slowest_call: Duration,
    pub slowest_call_name: &'static str,
}

pub struct Driver {
    pub slots: Vec<Slot>,
    /// Serialized states seen, for deserialization and mutation, and whether they are crafted.
    pub blobs: Vec<(Vec<u8>, bool)>,
    pub stats: Stats,
    /// FNV-1a over statuses and values read: equal for equal entropy (determinism check).
    pub trace: u64,
    /// Printed with a failed check: what the call was about.
    pub context: String,
}

/// The GUID as a C string (checked against the generated one in `Driver::new`).
const GUID_OK: &CStr = c"{8f3c2a61-5d0e-4b7a-9c1e-2b6f0d4a7e51}";

impl Default for Driver {
    fn default() -> Self {
        Self::new()
    }
}

impl Driver {
    pub fn new() -> Self {
        assert_eq!(GUID_OK.to_str().unwrap(), md::GUID, "update GUID_OK");
        Driver {
            slots: Vec::new(),
            blobs: Vec::new(),
            stats: Stats::default(),
            trace: 0xcbf2_9ce4_8422_2325,
            context: String::new(),
        }
    }

    fn mix(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.trace = (self.trace ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }

    /// Runs calls until `max_calls` or the entropy runs out, then frees everything.
    pub fn run(&mut self, e: &mut Entropy, max_calls: u64) {
        while self.stats.calls < max_calls && !e.exhausted() {
            self.one_call(e);
        }
        self.free_all();
    }

    pub fn free_all(&mut self) {
        for i in 0..self.slots.len() {
            self.free_slot(i);
        }
        self.slots.clear();
    }

    fn free_slot(&mut self, i: usize) {
        let slot = &mut self.slots[i];
        if !slot.c.is_null() {
            for mut s in slot.states.drain(..) {
                let status = unsafe { fmi::fmi2FreeFMUstate(slot.c, &mut s) };
                assert_eq!(
                    status,
                    OK,
                    "fmi2FreeFMUstate of a state of this instance: {:?}",
                    slot.log.0.lock().unwrap().last()
                );
                assert!(s.is_null(), "fmi2FreeFMUstate sets *FMUstate to NULL");
            }
            unsafe { fmi::fmi2FreeInstance(slot.c) };
            slot.c = std::ptr::null_mut();
        }
    }

    /// A slot with a live instance, if any (chosen by the entropy).
    fn live(&mut self, e: &mut Entropy) -> Option<usize> {
        let live: Vec<usize> = (0..self.slots.len())
            .filter(|&i| !self.slots[i].c.is_null())
            .collect();
        if live.is_empty() {
            None
        } else {
            Some(live[e.below(live.len())])
        }
    }

    fn instantiate(&mut self, e: &mut Entropy) {
        let name_bytes: &[u8] = e.pick(&[
            b"fuzz\0".as_slice(),
            b"fuzz\0",
            b"fuzz\0",
            b"with %s %n %% percent\0",
            b"\0",
            b"\xff\xfe\0",
        ]);
        let null_name = e.chance(8);
        let fmu_type = e.pick(&[1, 1, 1, 1, 1, 1, 0, 2, -1]);
        let guid: Option<&CStr> = match e.below(12) {
            0 => None,
            1 => Some(c"{00000000-0000-0000-0000-000000000000}"),
            2 => Some(c"{8f3c2a61-5d0e-4b7a-9c1e-2b6f0d4a7e5}"),
            _ => Some(GUID_OK),
        };
        let resource: Option<&[u8]> = e.pick(&[
            None,
            Some(b"file:///tmp/x\0".as_slice()),
            Some(b"file:/tmp/x\0"),
            Some(b"file:///tmp/a%20b\0"),
            Some(b"file://localhost/tmp/\0"),
            Some(b"http://example.org/\0"),
            Some(b"file:///%zz\0"),
            Some(b"\xff\0"),
            Some(b"\0"),
        ]);
        let callbacks_kind = e.pick(&[0, 0, 0, 0, 0, 1, 2]);
        let logging_on = e.pick(&[0, 0, 1, 7]);
        let log = Box::<Log>::default();
        let callbacks = match callbacks_kind {
            0 | 2 => callbacks::recording(&log),
            _ => callbacks::without_logger(),
        };
        let name = CStr::from_bytes_with_nul(name_bytes).expect("NUL-terminated");
        let functions = if callbacks_kind == 2 {
            std::ptr::null()
        } else {
            &*callbacks
        };
        let c = unsafe {
            fmi::fmi2Instantiate(
                if null_name {
                    std::ptr::null()
                } else {
                    name.as_ptr()
                },
                fmu_type,
                guid.map_or(std::ptr::null(), |g| g.as_ptr()),
                resource.map_or(std::ptr::null(), |r| r.as_ptr() as *const c_char),
                functions,
                0,
                logging_on,
            )
        };
        // A name that is not UTF-8 is taken lossily.
        let name_valid = !null_name && !name.is_empty();
        let valid = name_valid && fmu_type == 1 && guid == Some(GUID_OK) && callbacks_kind != 2;
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi2Instantiate(name {name:?} null {null_name}, type {fmu_type}, guid {guid:?}, \
             callbacks {callbacks_kind}) returned {c:?}"
        );
        self.mix(valid as u64);
        self.stats.calls += 1;
        if !valid {
            // A refusal with a logger is explained (when the callbacks struct was given).
            if callbacks_kind == 0 {
                let messages = log.0.lock().unwrap();
                assert!(
                    messages.iter().any(|m| m.status == ERROR),
                    "refused fmi2Instantiate without a message: {messages:?}"
                );
            }
            return;
        }
        self.stats.instances += 1;
        let slot = Slot {
            c,
            log,
            callbacks,
            name: name.to_string_lossy().into_owned(),
            has_logger: callbacks_kind == 0,
            states: Vec::new(),
            crafted_states: Default::default(),
            seen: 0,
        };
        // Keep at most three instances.
        match self.slots.iter().position(|s| s.c.is_null()) {
            Some(i) => self.slots[i] = slot,
            None if self.slots.len() < 3 => self.slots.push(slot),
            None => {
                let i = e.below(3);
                self.free_slot(i);
                self.slots[i] = slot;
            }
        }
    }

    /// The checks on a call's status and on the messages it produced.
    fn check(&mut self, i: usize, name: &'static str, status: c_int, started: Instant) {
        let elapsed = started.elapsed();
        if elapsed > self.stats.slowest_call {
            self.stats.slowest_call = elapsed;
            self.stats.slowest_call_name = name;
        }
        if tracing() {
            eprintln!("[{i}] {name} -> {status}");
        }
        self.stats.calls += 1;
        self.stats.ok_calls += (status == OK) as u64;
        self.mix(status as u64);
        assert!(
            (OK..=FATAL).contains(&status),
            "{name}: {status} is not an fmi2Status"
        );
        let slot = &mut self.slots[i];
        let messages = slot.log.0.lock().unwrap();
        let new = &messages[slot.seen..];
        assert!(
            status != FATAL,
            "{name} returned fmi2Fatal; messages: {new:#?}; context: {}",
            self.context
        );
        if status != OK && slot.has_logger {
            assert!(
                new.iter().any(|m| m.status >= WARNING),
                "{name} returned {status} without a message"
            );
        }
        for m in new {
            assert!(
                m.literal_format,
                "{name}: message not sent as \"%s\": {m:?}"
            );
            assert_eq!(m.instance, slot.name, "{name}: instance name in {m:?}");
            assert!(
                md::LOG_CATEGORIES.iter().any(|(c, _)| *c == m.category),
                "{name}: undeclared category in {m:?}"
            );
            assert!(!m.text.is_empty(), "{name}: empty message");
            if m.status >= WARNING {
                assert!(m.text.starts_with("fmi2"), "{name}: {m:?}");
            }
        }
        slot.seen = messages.len();
        // Bound the memory of long runs.
        drop(messages);
        let mut messages = slot.log.0.lock().unwrap();
        if messages.len() > 4096 {
            messages.clear();
            slot.seen = 0;
        }
    }

    /// One call, chosen by the entropy.
    pub fn one_call(&mut self, e: &mut Entropy) {
        let op = e.below(40);
        if op < 2 || self.slots.iter().all(|s| s.c.is_null()) {
            if op == 1 && !self.slots.is_empty() {
                let i = e.below(self.slots.len());
                self.free_slot(i);
                self.stats.calls += 1;
            } else {
                self.instantiate(e);
            }
            return;
        }
        let Some(i) = self.live(e) else { return };
        let c = self.slots[i].c;
        let t0 = Instant::now();
        unsafe {
            match op {
                2 => {
                    let names: [&CStr; 6] = [
                        c"logEvents",
                        c"logStatusWarning",
                        c"logStatusError",
                        c"logAll",
                        c"nonsense",
                        c"",
                    ];
                    let n = e.below(4);
                    let list: Vec<*const c_char> =
                        (0..n).map(|_| e.pick(&names).as_ptr()).collect();
                    let ptr = if e.chance(16) {
                        std::ptr::null()
                    } else {
                        list.as_ptr()
                    };
                    let status = fmi::fmi2SetDebugLogging(c, e.pick(&[0, 1]), n, ptr);
                    self.check(i, "fmi2SetDebugLogging", status, t0);
                }
                3 => {
                    let start = e.pick(&[0.0, 0.0, 0.0, 1.5, -3.0, 1e9, f64::NAN]);
                    let stop = e.pick(&[2.0, 0.5, 10.0, 1e-3, start, f64::NAN, -1.0]);
                    let defined = e.pick(&[0, 0, 1]);
                    let status = fmi::fmi2SetupExperiment(c, 0, 0.0, start, defined, stop);
                    self.check(i, "fmi2SetupExperiment", status, t0);
                }
                4 | 5 => {
                    let status = fmi::fmi2EnterInitializationMode(c);
                    self.check(i, "fmi2EnterInitializationMode", status, t0);
                }
                6 | 7 => {
                    let status = fmi::fmi2ExitInitializationMode(c);
                    self.check(i, "fmi2ExitInitializationMode", status, t0);
                }
                8 => {
                    let status = fmi::fmi2Terminate(c);
                    self.check(i, "fmi2Terminate", status, t0);
                }
                9 => {
                    let status = fmi::fmi2Reset(c);
                    self.check(i, "fmi2Reset", status, t0);
                }
                10..=12 => self.set_real(e, i),
                13 | 14 => self.get_real(e, i),
                15 => {
                    let vrs = [e.pick(&[vr::STICK_SLIP_TRANSITIONS, vr::STICKING, 1, 999])];
                    let mut v = [-7];
                    let status = fmi::fmi2GetInteger(c, vrs.as_ptr(), 1, v.as_mut_ptr());
                    if status == OK {
                        assert!(v[0] >= 0, "stickSlipTransitions = {}", v[0]);
                        self.mix(v[0] as u64);
                    }
                    self.check(i, "fmi2GetInteger", status, t0);
                }
                16 => {
                    let vrs = [e.pick(&[vr::STICKING, vr::STICK_SLIP_TRANSITIONS, 1, 999])];
                    let mut v = [-7];
                    let status = fmi::fmi2GetBoolean(c, vrs.as_ptr(), 1, v.as_mut_ptr());
                    if status == OK {
                        assert!(v[0] == 0 || v[0] == 1, "sticking = {}", v[0]);
                        self.mix(v[0] as u64);
                    }
                    self.check(i, "fmi2GetBoolean", status, t0);
                }
                17 => {
                    let vrs = [any_vr(e)];
                    let n = e.below(2);
                    let mut s: [*const c_char; 1] = [std::ptr::null()];
                    let status = fmi::fmi2GetString(c, vrs.as_ptr(), n, s.as_mut_ptr());
                    self.check(i, "fmi2GetString", status, t0);
                }
                18 => {
                    let vrs = [any_vr(e)];
                    let n = e.below(2);
                    let (status, name) = match e.below(3) {
                        0 => (
                            fmi::fmi2SetInteger(c, vrs.as_ptr(), n, [3].as_ptr()),
                            "fmi2SetInteger",
                        ),
                        1 => (
                            fmi::fmi2SetBoolean(c, vrs.as_ptr(), n, [1].as_ptr()),
                            "fmi2SetBoolean",
                        ),
                        _ => (
                            fmi::fmi2SetString(c, vrs.as_ptr(), n, [c"x".as_ptr()].as_ptr()),
                            "fmi2SetString",
                        ),
                    };
                    self.check(i, name, status, t0);
                }
                19..=25 => self.do_step(e, i),
                26 => {
                    let status = fmi::fmi2CancelStep(c);
                    self.check(i, "fmi2CancelStep", status, t0);
                }
                27 => self.status_query(e, i),
                28 | 29 => self.get_state(e, i),
                30 => self.set_state(e, i),
                31 => self.free_state(e, i),
                32 | 33 => self.serialize(e, i),
                34 | 35 => self.deserialize(e, i),
                36 => self.set_input_derivatives(e, i),
                37 => self.get_output_derivatives(e, i),
                38 => {
                    let (u, k) = ([vr::SLIP_VELOCITY], [vr::BRAKE_NORMAL_FORCE]);
                    let (dk, mut du) = ([1.0], [0.0]);
                    let status = fmi::fmi2GetDirectionalDerivative(
                        c,
                        u.as_ptr(),
                        1,
                        k.as_ptr(),
                        1,
                        dk.as_ptr(),
                        du.as_mut_ptr(),
                    );
                    self.check(i, "fmi2GetDirectionalDerivative", status, t0);
                }
                _ => {
                    // Foreign pointer: a readable block that is not an instance, as large as
                    // one (the component is repr(Rust): its magic number can sit anywhere in
                    // it, and the check reads it there).
                    let foreign = foreign_block();
                    let status = fmi::fmi2DoStep(foreign.as_ptr() as Fmi2Component, 0.0, 1e-4, 1);
                    assert_eq!(status, ERROR, "foreign component");
                    let status =
                        fmi::fmi2GetReal(std::ptr::null_mut(), [1].as_ptr(), 1, [0.0].as_mut_ptr());
                    assert_eq!(status, ERROR, "NULL component");
                    self.stats.calls += 2;
                }
            }
        }
    }

    fn set_real(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let n = e.pick(&[1, 1, 1, 2, 3, 0]);
        let mut vrs = Vec::with_capacity(n);
        let mut values = Vec::with_capacity(n);
        for _ in 0..n {
            let v = any_vr(e);
            vrs.push(v);
            values.push(value_for(e, v));
        }
        // Before: what a refused call must leave unchanged.
        let readable = {
            let mut probe = [0.0];
            unsafe { fmi::fmi2GetReal(c, [vr::JD].as_ptr(), 1, probe.as_mut_ptr()) == OK }
        };
        let before = if readable {
            self.read(
                c,
                &INPUTS
                    .iter()
                    .chain(&PARAMETERS)
                    .copied()
                    .collect::<Vec<_>>(),
            )
        } else {
            None
        };
        self.drain_unchecked(i);
        let t0 = Instant::now();
        let (pv, pval) = match e.below(16) {
            0 => (std::ptr::null(), values.as_ptr()),
            1 => (vrs.as_ptr(), std::ptr::null()),
            _ => (vrs.as_ptr(), values.as_ptr()),
        };
        let status = unsafe { fmi::fmi2SetReal(c, pv, n, pval) };
        if tracing() {
            eprintln!("[{i}] fmi2SetReal({vrs:?}, {values:?}) -> {status}");
        }
        self.check(i, "fmi2SetReal", status, t0);
        if status >= ERROR
            && let Some(before) = before
        {
            let after = self
                .read(
                    c,
                    &INPUTS
                        .iter()
                        .chain(&PARAMETERS)
                        .copied()
                        .collect::<Vec<_>>(),
                )
                .expect("still readable");
            assert!(
                before
                    .iter()
                    .zip(&after)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "refused fmi2SetReal({vrs:?}, {values:?}) changed values: {before:?} -> {after:?}"
            );
        }
        self.drain_unchecked(i);
    }

    /// Reads Reals; `None` when refused.
    fn read(&mut self, c: Fmi2Component, vrs: &[u32]) -> Option<Vec<f64>> {
        let mut values = vec![0.0; vrs.len()];
        let status = unsafe { fmi::fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status == OK).then_some(values)
    }

    /// Marks messages of the driver's own probing calls as seen.
    fn drain_unchecked(&mut self, i: usize) {
        let slot = &mut self.slots[i];
        slot.seen = slot.log.0.lock().unwrap().len();
    }

    fn get_real(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let vrs: Vec<u32> = match e.below(4) {
            0 => REAL_OUTPUTS.to_vec(),
            1 => INPUTS.iter().chain(&PARAMETERS).copied().collect(),
            2 => vec![],
            _ => (0..e.pick(&[1, 2, 5])).map(|_| any_vr(e)).collect(),
        };
        let mut values = vec![f64::NAN; vrs.len()];
        let null_values = e.chance(12);
        let t0 = Instant::now();
        let status = unsafe {
            fmi::fmi2GetReal(
                c,
                vrs.as_ptr(),
                vrs.len(),
                if null_values {
                    std::ptr::null_mut()
                } else {
                    values.as_mut_ptr()
                },
            )
        };
        if status == OK {
            for (vr, v) in vrs.iter().zip(&values) {
                if !v.is_finite() {
                    let known: Vec<u32> = INPUTS.iter().chain(&PARAMETERS).copied().collect();
                    panic!(
                        "fmi2GetReal: vr {vr} = {v}; inputs and parameters {known:?} = {:?}; \
                         last step: {}",
                        self.read(c, &known),
                        self.context
                    );
                }
                self.mix(v.to_bits());
            }
        }
        self.check(i, "fmi2GetReal", status, t0);
    }

    fn do_step(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        // The FMU's time, as fmi2LastSuccessfulTime reports it (refused outside stepping).
        let mut now = 0.0;
        let known = unsafe { fmi::fmi2GetRealStatus(c, 2, &mut now) } == OK;
        self.drain_unchecked(i);
        let h = step_size(e);
        let t = match e.below(16) {
            _ if !known => 0.0,
            0 => now + 1e-3,
            1 => now - 1e-3,
            2 => f64::NAN,
            _ => now,
        };
        let repeat = if h == 1e-4 { 1 + e.below(50) } else { 1 };
        let known: Vec<u32> = INPUTS.iter().chain(&PARAMETERS).copied().collect();
        let values = self.read(c, &known);
        self.context =
            format!("stepping from {t} by {h}; inputs and parameters {known:?} = {values:?}");
        self.drain_unchecked(i);
        // A step costs one internal piece per 0.5 rad of the fastest mode; the solver refuses
        // steps of more than MAX_PIECES_PER_STEP pieces (~1 s in release, far more in debug).
        // Steps that it would accept but that would take long are skipped, for speed; those it
        // refuses are made (the refusal is cheap and part of what is tested).
        if values
            .as_ref()
            .is_some_and(|v| pieces::too_long(&v[3..], h, repeat))
        {
            self.stats.steps_skipped += 1;
            return;
        }
        for k in 0..repeat {
            let t0 = Instant::now();
            let t = t + k as f64 * h;
            let status = unsafe { fmi::fmi2DoStep(c, t, h, e.pick(&[1, 0])) };
            self.check(i, "fmi2DoStep", status, t0);
            if status == OK {
                self.stats.steps_ok += 1;
                let outputs = self.read(c, &REAL_OUTPUTS).expect("outputs after a step");
                if outputs.iter().any(|v| !v.is_finite()) {
                    let known: Vec<u32> = INPUTS.iter().chain(&PARAMETERS).copied().collect();
                    let values = self.read(c, &known);
                    panic!(
                        "after fmi2DoStep({t}, {h}): outputs {:?} = {outputs:?}; \
                         inputs and parameters {known:?} = {values:?}",
                        REAL_OUTPUTS
                    );
                }
                for v in &outputs {
                    self.mix(v.to_bits());
                }
            } else {
                self.stats.steps_refused += 1;
                break;
            }
        }
    }

    fn status_query(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let kind = e.pick(&[0, 1, 2, 3, 4, -1, 99]);
        let null = e.chance(24);
        let t0 = Instant::now();
        let (status, name) = unsafe {
            match e.below(5) {
                0 => {
                    let mut v = 0;
                    let p = if null { std::ptr::null_mut() } else { &mut v };
                    (fmi::fmi2GetStatus(c, kind, p), "fmi2GetStatus")
                }
                1 => {
                    let mut v = 0.0;
                    let p = if null { std::ptr::null_mut() } else { &mut v };
                    let s = fmi::fmi2GetRealStatus(c, kind, p);
                    if s == OK {
                        assert!(v.is_finite(), "fmi2LastSuccessfulTime = {v}");
                    }
                    (s, "fmi2GetRealStatus")
                }
                2 => {
                    let mut v = 0;
                    let p = if null { std::ptr::null_mut() } else { &mut v };
                    (
                        fmi::fmi2GetIntegerStatus(c, kind, p),
                        "fmi2GetIntegerStatus",
                    )
                }
                3 => {
                    let mut v = 0;
                    let p = if null { std::ptr::null_mut() } else { &mut v };
                    (
                        fmi::fmi2GetBooleanStatus(c, kind, p),
                        "fmi2GetBooleanStatus",
                    )
                }
                _ => {
                    let mut v: *const c_char = std::ptr::null();
                    let p = if null { std::ptr::null_mut() } else { &mut v };
                    (fmi::fmi2GetStringStatus(c, kind, p), "fmi2GetStringStatus")
                }
            }
        };
        self.check(i, name, status, t0);
    }

    fn get_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let t0 = Instant::now();
        if e.chance(12) {
            let status = unsafe { fmi::fmi2GetFMUstate(c, std::ptr::null_mut()) };
            self.check(i, "fmi2GetFMUstate", status, t0);
            assert_ne!(status, OK, "fmi2GetFMUstate(NULL slot)");
            return;
        }
        let states = &self.slots[i].states;
        let reuse = !states.is_empty() && e.chance(96);
        let mut s = if reuse {
            states[e.below(states.len())]
        } else {
            std::ptr::null_mut()
        };
        let before = s;
        let status = unsafe { fmi::fmi2GetFMUstate(c, &mut s) };
        self.check(i, "fmi2GetFMUstate", status, t0);
        if status == OK {
            self.slots[i].crafted_states.remove(&(s as usize));
        }
        if reuse {
            assert_eq!(s, before, "fmi2GetFMUstate must reuse the state passed in");
        } else if status == OK {
            assert!(!s.is_null());
            if self.slots[i].states.len() >= 4 {
                let mut old = self.slots[i].states.remove(0);
                self.slots[i].crafted_states.remove(&(old as usize));
                let status = unsafe { fmi::fmi2FreeFMUstate(c, &mut old) };
                assert_eq!(status, OK);
                assert!(old.is_null(), "fmi2FreeFMUstate sets *FMUstate to NULL");
            }
            self.slots[i].states.push(s);
        } else {
            assert!(s.is_null(), "refused fmi2GetFMUstate wrote a state");
        }
    }

    fn set_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let states = &self.slots[i].states;
        let foreign = foreign_block();
        let s = match e.below(8) {
            0 => std::ptr::null_mut(),
            1 => foreign.as_ptr() as *mut c_void,
            _ if states.is_empty() => std::ptr::null_mut(),
            _ => states[e.below(states.len())],
        };
        let t0 = Instant::now();
        let crafted = self.slots[i].crafted_states.contains(&(s as usize));
        let status = unsafe { fmi::fmi2SetFMUstate(c, s) };
        self.check(i, "fmi2SetFMUstate", status, t0);
        if status == OK {
            self.stats.crafted_restores += crafted as u64;
        }
    }

    fn free_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let t0 = Instant::now();
        match e.below(4) {
            0 => {
                let status = unsafe { fmi::fmi2FreeFMUstate(c, std::ptr::null_mut()) };
                self.check(i, "fmi2FreeFMUstate", status, t0);
            }
            1 => {
                let mut s = std::ptr::null_mut();
                let status = unsafe { fmi::fmi2FreeFMUstate(c, &mut s) };
                self.check(i, "fmi2FreeFMUstate", status, t0);
            }
            _ => {
                let states = &mut self.slots[i].states;
                if states.is_empty() {
                    return;
                }
                let k = e.below(states.len());
                let mut s = states[k];
                let s_before = s;
                let status = unsafe { fmi::fmi2FreeFMUstate(c, &mut s) };
                if status == OK {
                    assert!(s.is_null(), "fmi2FreeFMUstate sets *FMUstate to NULL");
                    self.slots[i].states.remove(k);
                    self.slots[i].crafted_states.remove(&(s_before as usize));
                }
                self.check(i, "fmi2FreeFMUstate", status, t0);
            }
        }
    }

    fn serialize(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let states = &self.slots[i].states;
        if states.is_empty() {
            let mut size = 0;
            let t0 = Instant::now();
            let status =
                unsafe { fmi::fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), &mut size) };
            self.check(i, "fmi2SerializedFMUstateSize", status, t0);
            return;
        }
        let s = states[e.below(states.len())];
        let crafted = self.slots[i].crafted_states.contains(&(s as usize));
        let mut size = 0usize;
        let t0 = Instant::now();
        let null_size = e.chance(12);
        let status = unsafe {
            fmi::fmi2SerializedFMUstateSize(
                c,
                s,
                if null_size {
                    std::ptr::null_mut()
                } else {
                    &mut size
                },
            )
        };
        self.check(i, "fmi2SerializedFMUstateSize", status, t0);
        if status != OK {
            return;
        }
        let (len, null_buffer) = match e.below(10) {
            0 => (size.saturating_sub(1), false),
            1 => (size, true),
            2 => (size + 16, false),
            _ => (size, false),
        };
        let mut buffer = vec![0xA5u8; len];
        let t0 = Instant::now();
        let status = unsafe {
            fmi::fmi2SerializeFMUstate(
                c,
                s,
                if null_buffer {
                    std::ptr::null_mut()
                } else {
                    buffer.as_mut_ptr() as *mut c_char
                },
                len,
            )
        };
        self.check(i, "fmi2SerializeFMUstate", status, t0);
        if status != OK {
            return;
        }
        assert!(len >= size, "fmi2SerializeFMUstate accepted a short buffer");
        assert!(
            buffer[size..].iter().all(|&b| b == 0xA5),
            "fmi2SerializeFMUstate wrote past the state's size"
        );
        buffer.truncate(size);
        // Round trip: the bytes read back serialize to the same bytes.
        let mut copy = std::ptr::null_mut();
        let t0 = Instant::now();
        let status = unsafe {
            fmi::fmi2DeSerializeFMUstate(c, buffer.as_ptr() as *const c_char, size, &mut copy)
        };
        self.check(i, "fmi2DeSerializeFMUstate", status, t0);
        assert_eq!(
            status,
            OK,
            "a state this FMU serialized is refused: {:?}; state {:?}",
            self.slots[i].log.0.lock().unwrap().last(),
            decode(&buffer)
        );
        let mut again = vec![0u8; size];
        let mut size2 = 0;
        unsafe {
            assert_eq!(fmi::fmi2SerializedFMUstateSize(c, copy, &mut size2), OK);
            assert_eq!(size2, size);
            assert_eq!(
                fmi::fmi2SerializeFMUstate(c, copy, again.as_mut_ptr() as *mut c_char, size),
                OK
            );
            assert_eq!(fmi::fmi2FreeFMUstate(c, &mut copy), OK);
        }
        assert_eq!(again, buffer, "serialize(deserialize(bytes)) != bytes");
        self.drain_unchecked(i);
        if self.blobs.len() >= 8 {
            self.blobs.remove(0);
        }
        self.blobs.push((buffer, crafted));
    }

    fn deserialize(&mut self, e: &mut Entropy, i: usize) {
        let (mut bytes, mut crc_fixed): (Vec<u8>, bool) = if self.blobs.is_empty() || e.chance(24) {
            let n = e.below(256);
            ((0..n).map(|_| e.byte().unwrap_or(0)).collect(), false)
        } else {
            self.blobs[e.below(self.blobs.len())].clone()
        };
        let legit = !crc_fixed && self.blobs.iter().any(|(b, _)| *b == bytes);
        let (fixed, damaged) = mutate_state(e, &mut bytes);
        crc_fixed |= fixed;
        self.deserialize_bytes(e, i, bytes, crc_fixed, legit && damaged);
    }

    /// Deserializes `bytes` (into a new or a reused state), checks the outcome, and sometimes
    /// restores the state and steps from it. `crafted`: the bytes passed a recomputed
    /// checksum; `damaged`: they are a state of this FMU truncated, extended or with a bit
    /// flipped, which must be refused.
    pub fn deserialize_bytes(
        &mut self,
        e: &mut Entropy,
        i: usize,
        bytes: Vec<u8>,
        crc_fixed: bool,
        damaged: bool,
    ) {
        let c = self.slots[i].c;
        let reuse = !self.slots[i].states.is_empty() && e.chance(64);
        let mut s = if reuse {
            let states = &self.slots[i].states;
            states[e.below(states.len())]
        } else {
            std::ptr::null_mut()
        };
        let before = s;
        let null_bytes = e.chance(8);
        let t0 = Instant::now();
        let status = unsafe {
            fmi::fmi2DeSerializeFMUstate(
                c,
                if null_bytes {
                    std::ptr::null()
                } else {
                    bytes.as_ptr() as *const c_char
                },
                bytes.len(),
                &mut s,
            )
        };
        self.check(i, "fmi2DeSerializeFMUstate", status, t0);
        if damaged {
            assert_ne!(status, OK, "damaged state bytes accepted");
        }
        if status != OK {
            self.stats.deserialized_refused += 1;
            assert_eq!(
                s, before,
                "refused fmi2DeSerializeFMUstate changed *FMUstate"
            );
            return;
        }
        self.stats.deserialized_ok += 1;
        if tracing() {
            eprintln!(
                "[{i}] deserialized (crafted {crc_fixed}): {:?}",
                decode(&bytes)
            );
        }
        if crc_fixed {
            self.slots[i].crafted_states.insert(s as usize);
        } else {
            self.slots[i].crafted_states.remove(&(s as usize));
        }
        if reuse {
            assert_eq!(
                s, before,
                "fmi2DeSerializeFMUstate must reuse the state passed in"
            );
        } else {
            self.slots[i].states.push(s);
        }
        // Use it at once: restore, then step and read.
        if e.chance(192) {
            let t0 = Instant::now();
            let status = unsafe { fmi::fmi2SetFMUstate(c, s) };
            self.check(i, "fmi2SetFMUstate", status, t0);
            if status == OK {
                self.stats.crafted_restores += crc_fixed as u64;
                self.do_step(e, i);
                self.get_real(e, i);
            }
        }
    }

    fn set_input_derivatives(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let v = if e.chance(200) {
            e.pick(&INPUTS)
        } else {
            any_vr(e)
        };
        let order = e.pick(&[1, 1, 1, 1, 0, 2, -1]);
        let value = match e.below(8) {
            0 => f64::NAN,
            1 => e.pick(&[1e12, -1e12, f64::MAX, f64::INFINITY]),
            2 => 0.0,
            _ => -75.0 * (e.below(200) as f64 / 100.0),
        };
        let n = e.pick(&[1, 1, 1, 0]);
        let order_ptr = if e.chance(12) {
            std::ptr::null()
        } else {
            &order as *const c_int
        };
        let t0 = Instant::now();
        let status = unsafe { fmi::fmi2SetRealInputDerivatives(c, &v, n, order_ptr, &value) };
        self.check(i, "fmi2SetRealInputDerivatives", status, t0);
    }

    fn get_output_derivatives(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let v = if e.chance(200) {
            e.pick(&REAL_OUTPUTS)
        } else {
            any_vr(e)
        };
        let order = e.pick(&[1, 1, 1, 2, 0]);
        let mut value = f64::NAN;
        let t0 = Instant::now();
        let status = unsafe { fmi::fmi2GetRealOutputDerivatives(c, &v, 1, &order, &mut value) };
        if status == OK {
            let known: Vec<u32> = INPUTS.iter().chain(&PARAMETERS).copied().collect();
            assert!(
                value.is_finite(),
                "fmi2GetRealOutputDerivatives: d/dt vr {v} = {value}; inputs and parameters \
                 {known:?} = {:?}; last step: {}",
                self.read(c, &known),
                self.context
            );
            self.mix(value.to_bits());
        }
        self.check(i, "fmi2GetRealOutputDerivatives", status, t0);
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            self.free_all();
        }
    }
}

/// Whether to print the calls that change values (`BRAKEGROAN_ABI_RANDOM_TRACE=1`).
pub fn tracing() -> bool {
    static TRACE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("BRAKEGROAN_ABI_RANDOM_TRACE").is_some())
}

/// Zeroed memory as large as an instance (and an FMU state), for "foreign pointer" calls.
pub fn foreign_block() -> Vec<u64> {
    vec![0u64; std::mem::size_of::<brakegroan::instance::Instance>() / 8 + 64]
}

/// One seeded sequence of `calls` calls; returns its trace and statistics.
pub fn run_seed(seed: u64, calls: u64) -> (u64, Stats) {
    let mut driver = Driver::new();
    let mut entropy = Entropy::Seeded(seed);
    driver.run(&mut entropy, calls);
    (driver.trace, driver.stats)
}

impl Driver {
    /// A valid instance in slot 0 with a recording logger, initialized with the AT
    /// parameters and stepped `steps` times by 1e-4 s under a brake force 1% below the slip line
    /// (stick-slip groan from the start).
    pub fn instantiate_valid(&mut self, steps: usize) -> usize {
        let log = Box::<Log>::default();
        let callbacks = callbacks::recording(&log);
        let c = unsafe {
            fmi::fmi2Instantiate(
                c"state".as_ptr(),
                1,
                GUID_OK.as_ptr(),
                c"file:///tmp/".as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        self.free_all();
        self.slots.push(Slot {
            c,
            log,
            callbacks,
            name: "state".into(),
            has_logger: true,
            states: Vec::new(),
            crafted_states: Default::default(),
            seen: 0,
        });
        let line = physics::slip_line(&md::start_parameters(), 76.8, 0.0);
        unsafe {
            assert_eq!(fmi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi::fmi2EnterInitializationMode(c), OK);
            assert_eq!(
                fmi::fmi2SetReal(c, INPUTS.as_ptr(), 3, [0.99 * line, 76.8, 0.0].as_ptr()),
                OK
            );
            assert_eq!(fmi::fmi2ExitInitializationMode(c), OK);
            for k in 0..steps {
                assert_eq!(fmi::fmi2DoStep(c, k as f64 * 1e-4, 1e-4, 1), OK);
            }
        }
        0
    }

    /// This instance's current state, serialized.
    pub fn serialized(&mut self, i: usize) -> Vec<u8> {
        let c = self.slots[i].c;
        let mut s = std::ptr::null_mut();
        let mut size = 0;
        unsafe {
            assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), OK);
            assert_eq!(fmi::fmi2SerializedFMUstateSize(c, s, &mut size), OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                fmi::fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr() as *mut c_char, size),
                OK
            );
            assert_eq!(fmi::fmi2FreeFMUstate(c, &mut s), OK);
            bytes
        }
    }
}

/// libFuzzer entry for FMU-state bytes: a state of a running instance, replaced by the fuzzer's
/// bytes, truncated, bit-flipped or overwritten in place (with the checksum recomputed), is
/// deserialized and, if accepted, restored and stepped from; then a few random calls follow.
pub fn run_state_bytes(data: &[u8]) {
    let mut e = Entropy::Bytes(data);
    let mut driver = Driver::new();
    let i = driver.instantiate_valid(20 * e.below(64));
    let valid = driver.serialized(i);
    driver.blobs.push((valid.clone(), false));
    let mode = e.below(5);
    let (bytes, crafted, damaged) = match mode {
        0 => {
            let rest: Vec<u8> = std::iter::from_fn(|| e.byte()).collect();
            (rest, false, false)
        }
        1 => {
            let cut = e.u32() as usize % valid.len();
            (valid[..cut].to_vec(), false, true)
        }
        2 => {
            let mut b = valid.clone();
            for _ in 0..1 + e.below(4) {
                let k = e.u32() as usize % b.len();
                b[k] ^= 1 << e.below(8);
            }
            let damaged = b != valid;
            (b, false, damaged)
        }
        _ => {
            let mut b = valid.clone();
            let at = 12 + e.u32() as usize % (b.len() - 16);
            let mut j = at;
            while j < b.len() - 4 {
                match e.byte() {
                    Some(x) => b[j] = x,
                    None => break,
                }
                j += 1;
                if mode == 3 && j - at >= 8 {
                    break;
                }
            }
            fix_crc(&mut b);
            (b, true, false)
        }
    };
    let seed = bytes
        .iter()
        .fold(0u64, |h, &b| h.wrapping_mul(31).wrapping_add(b as u64));
    let mut rest = Entropy::Seeded(seed);
    driver.deserialize_bytes(&mut rest, i, bytes, crafted, damaged);
    for _ in 0..32 {
        driver.one_call(&mut rest);
    }
    driver.free_all();
}

/// libFuzzer entry: one sequence from the bytes.
pub fn run_bytes(data: &[u8]) {
    let mut driver = Driver::new();
    let mut entropy = Entropy::Bytes(data);
    driver.run(&mut entropy, u64::MAX);
}

#[cfg(test)]
mod tests {
    use super::*;

    const CALLS_PER_SEED: u64 = 600;

    fn env(name: &str) -> Option<u64> {
        std::env::var(name).ok().and_then(|v| v.parse().ok())
    }

    #[test]
    fn seeded_random_call_sequences() {
        // CI: a fixed set of seeds; long runs: as many seeds as fit in the time given.
        let budget = env("BRAKEGROAN_ABI_RANDOM_SECONDS").map(Duration::from_secs);
        let first = env("BRAKEGROAN_ABI_RANDOM_SEED").unwrap_or(1);
        let fixed_seeds = 40;
        let started = Instant::now();
        let mut total = Stats::default();
        let mut seed = first;
        loop {
            let done = match budget {
                Some(b) => started.elapsed() >= b,
                None => seed >= first + fixed_seeds,
            };
            if done {
                break;
            }
            if std::env::var_os("BRAKEGROAN_ABI_RANDOM_VERBOSE").is_some() {
                eprintln!("seed {seed}");
            }
            let (_, s) = std::panic::catch_unwind(|| run_seed(seed, CALLS_PER_SEED))
                .unwrap_or_else(|_| {
                    panic!("seed {seed} failed (BRAKEGROAN_ABI_RANDOM_SEED={seed})")
                });
            total.calls += s.calls;
            total.ok_calls += s.ok_calls;
            total.steps_ok += s.steps_ok;
            total.steps_refused += s.steps_refused;
            total.steps_skipped += s.steps_skipped;
            total.deserialized_ok += s.deserialized_ok;
            total.deserialized_refused += s.deserialized_refused;
            total.crafted_restores += s.crafted_restores;
            total.instances += s.instances;
            if s.slowest_call > total.slowest_call {
                total.slowest_call = s.slowest_call;
                total.slowest_call_name = s.slowest_call_name;
            }
            seed += 1;
        }
        println!(
            "abi_random: seeds {first}..{seed} ({} sequences of <= {CALLS_PER_SEED} calls) in {:.1} s: \
             {} calls ({} OK), {} instances, {} steps OK, {} steps refused, {} skipped, \
             {} states deserialized, {} refused; {} restores of checksum-fixed mutated states; \
             slowest call {:?} ({})",
            seed - first,
            started.elapsed().as_secs_f64(),
            total.calls,
            total.ok_calls,
            total.instances,
            total.steps_ok,
            total.steps_refused,
            total.steps_skipped,
            total.deserialized_ok,
            total.deserialized_refused,
            total.crafted_restores,
            total.slowest_call,
            total.slowest_call_name,
        );
        assert!(total.steps_ok > 0 && total.deserialized_ok > 0);
    }

    #[test]
    fn equal_seeds_give_equal_traces() {
        for seed in [7, 1234] {
            assert_eq!(run_seed(seed, 400).0, run_seed(seed, 400).0, "seed {seed}");
        }
    }

    #[test]
    fn seeded_state_bytes() {
        // The state-bytes entry with seeded data: every mode, many offsets.
        for seed in 0..60u64 {
            let mut e = Entropy::Seeded(seed);
            let n = 16 + e.below(200);
            let data: Vec<u8> = (0..n).map(|_| e.byte().unwrap()).collect();
            run_state_bytes(&data);
        }
    }

    #[test]
    fn fuzzer_bytes_drive_the_same_checks() {
        // Short, empty and patterned inputs, as libFuzzer starts with.
        run_bytes(&[]);
        run_bytes(&[0]);
        run_bytes(&[0, 0, 0, 4, 6, 20, 20, 20]);
        let pattern: Vec<u8> = (0..4096u32).map(|i| (i * 37 % 251) as u8).collect();
        run_bytes(&pattern);
    }
}
