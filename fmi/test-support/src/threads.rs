//! Instances are independent: runs stepped in several threads at once give, bit for bit, what
//! the same runs give one after the other. A [`Scenario`] says what a run sets and reads;
//! [`run_fmi2`] and [`run_fmi3`] drive it through either C ABI and keep its [`Outcome`], and
//! [`sequential_then_threaded`] runs a set of scenarios both ways and compares.

use crate::fmi2::{Fmi2Exports, Fmu, OK};
use crate::fmi3::Fmu3;
use fmi_layer::Model;
use fmi_layer::fmi3 as f3;
use std::ffi::CStr;
use std::fmt::Debug;
use std::sync::{Arc, Barrier};

/// A Real input as a scenario sets it before a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Input {
    pub vr: u32,
    pub value: f64,
    /// The first derivative over the step (FMI 2.0's fmi2SetRealInputDerivatives); `None`:
    /// none set. FMI 3.0 Co-Simulation has no input derivatives: its runs hold the value.
    pub slope: Option<f64>,
}

/// One run of an FMU: its parameters, inputs, steps and what is read from it.
pub trait Scenario: Copy + Debug + Send + 'static {
    /// The log categories switched on (fmi2SetDebugLogging / fmi3SetDebugLogging).
    const LOG_CATEGORIES: &'static [&'static CStr];
    /// The Real outputs read after every step.
    const OUTPUTS: &'static [u32];
    /// The Integer outputs read once at the end.
    const INTEGER_OUTPUTS: &'static [u32];

    /// Parameters set in initialization mode.
    fn parameters(&self) -> Vec<(u32, f64)>;
    /// The Real inputs set in initialization mode (value references, values).
    fn start_inputs(&self) -> (&'static [u32], Vec<f64>);
    /// The inputs set before the step from `t`.
    fn inputs(&self, t: f64) -> Vec<Input>;
    fn step_size(&self) -> f64;
    fn steps(&self) -> usize;
}

/// What a run produced: an FNV-1a hash of every output bit of every step, the bits of the last
/// outputs, the Integer outputs at the end and the texts of the messages logged.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub hash: u64,
    pub last: Vec<u64>,
    pub integers: Vec<i32>,
    pub events: Vec<String>,
}

impl Default for Outcome {
    fn default() -> Self {
        Outcome {
            hash: 0xcbf2_9ce4_8422_2325,
            last: Vec::new(),
            integers: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl Outcome {
    /// The outputs of `s`'s steps: `step(t, h, inputs)` sets the inputs, steps from `t` by `h`
    /// and returns the outputs after the step.
    pub fn of_steps<S: Scenario>(
        s: &S,
        mut step: impl FnMut(f64, f64, &[Input]) -> Vec<f64>,
    ) -> Self {
        let mut outcome = Outcome::default();
        let h = s.step_size();
        for k in 0..s.steps() {
            let t = k as f64 * h;
            outcome.record(&step(t, h, &s.inputs(t)));
        }
        outcome
    }

    /// Adds one step's outputs to the hash; they are the last ones so far.
    pub fn record(&mut self, outputs: &[f64]) {
        for v in outputs {
            for b in v.to_bits().to_le_bytes() {
                self.hash = (self.hash ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
            }
        }
        self.last = outputs.iter().map(|v| v.to_bits()).collect();
    }
}

/// Runs `s` through FMU `E`'s FMI 2.0 exports in an instance named `name`.
pub fn run_fmi2<E: Fmi2Exports, S: Scenario>(s: S, name: &str) -> Outcome {
    let name = std::ffi::CString::new(name).unwrap();
    let fmu = Fmu::<E>::named(&name, Some(c"file:///tmp/"));
    fmu.ok(fmu.set_debug_logging(true, S::LOG_CATEGORIES));
    fmu.ok(fmu.setup());
    for (vr, value) in s.parameters() {
        fmu.ok(fmu.set(&[vr], &[value]));
    }
    let f = E::FUNCTIONS;
    fmu.ok(unsafe { (f.enter_initialization_mode)(fmu.c) });
    let (vrs, values) = s.start_inputs();
    fmu.ok(fmu.set(vrs, &values));
    fmu.ok(unsafe { (f.exit_initialization_mode)(fmu.c) });
    let mut outcome = Outcome::of_steps(&s, |t, h, inputs| {
        for input in inputs {
            fmu.ok(fmu.set(&[input.vr], &[input.value]));
            if let Some(slope) = input.slope {
                let status =
                    unsafe { (f.set_real_input_derivatives)(fmu.c, &input.vr, 1, &1, &slope) };
                fmu.ok(status);
            }
        }
        fmu.ok(fmu.step(t, h));
        fmu.get(S::OUTPUTS)
    });
    let n = S::INTEGER_OUTPUTS.len();
    if n > 0 {
        outcome.integers = vec![0; n];
        let vrs = S::INTEGER_OUTPUTS.as_ptr();
        fmu.ok(unsafe { (f.get_integer)(fmu.c, vrs, n, outcome.integers.as_mut_ptr()) });
    }
    fmu.ok(unsafe { (f.terminate)(fmu.c) });
    outcome.events = fmu.take_messages().into_iter().map(|m| m.text).collect();
    outcome
}

/// Runs `s` through the layer's FMI 3.0 functions for model `M`; input derivatives are left
/// out (the inputs are held over each step).
pub fn run_fmi3<M: Model, S: Scenario>(s: S) -> Outcome {
    let fmu = Fmu3::<M>::new(false, false, None);
    fmu.ok(fmu.set_debug_logging(true, S::LOG_CATEGORIES));
    fmu.ok(unsafe { f3::fmi3EnterInitializationMode::<M>(fmu.c, 0, 0.0, 0.0, 0, 0.0) });
    for (vr, value) in s.parameters() {
        fmu.ok(fmu.set(&[vr], &[value]));
    }
    let (vrs, values) = s.start_inputs();
    fmu.ok(fmu.set(vrs, &values));
    fmu.ok(unsafe { f3::fmi3ExitInitializationMode::<M>(fmu.c) });
    let mut outcome = Outcome::of_steps(&s, |t, h, inputs| {
        for input in inputs {
            fmu.ok(fmu.set(&[input.vr], &[input.value]));
        }
        let step = fmu.step(t, h);
        assert_eq!((step.status, step.early_return), (OK, false), "{step:?}");
        fmu.get(S::OUTPUTS)
    });
    let n = S::INTEGER_OUTPUTS.len();
    if n > 0 {
        outcome.integers = vec![0; n];
        let (vrs, values) = (S::INTEGER_OUTPUTS.as_ptr(), outcome.integers.as_mut_ptr());
        fmu.ok(unsafe { f3::fmi3GetInt32::<M>(fmu.c, vrs, n, values, n) });
    }
    fmu.ok(unsafe { f3::fmi3Terminate::<M>(fmu.c) });
    outcome.events = fmu.take_messages().into_iter().map(|m| m.text).collect();
    outcome
}

/// Runs `run(scenario, k)` for every scenario one after the other, then each in a thread of its
/// own, the threads released together by a barrier; asserts that each threaded outcome equals
/// its sequential one and that the scenarios' outcomes differ from each other (the comparison
/// is not vacuous). Returns the sequential outcomes.
pub fn sequential_then_threaded<S, O>(scenarios: &[S], run: fn(S, usize) -> O) -> Vec<O>
where
    S: Copy + Debug + Send + 'static,
    O: PartialEq + Debug + Send + 'static,
{
    let sequential: Vec<O> = scenarios
        .iter()
        .enumerate()
        .map(|(k, &s)| run(s, k))
        .collect();
    for (i, a) in sequential.iter().enumerate() {
        for b in &sequential[i + 1..] {
            assert_ne!(a, b, "two scenarios gave the same outcome");
        }
    }
    let barrier = Arc::new(Barrier::new(scenarios.len()));
    let threads: Vec<_> = scenarios
        .iter()
        .enumerate()
        .map(|(k, &s)| {
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                barrier.wait();
                run(s, k)
            })
        })
        .collect();
    let threaded: Vec<O> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    for ((s, a), b) in scenarios.iter().zip(&sequential).zip(&threaded) {
        assert_eq!(
            a, b,
            "{s:?}: the threaded run differs from the sequential one"
        );
    }
    sequential
}
