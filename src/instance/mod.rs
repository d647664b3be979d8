//! One simulation instance, independent of the FMI version: its variables, its phase in the
//! call sequence, its clock and its integrator. The ABI layer translates C calls into these
//! methods; every refusal is logged here with a message that names the call.

mod log;
mod snapshot;
mod state;

pub use log::{Category, LogFilter, Logger, Silent, Status};
pub use snapshot::{Snapshot, SnapshotError};
pub use state::{Call, Phase};

use crate::model_description::{self as md, Causality, Inputs, Outputs, Variability, VariableKind};
use crate::physics::{self, Contact, Direction, Loads, Parameters};
use crate::solver::{Integrator, LoadRamp, Motion, Switch, SwitchKind};

/// Communication points agree when they differ by less than this fraction of the step (plus a
/// few ulps): masters compute their time as `start + n h` or by summing steps.
const TIME_TOLERANCE: f64 = 1e-6;

/// Time as `base + steps * step`: exact for a constant step, rebased when the step changes, so
/// it never accumulates rounding over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clock {
    base: f64,
    step: f64,
    steps: u64,
}

impl Clock {
    fn at(start: f64) -> Self {
        Clock {
            base: start,
            step: 0.0,
            steps: 0,
        }
    }

    fn now(&self) -> f64 {
        self.base + self.steps as f64 * self.step
    }

    fn advance(&mut self, h: f64) {
        if h != self.step {
            *self = Clock {
                base: self.now(),
                step: h,
                steps: 0,
            };
        }
        self.steps += 1;
    }

    /// Whether `t` names the same instant as `now` for a step `h`.
    fn matches(now: f64, t: f64, h: f64) -> bool {
        (t - now).abs() <= TIME_TOLERANCE * h + 4.0 * f64::EPSILON * now.abs().max(t.abs())
    }
}

/// Whether `vr` is a Real input.
fn is_input(vr: u32) -> bool {
    md::variable(vr)
        .is_some_and(|v| v.causality == Causality::Input && v.kind == VariableKind::Real)
}

/// Whether two parameter sets give the same linear dynamics (all but the friction law).
fn same_dynamics(a: &Parameters, b: &Parameters) -> bool {
    let friction_free = |p: &Parameters| Parameters {
        rb: 0.0,
        mu_s: 0.0,
        mu_k: 0.0,
        ..*p
    };
    friction_free(a) == friction_free(b)
}

/// The loads the inputs describe.
fn loads(inputs: &Inputs) -> Loads {
    // Destructured in full: an input added to the XML must be wired in here.
    let Inputs {
        brake_normal_force,
        drive_torque,
        slope_torque,
    } = *inputs;
    Loads {
        normal_force: brake_normal_force,
        drive_torque,
        slope_torque,
    }
}

/// The outputs of a motion under `loads`.
fn outputs(integrator: &Integrator, loads: &Loads) -> Outputs {
    use physics::index::*;
    let x = integrator.state();
    let (acceleration, brake_torque) = integrator.accelerations_and_friction(loads);
    Outputs {
        slip_velocity: physics::slip_velocity(x),
        drive_angle: x[DRIVE_ANGLE],
        rotor_angle: x[ROTOR_ANGLE],
        brake_angle: x[BRAKE_ANGLE],
        tire_angle: x[TIRE_ANGLE],
        drive_speed: x[DRIVE_SPEED],
        rotor_speed: x[ROTOR_SPEED],
        brake_speed: x[BRAKE_SPEED],
        tire_speed: x[TIRE_SPEED],
        drive_acceleration: acceleration[0],
        rotor_acceleration: acceleration[1],
        brake_acceleration: acceleration[2],
        tire_acceleration: acceleration[3],
        brake_torque,
        sticking: integrator.contact() == Contact::Sticking,
        stick_slip_transitions: i32::try_from(integrator.transitions()).unwrap_or(i32::MAX),
    }
}

fn direction_name(direction: Direction) -> &'static str {
    match direction {
        Direction::Forward => "forward",
        Direction::Backward => "backward",
    }
}

/// The text of a logged switch.
fn describe(time: f64, switch: &Switch) -> String {
    let what = match switch.kind {
        SwitchKind::Breakaway(d) => format!(
            "stick -> slip ({}): sticking torque {:.6} N.m exceeds breakaway torque {:.6} N.m",
            direction_name(d),
            switch.torque,
            switch.breakaway_torque
        ),
        SwitchKind::Stick => format!(
            "slip -> stick: sticking torque {:.6} N.m within breakaway torque {:.6} N.m",
            switch.torque, switch.breakaway_torque
        ),
        SwitchKind::Reversal(d) => format!(
            "slip reversal (now {}): sticking torque {:.6} N.m exceeds breakaway torque {:.6} N.m",
            direction_name(d),
            switch.torque,
            switch.breakaway_torque
        ),
    };
    format!("t = {time:.12} s: {what}")
}

/// One instance of the model.
pub struct Instance {
    /// Prefix of the API's function names in messages ("fmi2").
    api: &'static str,
    phase: Phase,
    logger: Box<dyn Logger>,
    filter: LogFilter,
    inputs: Inputs,
    /// First time derivatives of the inputs over the next step (`fmi2SetRealInputDerivatives`).
    input_slopes: Inputs,
    parameters: Parameters,
    outputs: Outputs,
    outputs_stale: bool,
    start_time: f64,
    stop_time: Option<f64>,
    clock: Clock,
    integrator: Option<Integrator>,
    lifted_pads_reported: bool,
}

impl Instance {
    /// A new instance with start values, in phase Instantiated.
    pub fn new(api: &'static str, logger: Box<dyn Logger>, logging_on: bool) -> Self {
        Instance {
            api,
            phase: Phase::Instantiated,
            logger,
            filter: LogFilter::new(logging_on),
            inputs: Inputs::default(),
            input_slopes: Inputs::ZERO,
            parameters: md::start_parameters(),
            outputs: Outputs::default(),
            outputs_stale: true,
            start_time: md::DEFAULT_START_TIME,
            stop_time: None,
            clock: Clock::at(md::DEFAULT_START_TIME),
            integrator: None,
            lifted_pads_reported: false,
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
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
    pub fn refuse(&self, call: &str, message: &str) -> Status {
        self.log(
            Status::Error,
            Category::StatusError,
            &format!("{}{call}: {message}", self.api),
        );
        Status::Error
    }

    /// A panic or other unrecoverable failure: the instance can only be freed.
    pub fn fail(&mut self, call: &str, message: &str) -> Status {
        self.phase = Phase::Fatal;
        self.log(
            Status::Fatal,
            Category::StatusError,
            &format!("{}{call}: {message}", self.api),
        );
        Status::Fatal
    }

    /// Checks the call sequence: `call` must be allowed in the current phase.
    pub fn check(&self, call: Call, name: &str) -> Result<(), Status> {
        if call.allowed_in(self.phase) {
            Ok(())
        } else if self.phase == Phase::Fatal {
            Err(self.refuse(name, "the instance failed fatally and can only be freed"))
        } else {
            Err(self.refuse(name, &format!("not allowed in phase {:?}", self.phase)))
        }
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        match self.filter.set(logging_on, categories) {
            Ok(()) => Status::Ok,
            Err(name) => self.refuse(
                "SetDebugLogging",
                &format!(
                    "unknown log category \"{name}\" (declared: {})",
                    md::LOG_CATEGORIES
                        .iter()
                        .map(|c| c.0)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        if !start.is_finite() {
            return self.refuse(
                "SetupExperiment",
                &format!("startTime {start} is not finite"),
            );
        }
        if let Some(stop) = stop
            && (stop.is_nan() || stop < start)
        {
            return self.refuse(
                "SetupExperiment",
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
        self.outputs_stale = true;
        Status::Ok
    }

    /// Starts the motion: sticking static equilibrium under the current inputs, slipping at once
    /// where the brake cannot hold it.
    pub fn exit_initialization(&mut self) -> Status {
        if let Err(e) = self.parameters.validate() {
            return self.refuse("ExitInitializationMode", &e.to_string());
        }
        let loads = loads(&self.inputs);
        let mut integrator = Integrator::at_equilibrium(&self.parameters, &loads);
        if !integrator.state().iter().all(|v| v.is_finite()) {
            return self.refuse(
                "ExitInitializationMode",
                "the start loads give a non-finite static equilibrium (loads near the overflow limit)",
            );
        }
        let start = self.start_time;
        integrator.resolve_contact(&loads, &mut |s| {
            self.log(Status::Ok, Category::Events, &describe(start, &s))
        });
        self.integrator = Some(integrator);
        self.clock = Clock::at(start);
        self.phase = Phase::StepComplete;
        self.outputs_stale = true;
        Status::Ok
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

    /// Recomputes the outputs if inputs or the motion changed since they were last computed.
    fn refresh_outputs(&mut self) {
        if !self.outputs_stale {
            return;
        }
        let loads = loads(&self.inputs);
        self.outputs = match &self.integrator {
            // Inputs set since the last step may already break a stick: show the contact that
            // holds now (the next step switches at its start), so outputs never show a stick
            // carrying more than the breakaway torque.
            Some(integrator) if integrator.holds(&loads) => outputs(integrator, &loads),
            Some(integrator) => {
                let mut now = integrator.clone();
                now.resolve_contact(&loads, &mut |_| {});
                outputs(&now, &loads)
            }
            // Initialization mode: the start state the current values would give.
            None if self.parameters.validate().is_ok() => {
                let mut integrator = Integrator::at_equilibrium(&self.parameters, &loads);
                integrator.resolve_contact(&loads, &mut |_| {});
                outputs(&integrator, &loads)
            }
            None => Outputs::default(),
        };
        self.outputs_stale = false;
    }

    /// Reads variables of one type through `read`, refusing unknown value references.
    fn get<T>(
        &mut self,
        name: &str,
        kind: &str,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&Inputs, &Parameters, &Outputs, u32) -> Option<T>,
    ) -> Status {
        self.refresh_outputs();
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            match read(&self.inputs, &self.parameters, &self.outputs, *vr) {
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
        let status = self.get("GetReal", "Real", vrs, values, md::get_real);
        // Loads near the overflow limit can make the start state or the outputs of the current
        // inputs overflow: never hand out a non-finite number as fine.
        if status == Status::Ok
            && let Some((vr, _)) = vrs.iter().zip(values.iter()).find(|(_, v)| !v.is_finite())
        {
            let name = md::variable(*vr).map_or("?", |v| v.name);
            return self.refuse(
                "GetReal",
                &format!("{name} is not finite for the current inputs and parameters (loads near the overflow limit)"),
            );
        }
        status
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get("GetInteger", "Integer", vrs, values, md::get_integer)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Status {
        self.get("GetBoolean", "Boolean", vrs, values, md::get_boolean)
    }

    /// Variables without a settable Real: every value reference is refused by name.
    pub fn refuse_set(&self, name: &str, kind: &str, vrs: &[u32]) -> Status {
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match md::variable(*vr) {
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
        const CALL: &str = "SetReal";
        let started = self.integrator.is_some();
        let (mut inputs, mut parameters) = (self.inputs, self.parameters);
        let mut tunables_changed = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let Some(variable) = md::variable(vr).filter(|v| v.kind == VariableKind::Real) else {
                return self.refuse(CALL, &format!("no Real variable has value reference {vr}"));
            };
            match (variable.causality, variable.variability) {
                (Causality::Output, _) => {
                    return self.refuse(
                        CALL,
                        &format!("{} is an output and cannot be set", variable.name),
                    );
                }
                (Causality::Parameter, Variability::Fixed) if started => {
                    return self.refuse(
                        CALL,
                        &format!(
                            "{} is a fixed parameter: set it before fmi2ExitInitializationMode",
                            variable.name
                        ),
                    );
                }
                (Causality::Parameter, _) => tunables_changed = true,
                _ => {}
            }
            if !value.is_finite() {
                return self.refuse(
                    CALL,
                    &format!("{} = {value} is not finite; value unchanged", variable.name),
                );
            }
            let slot =
                md::real_slot(&mut inputs, &mut parameters, vr).expect("settable Real has a slot");
            *slot = value;
        }
        if started
            && tunables_changed
            && let Err(e) = parameters.validate()
        {
            return self.refuse(CALL, &format!("{e}; values unchanged"));
        }
        self.inputs = inputs;
        self.parameters = parameters;
        self.outputs_stale = true;
        if let Some(integrator) = &mut self.integrator {
            integrator.set_friction(&parameters);
        }
        if inputs.brake_normal_force < 0.0 && !self.lifted_pads_reported {
            self.lifted_pads_reported = true;
            self.log(
                Status::Warning,
                Category::StatusWarning,
                &format!(
                    "{}{CALL}: brakeNormalForce = {} N is negative: the pads are lifted and there is no friction (reported once)",
                    self.api, inputs.brake_normal_force
                ),
            );
            return Status::Warning;
        }
        Status::Ok
    }

    /// Advances from `t` by `h`, switching between stick and slip at the exact instants.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const CALL: &str = "DoStep";
        if !(h > 0.0 && h.is_finite()) {
            return self.refuse(
                CALL,
                &format!("communicationStepSize {h} must be finite and > 0"),
            );
        }
        let now = self.clock.now();
        if !t.is_finite() || !Clock::matches(now, t, h) {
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
        let ramp = self.ramp();
        let Some(integrator) = self.integrator.as_mut() else {
            return self.fail(CALL, "stepping without an integrator");
        };
        let before: Motion = *integrator.motion();
        let (logger, filter) = (&self.logger, self.filter);
        let log_switches = filter.passes(Status::Ok, Category::Events);
        let result = integrator.step(&ramp, h, &mut |s| {
            if log_switches {
                logger.log(
                    Status::Ok,
                    Category::Events.name(),
                    &describe(now + s.offset, &s),
                );
            }
        });
        // Inputs move along their derivatives: the end of this step is where the next begins,
        // unless the master sets new values.
        let inputs = self.inputs.advanced(&self.input_slopes, h);
        let result = result.map_err(|e| e.to_string()).and_then(|()| {
            if let Some(name) = inputs.first_non_finite() {
                return Err(format!(
                    "{name} would leave the finite numbers along its derivative"
                ));
            }
            // A finite state can still give overflowing accelerations (loads near f64::MAX):
            // such a step is refused, not reported as fine.
            let end = outputs(integrator, &loads(&inputs));
            match end.first_non_finite() {
                Some(name) => Err(format!("{name} is not finite at the step's end")),
                None => Ok(end),
            }
        });
        match result {
            Ok(end) => {
                self.clock.advance(h);
                self.inputs = inputs;
                self.outputs = end;
                self.outputs_stale = false;
                Status::Ok
            }
            Err(e) => {
                integrator.set_motion(before);
                self.phase = Phase::Error;
                self.refuse(
                    CALL,
                    &format!("step from t = {now} by {h} s failed: {e}; state kept at t = {now}"),
                )
            }
        }
    }

    /// The loads over the next step: the inputs and their derivatives.
    fn ramp(&self) -> LoadRamp {
        LoadRamp {
            start: loads(&self.inputs),
            slope: loads(&self.input_slopes),
        }
    }

    /// `fmi2SetRealInputDerivatives`: first derivatives of Real inputs; all or nothing.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        const CALL: &str = "SetRealInputDerivatives";
        let mut slopes = self.input_slopes;
        let mut parameters = self.parameters;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let Some(variable) = md::variable(vr).filter(|_| is_input(vr)) else {
                return self.refuse(CALL, &format!("value reference {vr} is not a Real input"));
            };
            if order != 1 {
                return self.refuse(
                    CALL,
                    &format!(
                        "{}: derivative order {order} is not supported (only 1)",
                        variable.name
                    ),
                );
            }
            if !value.is_finite() {
                return self.refuse(
                    CALL,
                    &format!("d/dt {} = {value} is not finite; unchanged", variable.name),
                );
            }
            *md::real_slot(&mut slopes, &mut parameters, vr).expect("input slot") = value;
        }
        self.input_slopes = slopes;
        self.outputs_stale = true;
        Status::Ok
    }

    /// `fmi2GetRealOutputDerivatives`: first time derivatives of the continuous outputs at the
    /// current time (end of the last step).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        const CALL: &str = "GetRealOutputDerivatives";
        let Some(integrator) = &self.integrator else {
            return self.refuse(CALL, "no motion yet");
        };
        let (first, second, torque_rate) = integrator.rates(&self.ramp(), 0.0);
        for ((&vr, &order), value) in vrs.iter().zip(orders).zip(values.iter_mut()) {
            use md::vr::*;
            use physics::index as index_of;
            if order != 1 {
                return self.refuse(
                    CALL,
                    &format!("derivative order {order} is not supported (only 1)"),
                );
            }
            *value = match vr {
                SLIP_VELOCITY => first[index_of::ROTOR_SPEED] - first[index_of::BRAKE_SPEED],
                DRIVE_ANGLE => first[index_of::DRIVE_ANGLE],
                ROTOR_ANGLE => first[index_of::ROTOR_ANGLE],
                BRAKE_ANGLE => first[index_of::BRAKE_ANGLE],
                TIRE_ANGLE => first[index_of::TIRE_ANGLE],
                DRIVE_SPEED => first[index_of::DRIVE_SPEED],
                ROTOR_SPEED => first[index_of::ROTOR_SPEED],
                BRAKE_SPEED => first[index_of::BRAKE_SPEED],
                TIRE_SPEED => first[index_of::TIRE_SPEED],
                DRIVE_ACCELERATION => second[index_of::DRIVE_SPEED],
                ROTOR_ACCELERATION => second[index_of::ROTOR_SPEED],
                BRAKE_ACCELERATION => second[index_of::BRAKE_SPEED],
                TIRE_ACCELERATION => second[index_of::TIRE_SPEED],
                BRAKE_TORQUE => torque_rate,
                _ => {
                    return self.refuse(
                        CALL,
                        &format!("value reference {vr} is not a continuous Real output"),
                    );
                }
            };
            if !value.is_finite() {
                let name = md::variable(vr).map_or("?", |v| v.name);
                return self.refuse(
                    CALL,
                    &format!("d/dt {name} is not finite for the current inputs (loads near the overflow limit)"),
                );
            }
        }
        Status::Ok
    }

    /// `fmi2GetFMUstate`: everything that evolves or was set.
    pub fn snapshot(&self) -> Snapshot {
        let zero_outputs = Outputs::default();
        Snapshot {
            phase: self.phase,
            start_time: self.start_time,
            stop_time: self.stop_time,
            clock: (self.clock.base, self.clock.step, self.clock.steps),
            reals: snapshot::settable_reals()
                .map(|vr| {
                    let value = md::get_real(&self.inputs, &self.parameters, &zero_outputs, vr)
                        .unwrap_or(0.0);
                    let slope = if is_input(vr) {
                        md::get_real(&self.input_slopes, &self.parameters, &zero_outputs, vr)
                            .unwrap_or(0.0)
                    } else {
                        0.0
                    };
                    (vr, value, slope)
                })
                .collect(),
            motion: self.integrator.as_ref().map(|i| *i.motion()),
            lifted_pads_reported: self.lifted_pads_reported,
        }
    }

    /// `fmi2SetFMUstate`: back to a snapshot of this model (checked when it was read).
    pub fn restore(&mut self, snapshot: &Snapshot) -> Status {
        let (mut inputs, mut slopes, mut parameters) =
            (self.inputs, self.input_slopes, self.parameters);
        for &(vr, value, slope) in &snapshot.reals {
            let Some(slot) = md::real_slot(&mut inputs, &mut parameters, vr) else {
                return self.refuse(
                    "SetFMUstate",
                    &format!("the state names unknown value reference {vr}"),
                );
            };
            *slot = value;
            if is_input(vr) {
                let mut unused = parameters;
                *md::real_slot(&mut slopes, &mut unused, vr).expect("input slot") = slope;
            }
        }
        if snapshot.motion.is_some()
            && let Err(e) = parameters.validate()
        {
            return self.refuse("SetFMUstate", &format!("the state's {e}"));
        }
        self.integrator = snapshot.motion.map(|motion| {
            // Rebuild the dynamics only when the fixed parameters differ: caches stay warm for
            // the usual save-and-retry of a master.
            let mut integrator = match self.integrator.take() {
                Some(i) if same_dynamics(i.parameters(), &parameters) => i,
                _ => Integrator::at_equilibrium(&parameters, &loads(&inputs)),
            };
            integrator.set_friction(&parameters);
            integrator.set_motion(motion);
            integrator
        });
        self.inputs = inputs;
        self.input_slopes = slopes;
        self.parameters = parameters;
        self.phase = snapshot.phase;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        let (base, step, steps) = snapshot.clock;
        self.clock = Clock { base, step, steps };
        self.lifted_pads_reported = snapshot.lifted_pads_reported;
        self.outputs_stale = true;
        Status::Ok
    }

    /// `fmi2LastSuccessfulTime`: the time of the last completed step.
    pub fn last_successful_time(&self) -> f64 {
        self.clock.now()
    }
}

#[cfg(test)]
mod tests;
