//! A model-generic random-call driver for both C ABIs of an FMU built on fmi-layer, driven by a
//! seeded generator in the tests and by libFuzzer's bytes in `fuzz/`.
//!
//! The driver knows the model only through [`Model::description`]: its value references with
//! their types and causalities, start values, default step and capability flags. It keeps up
//! to three instances of one ABI ([`Fmi2`] or [`Fmi3`]) and their FMU states, and calls every
//! export in random order with mostly sensible and often hostile arguments: NULL where an
//! importer can pass a pointer, a zeroed foreign block as instance or state, unknown and
//! wrong-typed value references, non-finite, huge, tiny and subnormal values, parameters
//! outside physics, bad step sizes and communication points, calls out of sequence, long
//! arrays (as long as their counts), and FMU-state bytes that are exact, truncated,
//! bit-flipped, extended, random, or overwritten in place with the CRC recomputed. It never
//! passes what the standard forbids outright (dangling pointers, arrays shorter than counts).
//!
//! Checks after every call (a failed check panics, which libFuzzer reports as a crash):
//! - the status is a valid status and never Fatal;
//! - instantiation returns an instance exactly when its arguments are valid, and a refusal
//!   with a logger is explained;
//! - a non-OK status on a live instance with a logger comes with a message that names the
//!   function called ("fmi2DoStep...", "fmi3DoStep..."); every warning or error names a
//!   function of the ABI's version; FMI 2.0 messages come as ("%s", text) with the instance's
//!   name; every message has a category the modelDescription declares;
//! - Reals read (values, output derivatives, times) are finite; Booleans are 0 or 1; outputs
//!   after an OK step are finite;
//! - a refused set changes no stored Real (all settable Reals read back bit for bit);
//! - an FMU-state function of a capability the modelDescription does not declare is refused;
//! - a state serialized, deserialized and serialized again gives the same bytes; a state the
//!   FMU serialized is accepted back; truncated, extended or bit-flipped bytes of a real state
//!   are refused; refused calls leave the `FMUstate` out-pointer alone;
//! - equal seeds give equal traces (a hash of every status and value read).
//!
//! Long runs: `BRAKEGROAN_ABI_RANDOM_SECONDS` (seconds per test), `BRAKEGROAN_ABI_RANDOM_SEED`
//! (first seed), `BRAKEGROAN_ABI_RANDOM_VERBOSE` (print each seed), see [`seeded`].

use crate::fmi2::{Fmi2Exports, Log, Message, callbacks, fix_crc};
use crate::fmi3::{Answer, Importer};
use fmi_layer::fmi3 as f3;
use fmi_layer::{Causality, Model, ModelDescription, VariableKind};
use fmi_sys::fmi2::Fmi2CallbackFunctions;
use std::collections::HashSet;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::marker::PhantomData;
use std::ptr::{null, null_mut};
use std::time::{Duration, Instant};

// FMI 3.0's status codes are FMI 2.0's numbers.
pub use crate::fmi2::{DISCARD, ERROR, FATAL, OK, WARNING};

// ------------------------------------------------------------------------------------------
// Entropy: fuzzer bytes, or an endless seeded generator.

pub enum Entropy<'a> {
    Bytes(&'a [u8]),
    Seeded(u64),
}

impl Entropy<'_> {
    /// The next byte; `None` when fuzzer bytes are used up.
    pub fn byte(&mut self) -> Option<u8> {
        match self {
            Entropy::Bytes(b) => {
                let (&first, rest) = b.split_first()?;
                *b = rest;
                Some(first)
            }
            Entropy::Seeded(s) => {
                // splitmix64
                *s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
                let mut z = *s;
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                Some((z ^ (z >> 31)) as u8)
            }
        }
    }

    /// A number in `0..n` (`n <= 256`), 0 once the bytes are used up.
    pub fn below(&mut self, n: usize) -> usize {
        self.byte().map_or(0, |b| b as usize % n.max(1))
    }

    pub fn chance(&mut self, per_256: u8) -> bool {
        self.byte().is_some_and(|b| b < per_256)
    }

    pub fn u32(&mut self) -> u32 {
        (0..4).fold(0u32, |acc, _| (acc << 8) | self.byte().unwrap_or(0) as u32)
    }

    pub fn u64(&mut self) -> u64 {
        ((self.u32() as u64) << 32) | self.u32() as u64
    }

    pub fn pick<T: Copy>(&mut self, options: &[T]) -> T {
        options[self.below(options.len())]
    }

    pub fn exhausted(&self) -> bool {
        matches!(self, Entropy::Bytes(b) if b.is_empty())
    }
}

// ------------------------------------------------------------------------------------------
// What the driver reads from the modelDescription.

/// The value references of a model, by what they are.
pub struct Variables {
    pub description: &'static ModelDescription,
    pub reals: Vec<u32>,
    pub inputs: Vec<u32>,
    pub parameters: Vec<u32>,
    pub outputs: Vec<u32>,
    /// Inputs and parameters, the values a refused set must leave alone.
    pub settable: Vec<u32>,
    pub integers: Vec<u32>,
    pub booleans: Vec<u32>,
    /// References that name nothing (0 is FMI 3.0's `time` when no variable has it).
    pub unknown: Vec<u32>,
}

impl Variables {
    pub fn of(description: &'static ModelDescription) -> Self {
        let vars = description.variables;
        let select = |f: &dyn Fn(&fmi_layer::VariableInfo) -> bool| -> Vec<u32> {
            vars.iter()
                .filter(|v| f(v))
                .map(|v| v.value_reference)
                .collect()
        };
        let real = |c: Causality| {
            move |v: &fmi_layer::VariableInfo| v.kind == VariableKind::Real && v.causality == c
        };
        let max = vars.iter().map(|v| v.value_reference).max().unwrap_or(0);
        let unknown = [0, 4, 99, max + 1, max + 17, 1 << 31, u32::MAX]
            .into_iter()
            .filter(|&vr| description.variable(vr).is_none())
            .collect();
        Variables {
            description,
            reals: select(&|v| v.kind == VariableKind::Real),
            inputs: select(&real(Causality::Input)),
            parameters: select(&real(Causality::Parameter)),
            outputs: select(&real(Causality::Output)),
            settable: description
                .settable_reals()
                .map(|v| v.value_reference)
                .collect(),
            integers: select(&|v| v.kind == VariableKind::Integer),
            booleans: select(&|v| v.kind == VariableKind::Boolean),
            unknown,
        }
    }

    /// The start value of `vr` if the XML gives one, else 1.
    pub fn nominal(&self, vr: u32) -> f64 {
        self.description
            .variable(vr)
            .and_then(|v| v.start.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v != 0.0)
            .unwrap_or(1.0)
    }

    /// Any value reference, mostly Real ones.
    pub fn any(&self, e: &mut Entropy) -> u32 {
        let pools = [
            &self.inputs,
            &self.inputs,
            &self.parameters,
            &self.outputs,
            &self.integers,
            &self.booleans,
            &self.unknown,
        ];
        let pool = pools[e.below(pools.len())];
        if pool.is_empty() || e.chance(16) {
            e.u32() % (self.reals.iter().max().copied().unwrap_or(8) + 8)
        } else {
            e.pick(pool)
        }
    }

    /// Mostly one of `pool`, sometimes any value reference.
    pub fn one_of(&self, e: &mut Entropy, pool: &[u32]) -> u32 {
        if !pool.is_empty() && e.chance(200) {
            e.pick(pool)
        } else {
            self.any(e)
        }
    }

    /// A value of the kind `vr` takes: near nominal, zero, negative, huge, tiny, subnormal,
    /// non-finite.
    pub fn value(&self, e: &mut Entropy, vr: u32) -> f64 {
        let nominal = self.nominal(vr);
        if self.parameters.contains(&vr) {
            return match e.below(12) {
                0..=5 => nominal * e.pick(&[0.1, 0.5, 0.9, 1.0, 1.0, 1.1, 2.0, 10.0]),
                6 => 0.0,
                7 => -nominal,
                8 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
                9 => -0.0,
                _ => nominal * 2f64.powi(e.below(9) as i32 - 4),
            };
        }
        match e.below(16) {
            0..=5 => nominal * (1.0 + (e.below(256) as f64 - 128.0) / 1024.0),
            6 => 0.0,
            7 => -nominal,
            8 => e.pick(&[1e12, -1e12, 1e9, -1e9, 1e15]),
            9 => e.pick(&[1e-300, -1e-300, 5e-324, f64::MIN_POSITIVE, -0.0]),
            10 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            11 => e.pick(&[f64::MAX, -f64::MAX, 1e300]),
            _ => nominal * 2f64.powi(e.below(41) as i32 - 20),
        }
    }

    /// A communication step: mostly the default step, sometimes a multiple or fraction, tiny,
    /// zero, negative or non-finite.
    pub fn step_size(&self, e: &mut Entropy) -> f64 {
        let h = self.description.default_experiment.step_size;
        let h = if h.is_finite() && h > 0.0 { h } else { 1e-3 };
        match e.below(16) {
            0..=8 => h,
            9 => h * e.pick(&[2.0, 5.0, 10.0]),
            10 => h * e.pick(&[0.5, 0.1, 0.01]),
            11 => e.pick(&[1e-12, 1e-9, 5e-324]),
            12 => e.pick(&[0.0, -h, -0.0]),
            13 => e.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            14 => h * 100.0,
            _ => h * 1.5,
        }
    }
}

// ------------------------------------------------------------------------------------------
// The two ABIs.

/// The functions every ABI has that the shared part of the driver calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    GetReal,
    SetReal,
    GetState,
    SetState,
    FreeState,
    StateSize,
    Serialize,
    Deserialize,
    DoStep,
}

/// One instantiation attempt.
pub struct Instantiation<Env> {
    pub c: *mut c_void,
    /// What the callbacks point at: lives as long as the instance.
    pub env: Env,
    /// The instance name messages must carry (FMI 2.0), or `None`.
    pub name: Option<String>,
    pub has_logger: bool,
    /// Whether the arguments were valid: an instance must be returned exactly then.
    pub valid: bool,
    /// Whether a refusal must be explained through the logger.
    pub explains: bool,
    pub what: String,
}

/// One C ABI of the FMU under test.
pub trait Abi: Sized + 'static {
    type Model: Model;
    type Env;
    /// "fmi2" or "fmi3".
    const PREFIX: &'static str;
    /// How many kinds of calls [`Abi::other`] makes (one in about two calls is one of them).
    const OTHER_CALLS: usize;

    fn log(env: &Self::Env) -> &Log;
    fn name(op: Op) -> &'static str;

    unsafe fn instantiate(e: &mut Entropy) -> Instantiation<Self::Env>;
    unsafe fn free(c: *mut c_void);
    unsafe fn get_real(c: *mut c_void, vr: *const u32, n: usize, values: *mut f64) -> c_int;
    unsafe fn set_real(c: *mut c_void, vr: *const u32, n: usize, values: *const f64) -> c_int;
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> c_int;
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int;
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, bytes: *mut u8, size: usize) -> c_int;
    unsafe fn deserialize(
        c: *mut c_void,
        bytes: *const u8,
        size: usize,
        s: *mut *mut c_void,
    ) -> c_int;
    /// The instance's time, `None` where it cannot be read.
    unsafe fn time(c: *mut c_void) -> Option<f64>;
    /// One step (with the ABI's own output arguments and their checks).
    unsafe fn do_step(d: &mut Driver<Self>, e: &mut Entropy, i: usize, t: f64, h: f64) -> c_int;
    /// One of the ABI's own calls, `k < OTHER_CALLS`.
    unsafe fn other(d: &mut Driver<Self>, e: &mut Entropy, i: usize, k: usize);
}

/// Zeroed memory larger than an instance, for "foreign pointer" calls (the magic number can
/// sit anywhere in the instance, and the check reads it there).
pub fn foreign_block<M: Model>() -> Vec<u64> {
    vec![0u64; std::mem::size_of::<fmi_layer::Instance<M>>() / 8 + 256]
}

// ------------------------------------------------------------------------------------------
// The driver.

pub struct Slot<Env> {
    pub c: *mut c_void,
    pub env: Env,
    pub name: Option<String>,
    pub has_logger: bool,
    pub states: Vec<*mut c_void>,
    /// States whose bytes were mutated with the checksum recomputed (by address).
    pub crafted: HashSet<usize>,
    /// Messages already checked.
    pub seen: usize,
}

/// What a run did.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub calls: u64,
    pub ok_calls: u64,
    pub instances: u64,
    pub steps_ok: u64,
    pub steps_refused: u64,
    pub early_returns: u64,
    pub steps_skipped: u64,
    /// OK steps whose Reals could not be read as they were not finite (the model's step did
    /// not check its end, the layer refused the read).
    pub nonfinite_after_step: u64,
    pub sets_refused: u64,
    pub states_ok: u64,
    pub deserialized_ok: u64,
    pub deserialized_refused: u64,
    pub crafted_restores: u64,
    pub slowest_call: Duration,
    pub slowest_call_name: &'static str,
}

impl Stats {
    pub fn add(&mut self, s: &Stats) {
        self.calls += s.calls;
        self.ok_calls += s.ok_calls;
        self.instances += s.instances;
        self.steps_ok += s.steps_ok;
        self.steps_refused += s.steps_refused;
        self.early_returns += s.early_returns;
        self.steps_skipped += s.steps_skipped;
        self.nonfinite_after_step += s.nonfinite_after_step;
        self.sets_refused += s.sets_refused;
        self.states_ok += s.states_ok;
        self.deserialized_ok += s.deserialized_ok;
        self.deserialized_refused += s.deserialized_refused;
        self.crafted_restores += s.crafted_restores;
        if s.slowest_call > self.slowest_call {
            self.slowest_call = s.slowest_call;
            self.slowest_call_name = s.slowest_call_name;
        }
    }
}

/// A model's estimate of its work: whether a run of steps (settable Reals in XML order, step
/// size, count) would take too long for a test run.
pub type TooLong = fn(&[f64], f64, usize) -> bool;

pub struct Driver<A: Abi> {
    pub v: Variables,
    pub slots: Vec<Slot<A::Env>>,
    /// Serialized states seen, for deserialization and mutation, and whether they are crafted.
    pub blobs: Vec<(Vec<u8>, bool)>,
    pub stats: Stats,
    /// FNV-1a over statuses and values read: equal for equal entropy (determinism check).
    pub trace: u64,
    /// Printed with a failed check: what the call was about.
    pub context: String,
    /// Whether a run of steps (settable Reals in XML order, step size, count) would take too
    /// long for this run: the model's own estimate of its work, for speed only (skipped runs
    /// are counted).
    pub too_long: Option<TooLong>,
    abi: PhantomData<A>,
}

impl<A: Abi> Default for Driver<A> {
    fn default() -> Self {
        Self::new()
    }
}

impl<A: Abi> Driver<A> {
    pub fn new() -> Self {
        Driver {
            v: Variables::of(A::Model::description()),
            slots: Vec::new(),
            blobs: Vec::new(),
            stats: Stats::default(),
            trace: 0xcbf2_9ce4_8422_2325,
            context: String::new(),
            too_long: None,
            abi: PhantomData,
        }
    }

    pub fn mix(&mut self, v: u64) {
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
        if slot.c.is_null() {
            return;
        }
        for mut s in slot.states.drain(..) {
            let status = unsafe { A::free_state(slot.c, &mut s) };
            assert_eq!(
                status,
                OK,
                "{} of a state of this instance",
                A::name(Op::FreeState)
            );
            assert!(
                s.is_null(),
                "{} sets *FMUstate to NULL",
                A::name(Op::FreeState)
            );
        }
        unsafe { A::free(slot.c) };
        slot.c = null_mut();
    }

    fn caps(&self) -> fmi_layer::Capabilities {
        self.v.description.capabilities
    }

    fn instantiate(&mut self, e: &mut Entropy) {
        let made = unsafe { A::instantiate(e) };
        self.stats.calls += 1;
        assert_eq!(
            !made.c.is_null(),
            made.valid,
            "{}Instantiate...({}) returned {:?}; messages {:?}",
            A::PREFIX,
            made.what,
            made.c,
            A::log(&made.env).0.lock().unwrap()
        );
        self.mix(made.valid as u64);
        if !made.valid {
            let messages = A::log(&made.env).0.lock().unwrap();
            if made.explains {
                assert!(
                    messages
                        .iter()
                        .any(|m| m.status == ERROR && m.text.starts_with(A::PREFIX)),
                    "refused instantiation ({}) without a message: {messages:?}",
                    made.what
                );
            }
            for m in messages.iter() {
                self.check_message(A::PREFIX, made.name.as_deref(), m);
            }
            return;
        }
        self.stats.instances += 1;
        let slot = Slot {
            c: made.c,
            env: made.env,
            name: made.name,
            has_logger: made.has_logger,
            states: Vec::new(),
            crafted: HashSet::new(),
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

    fn check_message(&self, name: &str, instance: Option<&str>, m: &Message) {
        assert!(
            m.literal_format,
            "{name}: message not sent as \"%s\": {m:?}"
        );
        if let Some(instance) = instance {
            assert_eq!(m.instance, instance, "{name}: instance name in {m:?}");
        }
        assert!(
            self.v
                .description
                .log_categories
                .iter()
                .any(|(c, _)| *c == m.category),
            "{name}: undeclared category in {m:?}"
        );
        assert!(!m.text.is_empty(), "{name}: empty message");
        if m.status >= WARNING {
            assert!(m.text.starts_with(A::PREFIX), "{name}: {m:?}");
        }
        assert!((OK..=FATAL).contains(&m.status), "{name}: status of {m:?}");
    }

    /// The checks on a call's status and on the messages it produced.
    pub fn check(&mut self, i: usize, name: &'static str, status: c_int, started: Instant) {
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
            "{name}: {status} is not a status"
        );
        let slot = &self.slots[i];
        let log = A::log(&slot.env);
        let mut messages = log.0.lock().unwrap();
        let new = &messages[slot.seen.min(messages.len())..];
        assert!(
            status != FATAL,
            "{name} returned Fatal; messages: {new:#?}; context: {}",
            self.context
        );
        if status != OK && slot.has_logger {
            assert!(
                new.iter()
                    .any(|m| m.status >= WARNING && m.text.starts_with(name)),
                "{name} returned {status} without a message naming it: {new:#?}"
            );
        }
        for m in new {
            self.check_message(name, slot.name.as_deref(), m);
        }
        // Bound the memory of long runs.
        let seen = if messages.len() > 4096 {
            messages.clear();
            0
        } else {
            messages.len()
        };
        drop(messages);
        self.slots[i].seen = seen;
    }

    /// Marks messages of the driver's own probing calls as seen.
    pub fn drain_unchecked(&mut self, i: usize) {
        let slot = &mut self.slots[i];
        slot.seen = A::log(&slot.env).0.lock().unwrap().len();
    }

    /// NULL and a foreign block as instance: refused, the block not written.
    pub fn refuses_foreign(&mut self, e: &mut Entropy) {
        let foreign = foreign_block::<A::Model>();
        let fc = foreign.as_ptr() as *mut c_void;
        let vr = [self.v.any(e)];
        let mut v = [0.0];
        let mut size = 0;
        for c in [null_mut(), fc] {
            unsafe {
                assert_eq!(A::get_real(c, vr.as_ptr(), 1, v.as_mut_ptr()), ERROR);
                assert_eq!(A::set_real(c, vr.as_ptr(), 1, v.as_ptr()), ERROR);
                assert_eq!(A::set_state(c, fc), ERROR);
                assert_eq!(A::state_size(c, fc, &mut size), ERROR);
            }
        }
        assert!(
            foreign.iter().all(|&w| w == 0),
            "the foreign block was written"
        );
        self.stats.calls += 8;
    }

    /// A live slot, if any (chosen by the entropy).
    fn live(&mut self, e: &mut Entropy) -> Option<usize> {
        let live: Vec<usize> = (0..self.slots.len())
            .filter(|&i| !self.slots[i].c.is_null())
            .collect();
        (!live.is_empty()).then(|| live[e.below(live.len())])
    }

    /// One call, chosen by the entropy.
    pub fn one_call(&mut self, e: &mut Entropy) {
        let op = e.below(64);
        if op < 3 || self.slots.iter().all(|s| s.c.is_null()) {
            if op == 1 && !self.slots.is_empty() {
                let i = e.below(self.slots.len());
                self.free_slot(i);
                self.stats.calls += 1;
            } else if op == 2 {
                unsafe { A::free(null_mut()) };
                self.stats.calls += 1;
            } else {
                self.instantiate(e);
            }
            return;
        }
        let Some(i) = self.live(e) else { return };
        match op - 3 {
            0..=5 => self.set_real(e, i),
            6..=9 => self.get_real(e, i),
            10..=19 => self.do_step(e, i),
            20 | 21 => self.get_state(e, i),
            22 => self.set_state(e, i),
            23 => self.free_state(e, i),
            24 | 25 => self.serialize(e, i),
            26 | 27 => self.deserialize(e, i),
            _ => {
                let k = e.below(A::OTHER_CALLS);
                unsafe { A::other(self, e, i, k) }
            }
        }
    }

    /// Reads Reals; `None` when refused.
    pub fn read(&mut self, i: usize, vrs: &[u32]) -> Option<Vec<f64>> {
        let c = self.slots[i].c;
        let mut values = vec![0.0; vrs.len()];
        let status = unsafe { A::get_real(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.drain_unchecked(i);
        (status == OK).then_some(values)
    }

    fn set_real(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let n = e.pick(&[1, 1, 1, 2, 3, 0]);
        let mut vrs = Vec::with_capacity(n);
        let mut values = Vec::with_capacity(n);
        for _ in 0..n {
            let vr = self.v.any(e);
            vrs.push(vr);
            values.push(self.v.value(e, vr));
        }
        let settable = self.v.settable.clone();
        let before = self.read(i, &settable);
        let (pv, pval) = match e.below(16) {
            0 => (null(), values.as_ptr()),
            1 => (vrs.as_ptr(), null()),
            _ => (vrs.as_ptr(), values.as_ptr()),
        };
        let t0 = Instant::now();
        let status = unsafe { A::set_real(c, pv, n, pval) };
        if tracing() {
            eprintln!("[{i}] set {vrs:?} = {values:?} -> {status}");
        }
        self.check(i, A::name(Op::SetReal), status, t0);
        if status >= ERROR {
            self.stats.sets_refused += 1;
            if let Some(before) = before {
                let after = self.read(i, &settable).expect("still readable");
                assert!(
                    before
                        .iter()
                        .zip(&after)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "refused {}({vrs:?}, {values:?}) changed values {settable:?}: \
                     {before:?} -> {after:?}",
                    A::name(Op::SetReal)
                );
            }
        }
    }

    /// Asserts that Reals read are finite and mixes them into the trace.
    fn finite(&mut self, what: &str, vrs: &[u32], values: &[f64]) {
        for (vr, v) in vrs.iter().zip(values) {
            assert!(
                v.is_finite(),
                "{what}: vr {vr} = {v}; context: {}",
                self.context
            );
            self.mix(v.to_bits());
        }
    }

    fn get_real(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let vrs: Vec<u32> = match e.below(6) {
            0 => self.v.outputs.clone(),
            1 => self.v.reals.clone(),
            2 => vec![],
            // A long array, as long as its count.
            3 if !self.v.reals.is_empty() => (0..e.pick(&[64, 1000, 4096]))
                .map(|k| self.v.reals[k % self.v.reals.len()])
                .collect(),
            _ => (0..e.pick(&[1, 2, 5])).map(|_| self.v.any(e)).collect(),
        };
        let mut values = vec![f64::NAN; vrs.len()];
        let null_values = e.chance(12);
        let t0 = Instant::now();
        let status = unsafe {
            A::get_real(
                c,
                vrs.as_ptr(),
                vrs.len(),
                if null_values {
                    null_mut()
                } else {
                    values.as_mut_ptr()
                },
            )
        };
        if status == OK && !null_values {
            self.finite(A::name(Op::GetReal), &vrs, &values);
        }
        self.check(i, A::name(Op::GetReal), status, t0);
    }

    pub fn do_step(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let now = unsafe { A::time(c) };
        self.drain_unchecked(i);
        let h = self.v.step_size(e);
        let t = match (now, e.below(16)) {
            (None, _) => 0.0,
            (Some(now), 0) => now + h.abs().max(1e-3),
            (Some(now), 1) => now - h.abs().max(1e-3),
            (Some(_), 2) => f64::NAN,
            (Some(now), _) => now,
        };
        let repeat = if h == self.v.description.default_experiment.step_size {
            1 + e.below(20)
        } else {
            1
        };
        let settable = self.v.settable.clone();
        let values = self.read(i, &settable);
        self.context = format!("stepping from {t} by {h}; {settable:?} = {values:?}");
        if tracing() {
            eprintln!("[{i}] {}", self.context);
        }
        if let (Some(too_long), Some(values)) = (self.too_long, &values)
            && too_long(values, h, repeat)
        {
            self.stats.steps_skipped += 1;
            return;
        }
        for k in 0..repeat {
            let t = t + k as f64 * h;
            let status = unsafe { A::do_step(self, e, i, t, h) };
            if status > WARNING {
                self.stats.steps_refused += 1;
                break;
            }
            self.stats.steps_ok += 1;
            let reals = self.v.reals.clone();
            // The layer never hands out a non-finite value: a model whose step ended there
            // (it may not check) has its read refused with the variable named.
            let c = self.slots[i].c;
            let mut values = vec![0.0; reals.len()];
            let status =
                unsafe { A::get_real(c, reals.as_ptr(), reals.len(), values.as_mut_ptr()) };
            if status == OK {
                self.finite("after a step", &reals, &values);
            } else {
                let log = A::log(&self.slots[i].env).0.lock().unwrap();
                let last = log.last().filter(|m| m.text.contains("is not finite"));
                assert!(
                    status == ERROR && (last.is_some() || !self.slots[i].has_logger),
                    "Reals unreadable after a step: {status}, {:?}",
                    log.last()
                );
                drop(log);
                self.stats.nonfinite_after_step += 1;
            }
            self.drain_unchecked(i);
        }
    }

    fn get_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let name = A::name(Op::GetState);
        let t0 = Instant::now();
        if e.chance(12) {
            let status = unsafe { A::get_state(c, null_mut()) };
            self.check(i, name, status, t0);
            assert_ne!(status, OK, "{name}(NULL)");
            return;
        }
        let states = &self.slots[i].states;
        let reuse = !states.is_empty() && e.chance(96);
        let mut s = if reuse {
            states[e.below(states.len())]
        } else {
            null_mut()
        };
        let before = s;
        let status = unsafe { A::get_state(c, &mut s) };
        self.check(i, name, status, t0);
        if !self.caps().can_get_and_set_fmu_state {
            assert_ne!(status, OK, "{name} without canGetAndSetFMUstate");
        }
        if status == OK {
            self.stats.states_ok += 1;
            self.slots[i].crafted.remove(&(s as usize));
        }
        if reuse {
            assert_eq!(s, before, "{name} must reuse the state passed in");
        } else if status == OK {
            assert!(!s.is_null());
            if self.slots[i].states.len() >= 4 {
                let mut old = self.slots[i].states.remove(0);
                self.slots[i].crafted.remove(&(old as usize));
                assert_eq!(unsafe { A::free_state(c, &mut old) }, OK);
                assert!(old.is_null());
            }
            self.slots[i].states.push(s);
        } else {
            assert!(s.is_null(), "refused {name} wrote a state");
        }
    }

    fn set_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let foreign = foreign_block::<A::Model>();
        // Another live instance's state: a valid pointer, not this instance's.
        let others: Vec<*mut c_void> = self
            .slots
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .flat_map(|(_, s)| s.states.iter().copied())
            .collect();
        let states = &self.slots[i].states;
        let s = match e.below(10) {
            0 => null_mut(),
            1 => foreign.as_ptr() as *mut c_void,
            2 if !others.is_empty() => others[e.below(others.len())],
            _ if states.is_empty() => null_mut(),
            _ => states[e.below(states.len())],
        };
        let crafted = self.slots[i].crafted.contains(&(s as usize));
        let t0 = Instant::now();
        let status = unsafe { A::set_state(c, s) };
        self.check(i, A::name(Op::SetState), status, t0);
        if status == OK {
            assert!(
                self.slots[i].states.contains(&s),
                "{} accepted a state that is not this instance's",
                A::name(Op::SetState)
            );
            self.stats.crafted_restores += crafted as u64;
        }
    }

    fn free_state(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let name = A::name(Op::FreeState);
        let t0 = Instant::now();
        match e.below(4) {
            0 => {
                let status = unsafe { A::free_state(c, null_mut()) };
                self.check(i, name, status, t0);
            }
            1 => {
                let mut s = null_mut();
                let status = unsafe { A::free_state(c, &mut s) };
                self.check(i, name, status, t0);
            }
            _ => {
                let states = &self.slots[i].states;
                if states.is_empty() {
                    return;
                }
                let k = e.below(states.len());
                let mut s = states[k];
                let before = s;
                let status = unsafe { A::free_state(c, &mut s) };
                if status == OK {
                    assert!(s.is_null(), "{name} sets *FMUstate to NULL");
                    self.slots[i].states.remove(k);
                    self.slots[i].crafted.remove(&(before as usize));
                }
                self.check(i, name, status, t0);
            }
        }
    }

    fn serialize(&mut self, e: &mut Entropy, i: usize) {
        let c = self.slots[i].c;
        let (size_name, name) = (A::name(Op::StateSize), A::name(Op::Serialize));
        let states = &self.slots[i].states;
        if states.is_empty() {
            let mut size = 0;
            let t0 = Instant::now();
            let status = unsafe { A::state_size(c, null_mut(), &mut size) };
            self.check(i, size_name, status, t0);
            return;
        }
        let s = states[e.below(states.len())];
        let crafted = self.slots[i].crafted.contains(&(s as usize));
        let mut size = 0usize;
        let null_size = e.chance(12);
        let t0 = Instant::now();
        let status = unsafe { A::state_size(c, s, if null_size { null_mut() } else { &mut size }) };
        self.check(i, size_name, status, t0);
        if !self.caps().can_serialize_fmu_state {
            assert_ne!(status, OK, "{size_name} without canSerializeFMUstate");
        }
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
            A::serialize(
                c,
                s,
                if null_buffer {
                    null_mut()
                } else {
                    buffer.as_mut_ptr()
                },
                len,
            )
        };
        self.check(i, name, status, t0);
        if status != OK {
            return;
        }
        assert!(len >= size, "{name} accepted a short buffer");
        assert!(
            buffer[size..].iter().all(|&b| b == 0xA5),
            "{name} wrote past the state's size"
        );
        buffer.truncate(size);
        // Round trip: the bytes read back serialize to the same bytes.
        let again = self.round_trip(i, &buffer);
        assert_eq!(again, buffer, "serialize(deserialize(bytes)) != bytes");
        if self.blobs.len() >= 8 {
            self.blobs.remove(0);
        }
        self.blobs.push((buffer, crafted));
    }

    /// `bytes` (serialized by this FMU) deserialized into a new state and serialized again.
    fn round_trip(&mut self, i: usize, bytes: &[u8]) -> Vec<u8> {
        let c = self.slots[i].c;
        let mut copy = null_mut();
        let t0 = Instant::now();
        let status = unsafe { A::deserialize(c, bytes.as_ptr(), bytes.len(), &mut copy) };
        self.check(i, A::name(Op::Deserialize), status, t0);
        assert_eq!(status, OK, "a state this FMU serialized is refused");
        let mut size = 0;
        let mut again = vec![0u8; bytes.len()];
        unsafe {
            assert_eq!(A::state_size(c, copy, &mut size), OK);
            assert_eq!(size, bytes.len());
            assert_eq!(A::serialize(c, copy, again.as_mut_ptr(), size), OK);
            assert_eq!(A::free_state(c, &mut copy), OK);
        }
        self.drain_unchecked(i);
        again
    }

    fn deserialize(&mut self, e: &mut Entropy, i: usize) {
        let (mut bytes, mut crc_fixed) = if self.blobs.is_empty() || e.chance(24) {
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
        crafted: bool,
        damaged: bool,
    ) {
        let c = self.slots[i].c;
        let name = A::name(Op::Deserialize);
        let reuse = !self.slots[i].states.is_empty() && e.chance(64);
        let mut s = if reuse {
            let states = &self.slots[i].states;
            states[e.below(states.len())]
        } else {
            null_mut()
        };
        let before = s;
        let null_bytes = e.chance(8);
        let t0 = Instant::now();
        let status = unsafe {
            A::deserialize(
                c,
                if null_bytes { null() } else { bytes.as_ptr() },
                bytes.len(),
                &mut s,
            )
        };
        self.check(i, name, status, t0);
        if damaged {
            assert_ne!(status, OK, "{name}: damaged state bytes accepted");
        }
        if status != OK {
            self.stats.deserialized_refused += 1;
            assert_eq!(s, before, "refused {name} changed *FMUstate");
            return;
        }
        self.stats.deserialized_ok += 1;
        if crafted {
            self.slots[i].crafted.insert(s as usize);
        } else {
            self.slots[i].crafted.remove(&(s as usize));
        }
        if reuse {
            assert_eq!(s, before, "{name} must reuse the state passed in");
        } else {
            self.slots[i].states.push(s);
        }
        // Use it at once: restore, then step and read.
        if e.chance(192) {
            let t0 = Instant::now();
            let status = unsafe { A::set_state(c, s) };
            self.check(i, A::name(Op::SetState), status, t0);
            if status == OK {
                self.stats.crafted_restores += crafted as u64;
                self.do_step(e, i);
                self.get_real(e, i);
            }
        }
    }
}

impl<A: Abi> Drop for Driver<A> {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            self.free_all();
        }
    }
}

/// Damages serialized FMU-state bytes in place, or leaves them: truncated, one bit flipped,
/// three bytes appended (each `damaged`: a real state so changed must be refused), or one
/// field-sized run overwritten with the CRC recomputed (`crc_fixed`: past the checksum into the
/// field checks). Returns (crc_fixed, damaged).
pub fn mutate_state(e: &mut Entropy, bytes: &mut Vec<u8>) -> (bool, bool) {
    let mut crc_fixed = false;
    let mut damaged = false;
    match e.below(8) {
        0 => {
            let cut = e.below(bytes.len() + 1);
            damaged = cut < bytes.len();
            bytes.truncate(cut);
        }
        1 if !bytes.is_empty() => {
            let k = e.u32() as usize % bytes.len();
            bytes[k] ^= 1 << e.below(8);
            damaged = true;
        }
        // Overwrite one field-sized run of bytes, then fix the checksum: the field checks
        // must hold on their own.
        2..=4 if bytes.len() > 20 => {
            let k = 12 + e.u32() as usize % (bytes.len() - 16);
            let width = e.pick(&[1usize, 1, 2, 4, 8]);
            for j in k..(k + width).min(bytes.len() - 4) {
                bytes[j] = match e.below(4) {
                    0 => 0,
                    1 => 0xff,
                    2 => bytes[j] ^ (1 << e.below(8)),
                    _ => e.byte().unwrap_or(0),
                };
            }
            fix_crc(bytes);
            crc_fixed = true;
        }
        5 => {
            bytes.extend_from_slice(&[0, 1, 2]);
            damaged = true;
        }
        _ => {}
    }
    (crc_fixed, damaged)
}

/// Whether to print the calls that change values (`BRAKEGROAN_ABI_RANDOM_TRACE=1`).
pub fn tracing() -> bool {
    static TRACE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("BRAKEGROAN_ABI_RANDOM_TRACE").is_some())
}

// ------------------------------------------------------------------------------------------
// Entries: seeded runs and fuzzer bytes.

/// One seeded sequence of `calls` calls; returns its trace and statistics.
pub fn run_seed<A: Abi>(seed: u64, calls: u64) -> (u64, Stats) {
    run_seed_with::<A>(seed, calls, None)
}

/// [`run_seed`] with the model's estimate of a run of steps too long to make (see
/// [`Driver::too_long`]).
pub fn run_seed_with<A: Abi>(seed: u64, calls: u64, too_long: Option<TooLong>) -> (u64, Stats) {
    let mut driver = Driver::<A>::new();
    driver.too_long = too_long;
    driver.run(&mut Entropy::Seeded(seed), calls);
    (driver.trace, driver.stats)
}

/// libFuzzer entry: one sequence from the bytes.
pub fn run_bytes<A: Abi>(data: &[u8]) {
    Driver::<A>::new().run(&mut Entropy::Bytes(data), u64::MAX);
}

/// Two seeds, each run twice: the traces must be equal.
pub fn assert_equal_traces<A: Abi>(too_long: Option<TooLong>) {
    for seed in [7, 1234] {
        let (a, _) = run_seed_with::<A>(seed, 400, too_long);
        let (b, _) = run_seed_with::<A>(seed, 400, too_long);
        assert_eq!(a, b, "seed {seed}: equal seeds, different traces");
    }
}

/// Short, empty and patterned inputs, as libFuzzer starts with, through [`run_bytes`].
pub fn run_fuzzer_patterns<A: Abi>() {
    let pattern: Vec<u8> = (0..4096u32).map(|i| (i * 37 % 251) as u8).collect();
    for data in [&[][..], &[0], &[0, 0, 0, 4, 6, 20, 20, 20], &pattern] {
        run_bytes::<A>(data);
    }
}

fn env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Runs `seeds` sequences of `calls` calls (or, with `BRAKEGROAN_ABI_RANDOM_SECONDS`, as many
/// as fit in that time), prints what they did under `label`, and returns the totals. A failed
/// check names its seed (rerun it with `BRAKEGROAN_ABI_RANDOM_SEED`).
pub fn seeded<A: Abi>(label: &str, seeds: u64, calls: u64) -> Stats {
    seeded_with::<A>(label, seeds, calls, None)
}

/// [`seeded`] with the model's estimate of a run of steps too long to make.
pub fn seeded_with<A: Abi>(
    label: &str,
    seeds: u64,
    calls: u64,
    too_long: Option<TooLong>,
) -> Stats {
    let budget = env("BRAKEGROAN_ABI_RANDOM_SECONDS").map(Duration::from_secs);
    let first = env("BRAKEGROAN_ABI_RANDOM_SEED").unwrap_or(1);
    let started = Instant::now();
    let mut total = Stats::default();
    let mut seed = first;
    while match budget {
        Some(b) => started.elapsed() < b,
        None => seed < first + seeds,
    } {
        if std::env::var_os("BRAKEGROAN_ABI_RANDOM_VERBOSE").is_some() {
            eprintln!("{label}: seed {seed}");
        }
        let (_, s) = std::panic::catch_unwind(|| run_seed_with::<A>(seed, calls, too_long))
            .unwrap_or_else(|_| {
                panic!("{label}: seed {seed} failed (BRAKEGROAN_ABI_RANDOM_SEED={seed})")
            });
        total.add(&s);
        seed += 1;
    }
    println!(
        "{label}: seeds {first}..{seed} (<= {calls} calls each) in {:.1} s: {total:?}",
        started.elapsed().as_secs_f64()
    );
    total
}

// ------------------------------------------------------------------------------------------
// FMI 2.0.

/// The FMI 2.0 C ABI of the exports `E` of model `M`.
pub struct Fmi2<E, M>(PhantomData<(E, M)>);

/// What an FMI 2.0 instance's callbacks point at.
pub struct Fmi2Env {
    pub log: Box<Log>,
    pub callbacks: Box<Fmi2CallbackFunctions>,
}

impl<E: Fmi2Exports, M: Model> Abi for Fmi2<E, M> {
    type Model = M;
    type Env = Fmi2Env;
    const PREFIX: &'static str = "fmi2";
    const OTHER_CALLS: usize = 33;

    fn log(env: &Fmi2Env) -> &Log {
        &env.log
    }

    fn name(op: Op) -> &'static str {
        match op {
            Op::GetReal => "fmi2GetReal",
            Op::SetReal => "fmi2SetReal",
            Op::GetState => "fmi2GetFMUstate",
            Op::SetState => "fmi2SetFMUstate",
            Op::FreeState => "fmi2FreeFMUstate",
            Op::StateSize => "fmi2SerializedFMUstateSize",
            Op::Serialize => "fmi2SerializeFMUstate",
            Op::Deserialize => "fmi2DeSerializeFMUstate",
            Op::DoStep => "fmi2DoStep",
        }
    }

    unsafe fn instantiate(e: &mut Entropy) -> Instantiation<Fmi2Env> {
        let name: &CStr = e.pick(&[
            c"random",
            c"random",
            c"random",
            c"with %s %n %% percent",
            c"",
            c"\xff\xfe",
        ]);
        let null_name = e.chance(8);
        let fmu_type = e.pick(&[1, 1, 1, 1, 1, 1, 0, 2, -1]);
        let guid = CString::new(E::GUID).unwrap();
        let guid: Option<&CStr> = match e.below(12) {
            0 => None,
            1 => Some(c"{00000000-0000-0000-0000-000000000000}"),
            2 => Some(c""),
            _ => Some(&guid),
        };
        let resource: Option<&CStr> = e.pick(&[
            None,
            Some(c"file:///tmp/x"),
            Some(c"file:/tmp/x"),
            Some(c"file:///tmp/a%20b"),
            Some(c"http://example.org/"),
            Some(c"file:///%zz"),
            Some(c"\xff"),
            Some(c""),
        ]);
        let kind = e.pick(&[0, 0, 0, 0, 0, 1, 2]);
        let log = Box::<Log>::default();
        let callbacks = match kind {
            0 | 2 => callbacks::recording(&log),
            _ => callbacks::without_logger(),
        };
        let c = unsafe {
            (E::FUNCTIONS.instantiate)(
                if null_name { null() } else { name.as_ptr() },
                fmu_type,
                guid.map_or(null(), |g| g.as_ptr()),
                resource.map_or(null(), |r| r.as_ptr()),
                if kind == 2 { null() } else { &*callbacks },
                0,
                e.pick(&[0, 0, 1, 7]),
            )
        };
        // A name that is not UTF-8 is taken lossily.
        let valid = !null_name
            && !name.is_empty()
            && fmu_type == 1
            && guid.is_some_and(|g| g.to_bytes() == E::GUID.as_bytes())
            && kind != 2;
        Instantiation {
            c,
            env: Fmi2Env { log, callbacks },
            // The layer names a nameless instance "?" in its messages.
            name: Some(match name.to_string_lossy() {
                n if null_name || n.is_empty() => "?".into(),
                n => n.into_owned(),
            }),
            has_logger: kind == 0,
            valid,
            explains: kind == 0,
            what: format!(
                "name {name:?} null {null_name}, type {fmu_type}, guid {guid:?}, callbacks {kind}"
            ),
        }
    }

    unsafe fn free(c: *mut c_void) {
        unsafe { (E::FUNCTIONS.free_instance)(c) }
    }
    unsafe fn get_real(c: *mut c_void, vr: *const u32, n: usize, values: *mut f64) -> c_int {
        unsafe { (E::FUNCTIONS.get_real)(c, vr, n, values) }
    }
    unsafe fn set_real(c: *mut c_void, vr: *const u32, n: usize, values: *const f64) -> c_int {
        unsafe { (E::FUNCTIONS.set_real)(c, vr, n, values) }
    }
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> c_int {
        unsafe { (E::FUNCTIONS.get_fmu_state)(c, s) }
    }
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> c_int {
        unsafe { (E::FUNCTIONS.set_fmu_state)(c, s) }
    }
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> c_int {
        unsafe { (E::FUNCTIONS.free_fmu_state)(c, s) }
    }
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int {
        unsafe { (E::FUNCTIONS.serialized_fmu_state_size)(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, bytes: *mut u8, size: usize) -> c_int {
        unsafe { (E::FUNCTIONS.serialize_fmu_state)(c, s, bytes as *mut c_char, size) }
    }
    unsafe fn deserialize(
        c: *mut c_void,
        bytes: *const u8,
        size: usize,
        s: *mut *mut c_void,
    ) -> c_int {
        unsafe { (E::FUNCTIONS.de_serialize_fmu_state)(c, bytes as *const c_char, size, s) }
    }
    unsafe fn time(c: *mut c_void) -> Option<f64> {
        let mut now = 0.0;
        // fmi2LastSuccessfulTime
        (unsafe { (E::FUNCTIONS.get_real_status)(c, 2, &mut now) } == OK).then_some(now)
    }

    unsafe fn do_step(d: &mut Driver<Self>, e: &mut Entropy, i: usize, t: f64, h: f64) -> c_int {
        let c = d.slots[i].c;
        let t0 = Instant::now();
        let status = unsafe { (E::FUNCTIONS.do_step)(c, t, h, e.pick(&[1, 0])) };
        d.check(i, "fmi2DoStep", status, t0);
        status
    }

    unsafe fn other(d: &mut Driver<Self>, e: &mut Entropy, i: usize, k: usize) {
        let f = E::FUNCTIONS;
        let c = d.slots[i].c;
        let t0 = Instant::now();
        let (name, status) = unsafe {
            match k {
                0 | 1 => {
                    let (on, n, list) = debug_logging(d, e);
                    (
                        "fmi2SetDebugLogging",
                        (f.set_debug_logging)(c, on as c_int, n, list.ptr),
                    )
                }
                2 | 3 => {
                    let x = Experiment::random(e);
                    let (tolerance, stop) = (x.tolerance as c_int, x.stop as c_int);
                    (
                        "fmi2SetupExperiment",
                        (f.setup_experiment)(c, tolerance, x.tol, x.start, stop, x.stop_time),
                    )
                }
                4..=7 => (
                    "fmi2EnterInitializationMode",
                    (f.enter_initialization_mode)(c),
                ),
                8..=11 => (
                    "fmi2ExitInitializationMode",
                    (f.exit_initialization_mode)(c),
                ),
                12 => ("fmi2Terminate", (f.terminate)(c)),
                13 => ("fmi2Reset", (f.reset)(c)),
                14 | 15 => {
                    let vrs = typed_vrs(d, e, &d.v.integers);
                    let mut v = vec![-7; vrs.len()];
                    let s = (f.get_integer)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                    if s == OK {
                        v.iter().for_each(|&x| d.mix(x as u64));
                    }
                    ("fmi2GetInteger", s)
                }
                16 | 17 => {
                    let vrs = typed_vrs(d, e, &d.v.booleans);
                    let mut v = vec![-7; vrs.len()];
                    let s = (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
                    if s == OK {
                        assert!(v.iter().all(|&x| x == 0 || x == 1), "fmi2GetBoolean: {v:?}");
                        v.iter().for_each(|&x| d.mix(x as u64));
                    }
                    ("fmi2GetBoolean", s)
                }
                18 => {
                    let vrs = [d.v.any(e)];
                    let mut s: [*const c_char; 1] = [null()];
                    let n = e.below(2);
                    (
                        "fmi2GetString",
                        (f.get_string)(c, vrs.as_ptr(), n, s.as_mut_ptr()),
                    )
                }
                19 => {
                    let vrs = [d.v.any(e)];
                    let n = e.below(2);
                    (
                        "fmi2SetInteger",
                        (f.set_integer)(c, vrs.as_ptr(), n, [3].as_ptr()),
                    )
                }
                20 => {
                    let vrs = [d.v.any(e)];
                    let n = e.below(2);
                    (
                        "fmi2SetBoolean",
                        (f.set_boolean)(c, vrs.as_ptr(), n, [1].as_ptr()),
                    )
                }
                21 => {
                    let vrs = [d.v.any(e)];
                    let n = e.below(2);
                    let v = [c"x".as_ptr()];
                    (
                        "fmi2SetString",
                        (f.set_string)(c, vrs.as_ptr(), n, v.as_ptr()),
                    )
                }
                22 => ("fmi2CancelStep", (f.cancel_step)(c)),
                23..=25 => status_query::<E>(e, c),
                26 | 27 => {
                    let vr = d.v.one_of(e, &d.v.inputs);
                    let order = e.pick(&[1, 1, 1, 1, 0, 2, -1]);
                    let value = match e.below(8) {
                        0 => f64::NAN,
                        1 => e.pick(&[1e12, -1e12, f64::MAX, f64::INFINITY]),
                        2 => 0.0,
                        _ => d.v.nominal(vr) * (e.below(200) as f64 / 100.0 - 1.0),
                    };
                    let n = e.pick(&[1, 1, 1, 0]);
                    let order_ptr = if e.chance(12) {
                        null()
                    } else {
                        &order as *const c_int
                    };
                    (
                        "fmi2SetRealInputDerivatives",
                        (f.set_real_input_derivatives)(c, &vr, n, order_ptr, &value),
                    )
                }
                28 | 29 => {
                    let vr = d.v.one_of(e, &d.v.outputs);
                    let order = e.pick(&[1, 1, 1, 2, 0]);
                    let mut value = f64::NAN;
                    let s = (f.get_real_output_derivatives)(c, &vr, 1, &order, &mut value);
                    if s == OK {
                        d.finite("fmi2GetRealOutputDerivatives", &[vr], &[value]);
                    }
                    ("fmi2GetRealOutputDerivatives", s)
                }
                30 => {
                    let (u, k) = ([d.v.any(e)], [d.v.any(e)]);
                    let (dk, mut du) = ([1.0], [0.0]);
                    (
                        "fmi2GetDirectionalDerivative",
                        (f.get_directional_derivative)(
                            c,
                            u.as_ptr(),
                            1,
                            k.as_ptr(),
                            1,
                            dk.as_ptr(),
                            du.as_mut_ptr(),
                        ),
                    )
                }
                31 => {
                    let platform = CStr::from_ptr((f.get_types_platform)());
                    let version = CStr::from_ptr((f.get_version)());
                    assert_eq!(platform, c"default");
                    assert_eq!(version, c"2.0");
                    d.stats.calls += 2;
                    return;
                }
                _ => return d.refuses_foreign(e),
            }
        };
        d.check(i, name, status, t0);
    }
}

/// The list of SetDebugLogging: NULL sometimes, else the entries.
struct Categories {
    _entries: Vec<*const c_char>,
    ptr: *const *const c_char,
}

/// Arguments of SetDebugLogging: loggingOn (sometimes neither 0 nor 1), the count, the list of
/// declared, unknown and empty names (sometimes many, sometimes NULL).
fn debug_logging<A: Abi>(d: &Driver<A>, e: &mut Entropy) -> (u8, usize, Categories) {
    let declared = d.v.description.log_categories;
    let n = if e.chance(8) { 300 } else { e.below(4) };
    let entries: Vec<*const c_char> = (0..n)
        .map(|_| match e.below(8) {
            0 => c"nonsense".as_ptr(),
            1 => c"".as_ptr(),
            _ if declared.is_empty() => c"logAll".as_ptr(),
            _ => category_name(e.pick(declared).0),
        })
        .collect();
    let ptr = if e.chance(16) {
        null()
    } else {
        entries.as_ptr()
    };
    let on = e.pick(&[0, 1, 2]);
    (
        on,
        n,
        Categories {
            _entries: entries,
            ptr,
        },
    )
}

/// The arguments of fmi2SetupExperiment and fmi3EnterInitializationMode.
struct Experiment {
    tolerance: bool,
    tol: f64,
    start: f64,
    stop: bool,
    stop_time: f64,
}

impl Experiment {
    fn random(e: &mut Entropy) -> Self {
        let start = e.pick(&[0.0, 0.0, 0.0, 1.5, -3.0, 1e9, f64::NAN]);
        Experiment {
            tolerance: e.chance(128),
            tol: e.pick(&[0.0, 1e-6, -1.0, f64::NAN]),
            start,
            stop: e.chance(85),
            stop_time: e.pick(&[2.0, 0.5, 10.0, 1e-3, start, f64::NAN, -1.0]),
        }
    }
}

/// A category's name as a C string that lives as long as the process (one per name).
fn category_name(name: &'static str) -> *const c_char {
    static NAMES: std::sync::Mutex<Vec<(&'static str, &'static CStr)>> =
        std::sync::Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap();
    if let Some((_, c)) = names.iter().find(|(n, _)| *n == name) {
        return c.as_ptr();
    }
    let c: &'static CStr = Box::leak(CString::new(name).unwrap().into_boxed_c_str());
    names.push((name, c));
    c.as_ptr()
}

/// Value references for a typed getter: mostly of that type, sometimes any.
fn typed_vrs<A: Abi>(d: &Driver<A>, e: &mut Entropy, of_type: &[u32]) -> Vec<u32> {
    let n = e.pick(&[1, 1, 2, 0]);
    (0..n).map(|_| d.v.one_of(e, of_type)).collect()
}

unsafe fn status_query<E: Fmi2Exports>(e: &mut Entropy, c: *mut c_void) -> (&'static str, c_int) {
    let f = E::FUNCTIONS;
    let kind = e.pick(&[0, 1, 2, 3, 4, -1, 99]);
    let no_out = e.chance(24);
    unsafe {
        match e.below(5) {
            0 => {
                let mut v = 0;
                let p = if no_out { null_mut() } else { &mut v };
                ("fmi2GetStatus", (f.get_status)(c, kind, p))
            }
            1 => {
                let mut v = 0.0;
                let p = if no_out { null_mut() } else { &mut v };
                let s = (f.get_real_status)(c, kind, p);
                if s == OK && !no_out {
                    assert!(v.is_finite(), "fmi2GetRealStatus({kind}) = {v}");
                }
                ("fmi2GetRealStatus", s)
            }
            2 => {
                let mut v = 0;
                let p = if no_out { null_mut() } else { &mut v };
                ("fmi2GetIntegerStatus", (f.get_integer_status)(c, kind, p))
            }
            3 => {
                let mut v = 0;
                let p = if no_out { null_mut() } else { &mut v };
                ("fmi2GetBooleanStatus", (f.get_boolean_status)(c, kind, p))
            }
            _ => {
                let mut v: *const c_char = null();
                let p = if no_out { null_mut() } else { &mut v };
                ("fmi2GetStringStatus", (f.get_string_status)(c, kind, p))
            }
        }
    }
}

// ------------------------------------------------------------------------------------------
// FMI 3.0.

/// `(name, status)` of a call of the layer's FMI 3.0 function `$f`.
macro_rules! named {
    ($f:ident::<$m:ty>($($arg:expr),* $(,)?) $(,)?) => {
        (stringify!($f), f3::$f::<$m>($($arg),*))
    };
}

/// The FMI 3.0 Co-Simulation C ABI of model `M` (the layer's generic functions).
pub struct Fmi3<M>(PhantomData<M>);

impl<M: Model> Abi for Fmi3<M> {
    type Model = M;
    type Env = Box<Importer>;
    const PREFIX: &'static str = "fmi3";
    const OTHER_CALLS: usize = 30;

    fn log(env: &Box<Importer>) -> &Log {
        &env.log
    }

    fn name(op: Op) -> &'static str {
        match op {
            Op::GetReal => "fmi3GetFloat64",
            Op::SetReal => "fmi3SetFloat64",
            Op::GetState => "fmi3GetFMUState",
            Op::SetState => "fmi3SetFMUState",
            Op::FreeState => "fmi3FreeFMUState",
            Op::StateSize => "fmi3SerializedFMUStateSize",
            Op::Serialize => "fmi3SerializeFMUState",
            Op::Deserialize => "fmi3DeserializeFMUState",
            Op::DoStep => "fmi3DoStep",
        }
    }

    unsafe fn instantiate(e: &mut Entropy) -> Instantiation<Box<Importer>> {
        let name: &CStr = e.pick(&[
            c"random",
            c"random",
            c"random",
            c"with %s %n",
            c"",
            c"\xff\xfe",
        ]);
        let null_name = e.chance(8);
        let token = CString::new(M::description().guid).unwrap();
        let token: Option<&CStr> = match e.below(12) {
            0 => None,
            1 => Some(c"{00000000-0000-0000-0000-000000000000}"),
            2 => Some(c""),
            _ => Some(&token),
        };
        let required = [1u32, 2];
        let n_required = e.pick(&[0, 0, 0, 0, 0, 0, 0, 1, 2]);
        let answer = e.pick(&[None, Some(Answer::Continue), Some(Answer::ReturnEarly)]);
        let importer = Box::new(Importer::new(answer.unwrap_or(Answer::Continue)));
        let has_logger = !e.chance(32);
        let event_mode_used = e.chance(64);
        let early_return_allowed = e.chance(128);
        let c = unsafe {
            f3::fmi3InstantiateCoSimulation::<M>(
                if null_name { null() } else { name.as_ptr() },
                token.map_or(null(), |t| t.as_ptr()),
                e.pick(&[null(), c"/tmp/".as_ptr(), c"".as_ptr()]),
                e.pick(&[0, 1]),
                e.pick(&[0, 1, 7]),
                event_mode_used as u8,
                early_return_allowed as u8,
                if e.chance(16) {
                    null()
                } else {
                    required.as_ptr()
                },
                n_required,
                &*importer as *const Importer as *mut c_void,
                has_logger.then_some(crate::fmi3::log_message as f3::LogMessageCallback),
                answer.map(|_| {
                    crate::fmi3::intermediate_update::<M> as f3::IntermediateUpdateCallback
                }),
            )
        };
        let valid = !null_name
            && name.to_str().is_ok_and(|n| !n.is_empty())
            && n_required == 0
            && token.is_some_and(|t| t.to_bytes() == M::description().guid.as_bytes());
        Instantiation {
            c,
            env: importer,
            name: None,
            has_logger,
            valid,
            explains: has_logger,
            what: format!(
                "name {name:?} null {null_name}, token {token:?}, {n_required} required, \
                 logger {has_logger}"
            ),
        }
    }

    unsafe fn free(c: *mut c_void) {
        unsafe { f3::fmi3FreeInstance::<M>(c) }
    }
    unsafe fn get_real(c: *mut c_void, vr: *const u32, n: usize, values: *mut f64) -> c_int {
        unsafe { f3::fmi3GetFloat64::<M>(c, vr, n, values, n) }
    }
    unsafe fn set_real(c: *mut c_void, vr: *const u32, n: usize, values: *const f64) -> c_int {
        unsafe { f3::fmi3SetFloat64::<M>(c, vr, n, values, n) }
    }
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> c_int {
        unsafe { f3::fmi3GetFMUState::<M>(c, s) }
    }
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> c_int {
        unsafe { f3::fmi3SetFMUState::<M>(c, s) }
    }
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> c_int {
        unsafe { f3::fmi3FreeFMUState::<M>(c, s) }
    }
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int {
        unsafe { f3::fmi3SerializedFMUStateSize::<M>(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, bytes: *mut u8, size: usize) -> c_int {
        unsafe { f3::fmi3SerializeFMUState::<M>(c, s, bytes, size) }
    }
    unsafe fn deserialize(
        c: *mut c_void,
        bytes: *const u8,
        size: usize,
        s: *mut *mut c_void,
    ) -> c_int {
        unsafe { f3::fmi3DeserializeFMUState::<M>(c, bytes, size, s) }
    }
    unsafe fn time(c: *mut c_void) -> Option<f64> {
        let mut now = 0.0;
        let vr = f3::TIME_VALUE_REFERENCE;
        (unsafe { f3::fmi3GetFloat64::<M>(c, &vr, 1, &mut now, 1) } == OK).then_some(now)
    }

    unsafe fn do_step(d: &mut Driver<Self>, e: &mut Entropy, i: usize, t: f64, h: f64) -> c_int {
        let c = d.slots[i].c;
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let null_output = e.chance(6);
        let t0 = Instant::now();
        let status = unsafe {
            f3::fmi3DoStep::<M>(
                c,
                t,
                h,
                e.pick(&[0, 1]),
                &mut event,
                if null_output {
                    null_mut()
                } else {
                    &mut terminate as *mut u8
                },
                &mut early,
                &mut last,
            )
        };
        d.check(i, "fmi3DoStep", status, t0);
        if status <= DISCARD && !null_output {
            assert!(
                event <= 1 && terminate == 0 && early <= 1,
                "fmi3DoStep flags"
            );
            assert!(last.is_finite(), "fmi3DoStep: lastSuccessfulTime {last}");
            if status <= WARNING && early == 0 {
                assert_eq!(last, t + h, "fmi3DoStep: lastSuccessfulTime of a full step");
            } else {
                assert!(
                    t <= last && last <= t + h,
                    "lastSuccessfulTime {last} of [{t}, {}]",
                    t + h
                );
            }
            d.stats.early_returns += (early == 1) as u64;
            d.mix(last.to_bits());
        }
        status
    }

    unsafe fn other(d: &mut Driver<Self>, e: &mut Entropy, i: usize, k: usize) {
        let c = d.slots[i].c;
        let t0 = Instant::now();
        let (name, status) = unsafe {
            match k {
                0 | 1 => {
                    let (on, n, list) = debug_logging(d, e);
                    named!(fmi3SetDebugLogging::<M>(c, on, n, list.ptr))
                }
                2..=5 => {
                    let x = Experiment::random(e);
                    let (tolerance, stop) = (x.tolerance as u8, x.stop as u8);
                    named!(fmi3EnterInitializationMode::<M>(
                        c,
                        tolerance,
                        x.tol,
                        x.start,
                        stop,
                        x.stop_time
                    ))
                }
                6..=9 => named!(fmi3ExitInitializationMode::<M>(c)),
                10 => named!(fmi3EnterEventMode::<M>(c)),
                11 | 12 => named!(fmi3EnterStepMode::<M>(c)),
                13 => {
                    let mut flags = [9u8; 5];
                    let mut next = f64::NAN;
                    let null_one = e.chance(32);
                    let [a, b, cc, dd, ee] = &mut flags;
                    let s = f3::fmi3UpdateDiscreteStates::<M>(
                        c,
                        a,
                        if null_one { null_mut() } else { b as *mut u8 },
                        cc,
                        dd,
                        ee,
                        &mut next,
                    );
                    if s == OK {
                        assert!(flags.iter().all(|&f| f <= 1) && next.is_finite());
                    }
                    ("fmi3UpdateDiscreteStates", s)
                }
                14 => named!(fmi3Terminate::<M>(c)),
                15 => named!(fmi3Reset::<M>(c)),
                16 | 17 => {
                    let vrs = typed_vrs(d, e, &d.v.integers);
                    let mut v = vec![-7; vrs.len()];
                    let s =
                        f3::fmi3GetInt32::<M>(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len());
                    if s == OK {
                        v.iter().for_each(|&x| d.mix(x as u64));
                    }
                    ("fmi3GetInt32", s)
                }
                18 | 19 => {
                    let vrs = typed_vrs(d, e, &d.v.booleans);
                    let mut v = vec![9u8; vrs.len()];
                    let s = f3::fmi3GetBoolean::<M>(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        v.as_mut_ptr(),
                        v.len(),
                    );
                    if s == OK {
                        assert!(v.iter().all(|&x| x <= 1), "fmi3GetBoolean: {v:?}");
                        v.iter().for_each(|&x| d.mix(x as u64));
                    }
                    ("fmi3GetBoolean", s)
                }
                20 | 21 => typed_getter::<M>(d, e, c),
                22 | 23 => typed_setter::<M>(d, e, c),
                24 | 25 => {
                    let vrs = typed_vrs(d, e, &d.v.outputs);
                    let orders: Vec<i32> =
                        vrs.iter().map(|_| e.pick(&[1, 1, 1, 2, 0, -1])).collect();
                    let mut v = vec![f64::NAN; vrs.len()];
                    let nv = if e.chance(16) {
                        vrs.len() + 1
                    } else {
                        vrs.len()
                    };
                    v.resize(nv, f64::NAN);
                    let s = f3::fmi3GetOutputDerivatives::<M>(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        v.as_mut_ptr(),
                        nv,
                    );
                    if s == OK {
                        d.finite("fmi3GetOutputDerivatives", &vrs, &v);
                    }
                    ("fmi3GetOutputDerivatives", s)
                }
                26 | 27 => unsupported::<M>(e, c),
                28 => {
                    let version = CStr::from_ptr(f3::fmi3GetVersion::<M>());
                    assert_eq!(version, c"3.0");
                    // Model Exchange and Scheduled Execution: refused, with a message.
                    let importer = Importer::new(Answer::Continue);
                    let env = &importer as *const Importer as *mut c_void;
                    let token = CString::new(M::description().guid).unwrap();
                    let logger = Some(crate::fmi3::log_message as f3::LogMessageCallback);
                    let me = f3::fmi3InstantiateModelExchange::<M>(
                        c"me".as_ptr(),
                        token.as_ptr(),
                        null(),
                        0,
                        0,
                        env,
                        logger,
                    );
                    let se = f3::fmi3InstantiateScheduledExecution::<M>(
                        c"se".as_ptr(),
                        token.as_ptr(),
                        null(),
                        0,
                        0,
                        env,
                        logger,
                        None,
                        None,
                        None,
                    );
                    assert!(me.is_null() && se.is_null());
                    let messages = importer.log.0.lock().unwrap();
                    assert!(
                        messages
                            .iter()
                            .any(|m| m.text.starts_with("fmi3InstantiateModelExchange"))
                            && messages
                                .iter()
                                .any(|m| m.text.starts_with("fmi3InstantiateScheduledExecution")),
                        "{messages:?}"
                    );
                    d.stats.calls += 3;
                    return;
                }
                _ => return d.refuses_foreign(e),
            }
        };
        d.check(i, name, status, t0);
    }
}

/// One of the FMI 3.0 getters of types the FMU may have no variable of.
unsafe fn typed_getter<M: Model>(
    d: &mut Driver<Fmi3<M>>,
    e: &mut Entropy,
    c: *mut c_void,
) -> (&'static str, c_int) {
    let vrs = typed_vrs(d, e, &d.v.reals);
    let (p, n) = (vrs.as_ptr(), vrs.len());
    let nv = if e.chance(16) { n + 1 } else { n };
    let mut buffer = vec![0u64; nv + 1];
    let out = buffer.as_mut_ptr();
    unsafe {
        match e.below(11) {
            0 => named!(fmi3GetFloat32::<M>(c, p, n, out.cast(), nv)),
            1 => named!(fmi3GetInt8::<M>(c, p, n, out.cast(), nv)),
            2 => named!(fmi3GetUInt8::<M>(c, p, n, out.cast(), nv)),
            3 => named!(fmi3GetInt16::<M>(c, p, n, out.cast(), nv)),
            4 => named!(fmi3GetUInt16::<M>(c, p, n, out.cast(), nv)),
            5 => named!(fmi3GetUInt32::<M>(c, p, n, out.cast(), nv)),
            6 => named!(fmi3GetInt64::<M>(c, p, n, out.cast(), nv)),
            7 => named!(fmi3GetUInt64::<M>(c, p, n, out.cast(), nv)),
            8 => named!(fmi3GetString::<M>(c, p, n, out.cast(), nv)),
            9 => {
                let mut sizes = vec![0usize; nv + 1];
                let s = f3::fmi3GetBinary::<M>(c, p, n, sizes.as_mut_ptr(), out.cast(), nv);
                ("fmi3GetBinary", s)
            }
            _ => named!(fmi3GetClock::<M>(c, p, n, out.cast())),
        }
    }
}

/// One of the FMI 3.0 setters of types without a settable variable.
unsafe fn typed_setter<M: Model>(
    d: &mut Driver<Fmi3<M>>,
    e: &mut Entropy,
    c: *mut c_void,
) -> (&'static str, c_int) {
    let vrs = typed_vrs(d, e, &d.v.settable);
    let (p, n) = (vrs.as_ptr(), vrs.len());
    let nv = if e.chance(16) { n + 1 } else { n };
    let strings = vec![c"x".as_ptr(); nv + 1];
    let buffer = vec![1u64; nv + 1];
    let input = buffer.as_ptr();
    unsafe {
        match e.below(13) {
            0 => named!(fmi3SetFloat32::<M>(c, p, n, input.cast(), nv)),
            1 => named!(fmi3SetInt8::<M>(c, p, n, input.cast(), nv)),
            2 => named!(fmi3SetUInt8::<M>(c, p, n, input.cast(), nv)),
            3 => named!(fmi3SetInt16::<M>(c, p, n, input.cast(), nv)),
            4 => named!(fmi3SetUInt16::<M>(c, p, n, input.cast(), nv)),
            5 => named!(fmi3SetInt32::<M>(c, p, n, input.cast(), nv)),
            6 => named!(fmi3SetUInt32::<M>(c, p, n, input.cast(), nv)),
            7 => named!(fmi3SetInt64::<M>(c, p, n, input.cast(), nv)),
            8 => named!(fmi3SetUInt64::<M>(c, p, n, input.cast(), nv)),
            9 => named!(fmi3SetBoolean::<M>(c, p, n, input.cast(), nv)),
            10 => named!(fmi3SetString::<M>(c, p, n, strings.as_ptr(), nv)),
            11 => {
                let sizes = vec![1usize; nv + 1];
                let values = vec![c"x".as_ptr() as *const u8; nv + 1];
                let s = f3::fmi3SetBinary::<M>(c, p, n, sizes.as_ptr(), values.as_ptr(), nv);
                ("fmi3SetBinary", s)
            }
            _ => named!(fmi3SetClock::<M>(c, p, n, input.cast())),
        }
    }
}

/// One of the FMI 3.0 functions of capabilities the FMU does not have, with valid arguments.
unsafe fn unsupported<M: Model>(e: &mut Entropy, c: *mut c_void) -> (&'static str, c_int) {
    let vr = [1u32, 2];
    let mut f = [0.0f64; 4];
    let mut u = [0u64; 4];
    let mut z = [0usize; 4];
    let mut q = [0 as c_int; 4];
    let mut b = [0u8; 4];
    let seed = [1.0f64; 2];
    let fp = f.as_mut_ptr();
    let v = vr.as_ptr();
    let um = u.as_mut_ptr();
    let up = um as *const u64;
    let zp = z.as_mut_ptr();
    let qp = q.as_mut_ptr();
    unsafe {
        match e.below(24) {
            0 => named!(fmi3GetNumberOfVariableDependencies::<M>(c, 1, zp)),
            1 => {
                let mut deps = [0u32; 4];
                let s =
                    f3::fmi3GetVariableDependencies::<M>(c, 1, zp, deps.as_mut_ptr(), zp, qp, 0);
                ("fmi3GetVariableDependencies", s)
            }
            2 => named!(fmi3GetDirectionalDerivative::<M>(
                c,
                v,
                1,
                v,
                1,
                seed.as_ptr(),
                1,
                fp,
                1,
            )),
            3 => named!(fmi3GetAdjointDerivative::<M>(
                c,
                v,
                1,
                v,
                1,
                seed.as_ptr(),
                1,
                fp,
                1,
            )),
            4 => named!(fmi3EnterConfigurationMode::<M>(c)),
            5 => named!(fmi3ExitConfigurationMode::<M>(c)),
            6 => named!(fmi3GetIntervalDecimal::<M>(c, v, 2, fp, qp)),
            7 => named!(fmi3GetIntervalFraction::<M>(c, v, 2, um, um, qp)),
            8 => named!(fmi3GetShiftDecimal::<M>(c, v, 2, fp)),
            9 => named!(fmi3GetShiftFraction::<M>(c, v, 2, um, um)),
            10 => named!(fmi3SetIntervalDecimal::<M>(c, v, 2, fp)),
            11 => named!(fmi3SetIntervalFraction::<M>(c, v, 2, up, up)),
            12 => named!(fmi3SetShiftDecimal::<M>(c, v, 2, fp)),
            13 => named!(fmi3SetShiftFraction::<M>(c, v, 2, up, up)),
            14 => named!(fmi3EvaluateDiscreteStates::<M>(c)),
            15 => named!(fmi3EnterContinuousTimeMode::<M>(c)),
            16 => {
                let (p0, p1) = b.split_at_mut(1);
                named!(fmi3CompletedIntegratorStep::<M>(
                    c,
                    1,
                    p0.as_mut_ptr(),
                    p1.as_mut_ptr()
                ),)
            }
            17 => named!(fmi3SetTime::<M>(c, e.pick(&[0.0, f64::NAN]))),
            18 => named!(fmi3SetContinuousStates::<M>(c, fp, 4)),
            19 => named!(fmi3GetContinuousStateDerivatives::<M>(c, fp, 4)),
            20 => named!(fmi3GetEventIndicators::<M>(c, fp, 4)),
            21 => named!(fmi3GetContinuousStates::<M>(c, fp, 4)),
            22 => named!(fmi3GetNominalsOfContinuousStates::<M>(c, fp, 4)),
            _ => match e.below(3) {
                0 => named!(fmi3GetNumberOfEventIndicators::<M>(c, zp)),
                1 => named!(fmi3GetNumberOfContinuousStates::<M>(c, zp)),
                _ => named!(fmi3ActivateModelPartition::<M>(c, 1, 0.0)),
            },
        }
    }
}
