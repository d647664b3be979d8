//! One instance of a model, independent of the FMI version: its phase, clock, input
//! derivatives, logging and FMU states around the model's physics. An ABI module translates C
//! calls into these methods after checking the call sequence with its own phase table; every
//! refusal is logged here with a message that names the call.

use crate::description::{Causality, ModelDescription, Variability, VariableKind};
use crate::log::{Category, CategoryRefusal, LogFilter, Logger, Silent, Status};
use crate::model::{EventSink, Flow, Model, SetReals, StepError};
use crate::phase::Phase;
use crate::state::FmuState;

/// Communication points agree when they differ by less than this fraction of the step (plus a
/// few ulps).
const TIME_TOLERANCE: f64 = 1e-6;

/// Time as `base + steps * step`: exact for a constant step, rebased when the step changes, so
/// it never accumulates rounding over a run. Masters compute their time either way: as
/// `start + n h`, or by adding up their steps (`t += h`), which drifts from `n h` by rounding
/// (0.18 h after 1e8 steps of 1e-5 s). The clock adds up the steps too, exactly as such a
/// master does, and accepts a communication point that agrees with either.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clock {
    base: f64,
    step: f64,
    steps: u64,
    /// `start + h1 + h2 + ...` added up in floating point, step by step.
    summed: f64,
}

impl Clock {
    fn at(start: f64) -> Self {
        Clock {
            base: start,
            step: 0.0,
            steps: 0,
            summed: start,
        }
    }

    /// Whether `t` is this clock's current time for a step `h`, as `start + n h` or as the sum.
    #[inline]
    fn is_now(&self, now: f64, t: f64, h: f64) -> bool {
        Clock::matches(now, t, h) || Clock::matches(self.summed, t, h)
    }

    #[inline]
    fn now(&self) -> f64 {
        self.base + self.steps as f64 * self.step
    }

    #[inline]
    fn advance(&mut self, h: f64) {
        if h != self.step {
            *self = Clock {
                base: self.now(),
                step: h,
                steps: 0,
                summed: self.summed,
            };
        }
        self.steps += 1;
        self.summed += h;
    }

    /// Whether `t` names the same instant as `now` for a step `h`.
    #[inline]
    fn matches(now: f64, t: f64, h: f64) -> bool {
        (t - now).abs() <= TIME_TOLERANCE * h + 4.0 * f64::EPSILON * now.abs().max(t.abs())
    }
}

/// The event sink of one call: event lines to the logger when the filter lets them through.
struct Events<'a> {
    logger: &'a dyn Logger,
    logging: bool,
    filter: LogFilter,
    declared: &'static [(&'static str, &'static str)],
}

impl EventSink for Events<'_> {
    fn logging(&self) -> bool {
        self.logging
    }
    fn log(&mut self, message: &str) {
        if self.logging {
            self.logger
                .log(Status::Ok, Category::Events.name(), message);
        }
    }
    fn event(&mut self, _time: f64) -> Flow {
        Flow::Continue
    }
    fn logging_in(&self, category: &'static str) -> bool {
        self.filter.passes_named(category, self.declared)
    }
    fn log_in(&mut self, category: &'static str, message: &str) {
        if self.logging_in(category) {
            self.logger.log(Status::Ok, category, message);
        }
    }
}

/// The names of the functions an ABI reports the instance's operations under: each ABI names
/// its own functions, the instance none (its messages take the names from here).
#[derive(Debug)]
pub struct FunctionNames {
    /// The prefix of every function name ("fmi2").
    pub prefix: &'static str,
    pub get_real: &'static str,
    pub get_integer: &'static str,
    pub set_real: &'static str,
    /// Where the start and stop time are given.
    pub setup_experiment: &'static str,
    pub set_fmu_state: &'static str,
    pub set_input_derivatives: &'static str,
    pub get_output_derivatives: &'static str,
    /// How the importer asks for the time the model is at after a failed step.
    pub last_successful_time: &'static str,
}

/// Names for an instance that reports to no one (checks of FMU states read from bytes).
const UNNAMED: FunctionNames = FunctionNames {
    prefix: "",
    get_real: "",
    get_integer: "",
    set_real: "",
    setup_experiment: "",
    set_fmu_state: "",
    set_input_derivatives: "",
    get_output_derivatives: "",
    last_successful_time: "",
};

/// One instance of model `M`.
pub struct Instance<M: Model> {
    /// The ABI's function names for its messages.
    api: &'static FunctionNames,
    phase: Phase,
    logger: Box<dyn Logger>,
    filter: LogFilter,
    /// First time derivatives of the Real inputs over the next step, by input slot.
    input_slopes: Box<[f64]>,
    /// Some input slope is not 0: only then can a new input value end one (a flag, so that a
    /// `SetReal` without derivatives does not scan the slopes).
    sloped: bool,
    start_time: f64,
    stop_time: Option<f64>,
    clock: Clock,
    model: M,
}

impl<M: Model> Instance<M> {
    /// A new instance with start values, in phase Instantiated.
    pub fn new(api: &'static FunctionNames, logger: Box<dyn Logger>, logging_on: bool) -> Self {
        let d = M::description();
        Instance {
            api,
            phase: Phase::Instantiated,
            logger,
            filter: LogFilter::new(logging_on),
            input_slopes: d.real_inputs().map(|_| 0.0).collect(),
            sloped: false,
            start_time: d.default_experiment.start_time,
            stop_time: None,
            clock: Clock::at(d.default_experiment.start_time),
            model: M::new(),
        }
    }

    fn description(&self) -> &'static ModelDescription {
        M::description()
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The model, for reading (tests, diagnostics).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The instance's simulated time.
    pub fn time(&self) -> f64 {
        self.clock.now()
    }

    /// Logs `message` when the filter lets it through.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if self.filter.passes(status, category) {
            self.logger.log(status, category.name(), message);
        }
    }

    /// Logs an error about `call` and returns [`Status::Error`].
    #[cold]
    pub fn refuse(&self, call: &str, message: &str) -> Status {
        self.log(
            Status::Error,
            Category::StatusError,
            &format!("{}{call}: {message}", self.api.prefix),
        );
        Status::Error
    }

    /// Logs a warning about `call` and returns [`Status::Discard`].
    #[cold]
    pub fn discard(&self, call: &str, message: &str) -> Status {
        self.log(
            Status::Discard,
            Category::StatusWarning,
            &format!("{}{call}: {message}", self.api.prefix),
        );
        Status::Discard
    }

    /// A panic or other unrecoverable failure: the instance can only be freed.
    #[cold]
    pub fn fail(&mut self, call: &str, message: &str) -> Status {
        self.phase = Phase::Fatal;
        self.log(
            Status::Fatal,
            Category::StatusError,
            &format!("{}{call}: {message}", self.api.prefix),
        );
        Status::Fatal
    }

    /// Refuses `name`, not allowed in the current phase by the ABI's table.
    #[cold]
    pub fn refuse_out_of_sequence(&self, name: &str) -> Status {
        if self.phase == Phase::Fatal {
            self.refuse(name, "the instance failed fatally and can only be freed")
        } else {
            self.refuse(name, &format!("not allowed in phase {:?}", self.phase))
        }
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        self.set_debug_logging_each(logging_on, categories.iter().map(|&c| Some(c)))
    }

    /// `categories`: the importer's names in order, `None` for one that is NULL or not UTF-8;
    /// read up to the first refused one.
    pub fn set_debug_logging_each<'a>(
        &mut self,
        logging_on: bool,
        categories: impl IntoIterator<Item = Option<&'a str>>,
    ) -> Status {
        let declared = self.description().log_categories;
        match self.filter.set(logging_on, categories, declared) {
            Ok(()) => Status::Ok,
            Err(CategoryRefusal::Unreadable(k)) => self.refuse(
                "SetDebugLogging",
                &format!("categories[{k}] is NULL or not UTF-8; logging unchanged"),
            ),
            Err(CategoryRefusal::Unknown(name)) => self.refuse(
                "SetDebugLogging",
                &format!(
                    "unknown log category \"{name}\" (declared: {})",
                    declared.iter().map(|c| c.0).collect::<Vec<_>>().join(", ")
                ),
            ),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        if !start.is_finite() {
            return self.refuse(
                self.api.setup_experiment,
                &format!("startTime {start} is not finite"),
            );
        }
        if let Some(stop) = stop
            && (stop.is_nan() || stop < start)
        {
            return self.refuse(
                self.api.setup_experiment,
                &format!("stopTime {stop} is before startTime {start}"),
            );
        }
        self.start_time = start;
        self.stop_time = stop;
        self.clock = Clock::at(start);
        Status::Ok
    }

    pub fn enter_initialization(&mut self) -> Status {
        self.phase = Phase::InitializationMode;
        self.model.enter_initialization();
        Status::Ok
    }

    pub fn exit_initialization(&mut self) -> Status {
        let start = self.start_time;
        let mut events = Events {
            logger: &*self.logger,
            logging: self.filter.passes(Status::Ok, Category::Events),
            filter: self.filter,
            declared: self.description().log_categories,
        };
        match self.model.exit_initialization(start, &mut events) {
            Ok(()) => {
                self.clock = Clock::at(start);
                self.phase = Phase::StepComplete;
                Status::Ok
            }
            Err(e) => self.refuse("ExitInitializationMode", &e),
        }
    }

    pub fn terminate(&mut self) -> Status {
        self.phase = Phase::Terminated;
        Status::Ok
    }

    /// Back to the state after instantiation, every variable at its start value; the log
    /// settings are kept.
    pub fn reset(&mut self) -> Status {
        let fresh = Instance::new(self.api, Box::new(Silent), false);
        let logger = std::mem::replace(&mut self.logger, fresh.logger);
        let filter = self.filter;
        *self = Instance {
            logger,
            filter,
            ..fresh
        };
        Status::Ok
    }

    /// Reads variables of one type through `read`, refusing unknown value references.
    #[inline]
    fn get<T>(
        &mut self,
        name: &str,
        kind: &str,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&M, u32) -> Option<T>,
    ) -> Status {
        self.model.refresh_outputs();
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            match read(&self.model, *vr) {
                Some(v) => *value = v,
                None => {
                    return self.refuse(
                        name,
                        &format!("no {kind} variable has value reference {vr}"),
                    );
                }
            }
        }
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.model.refresh_outputs();
        let slots = self.description().real_output_slot;
        let outputs = self.model.real_outputs().unwrap_or(&[]);
        let mut finite = true;
        // Tested once for the whole array when the model knows it is finite, else per value.
        let test_each = !self.model.real_outputs_finite();
        // Outputs from the model's array by slot, in a loop without calls while they last
        // (the usual request); from the first other reference on, each value by itself.
        let mut fast = 0;
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            let slot = slots.get(vr as usize).map_or(usize::MAX, |&s| s as usize);
            let Some(&v) = outputs.get(slot) else {
                break;
            };
            if test_each {
                finite &= v.is_finite();
            }
            *value = v;
            fast += 1;
        }
        // Inputs and parameters through `real` (outputs still from the array).
        for (&vr, value) in vrs[fast..].iter().zip(values[fast..].iter_mut()) {
            let slot = slots.get(vr as usize).map_or(usize::MAX, |&s| s as usize);
            let v = match outputs.get(slot) {
                Some(&v) => v,
                None => match self.model.real(vr) {
                    Some(v) => v,
                    None => {
                        return self.refuse(
                            self.api.get_real,
                            &format!("no Real variable has value reference {vr}"),
                        );
                    }
                },
            };
            finite &= v.is_finite();
            *value = v;
        }
        // Never hand out a non-finite number as fine (loads near the overflow limit can make
        // the start state or the outputs of the current inputs overflow).
        if !finite {
            return self.refuse_non_finite(vrs, values);
        }
        Status::Ok
    }

    #[cold]
    fn refuse_non_finite(&self, vrs: &[u32], values: &[f64]) -> Status {
        let vr = vrs
            .iter()
            .zip(values)
            .find(|(_, v)| !v.is_finite())
            .map_or(0, |(vr, _)| *vr);
        let name = self.description().variable(vr).map_or("?", |v| v.name);
        self.refuse(
            self.api.get_real,
            &format!("{name} is not finite for the current inputs and parameters (loads near the overflow limit)"),
        )
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get(self.api.get_integer, "Integer", vrs, values, M::integer)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Status {
        self.get("GetBoolean", "Boolean", vrs, values, M::boolean)
    }

    /// Variables without a settable Real: every value reference is refused by name.
    pub fn refuse_set(&self, name: &str, kind: &str, vrs: &[u32]) -> Status {
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match self.description().variable(*vr) {
                Some(v) => self.refuse(
                    name,
                    &format!("{} ({:?}) cannot be set as {kind}", v.name, v.kind),
                ),
                None => self.refuse(
                    name,
                    &format!("no {kind} variable has value reference {vr}"),
                ),
            },
        }
    }

    /// Sets Real inputs and parameters. All or nothing: a refused value leaves every stored
    /// value as it was.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let d = self.description();
        let started = self.phase.started();
        let mut parameters = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let Some(variable) = d.variable(vr).filter(|v| v.kind == VariableKind::Real) else {
                return self.refuse(
                    self.api.set_real,
                    &format!("no Real variable has value reference {vr}"),
                );
            };
            match (variable.causality, variable.variability) {
                (Causality::Output, _) => {
                    return self.refuse(
                        self.api.set_real,
                        &format!("{} is an output and cannot be set", variable.name),
                    );
                }
                (Causality::Parameter, Variability::Fixed) if started => {
                    return self.refuse(
                        self.api.set_real,
                        &format!(
                            "{} is a fixed parameter: set it before {}ExitInitializationMode",
                            variable.name, self.api.prefix
                        ),
                    );
                }
                (Causality::Parameter, _) => parameters = true,
                _ => {}
            }
            if !value.is_finite() {
                return self.refuse(
                    self.api.set_real,
                    &format!("{} = {value} is not finite; value unchanged", variable.name),
                );
            }
        }
        let n = vrs.len().min(values.len());
        let status = match self.model.set_reals(
            &vrs[..n],
            &values[..n],
            SetReals {
                started,
                parameters,
            },
        ) {
            Ok(None) => Status::Ok,
            Ok(Some(warning)) => {
                self.log(
                    Status::Warning,
                    Category::StatusWarning,
                    &format!("{}{}: {warning}", self.api.prefix, self.api.set_real),
                );
                Status::Warning
            }
            Err(e) => return self.refuse(self.api.set_real, &format!("{e}; values unchanged")),
        };
        self.end_slopes_of(&vrs[..n]);
        status
    }

    /// A new value of a Real input starts a new interval with no derivative: FMI 2.0 (section
    /// 4.2.1) sets inputs and their derivatives with respect to the beginning of a communication
    /// step, so a derivative belongs to the value it was given with. It holds over the steps
    /// that follow until the input or its derivative is set again.
    #[inline]
    fn end_slopes_of(&mut self, vrs: &[u32]) {
        if !self.sloped {
            return;
        }
        let d = self.description();
        let mut changed = false;
        for &vr in vrs {
            if let Some(v) = d.variable(vr).filter(|v| v.causality == Causality::Input) {
                let slope = &mut self.input_slopes[v.slot as usize];
                changed |= *slope != 0.0;
                *slope = 0.0;
            }
        }
        self.note_slopes();
        if changed {
            self.model.input_derivatives_changed();
        }
    }

    fn note_slopes(&mut self) {
        self.sloped = self.input_slopes.iter().any(|&s| s != 0.0);
    }

    /// Advances from `t` by `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.step_reporting(t, h, None)
    }

    /// [`Instance::do_step`] with the model's events and event lines going to `sink` instead of
    /// the logger (FMI 3.0: intermediate update and early return).
    pub fn do_step_into(&mut self, t: f64, h: f64, sink: &mut dyn EventSink) -> Status {
        self.step_reporting(t, h, Some(sink))
    }

    /// The log filter now.
    pub fn log_filter(&self) -> LogFilter {
        self.filter
    }

    /// Whether lines of the model's own category `category` pass the log filter now.
    pub fn logs_in(&self, category: &str) -> bool {
        self.filter
            .passes_named(category, self.description().log_categories)
    }

    /// Logs a line of the model's own category `category` when the filter lets it through.
    pub fn log_in(&self, category: &str, message: &str) {
        if self.logs_in(category) {
            self.logger.log(Status::Ok, category, message);
        }
    }

    /// Whether event lines (logEvents) pass the log filter now.
    pub fn logs_events(&self) -> bool {
        self.filter.passes(Status::Ok, Category::Events)
    }

    fn step_reporting(&mut self, t: f64, h: f64, sink: Option<&mut dyn EventSink>) -> Status {
        const CALL: &str = "DoStep";
        if !(h > 0.0 && h.is_finite()) {
            return self.refuse(
                CALL,
                &format!("communicationStepSize {h} must be finite and > 0"),
            );
        }
        let now = self.clock.now();
        if !t.is_finite() || !self.clock.is_now(now, t, h) {
            return self.refuse(
                CALL,
                &format!("currentCommunicationPoint {t} is not the FMU's current time {now}"),
            );
        }
        if let Some(stop) = self.stop_time
            && now + h > stop
            && !Clock::matches(stop, now + h, h)
        {
            return self.refuse(
                CALL,
                &format!("the step to {} would pass stopTime {stop}", now + h),
            );
        }
        if h != self.clock.step
            && self.clock.steps > 0
            && !self
                .description()
                .capabilities
                .can_handle_variable_communication_step_size
        {
            return self.refuse(
                CALL,
                &format!(
                    "communicationStepSize {h} differs from the previous {}: canHandleVariableCommunicationStepSize is false in the modelDescription",
                    self.clock.step
                ),
            );
        }
        let mut events = Events {
            logger: &*self.logger,
            logging: self.filter.passes(Status::Ok, Category::Events),
            filter: self.filter,
            declared: self.description().log_categories,
        };
        let sink: &mut dyn EventSink = match sink {
            Some(sink) => sink,
            None => &mut events,
        };
        match self.model.do_step(now, h, &self.input_slopes, sink) {
            Ok(()) => {
                self.clock.advance(h);
                Status::Ok
            }
            // FMI 2.0 section 4.2.2: fmi2Discard, the step was not computed; the state is
            // that of the step's start, fmi2LastSuccessfulTime says so. The master may retry
            // from there with a smaller step (or restore an FMU state, or terminate).
            Err(StepError::Failed(e)) => {
                self.phase = Phase::StepFailed;
                self.discard(CALL, &format!("step from t = {now} by {h} s not done: {e}; state kept at t = {now} ({}): retry with a smaller step", self.api.last_successful_time))
            }
            Err(StepError::Fatal(e)) => self.fail(CALL, &e),
        }
    }

    /// `SetRealInputDerivatives`: first derivatives of Real inputs; all or nothing.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        let call = self.api.set_input_derivatives;
        let d = self.description();
        if !d.capabilities.can_interpolate_inputs {
            return self.refuse(
                call,
                "canInterpolateInputs is false in the modelDescription",
            );
        }
        // Every value checked before any is stored: all or nothing, without a copy.
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let Some(variable) = d.variable(vr).filter(|_| d.is_real_input(vr)) else {
                return self.refuse(call, &format!("value reference {vr} is not a Real input"));
            };
            if order != 1 {
                return self.refuse(
                    call,
                    &format!(
                        "{}: derivative order {order} is not supported (only 1)",
                        variable.name
                    ),
                );
            }
            if !value.is_finite() {
                return self.refuse(
                    call,
                    &format!("d/dt {} = {value} is not finite; unchanged", variable.name),
                );
            }
        }
        for ((&vr, _), &value) in vrs.iter().zip(orders).zip(values) {
            if let Some(variable) = d.variable(vr) {
                self.input_slopes[variable.slot as usize] = value;
            }
        }
        self.note_slopes();
        self.model.input_derivatives_changed();
        Status::Ok
    }

    /// `GetRealOutputDerivatives`: time derivatives of continuous Real outputs now.
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        let call = self.api.get_output_derivatives;
        let d = self.description();
        let max = d.capabilities.max_output_derivative_order;
        if max == 0 {
            return self.refuse(
                call,
                "maxOutputDerivativeOrder is 0 in the modelDescription",
            );
        }
        if !self.phase.started() {
            return self.refuse(call, "no motion yet");
        }
        for (&vr, &order) in vrs.iter().zip(orders) {
            if !(1..=max as i32).contains(&order) {
                let supported = if max == 1 {
                    "only 1".to_string()
                } else {
                    format!("1 to {max}")
                };
                return self.refuse(
                    call,
                    &format!("derivative order {order} is not supported ({supported})"),
                );
            }
            let continuous_real_output = d.variable(vr).is_some_and(|v| {
                v.causality == Causality::Output
                    && v.kind == VariableKind::Real
                    && v.variability == Variability::Continuous
            });
            if !continuous_real_output {
                return self.refuse(
                    call,
                    &format!("value reference {vr} is not a continuous Real output"),
                );
            }
        }
        let n = vrs.len().min(values.len());
        if let Err(e) =
            self.model
                .output_derivatives(&vrs[..n], &mut values[..n], &self.input_slopes)
        {
            return self.refuse(call, &e);
        }
        if let Some((vr, _)) = vrs.iter().zip(values.iter()).find(|(_, v)| !v.is_finite()) {
            let name = d.variable(*vr).map_or("?", |v| v.name);
            return self.refuse(
                call,
                &format!("d/dt {name} is not finite for the current inputs (loads near the overflow limit)"),
            );
        }
        Status::Ok
    }

    /// `GetFMUstate`: everything that evolves or was set.
    pub fn snapshot(&self) -> FmuState<M::Payload> {
        self.snapshot_reusing(Vec::with_capacity(
            self.description().settable_reals().count(),
        ))
    }

    /// [`Instance::snapshot`] into `into`, reusing the storage of the one it holds: a step that
    /// may have to rewind takes one every time, without allocating once `into` holds one.
    pub fn snapshot_into(&self, into: &mut Option<FmuState<M::Payload>>) {
        let reals = into.take().map(|state| state.reals).unwrap_or_default();
        *into = Some(self.snapshot_reusing(reals));
    }

    /// The snapshot, with every settable Real as (value reference, value, first time
    /// derivative) written into `reals` (emptied first, its capacity kept).
    fn snapshot_reusing(&self, mut reals: Vec<(u32, f64, f64)>) -> FmuState<M::Payload> {
        reals.clear();
        reals.extend(self.description().settable_reals().map(|v| {
            let value = self.model.real(v.value_reference).unwrap_or(0.0);
            let slope = if v.causality == Causality::Input {
                self.input_slopes[v.slot as usize]
            } else {
                0.0
            };
            (v.value_reference, value, slope)
        }));
        let c = &self.clock;
        FmuState {
            phase: self.phase,
            start_time: self.start_time,
            stop_time: self.stop_time,
            clock: (c.base, c.step, c.steps, c.summed),
            reals,
            payload: self.model.payload(),
        }
    }

    /// `SetFMUstate`: back to a snapshot of this model (checked when it was read).
    pub fn restore(&mut self, state: &FmuState<M::Payload>) -> Status {
        match self.try_restore(state) {
            Ok(()) => Status::Ok,
            Err(e) => self.refuse(self.api.set_fmu_state, &e),
        }
    }

    /// Whether `state` restores (into a fresh instance): what `SetFMUstate` would refuse.
    pub fn restorable(state: &FmuState<M::Payload>) -> Result<(), String> {
        Instance::<M>::new(&UNNAMED, Box::new(Silent), false).try_restore(state)
    }

    fn try_restore(&mut self, state: &FmuState<M::Payload>) -> Result<(), String> {
        let d = self.description();
        for &(vr, _, _) in &state.reals {
            let settable = d
                .variable(vr)
                .is_some_and(|v| v.kind == VariableKind::Real && v.causality != Causality::Output);
            if !settable {
                return Err(format!("the state names unknown value reference {vr}"));
            }
        }
        self.model.restore(&state.reals, &state.payload)?;
        for &(vr, _, slope) in &state.reals {
            if let Some(v) = d.variable(vr).filter(|v| v.causality == Causality::Input) {
                self.input_slopes[v.slot as usize] = slope;
            }
        }
        self.note_slopes();
        self.phase = state.phase;
        self.start_time = state.start_time;
        self.stop_time = state.stop_time;
        let (base, step, steps, summed) = state.clock;
        self.clock = Clock {
            base,
            step,
            steps,
            summed,
        };
        Ok(())
    }

    /// `LastSuccessfulTime`: the time of the last completed step.
    pub fn last_successful_time(&self) -> f64 {
        self.clock.now()
    }
}

#[cfg(test)]
mod tests {
    //! The layer with a minimal model that declares no optional capability: y' = u.
    use super::*;
    use crate::description::{Capabilities, DefaultExperiment, VariableInfo};
    use crate::payload::Reader;

    const fn variable(
        name: &'static str,
        value_reference: u32,
        causality: Causality,
        variability: Variability,
    ) -> VariableInfo {
        VariableInfo {
            name,
            value_reference,
            kind: VariableKind::Real,
            causality,
            variability,
            unit: "1",
            description: name,
            start: "",
            slot: 0,
        }
    }

    static VARIABLES: [VariableInfo; 2] = [
        variable("u", 0, Causality::Input, Variability::Continuous),
        variable("y", 1, Causality::Output, Variability::Continuous),
    ];

    static DESCRIPTION: ModelDescription = ModelDescription {
        guid: "{integrator}",
        model_name: "Integrator",
        model_identifier: "Integrator",
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
        log_categories: &[
            ("logEvents", ""),
            ("logStatusWarning", ""),
            ("logStatusError", ""),
        ],
        capabilities: Capabilities {
            can_handle_variable_communication_step_size: false,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_get_and_set_fmu_state: false,
            can_serialize_fmu_state: false,
            provides_directional_derivative: false,
        },
        variables: &VARIABLES,
        variable_index: &[0, 1],
        real_output_slot: &[u16::MAX, 0],
    };

    struct Integrator {
        u: f64,
        y: f64,
    }

    impl Model for Integrator {
        type Payload = ();
        fn description() -> &'static ModelDescription {
            &DESCRIPTION
        }
        fn new() -> Self {
            Integrator { u: 0.0, y: 0.0 }
        }
        fn real(&self, vr: u32) -> Option<f64> {
            [self.u, self.y].get(vr as usize).copied()
        }
        fn set_reals(
            &mut self,
            _: &[u32],
            values: &[f64],
            _: SetReals,
        ) -> Result<Option<String>, String> {
            self.u = values[values.len() - 1];
            Ok(None)
        }
        fn exit_initialization(&mut self, _: f64, _: &mut dyn EventSink) -> Result<(), String> {
            Ok(())
        }
        fn do_step(
            &mut self,
            _: f64,
            h: f64,
            _: &[f64],
            _: &mut dyn EventSink,
        ) -> Result<(), StepError> {
            self.y += self.u * h;
            Ok(())
        }
        fn payload(&self) {}
        fn read_payload(_: &mut Reader, _: bool) -> Result<(), &'static str> {
            Ok(())
        }
    }

    type Messages = std::sync::Arc<std::sync::Mutex<Vec<String>>>;

    struct Capture(Messages);

    impl Logger for Capture {
        fn log(&self, _: Status, _: &str, message: &str) {
            self.0.lock().unwrap().push(message.to_string());
        }
    }

    fn started() -> (Instance<Integrator>, Messages) {
        started_until(None)
    }

    fn started_until(stop: Option<f64>) -> (Instance<Integrator>, Messages) {
        let messages = Messages::default();
        let mut i = Instance::new(
            &crate::fmi2::NAMES,
            Box::new(Capture(messages.clone())),
            false,
        );
        assert_eq!(i.setup_experiment(0.0, stop), Status::Ok);
        assert_eq!(i.enter_initialization(), Status::Ok);
        assert_eq!(i.set_real(&[0], &[2.0]), Status::Ok);
        assert_eq!(i.exit_initialization(), Status::Ok);
        (i, messages)
    }

    fn last(messages: &Messages) -> String {
        messages.lock().unwrap().last().cloned().unwrap_or_default()
    }

    #[test]
    fn undeclared_capabilities_are_refused_with_the_flag_and_the_function_named() {
        // FMI 2.0 section 4.3.1: the capability flags say which functions the FMU supports.
        let (mut i, m) = started();
        assert_eq!(i.set_input_derivatives(&[0], &[1], &[1.0]), Status::Error);
        assert_eq!(
            last(&m),
            "fmi2SetRealInputDerivatives: canInterpolateInputs is false in the modelDescription"
        );
        assert_eq!(
            i.get_output_derivatives(&[1], &[1], &mut [0.0]),
            Status::Error
        );
        assert_eq!(
            last(&m),
            "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0 in the modelDescription"
        );
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        assert_eq!(i.do_step(0.1, 0.2), Status::Error);
        assert!(
            last(&m).contains("canHandleVariableCommunicationStepSize is false"),
            "{}",
            last(&m)
        );
        // The refused step changed nothing: y = 2 * 0.1 from the one step taken.
        let mut y = [0.0];
        assert_eq!(i.get_real(&[1], &mut y), Status::Ok);
        assert_eq!(y[0], 2.0 * 0.1);
        assert_eq!(i.time(), 0.1);
    }

    /// A master that adds up its steps (`t += h`) drifts from `n h` by rounding: 0.18 h after
    /// 1e8 steps of 1e-5 s, far beyond a plain tolerance of `1e-6 h + 4 eps t` (which such a
    /// master leaves at step 368,583 for h = 1e-4). Every one of its 1e8 communication points
    /// is accepted, and a point a whole step away never is.
    #[test]
    fn a_master_adding_up_its_steps_is_accepted_for_1e8_steps() {
        for h in [1e-4, 1e-5] {
            let mut clock = Clock::at(0.0);
            let mut t = 0.0f64;
            let mut worst_drift = 0.0f64;
            for n in 0..100_000_000u64 {
                let now = clock.now();
                assert!(
                    clock.is_now(now, t, h),
                    "h = {h}, step {n}: t = {t}, now {now}"
                );
                if n % 1_000_000 == 0 {
                    assert!(!clock.is_now(now, t + h, h), "h = {h}, step {n}");
                }
                worst_drift = worst_drift.max((t - now).abs());
                clock.advance(h);
                t += h;
            }
            // The drift is real: the rule without the sum would refuse (independent of the
            // clock: the summed times against n h).
            assert!(worst_drift > 0.1 * h, "h = {h}: drift {worst_drift}");
        }
    }

    /// FMI 2.0 section 4.2.2 (fmi2DoStep): a step starts at the FMU's current time, has a
    /// positive finite size, and (section 4.2.1: a stop time was defined) does not pass the
    /// stop time; one that ends on it, up to the rounding of the master's sum, is taken.
    #[test]
    fn steps_start_now_are_positive_and_end_by_the_stop_time() {
        let (mut i, messages) = started_until(Some(0.3));
        for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert_eq!(i.do_step(0.0, h), Status::Error, "{h}");
            assert!(last(&messages).contains("must be finite and > 0"), "{h}");
        }
        assert_eq!(i.do_step(0.05, 0.1), Status::Error);
        assert!(last(&messages).contains("is not the FMU's current time 0"));
        let mut t = 0.0;
        for _ in 0..3 {
            // the third step ends at 0.30000000000000004, on the stop time up to rounding
            assert_eq!(i.do_step(t, 0.1), Status::Ok, "{t}");
            t += 0.1;
        }
        assert_eq!(i.do_step(t, 0.1), Status::Error);
        assert!(
            last(&messages).contains("would pass stopTime 0.3"),
            "{}",
            last(&messages)
        );
        let mut y = [0.0];
        assert_eq!(i.get_real(&[1], &mut y), Status::Ok);
        assert!((y[0] - 2.0 * 0.3).abs() < 1e-15, "{}", y[0]);
        assert_eq!(i.time(), t);
    }

    #[test]
    fn a_model_without_an_output_array_is_read_through_real() {
        let (mut i, _) = started();
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        let mut values = [0.0; 2];
        assert_eq!(i.get_real(&[0, 1], &mut values), Status::Ok);
        assert_eq!(values, [2.0, 2.0 * 0.1]);
        assert_eq!(i.get_real(&[7], &mut [0.0]), Status::Error);
    }
}
