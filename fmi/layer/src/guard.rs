//! The guard around every C-ABI call of both FMI versions: the instance pointer and the model's
//! identity checked before anything is read through it, re-entrant calls refused (and a free
//! from inside a call deferred until the call returns), `catch_unwind` with a panic hook that
//! stays quiet inside the layer's calls, and the one place where a component is allocated and
//! freed. The FMI 2.0 and 3.0 modules translate their arguments and name their functions; the
//! rest is here.

use crate::abi::States;
use crate::abi::panic_message;
use crate::description::ModelDescription;
use crate::instance::Instance;
use crate::log::{Category, Logger, Status};
use crate::model::Model;
use std::cell::Cell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
use std::sync::{Mutex, Once};

/// The version-specific part of a component, and what the guard needs to know of its ABI.
pub(crate) trait Abi: Send + 'static {
    /// Opens the component: tells a component of this layer and ABI from anything else. The
    /// model is told apart by [`Header::model`].
    const MAGIC: u64;
    /// The prefix of the ABI's function names ("fmi2").
    const PREFIX: &'static str;
    /// The capability flags `canGetAndSetFMUstate` and `canSerializeFMUstate` as the ABI's
    /// standard spells them (FMI 3.0 writes `FMUState`).
    const FMU_STATE_FLAGS: [&'static str; 2];
}

/// The optional capability of the modelDescription a call needs: the same flags in both FMI
/// versions, checked here for both, so that a model lacking one is refused by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    Nothing,
    /// Getting, setting and freeing FMU states.
    FmuState,
    /// Serializing FMU states, which needs the states themselves too.
    SerializedFmuState,
}

/// The flag `needs` names when the model does not declare it: the get-and-set flag first,
/// since a serialized state is a state.
fn missing_capability<M: Model, X: Abi>(needs: Needs) -> Option<&'static str> {
    let capabilities = &M::description().capabilities;
    let [get_and_set, serialize] = X::FMU_STATE_FLAGS;
    match needs {
        Needs::Nothing => None,
        _ if !capabilities.can_get_and_set_fmu_state => Some(get_and_set),
        Needs::SerializedFmuState if !capabilities.can_serialize_fmu_state => Some(serialize),
        Needs::FmuState | Needs::SerializedFmuState => None,
    }
}

/// The first fields of every component, in a fixed layout that does not depend on the model:
/// what a call may read through a pointer before it knows whose instance it is. Two libraries
/// built on this layer in one process (BrakeGroan and HydraulicBrake in one SSP) share it, so
/// each recognises the other's instances and refuses them.
#[repr(C)]
pub(crate) struct Header {
    magic: u64,
    /// The model whose library made the instance: the address of its static description,
    /// unique per model and per loaded library.
    model: *const ModelDescription,
    /// While a call runs: where it entered the stack (an address in its frame); 0 when idle.
    /// The busy flag of the re-entrancy check, and what the panic hook recognises a panic of
    /// this call by. Atomic only because the hook reads it from whichever thread panics.
    entry: AtomicUsize,
    /// The instance was freed from inside a call: that call frees it when it returns.
    free_pending: AtomicBool,
    /// A refusal is being logged through the guard logger: a logger that calls back again from
    /// that message is refused silently, so the nesting ends there.
    refusing: AtomicBool,
    /// Logs an error through this instance's guard logger: a function of the library that made
    /// the instance, so that a foreign library's call can report through it.
    report: unsafe extern "C" fn(*const Header, *const c_char),
}

/// A component: the header, a copy of the logger for refusals that must not touch the instance
/// (re-entrant and foreign calls), and the parts a call works on. Its fields are reached
/// through the raw pointer one at a time, never as one `&mut Component`, so that a re-entrant
/// call reading the header aliases nothing the outer call holds.
#[repr(C)]
struct Component<M: Model, X: Abi> {
    header: Header,
    guard: Option<Box<dyn Logger>>,
    parts: Parts<M, X>,
}

/// What a call of the ABI works on.
pub(crate) struct Parts<M: Model, X> {
    pub instance: Instance<M>,
    /// The FMU states the instance handed out (freed with it).
    pub states: States<M>,
    /// The ABI's own per-instance data.
    pub abi: X,
}

unsafe extern "C" fn report<M: Model, X: Abi>(header: *const Header, message: *const c_char) {
    let _ = catch_unwind(|| unsafe {
        let component = header as *const Component<M, X>;
        let refusing = &(*header).refusing;
        if refusing.swap(true, Relaxed) {
            return;
        }
        if let (Some(logger), Ok(text)) = (&(*component).guard, CStr::from_ptr(message).to_str()) {
            logger.log(Status::Error, Category::StatusError.name(), text);
        }
        refusing.store(false, Relaxed);
    });
}

/// How a pointer passed as an instance checks out.
enum Found<M: Model, X: Abi> {
    Ours(*mut Component<M, X>),
    /// A component of this layer and ABI, made by another model's library.
    Foreign(*const Header),
    Unknown,
}

/// Reads the header behind `c` one field at a time, never taking it for a whole component
/// before magic and model passed.
unsafe fn find<M: Model, X: Abi>(c: *mut c_void) -> Found<M, X> {
    let Some(magic) = (unsafe { (c as *const u64).as_ref() }) else {
        return Found::Unknown;
    };
    if *magic != X::MAGIC {
        return Found::Unknown;
    }
    let header = c as *const Header;
    if std::ptr::eq(unsafe { (*header).model }, M::description()) {
        Found::Ours(c as *mut Component<M, X>)
    } else {
        Found::Foreign(header)
    }
}

/// Logs `message` through the guard logger of the component behind `header`.
#[cold]
unsafe fn report_through(header: *const Header, message: &str) {
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    unsafe { ((*header).report)(header, text.as_ptr()) };
}

/// The refusal of an instance made by another model's library.
#[cold]
unsafe fn refuse_foreign<M: Model, X: Abi>(header: *const Header, name: &str) -> Status {
    let d = M::description();
    unsafe {
        report_through(
            header,
            &format!(
                "{}{name}: the instance was made by another FMU's library, not by {}'s \
                 (model {}); refused, the instance is unchanged",
                X::PREFIX,
                d.model_identifier,
                d.guid
            ),
        )
    };
    Status::Error
}

/// Refuses a call that arrived while another call on the same instance runs (from inside the
/// importer's callbacks), through the guard logger: it never touches the running call's parts.
#[cold]
unsafe fn refuse_reentrant<X: Abi>(header: *const Header, name: &str) -> Status {
    unsafe {
        report_through(
            header,
            &format!(
                "{}{name}: called from inside the logger or another callback while another call \
                 on this instance runs; refused (the standard allows no calls on an instance \
                 from its callbacks)",
                X::PREFIX
            ),
        )
    };
    Status::Error
}

/// Allocates a component and registers it with the panic hook; returns the instance pointer.
pub(crate) fn allocate<M: Model, X: Abi>(
    guard: Option<Box<dyn Logger>>,
    instance: Instance<M>,
    abi: X,
) -> *mut c_void {
    let component = Box::new(Component::<M, X> {
        header: Header {
            magic: X::MAGIC,
            model: M::description(),
            entry: AtomicUsize::new(0),
            free_pending: AtomicBool::new(false),
            refusing: AtomicBool::new(false),
            report: report::<M, X>,
        },
        guard,
        parts: Parts {
            instance,
            states: States::<M>::new(),
            abi,
        },
    });
    let entry = &component.header.entry as *const AtomicUsize as usize;
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
    Box::into_raw(component) as *mut c_void
}

/// Runs `body` on the parts behind `c`: refuses NULL, unknown and foreign pointers, refuses a
/// re-entrant call, lets `check` (the ABI's call-sequence rules) refuse, refuses a call that
/// `needs` a capability the modelDescription does not declare, and turns a panic into a fatal
/// status with a message instead of unwinding into the host. A free requested during the call
/// happens when it returns.
#[inline]
pub(crate) unsafe fn call<M: Model, X: Abi>(
    c: *mut c_void,
    name: &str,
    needs: Needs,
    check: impl FnOnce(&Parts<M, X>) -> Result<(), Status>,
    body: impl FnOnce(&mut Parts<M, X>) -> Status,
) -> Status {
    let component = match unsafe { find::<M, X>(c) } {
        Found::Ours(component) => component,
        Found::Foreign(header) => return unsafe { refuse_foreign::<M, X>(header, name) },
        Found::Unknown => return Status::Error,
    };
    // SAFETY: `component` passed magic and model; each field is borrowed on its own.
    let header = unsafe { &(*component).header };
    if header.entry.load(Relaxed) != 0 {
        return unsafe { refuse_reentrant::<X>(header, name) };
    }
    header.entry.store(stack_address(), Relaxed);
    let parts = unsafe { &mut (*component).parts };
    let status = catch_unwind(AssertUnwindSafe(|| {
        if let Err(status) = check(parts) {
            return status;
        }
        match missing_capability::<M, X>(needs) {
            Some(flag) => parts
                .instance
                .refuse(name, &format!("{flag} is false in the modelDescription")),
            None => body(parts),
        }
    }))
    .unwrap_or_else(|payload| {
        parts.instance.fail(
            name,
            &format!("internal error: {}", panic_message(payload.as_ref())),
        )
    });
    header.entry.store(0, Relaxed);
    if header.free_pending.load(Relaxed) {
        unsafe { free_now(component) };
    }
    status
}

/// Frees the instance behind `c`. From inside a call on it (the importer's logger or
/// intermediate-update callback), the free is deferred until that call returns: the importer
/// gave the instance up either way. NULL, unknown and foreign pointers free nothing.
pub(crate) unsafe fn free<M: Model, X: Abi>(c: *mut c_void, name: &str) {
    match unsafe { find::<M, X>(c) } {
        Found::Ours(component) => unsafe {
            let header = &(*component).header;
            if header.entry.load(Relaxed) != 0 {
                header.free_pending.store(true, Relaxed);
            } else {
                free_now(component);
            }
        },
        Found::Foreign(header) => {
            unsafe { refuse_foreign::<M, X>(header, name) };
        }
        Found::Unknown => {}
    }
}

unsafe fn free_now<M: Model, X: Abi>(component: *mut Component<M, X>) {
    let _ = in_call(|| {
        catch_unwind(AssertUnwindSafe(|| unsafe {
            let entry = &(*component).header.entry as *const AtomicUsize as usize;
            let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(k) = live.iter().position(|&e| e == entry) {
                live.swap_remove(k);
            }
            drop(live);
            (*component).header.magic = 0;
            // SAFETY: allocated by `allocate` with Box::into_raw, and no call uses it now.
            drop(Box::from_raw(component));
        }))
    });
}

thread_local! {
    /// Whether this thread is in an instantiation or a free (calls without an instance's
    /// `entry` to mark): the panic hook stays silent then.
    static IN_CALL: Cell<bool> = const { Cell::new(false) };
}

/// The addresses of the `entry` fields of every live instance, for the panic hook (changed when
/// an instance is made or freed, never per call).
pub(crate) static LIVE: Mutex<Vec<usize>> = Mutex::new(Vec::new());

/// How far below a call's entry a panic inside that call is at most (the model's frames and
/// the unwinder's: kilobytes). Another thread's stack is a mapping of its own, megabytes away.
const CALL_DEPTH: usize = 1 << 20;

/// An address in the caller's stack frame.
#[inline(always)]
pub(crate) fn stack_address() -> usize {
    let marker = 0u8;
    std::hint::black_box(&marker) as *const u8 as usize
}

/// Whether the panicking thread is inside one of the layer's calls: a live instance's call
/// entered the stack just above the panic, or the thread is instantiating or freeing. The
/// per-call mark is the re-entrancy flag's one store: no thread-local lookup per call.
fn panicking_inside_a_call() -> bool {
    if IN_CALL.with(Cell::get) {
        return true;
    }
    let here = stack_address();
    // try_lock: a panic while the list is held (while instantiating, marked above) never waits.
    let Ok(live) = LIVE.try_lock() else {
        return false;
    };
    live.iter().any(|&entry| {
        // SAFETY: the list holds the entries of live components only; a component leaves it
        // under this lock before it is freed.
        let at = unsafe { &*(entry as *const AtomicUsize) }.load(Relaxed);
        at != 0 && here < at && at - here < CALL_DEPTH
    })
}

/// Installs, once, a panic hook that is silent for panics inside the layer's calls (each is
/// caught and reported through the importer's logger as a fatal status) and hands every other
/// panic to the hook that was installed before, so a Rust host's own panics print as before.
pub(crate) fn install_quiet_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !panicking_inside_a_call() {
                previous(info);
            }
        }));
    });
}

/// Runs `f` with this thread marked as inside a layer call, restoring the mark afterwards.
pub(crate) fn in_call<R>(f: impl FnOnce() -> R) -> R {
    IN_CALL.with(|flag| {
        let outer = flag.replace(true);
        let result = f();
        flag.set(outer);
        result
    })
}

/// What the importer asked an instantiation for, read from either ABI's arguments.
pub(crate) struct Request<'a> {
    /// The instantiating function's name, without the prefix.
    pub function: &'static str,
    /// The instance name; refused when empty.
    pub instance_name: &'a str,
    /// Why an empty name is refused, in the ABI's words (what it takes for empty).
    pub empty_name: &'static str,
    /// The ABI's own refusal of its other arguments, if any.
    pub refusal: Option<String>,
    /// The GUID or instantiation token, `None` when NULL or not UTF-8, and the argument's name.
    pub token: (Option<&'a str>, &'static str),
}

impl Request<'_> {
    /// Why the request is refused, in order: the name, the ABI's own rules, the token.
    fn problem(self, d: &ModelDescription) -> Option<String> {
        let (token, token_name) = self.token;
        if self.instance_name.is_empty() {
            Some(self.empty_name.to_string())
        } else if self.refusal.is_some() {
            self.refusal
        } else if token == Some(d.guid) {
            None
        } else {
            Some(format!(
                "{token_name} {} does not match this binary's {}: the modelDescription.xml and \
                 binary are of different versions",
                token.unwrap_or("(NULL)"),
                d.guid
            ))
        }
    }
}

/// Makes an instance for `request`, or refuses it through `logger` (NULL returned): the one
/// instantiation of both ABIs. `guard` is the logger for refusals that must not touch the
/// instance; `abi` makes the ABI's own part once the request passed.
pub(crate) fn make<M: Model, X: Abi>(
    names: &'static crate::instance::FunctionNames,
    (logger, guard): (Box<dyn Logger>, Option<Box<dyn Logger>>),
    logging_on: bool,
    request: Request,
    abi: impl FnOnce(&Instance<M>) -> X,
) -> Option<*mut c_void> {
    let instance = Instance::<M>::new(names, logger, logging_on);
    let function = request.function;
    if let Some(problem) = request.problem(M::description()) {
        instance.refuse(function, &problem);
        return None;
    }
    let abi = abi(&instance);
    Some(allocate::<M, X>(guard, instance, abi))
}

/// An instantiation: the quiet panic hook installed, the thread marked, panics caught.
pub(crate) fn instantiate(make: impl FnOnce() -> Option<*mut c_void>) -> *mut c_void {
    install_quiet_panic_hook();
    in_call(|| catch_unwind(AssertUnwindSafe(make)))
        .ok()
        .flatten()
        .unwrap_or(std::ptr::null_mut())
}

#[cfg(test)]
mod tests {
    use super::{LIVE, in_call, install_quiet_panic_hook, stack_address};
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

    #[test]
    fn panics_inside_calls_are_silent_and_others_reach_the_previous_hook() {
        static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());
        std::panic::set_hook(Box::new(|info| {
            let text = info.payload().downcast_ref::<&str>().copied().unwrap_or("");
            SEEN.lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(text.into());
        }));
        install_quiet_panic_hook();
        let inside = in_call(|| std::panic::catch_unwind(|| panic!("inside a call")));
        // An instance's call, marked as calls mark it: the entry's stack address.
        static ENTRY: AtomicUsize = AtomicUsize::new(0);
        LIVE.lock()
            .unwrap()
            .push(&ENTRY as *const AtomicUsize as usize);
        ENTRY.store(stack_address(), Relaxed);
        let marked = std::panic::catch_unwind(|| panic!("inside a marked call"));
        ENTRY.store(0, Relaxed);
        let outside = std::panic::catch_unwind(|| panic!("outside"));
        LIVE.lock().unwrap().clear();
        let _ = std::panic::take_hook();
        assert!(inside.is_err() && marked.is_err() && outside.is_err());
        let seen = SEEN.lock().unwrap().clone();
        assert!(seen.iter().any(|s| s == "outside"), "{seen:?}");
        assert!(!seen.iter().any(|s| s.starts_with("inside")), "{seen:?}");
    }
}
