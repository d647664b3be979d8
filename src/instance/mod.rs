//! One simulation instance, independent of the FMI version: its variables, its phase in the
//! call sequence, its clock and its integrator. The ABI layer translates C calls into these
//! methods; every refusal is logged here with a message that names the call.

mod log;
mod state;

pub use log::{Category, LogFilter, Logger, Silent, Status};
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
            Some(integrator) => outputs(integrator, &loads),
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
        self.get("GetReal", "Real", vrs, values, md::get_real)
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
        let ramp = LoadRamp::constant(loads(&self.inputs));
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
        if let Err(e) = result {
            integrator.set_motion(before);
            self.phase = Phase::Error;
            return self.refuse(
                CALL,
                &format!("step from t = {now} by {h} s failed: {e}; state kept at t = {now}"),
            );
        }
        self.clock.advance(h);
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
