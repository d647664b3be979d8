//! What hostile C masters did to the FMI 3.0 ABI, each now handled as FMI 2.0 handles it
//! (docs/robustness.md, "Hostile importers"): fmi3FreeInstance from inside intermediateUpdate
//! and from inside the logger, fmi3SetDebugLogging with counts the array does not have,
//! fmi3GetFloat64 with a count far beyond a short array, and a master that adds up its steps
//! and continues from lastSuccessfulTime after each early return. Each test names what the FMU
//! did before and checks what it does now.

#![allow(clippy::missing_safety_doc)]

mod common;

use common::alloc::{allocations_in, retained_by};
use common::{ERROR, Log, OK, md};
use fmi_layer::fmi3 as f3;
use fmi_test_support::fmi3::{Answer, assert_refused, log_message};

/// The model under test, through the layer's generic FMI 3.0 functions.
type Model = brakegroan::model::BrakeGroanModel;
type Fmu3 = fmi_test_support::fmi3::Fmu3<Model>;
use std::ffi::{CString, c_char, c_int, c_void};
use std::ptr::null;
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

const SLIP_LINE: f64 = 76.8 / (0.12 * 0.6);

/// The AT release force of the paper, sampled at the communication point.
fn paper_force(t: f64) -> f64 {
    SLIP_LINE + 15.0 - 30.0 * (t / 0.4).tanh()
}

// ------------------------------------------------------------------------------------------
// fmi3FreeInstance from inside the importer's callbacks.

/// An importer whose callbacks free the instance: from the first intermediate update, or from
/// the first message of status Error.
struct Freeing {
    log: Log,
    c: AtomicUsize,
    from_update: bool,
    frees: AtomicUsize,
}

impl Freeing {
    fn free_once(&self) {
        let c = self.c.swap(0, SeqCst);
        if c != 0 {
            self.frees.fetch_add(1, SeqCst);
            unsafe { f3::fmi3FreeInstance::<Model>(c as *mut c_void) };
        }
    }
}

unsafe extern "C" fn freeing_logger(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let freeing = unsafe { &*(env as *const Freeing) };
    unsafe {
        log_message(
            &freeing.log as *const Log as *mut c_void,
            status,
            category,
            message,
        )
    };
    if !freeing.from_update && status == ERROR {
        freeing.free_once();
    }
}

unsafe extern "C" fn freeing_update(
    env: *mut c_void,
    _time: f64,
    _set_requested: u8,
    _get_allowed: u8,
    _step_finished: u8,
    _can_return_early: u8,
    _early_return_requested: *mut u8,
    _early_return_time: *mut f64,
) {
    let freeing = unsafe { &*(env as *const Freeing) };
    if freeing.from_update {
        freeing.free_once();
    }
}

/// Instantiates with the freeing callbacks, starts the AT release, and runs `provoke` on the
/// instance (which the callbacks free from inside). Returns the status `provoke` got and the
/// number of frees the callbacks made.
fn freed_from_inside(from_update: bool, provoke: fn(*mut c_void) -> c_int) -> (c_int, usize) {
    let freeing = Box::new(Freeing {
        log: Log::default(),
        c: AtomicUsize::new(0),
        from_update,
        frees: AtomicUsize::new(0),
    });
    let token = CString::new(md::GUID).unwrap();
    let c = unsafe {
        f3::fmi3InstantiateCoSimulation::<Model>(
            c"hostile3".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            &*freeing as *const Freeing as *mut c_void,
            Some(freeing_logger),
            Some(freeing_update),
        )
    };
    assert!(!c.is_null());
    let inputs = [paper_force(0.0), 76.8, 0.0];
    unsafe {
        assert_eq!(
            f3::fmi3EnterInitializationMode::<Model>(c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        let vrs = md::group::INPUTS;
        assert_eq!(
            f3::fmi3SetFloat64::<Model>(c, vrs.as_ptr(), 3, inputs.as_ptr(), 3),
            OK
        );
        assert_eq!(f3::fmi3ExitInitializationMode::<Model>(c), OK);
    }
    freeing.c.store(c as usize, SeqCst);
    let status = provoke(c);
    (status, freeing.frees.load(SeqCst))
}

/// One long step of the AT release: the pads break away inside it (an intermediate update).
fn long_step(c: *mut c_void) -> c_int {
    let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    let force = [paper_force(0.0) - 30.0];
    unsafe {
        let vr = md::vr::BRAKE_NORMAL_FORCE;
        assert_eq!(
            f3::fmi3SetFloat64::<Model>(c, &vr, 1, force.as_ptr(), 1),
            OK
        );
        f3::fmi3DoStep::<Model>(
            c,
            0.0,
            0.2,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    }
}

/// A refused call: a step from a time that is not the FMU's.
fn refused_step(c: *mut c_void) -> c_int {
    let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe {
        f3::fmi3DoStep::<Model>(
            c,
            5.0,
            1e-3,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    }
}

/// Before (finding 1): fmi3FreeInstance from inside intermediateUpdate freed the instance under
/// the running fmi3DoStep (heap use after free; `free(): corrupted unsorted chunks`), and from
/// inside the logger during a refused call it wrote into the freed instance. Now the free is
/// deferred until the call returns, as in FMI 2.0: the call completes, and everything the
/// instance held is released afterwards (nothing retained, nothing freed twice).
#[test]
fn free_instance_from_inside_a_callback_is_deferred_until_the_call_returns() {
    for (from_update, provoke, expected) in [
        (true, long_step as fn(*mut c_void) -> c_int, OK),
        (false, refused_step as fn(*mut c_void) -> c_int, ERROR),
    ] {
        // Warm-up: what the layer keeps for the process on its first use (the panic hook,
        // the registry of live instances) is not the instance's.
        drop(Fmu3::running(&[2.0 * SLIP_LINE, 76.8, 0.0], false, None));
        let mut outcome = (-1, 0);
        let retained = retained_by(|| outcome = freed_from_inside(from_update, provoke));
        assert_eq!(outcome, (expected, 1), "from_update = {from_update}");
        // The Freeing box itself is freed inside the closure too: everything is returned.
        assert_eq!(retained, 0, "from_update = {from_update}: bytes left");
    }
}

// ------------------------------------------------------------------------------------------
// fmi3SetDebugLogging with a count the array does not have.

/// Before (finding 2): the categories were collected into a vector reserved for nCategories
/// entries: 1e10 aborted the host (`memory allocation of 160000000000 bytes failed`), and
/// SIZE_MAX panicked with a Rust backtrace on the host's stderr and left the instance dead.
/// Now the names are read one at a time up to the first invalid one, with no allocation from
/// the count, and the instance goes on.
#[test]
fn huge_category_counts_are_read_up_to_the_first_invalid_entry() {
    let fmu = Fmu3::running(&[2.0 * SLIP_LINE, 76.8, 0.0], false, None);
    let categories = [c"logEvents".as_ptr(), null()];
    let mut allocations = Vec::new();
    for n in [2, 10_000_000_000usize, usize::MAX] {
        let mut status = OK;
        allocations.push(allocations_in(|| {
            status = unsafe { f3::fmi3SetDebugLogging::<Model>(fmu.c, 1, n, categories.as_ptr()) };
        }));
        assert_refused(&fmu, status, "fmi3SetDebugLogging", &["categories[1]"]);
    }
    assert!(
        allocations.iter().all(|&a| a == allocations[0]),
        "{allocations:?}"
    );
    fmu.ok(unsafe { f3::fmi3SetDebugLogging::<Model>(fmu.c, 1, 1, categories.as_ptr()) });
    fmu.ok(fmu.step(0.0, 1e-3).status);
}

// ------------------------------------------------------------------------------------------
// fmi3GetFloat64 with a count beyond the array.

/// `n` elements of `T` ending exactly where an inaccessible page begins: reading one element
/// past them faults (the test process dies), so a test passing is a proof that nothing beyond
/// them was read.
struct Fenced<T> {
    base: *mut c_void,
    len: usize,
    at: *mut T,
}

impl<T: Copy> Fenced<T> {
    fn new(values: &[T]) -> Fenced<T> {
        let page = 4096 * 4;
        unsafe {
            let base = libc::mmap(
                std::ptr::null_mut(),
                2 * page,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(base, libc::MAP_FAILED);
            assert_eq!(
                libc::mprotect(base.byte_add(page), page, libc::PROT_NONE),
                0
            );
            let at = (base.byte_add(page) as *mut T).sub(values.len());
            std::ptr::copy_nonoverlapping(values.as_ptr(), at, values.len());
            Fenced {
                base,
                len: 2 * page,
                at,
            }
        }
    }
}

impl<T> Drop for Fenced<T> {
    fn drop(&mut self) {
        unsafe { libc::munmap(self.base, self.len) };
    }
}

/// Before (finding 4): fmi3GetFloat64 looked for `time` among all nValueReferences first, so
/// a count of 1e9 over a two-element array whose second reference is unknown read far past the
/// array. Now the references are read in order, as fmi2GetReal reads them, up to the first
/// unknown one, which is refused by number.
#[test]
fn a_huge_count_over_a_short_array_stops_at_the_first_unknown_reference() {
    let fmu = Fmu3::running(&[2.0 * SLIP_LINE, 76.8, 0.0], false, None);
    fmu.ok(fmu.step(0.0, 1e-3).status);
    let expected = fmu.get(&[md::vr::SLIP_VELOCITY])[0];
    for first in [md::vr::SLIP_VELOCITY, f3::TIME_VALUE_REFERENCE] {
        let vrs = Fenced::new(&[first, 999_999u32]);
        let values = Fenced::new(&[f64::NAN; 2]);
        let n = 1_000_000_000;
        let status = unsafe { f3::fmi3GetFloat64::<Model>(fmu.c, vrs.at, n, values.at, n) };
        assert_refused(&fmu, status, "fmi3GetFloat64", &["999999"]);
        let got = unsafe { *values.at };
        let want = if first == f3::TIME_VALUE_REFERENCE {
            1e-3
        } else {
            expected
        };
        assert_eq!(got, want, "first reference {first}");
    }
}

// ------------------------------------------------------------------------------------------
// lastSuccessfulTime in the importer's frame.

/// Before (finding 7): lastSuccessfulTime was the FMU's own clock. A master that adds up its
/// steps (`t += h`) passed currentCommunicationPoint = 0.22000000000000017 and got an early
/// return at lastSuccessfulTime = 0.22000000000000006, before the point it passed. Now it is
/// reported in the importer's frame: the point passed plus the time the FMU advanced, never
/// before the point passed and never past the step's end, and the master continues from it.
/// (FMI 3.0 section 4.2.1, fmi3DoStep: lastSuccessfulTime is the time up to which the FMU
/// computed, within [currentCommunicationPoint, currentCommunicationPoint +
/// communicationStepSize].)
#[test]
fn last_successful_time_is_in_the_frame_of_a_master_adding_up_its_steps() {
    let h = 1e-3;
    let fmu = Fmu3::running(
        &[paper_force(0.0), 76.8, 0.0],
        true,
        Some(Answer::ReturnEarly),
    );
    let mut t = 0.0f64;
    let mut returns = 0;
    while t < 0.5 {
        fmu.ok(fmu.set(&[md::vr::BRAKE_NORMAL_FORCE], &[paper_force(t)]));
        let s = fmu.step(t, h);
        fmu.ok(s.status);
        let last = s.last_successful_time;
        assert!(
            last >= t && last <= t + h,
            "passed {t}, step {h}: lastSuccessfulTime {last}"
        );
        if s.early_return {
            returns += 1;
            t = last;
        } else {
            assert_eq!(last, t + h, "a full step ends at the point plus the step");
            t += h;
        }
    }
    assert!(returns >= 8, "{returns} early returns");
}
