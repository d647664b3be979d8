//! BrakeGroan for the generic FMI layer (`fmi-layer`): how its variables map onto the physics
//! and the solver, its part of an FMU state, and the texts of its event log lines. The call
//! sequence, argument checks, clock, input derivatives and the FMU-state envelope are the
//! layer's.

use crate::model_description::{self as md, Inputs, Outputs};
use crate::physics::{self, Contact, Direction, Loads, Parameters, STATES, State};
use crate::solver::{Integrator, LoadRamp, Motion, Switch, SwitchKind};
use fmi_layer::{EventSink, Model, ModelDescription, Reader, SetReals, StepError, all_finite};

/// One BrakeGroan instance's model: what was set, the motion and the outputs shown.
pub struct BrakeGroanModel {
    inputs: Inputs,
    parameters: Parameters,
    outputs: Outputs,
    /// `outputs`' Reals by slot, for the layer's reads.
    output_reals: [f64; md::REAL_OUTPUT_COUNT],
    /// Whether every value of `output_reals` is finite (tested where they are computed).
    output_reals_finite: bool,
    outputs_stale: bool,
    integrator: Option<Integrator>,
    lifted_pads_reported: bool,
}

/// BrakeGroan's part of an FMU state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Payload {
    /// The motion, once initialization is over.
    pub motion: Option<Motion>,
    pub lifted_pads_reported: bool,
}

/// Whether two parameter sets give the same linear dynamics (all but the friction law).
fn same_dynamics(a: &Parameters, b: &Parameters) -> bool {
    let friction_free = |p: &Parameters| Parameters {
        rb: 0.0,
        mu_s: 0.0,
        mu_k: 0.0,
        friction_speed: [0.0; physics::CURVE_POINTS],
        friction_coefficient: [0.0; physics::CURVE_POINTS],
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
        friction_point_crossings: i32::try_from(integrator.curve_crossings()).unwrap_or(i32::MAX),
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
        SwitchKind::CurvePoint {
            point,
            direction,
            rising,
        } => format!(
            "friction curve point {} (slipping {}): slip speed {} frictionSpeed[{}], kinetic torque {:.6} N.m",
            point + 1,
            direction_name(direction),
            if rising {
                "rises through"
            } else {
                "falls through"
            },
            point + 1,
            switch.torque
        ),
    };
    format!("t = {time:.12} s: {what}")
}

/// The log category of the friction curve's point crossings (declared in the XML).
const FRICTION_CURVE_LOG: &str = "logFrictionCurve";

/// Reports a switch at `time` to the layer, with its log line when its category is logged:
/// stick-slip switches under logEvents, friction curve points under their own category.
fn report(events: &mut dyn EventSink, time: f64, switch: &Switch) {
    // FMI 2.0 never stops a step early; an FMI 3.0 layer may, once the solver can.
    let _ = events.event(time);
    if switch.kind.is_curve_point() {
        if events.logging_in(FRICTION_CURVE_LOG) {
            events.log_in(FRICTION_CURVE_LOG, &describe(time, switch));
        }
    } else if events.logging() {
        events.log(&describe(time, switch));
    }
}

impl BrakeGroanModel {
    /// The outputs to show until the inputs or the motion change, with their Reals by slot and
    /// whether those are all finite.
    #[inline]
    fn show(&mut self, outputs: Outputs, reals: [f64; md::REAL_OUTPUT_COUNT], finite: bool) {
        self.outputs = outputs;
        self.output_reals = reals;
        self.output_reals_finite = finite;
        self.outputs_stale = false;
    }

    /// Recomputes the outputs (inputs or the motion changed since they were last computed).
    #[inline(never)]
    fn recompute_outputs(&mut self) {
        let loads = loads(&self.inputs);
        let shown = match &self.integrator {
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
        let reals = shown.reals();
        self.show(shown, reals, all_finite(&reals));
    }

    /// The loads over the next step: the inputs and their derivatives.
    fn ramp(&self, slopes: &Inputs) -> LoadRamp {
        LoadRamp {
            start: loads(&self.inputs),
            slope: loads(slopes),
        }
    }
}

impl Model for BrakeGroanModel {
    type Payload = Payload;
    const STATE_MAGIC: [u8; 4] = *b"BGFS";

    fn description() -> &'static ModelDescription {
        &md::DESCRIPTION
    }

    fn new() -> Self {
        BrakeGroanModel {
            inputs: Inputs::default(),
            parameters: md::start_parameters(),
            outputs: Outputs::default(),
            output_reals: Outputs::default().reals(),
            output_reals_finite: true,
            outputs_stale: true,
            integrator: None,
            lifted_pads_reported: false,
        }
    }

    /// Recomputes the outputs if inputs or the motion changed since they were last computed.
    #[inline]
    fn refresh_outputs(&mut self) {
        if self.outputs_stale {
            self.recompute_outputs();
        }
    }

    #[inline]
    fn real_outputs(&self) -> Option<&[f64]> {
        Some(&self.output_reals)
    }

    #[inline]
    fn real_outputs_finite(&self) -> bool {
        self.output_reals_finite
    }

    #[inline]
    fn real(&self, vr: u32) -> Option<f64> {
        md::get_real(&self.inputs, &self.parameters, &self.outputs, vr)
    }

    fn integer(&self, vr: u32) -> Option<i32> {
        md::get_integer(&self.inputs, &self.parameters, &self.outputs, vr)
    }

    fn boolean(&self, vr: u32) -> Option<bool> {
        md::get_boolean(&self.inputs, &self.parameters, &self.outputs, vr)
    }

    #[inline]
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        what: SetReals,
    ) -> Result<Option<String>, String> {
        if what.parameters {
            let (mut inputs, mut parameters) = (self.inputs, self.parameters);
            for (&vr, &value) in vrs.iter().zip(values) {
                *md::real_slot(&mut inputs, &mut parameters, vr).ok_or("not settable")? = value;
            }
            if what.started {
                parameters.validate().map_err(|e| e.to_string())?;
            }
            self.inputs = inputs;
            self.parameters = parameters;
            if let Some(integrator) = &mut self.integrator {
                integrator.set_friction(&parameters);
            }
        } else {
            // Inputs only: nothing to validate, and nothing can be refused half-way.
            for (&vr, &value) in vrs.iter().zip(values) {
                if let Some(slot) = md::input_slot(&mut self.inputs, vr) {
                    *slot = value;
                }
            }
        }
        self.outputs_stale = true;
        if self.inputs.brake_normal_force < 0.0 && !self.lifted_pads_reported {
            self.lifted_pads_reported = true;
            return Ok(Some(format!(
                "brakeNormalForce = {} N is negative: the pads are lifted and there is no friction (reported once)",
                self.inputs.brake_normal_force
            )));
        }
        Ok(None)
    }

    fn enter_initialization(&mut self) {
        self.outputs_stale = true;
    }

    /// Starts the motion: sticking static equilibrium under the current inputs, slipping at once
    /// where the brake cannot hold it.
    fn exit_initialization(
        &mut self,
        start_time: f64,
        events: &mut dyn EventSink,
    ) -> Result<(), String> {
        self.parameters.validate().map_err(|e| e.to_string())?;
        let loads = loads(&self.inputs);
        let mut integrator = Integrator::at_equilibrium(&self.parameters, &loads);
        if !integrator.state().iter().all(|v| v.is_finite()) {
            return Err(
                "the start loads give a non-finite static equilibrium (loads near the overflow limit)"
                    .into(),
            );
        }
        integrator.resolve_contact(&loads, &mut |s| report(events, start_time, &s));
        self.integrator = Some(integrator);
        self.outputs_stale = true;
        Ok(())
    }

    /// Advances from `now` by `h`, switching between stick and slip at the exact instants.
    #[inline]
    fn do_step(
        &mut self,
        now: f64,
        h: f64,
        input_slopes: &[f64],
        events: &mut dyn EventSink,
    ) -> Result<(), StepError> {
        let slopes = Inputs::from_slots(input_slopes);
        let ramp = self.ramp(&slopes);
        let Some(integrator) = self.integrator.as_mut() else {
            return Err(StepError::Fatal("stepping without an integrator".into()));
        };
        let before: Motion = *integrator.motion();
        let result = integrator.step(&ramp, h, &mut |s| report(events, now + s.offset, &s));
        // Inputs move along their derivatives: the end of this step is where the next begins,
        // unless the master sets new values.
        let inputs = self.inputs.advanced(&slopes, h);
        let failure = match result {
            Err(e) => e.to_string(),
            Ok(()) => match inputs.first_non_finite() {
                Some(name) => format!("{name} would leave the finite numbers along its derivative"),
                None => {
                    // A finite state can still give overflowing accelerations (loads near
                    // f64::MAX): such a step is refused, not reported as fine. All 14 are
                    // tested without a branch per value; the name is looked up only on failure.
                    let end = outputs(integrator, &loads(&inputs));
                    let reals = end.reals();
                    if all_finite(&reals) {
                        self.inputs = inputs;
                        self.show(end, reals, true);
                        return Ok(());
                    }
                    let name = end.first_non_finite().unwrap_or("an output");
                    format!("{name} is not finite at the step's end")
                }
            },
        };
        integrator.set_motion(before);
        Err(StepError::Failed(failure))
    }

    fn input_derivatives_changed(&mut self) {
        self.outputs_stale = true;
    }

    /// First time derivatives of the continuous outputs at the current time.
    fn output_derivatives(
        &self,
        vrs: &[u32],
        values: &mut [f64],
        input_slopes: &[f64],
    ) -> Result<(), String> {
        let Some(integrator) = &self.integrator else {
            return Err("no motion yet".into());
        };
        let (first, second, torque_rate) =
            integrator.rates(&self.ramp(&Inputs::from_slots(input_slopes)), 0.0);
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            use md::vr::*;
            use physics::index as index_of;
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
                _ => return Err(format!("value reference {vr} has no derivative")),
            };
        }
        Ok(())
    }

    fn payload(&self) -> Payload {
        Payload {
            motion: self.integrator.as_ref().map(|i| *i.motion()),
            lifted_pads_reported: self.lifted_pads_reported,
        }
    }

    fn restore(&mut self, reals: &[(u32, f64, f64)], payload: &Payload) -> Result<(), String> {
        let (mut inputs, mut parameters) = (self.inputs, self.parameters);
        for &(vr, value, _) in reals {
            *md::real_slot(&mut inputs, &mut parameters, vr)
                .ok_or_else(|| format!("the state names unknown value reference {vr}"))? = value;
        }
        // The parameters in use were validated when they were set: the usual save-and-retry of
        // a master skips the validation (its eigenvalue check allocates).
        let in_use = self.integrator.is_some() && parameters == self.parameters;
        if payload.motion.is_some() && !in_use {
            parameters
                .validate()
                .map_err(|e| format!("the state's {e}"))?;
        }
        self.integrator = payload.motion.map(|motion| {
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
        self.parameters = parameters;
        self.lifted_pads_reported = payload.lifted_pads_reported;
        self.outputs_stale = true;
        Ok(())
    }

    /// Motion flag u8, then state 8 x f64, contact u8, switch count u64; lifted-pads flag u8;
    /// friction curve segment u8, curve point crossings u64.
    fn write_payload(payload: &Payload, p: &mut Vec<u8>) {
        p.push(payload.motion.is_some() as u8);
        let motion = payload.motion.unwrap_or(Motion::sticking(State::zeros()));
        for v in motion.state.iter() {
            p.extend_from_slice(&v.to_le_bytes());
        }
        p.push(match motion.contact {
            Contact::Sticking => 0,
            Contact::Slipping(Direction::Forward) => 1,
            Contact::Slipping(Direction::Backward) => 2,
        });
        p.extend_from_slice(&motion.transitions.to_le_bytes());
        p.push(payload.lifted_pads_reported as u8);
        // Appended after the fields of states without a friction curve.
        p.push(motion.segment.min(u8::MAX as usize) as u8);
        p.extend_from_slice(&motion.curve_crossings.to_le_bytes());
    }

    fn read_payload(r: &mut Reader, started: bool) -> Result<Payload, &'static str> {
        let has_motion = r.flag()?;
        let mut state = State::zeros();
        for i in 0..STATES {
            state[i] = r.f64()?;
        }
        let contact = match r.u8()? {
            0 => Contact::Sticking,
            1 => Contact::Slipping(Direction::Forward),
            2 => Contact::Slipping(Direction::Backward),
            _ => return Err("unknown contact"),
        };
        let transitions = r.u64()?;
        let lifted_pads_reported = r.flag()?;
        let segment = usize::from(r.u8()?);
        if segment >= physics::CURVE_POINTS {
            return Err("friction curve segment out of range");
        }
        let curve_crossings = r.u64()?;
        // A motion exists exactly once initialization is over.
        if started != has_motion {
            return Err("phase and motion do not fit together");
        }
        if !state.iter().all(|v| v.is_finite()) {
            return Err("non-finite value");
        }
        // Sticking rotor and pad share one speed exactly (the solver keeps them so): a state
        // that says otherwise was never saved by this FMU.
        if has_motion
            && contact == Contact::Sticking
            && state[physics::index::ROTOR_SPEED] != state[physics::index::BRAKE_SPEED]
        {
            return Err("sticking, but rotor and brake speeds differ");
        }
        Ok(Payload {
            motion: has_motion.then_some(Motion {
                state,
                contact,
                transitions,
                segment,
                curve_crossings,
            }),
            lifted_pads_reported,
        })
    }
}

#[cfg(test)]
mod tests;
