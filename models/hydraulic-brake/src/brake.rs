//! One wheel's brake hydraulics as a steppable system: what an FMI 2.0 Co-Simulation slave needs.

use crate::dopri5::{self, Failure, Tolerances};
use crate::physics::Hydraulics;
use crate::{Error, Parameters};

/// Largest pedal force accepted (N): several times what a driver can push, so a larger value is
/// a unit or wiring mistake, and it bounds every pressure the model can reach.
pub const MAX_PEDAL_FORCE: f64 = 5000.0;
/// Relative tolerance of the Dormand-Prince error control ([`crate::dopri5`]).
pub const RELATIVE_TOLERANCE: f64 = 1e-10;
/// Absolute tolerance of the Dormand-Prince error control on the fluid volume (m^3): 1e-10 of
/// the volume at contact with the default parameters.
pub const ABSOLUTE_TOLERANCE: f64 = 3e-17;
const TOLERANCES: Tolerances = Tolerances {
    relative: RELATIVE_TOLERANCE,
    absolute: ABSOLUTE_TOLERANCE,
};
/// Longest interval one solver run covers (s): a held pedal's volume is checked for having
/// settled between runs at least this often.
const MAX_SOLVE_SPAN: f64 = 0.05;
/// Longest communication step accepted (s).
pub const MAX_STEP_SIZE: f64 = 3600.0;
/// Most Dormand-Prince steps (accepted and rejected) one call of [`HydraulicBrake::step`] may
/// take: the bound on its work, whatever the parameters and the step. Valid parameters can make
/// the line so fast (a wide, short line) that the explicit method needs millions of steps per
/// second of a ramp; such a step is refused with the state unchanged, and a shorter one goes
/// through.
pub const MAX_SOLVER_STEPS: u32 = 1_000_000;
/// Spans shorter than this (s) take one classical Runge-Kutta step instead of a Dormand-Prince
/// run, whose step-size control cannot resolve them (a step of 5e-324 s underflows it).
const MIN_SOLVE_SPAN: f64 = 1e-12;
/// Number of f64 values in the state vector: fluid volume (m^3), pedal force (N).
pub const STATE_LEN: usize = 2;
const STATE_MAGIC: &[u8; 4] = b"HBRK";
const STATE_VERSION: u16 = 1;
/// Length of [`HydraulicBrake::to_bytes`]: magic, version, value count, the values.
pub const STATE_BYTES: usize = 4 + 2 + 2 + 8 * STATE_LEN;

/// What the model reports at the current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// pedal force in effect (N)
    pub pedal_force: f64,
    /// master cylinder pressure (Pa, gauge)
    pub master_cylinder_pressure: f64,
    /// caliper pressure (Pa, gauge)
    pub caliper_pressure: f64,
    /// pad normal force summed over both friction faces (N, >= 0): BrakeGroan's input
    pub brake_normal_force: f64,
    /// caliper piston travel from the retracted position (m)
    pub piston_travel: f64,
    /// fluid flow through the line towards the caliper (m^3/s)
    pub line_flow: f64,
}

/// The brake hydraulics of one wheel, pedal to pad.
#[derive(Debug, Clone, PartialEq)]
pub struct HydraulicBrake {
    hydraulics: Hydraulics,
    volume: f64,
    pedal_force: f64,
}

/// The solver steps one call of [`HydraulicBrake::step`] may take, shared by its spans.
struct Budget {
    /// the step's whole budget ([`MAX_SOLVER_STEPS`] in every FMU step)
    max: u32,
    /// what its spans have not taken yet
    left: u32,
}

/// The ODE over one step, time counted from the step's start.
struct TravelOde<'a> {
    hydraulics: &'a Hydraulics,
    pedal_force_start: f64,
    pedal_force_slope: f64,
}

impl TravelOde<'_> {
    /// dV/dt at `t` into the step with `volume` in line and caliper.
    fn rate(&self, t: f64, volume: f64) -> f64 {
        let pedal = pedal_force_at(self.pedal_force_start, self.pedal_force_slope, t);
        self.hydraulics
            .volume_rate(self.hydraulics.master_cylinder_pressure(pedal), volume)
    }
}

/// Whether the pedal force is held from `t` on under the ramp (start, slope): no ramp, or the
/// foot already off the pedal.
fn held((start, slope): (f64, f64), t: f64) -> bool {
    slope == 0.0 || (slope < 0.0 && pedal_force_at(start, slope, t) == 0.0)
}

/// The refusal of a step whose work would exceed its budget of `max_steps` solver steps
/// ([`MAX_SOLVER_STEPS`] in every FMU step).
fn too_stiff(max_steps: u32, at: f64) -> Error {
    Error::Integration(format!(
        "the step needs more than {max_steps} solver steps (reached t = {at:e} s into \
         it): the line's time constant is too short for a step this long; retry with a \
         shorter step"
    ))
}

fn finite_volume(volume: f64, t: f64) -> Result<f64, Error> {
    if volume.is_finite() {
        Ok(volume)
    } else {
        Err(Error::Integration(format!(
            "non-finite fluid volume after t = {t:e} s"
        )))
    }
}

/// One classical Runge-Kutta step of length `h` from (`t`, `volume`).
fn rk4(ode: &TravelOde, t: f64, h: f64, volume: f64) -> f64 {
    let f = |t: f64, v: f64| ode.rate(t, v);
    let k1 = f(t, volume);
    let k2 = f(t + h / 2.0, volume + h / 2.0 * k1);
    let k3 = f(t + h / 2.0, volume + h / 2.0 * k2);
    let k4 = f(t + h, volume + h * k3);
    volume + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// The ramp, with the foot off the pedal once it reaches zero.
fn pedal_force_at(start: f64, slope: f64, t: f64) -> f64 {
    (start + slope * t).max(0.0)
}

fn check_pedal_force(name: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() && (0.0..=MAX_PEDAL_FORCE).contains(&value) {
        Ok(())
    } else {
        Err(Error::Input {
            name,
            value,
            rule: format!("finite and within [0, {MAX_PEDAL_FORCE}] N"),
        })
    }
}

fn check_finite(name: &'static str, value: f64, rule: &str) -> Result<(), Error> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::Input {
            name,
            value,
            rule: rule.to_string(),
        })
    }
}

impl HydraulicBrake {
    /// Starts at the static equilibrium under `pedal_force`: no flow, caliper pressure equal to
    /// master cylinder pressure.
    pub fn at_equilibrium(parameters: &Parameters, pedal_force: f64) -> Result<Self, Error> {
        parameters.validate()?;
        check_pedal_force("pedalForce", pedal_force)?;
        let hydraulics = Hydraulics::new(parameters);
        let travel =
            hydraulics.equilibrium_travel(hydraulics.master_cylinder_pressure(pedal_force));
        Ok(Self {
            hydraulics,
            volume: hydraulics.volume(travel),
            pedal_force,
        })
    }

    pub fn parameters(&self) -> &Parameters {
        &self.hydraulics.p
    }

    /// Advances by `h` seconds with the pedal force `start + slope * t` over the step (slope 0:
    /// held; a ramp that reaches zero leaves the pedal released for the rest of the step).
    /// On error the state is unchanged.
    pub fn step(
        &mut self,
        pedal_force_start: f64,
        pedal_force_slope: f64,
        h: f64,
    ) -> Result<(), Error> {
        self.step_within(pedal_force_start, pedal_force_slope, h, MAX_SOLVER_STEPS)
    }

    /// [`HydraulicBrake::step`] in at most `max_steps` solver steps (accepted and rejected,
    /// over all of the step's spans), refused beyond them.
    fn step_within(
        &mut self,
        pedal_force_start: f64,
        pedal_force_slope: f64,
        h: f64,
        max_steps: u32,
    ) -> Result<(), Error> {
        check_pedal_force("pedalForce", pedal_force_start)?;
        check_finite("der(pedalForce)", pedal_force_slope, "finite")?;
        if !(h.is_finite() && (0.0..=MAX_STEP_SIZE).contains(&h)) {
            return Err(Error::Input {
                name: "communicationStepSize",
                value: h,
                rule: format!("finite and within [0, {MAX_STEP_SIZE}] s"),
            });
        }
        let end_force = pedal_force_at(pedal_force_start, pedal_force_slope, h);
        check_pedal_force("pedalForce at the end of the step", end_force)?;

        // The master cylinder pressure has kinks in time where the ramp crosses the response
        // force, the run-out force or zero: integrate up to each and restart there, so the
        // error control never has to step across one. A kink within rounding of either end of
        // the step is left alone: the piece before or after it would be too short to step.
        let p = &self.hydraulics.p;
        let run_out = p.pedal_response_force
            + p.booster_max_assist / ((p.booster_gain - 1.0) * p.pedal_ratio);
        let mut kinks = [p.pedal_response_force, run_out, 0.0].map(|force| {
            let t = (force - pedal_force_start) / pedal_force_slope;
            if t > 1e-9 * h && t < h * (1.0 - 1e-9) {
                t
            } else {
                h
            }
        });
        kinks.sort_by(f64::total_cmp);
        let mut volume = self.volume;
        let mut t0 = 0.0;
        let mut budget = Budget {
            max: max_steps,
            left: max_steps,
        };
        let ramp = (pedal_force_start, pedal_force_slope);
        for t_end in kinks {
            if t_end <= t0 {
                continue;
            }
            if held(ramp, t0) {
                // Spans of 100 time constants at most: a settled volume is found early and the
                // rest of the span skipped, however short the time constant.
                while t0 < t_end {
                    if let Some(end) = self.settled(ramp, (t0, t_end), volume) {
                        volume = end;
                        t0 = t_end;
                        break;
                    }
                    let pressure = self.hydraulics.master_cylinder_pressure(pedal_force_at(
                        pedal_force_start,
                        pedal_force_slope,
                        t0,
                    ));
                    let span = (100.0 / self.decay_rate(pressure, volume)).min(MAX_SOLVE_SPAN);
                    let span = if span > 0.0 { span } else { MAX_SOLVE_SPAN };
                    let t1 = if t_end - t0 <= span * (1.0 + 1e-9) {
                        t_end
                    } else {
                        t0 + span
                    };
                    volume = self.solve(ramp, (t0, t1), volume, &mut budget)?;
                    t0 = t1;
                }
                continue;
            }
            // At most 72000 spans: h <= MAX_STEP_SIZE.
            let spans = (((t_end - t0) / MAX_SOLVE_SPAN).ceil() as u32).max(1);
            let start = t0;
            for i in 1..=spans {
                let t1 = if i == spans {
                    t_end
                } else {
                    start + (t_end - start) * f64::from(i) / f64::from(spans)
                };
                if t1 > t0 {
                    volume = self.solve(ramp, (t0, t1), volume, &mut budget)?;
                    t0 = t1;
                }
            }
        }
        self.volume = volume;
        self.pedal_force = end_force;
        Ok(())
    }

    /// The volume at `t_end` if the pedal force is held from `t` on and `volume` has settled:
    /// within the solver's tolerance of its equilibrium, with so many time constants left that
    /// the rest of the deviation decays below rounding. The volume obeys one autonomous
    /// equation then, whose solutions approach the equilibrium monotonically at a rate of at
    /// least the smaller of the rates at either end.
    fn settled(&self, ramp: (f64, f64), (t, t_end): (f64, f64), volume: f64) -> Option<f64> {
        if !held(ramp, t) {
            return None;
        }
        let h = &self.hydraulics;
        let pressure = h.master_cylinder_pressure(pedal_force_at(ramp.0, ramp.1, t));
        let equilibrium = h.volume(h.equilibrium_travel(pressure));
        if (volume - equilibrium).abs() > ABSOLUTE_TOLERANCE + RELATIVE_TOLERANCE * equilibrium {
            return None;
        }
        let slowest = self
            .decay_rate(pressure, volume)
            .min(self.decay_rate(pressure, equilibrium));
        // e^-50: of a deviation within the tolerance, nothing a double can hold is left.
        (slowest * (t_end - t) >= 50.0).then_some(equilibrium)
    }

    /// The rate at which the volume approaches its equilibrium near `volume` (1/s):
    /// -d(dV/dt)/dV, by a difference over a part in 1e6 of the volume.
    fn decay_rate(&self, master_pressure: f64, volume: f64) -> f64 {
        let h = &self.hydraulics;
        let dv = 1e-6 * volume.abs() + ABSOLUTE_TOLERANCE;
        (h.volume_rate(master_pressure, volume) - h.volume_rate(master_pressure, volume + dv)) / dv
    }

    /// One Dormand-Prince run from `t0` to `t1` (times from the step's start) under the pedal
    /// ramp (start, slope), taking at most the solver steps left in `budget` and counting them
    /// off it.
    fn solve(
        &self,
        (pedal_force_start, pedal_force_slope): (f64, f64),
        (t0, t1): (f64, f64),
        volume: f64,
        Budget { max, left: budget }: &mut Budget,
    ) -> Result<f64, Error> {
        let ode = TravelOde {
            hydraulics: &self.hydraulics,
            pedal_force_start,
            pedal_force_slope,
        };
        if *budget == 0 {
            return Err(too_stiff(*max, t0));
        }
        if t1 - t0 < MIN_SOLVE_SPAN {
            *budget -= 1;
            return finite_volume(rk4(&ode, t0, t1 - t0, volume), t1);
        }
        // Initial step chosen by the solver, largest step the span, no stiffness test (it would
        // stop a long step at rest, where the step size is set by stability rather than
        // accuracy; the result is still error-controlled).
        let run = dopri5::integrate(
            |t, v: &[f64; 1]| [ode.rate(t, v[0])],
            (t0, t1),
            [volume],
            TOLERANCES,
            *budget,
        )
        .map_err(|e| match e {
            Failure::TooManySteps { t, .. } => too_stiff(*max, t),
            e @ Failure::StepSizeUnderflow { .. } => Error::Integration(e.to_string()),
        })?;
        *budget -= run.steps();
        finite_volume(run.y[0], t1)
    }

    /// True while the pads touch the disc (the piston is past the running clearance).
    pub fn pads_touching(&self) -> bool {
        self.hydraulics.travel(self.volume) > self.hydraulics.p.seal_rollback
    }

    /// True while the booster gives its largest assist (run-out): more pedal force adds only
    /// its lever share.
    pub fn booster_at_run_out(&self) -> bool {
        let p = &self.hydraulics.p;
        let rod = p.pedal_ratio * (self.pedal_force - p.pedal_response_force).max(0.0);
        (p.booster_gain - 1.0) * rod >= p.booster_max_assist
    }

    pub fn outputs(&self) -> Outputs {
        let h = &self.hydraulics;
        let master = h.master_cylinder_pressure(self.pedal_force);
        let travel = h.travel(self.volume);
        Outputs {
            pedal_force: self.pedal_force,
            master_cylinder_pressure: master,
            caliper_pressure: h.caliper_pressure(travel),
            brake_normal_force: h.brake_normal_force(travel),
            piston_travel: travel,
            line_flow: h.line_flow(master, travel),
        }
    }

    /// The state: `[fluid volume in line and caliper (m^3), pedal force in effect (N)]`.
    pub fn state(&self) -> [f64; STATE_LEN] {
        [self.volume, self.pedal_force]
    }

    /// Rebuilds a brake from [`HydraulicBrake::state`]; refuses a state no run can reach.
    pub fn from_state(parameters: &Parameters, state: [f64; STATE_LEN]) -> Result<Self, Error> {
        parameters.validate()?;
        let [volume, pedal_force] = state;
        check_pedal_force("pedalForce", pedal_force).map_err(|e| Error::State(e.to_string()))?;
        let hydraulics = Hydraulics::new(parameters);
        // The caliper pressure never leaves [0, largest master cylinder pressure], so neither
        // does the volume leave the equilibrium volumes of those two pressures.
        let largest = hydraulics.volume(
            hydraulics.equilibrium_travel(hydraulics.master_cylinder_pressure(MAX_PEDAL_FORCE)),
        );
        let slack = 1e-9 * largest;
        if !(volume.is_finite() && (-slack..=largest + slack).contains(&volume)) {
            return Err(Error::State(format!(
                "fluid volume {volume:e} m^3 is outside [0, {largest:e}] m^3, the range the pedal forces reach"
            )));
        }
        Ok(Self {
            hydraulics,
            volume,
            pedal_force,
        })
    }

    /// The state as bytes: "HBRK", version u16, value count u16, then the values as f64, all
    /// little-endian.
    pub fn to_bytes(&self) -> [u8; STATE_BYTES] {
        let mut bytes = [0u8; STATE_BYTES];
        bytes[..4].copy_from_slice(STATE_MAGIC);
        bytes[4..6].copy_from_slice(&STATE_VERSION.to_le_bytes());
        bytes[6..8].copy_from_slice(&(STATE_LEN as u16).to_le_bytes());
        for (chunk, value) in bytes[8..].chunks_exact_mut(8).zip(self.state()) {
            chunk.copy_from_slice(&value.to_le_bytes());
        }
        bytes
    }

    /// Reads [`HydraulicBrake::to_bytes`]; refuses other lengths, magic, versions or counts and
    /// values [`HydraulicBrake::from_state`] refuses.
    pub fn from_bytes(parameters: &Parameters, bytes: &[u8]) -> Result<Self, Error> {
        if bytes.len() != STATE_BYTES {
            return Err(Error::State(format!(
                "{} bytes, expected {STATE_BYTES}",
                bytes.len()
            )));
        }
        if &bytes[..4] != STATE_MAGIC {
            return Err(Error::State(
                "the bytes do not start with \"HBRK\"".to_string(),
            ));
        }
        let version = u16::from_le_bytes([bytes[4], bytes[5]]);
        let count = u16::from_le_bytes([bytes[6], bytes[7]]);
        if version != STATE_VERSION || usize::from(count) != STATE_LEN {
            return Err(Error::State(format!(
                "version {version} with {count} values, expected version {STATE_VERSION} with {STATE_LEN}"
            )));
        }
        let mut state = [0.0; STATE_LEN];
        for (value, chunk) in state.iter_mut().zip(bytes[8..].chunks_exact(8)) {
            let mut le = [0u8; 8];
            le.copy_from_slice(chunk);
            *value = f64::from_le_bytes(le);
        }
        Self::from_state(parameters, state)
    }
}

/// The pedal force whose static equilibrium gives this pad normal force (both faces), found by
/// bisection on the model's own pedal-to-pad chain.
pub fn pedal_force_for_normal_force(
    parameters: &Parameters,
    brake_normal_force: f64,
) -> Result<f64, Error> {
    parameters.validate()?;
    let hydraulics = Hydraulics::new(parameters);
    let normal_force = |pedal: f64| {
        hydraulics.brake_normal_force(
            hydraulics.equilibrium_travel(hydraulics.master_cylinder_pressure(pedal)),
        )
    };
    let largest = normal_force(MAX_PEDAL_FORCE);
    if !(brake_normal_force.is_finite()
        && brake_normal_force > 0.0
        && brake_normal_force <= largest)
    {
        return Err(Error::Input {
            name: "brakeNormalForce",
            value: brake_normal_force,
            rule: format!("finite, > 0 and <= {largest:e} N (the largest pedal force's)"),
        });
    }
    let (mut low, mut high) = (0.0, MAX_PEDAL_FORCE);
    loop {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            return Ok(high);
        }
        if normal_force(mid) < brake_normal_force {
            low = mid;
        } else {
            high = mid;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brake at rest under `pedal` N on a valid line 2 cm wide (3 mm by default): the
    /// line's time constant is ~2000 times shorter, microseconds, so that the explicit method's
    /// steps are set by its stability and a ramp needs thousands of them, rejections among them.
    fn on_a_fast_line(pedal: f64) -> HydraulicBrake {
        let p = Parameters {
            line_diameter: 0.02,
            ..Parameters::default()
        };
        HydraulicBrake::at_equilibrium(&p, pedal).unwrap()
    }

    /// One Dormand-Prince run of the step's equation under the pedal ramp `start + slope t`
    /// from (`t0`, `volume`) to `t1` at the step's tolerances, within the FMU's budget: the end
    /// volume, and the run's steps counted from the evaluations of the right-hand side (two to
    /// start, then six a step, accepted or rejected) and the rejected ones among them.
    fn counted_run(
        brake: &HydraulicBrake,
        (start, slope): (f64, f64),
        (t0, t1): (f64, f64),
        volume: f64,
    ) -> (f64, u32, u32) {
        let h = &brake.hydraulics;
        let mut evaluations = 0u32;
        let rate = |t: f64, v: &[f64; 1]| {
            evaluations += 1;
            [h.volume_rate(
                h.master_cylinder_pressure((start + slope * t).max(0.0)),
                v[0],
            )]
        };
        let run =
            dopri5::integrate(rate, (t0, t1), [volume], TOLERANCES, MAX_SOLVER_STEPS).unwrap();
        assert_eq!((evaluations - 2) % 6, 0, "{evaluations}");
        let steps = (evaluations - 2) / 6;
        (run.y[0], steps, steps - run.accepted)
    }

    fn refused_for_more_than(result: Result<(), Error>, max_steps: u32) {
        let expected = format!("more than {max_steps} solver steps");
        match result {
            Err(Error::Integration(message)) if message.contains(&expected) => {}
            other => panic!("expected a refusal for {expected}, got {other:?}"),
        }
    }

    #[test]
    fn a_span_may_take_its_accepted_and_rejected_steps_and_no_more() {
        // One span: a ramp from 100 N at 200 N/s for MAX_SOLVE_SPAN, clear of the kinks (the
        // response force 20 N, the run-out 270 N).
        let start = on_a_fast_line(100.0);
        let ramp = (100.0, 200.0);
        let (volume, steps, rejected) =
            counted_run(&start, ramp, (0.0, MAX_SOLVE_SPAN), start.volume);
        assert!(
            steps > 1000 && rejected > 0,
            "{steps} steps, {rejected} rejected"
        );
        let mut brake = start.clone();
        brake
            .step_within(ramp.0, ramp.1, MAX_SOLVE_SPAN, steps)
            .unwrap();
        assert_eq!(brake.volume, volume, "the step is that one run");
        // One step fewer, or the accepted steps alone: refused, the state kept.
        for budget in [steps - 1, steps - rejected] {
            let mut brake = start.clone();
            refused_for_more_than(
                brake.step_within(ramp.0, ramp.1, MAX_SOLVE_SPAN, budget),
                budget,
            );
            assert_eq!(brake, start);
        }
    }

    #[test]
    fn the_spans_of_a_step_share_its_budget() {
        // The same ramp for two spans of MAX_SOLVE_SPAN: each needs about half the steps of
        // the whole step.
        let start = on_a_fast_line(100.0);
        let ramp = (100.0, 200.0);
        let h = 2.0 * MAX_SOLVE_SPAN;
        let (middle, first, _) = counted_run(&start, ramp, (0.0, MAX_SOLVE_SPAN), start.volume);
        let (end, second, _) = counted_run(&start, ramp, (MAX_SOLVE_SPAN, h), middle);
        let total = first + second;
        assert!(
            first.max(second) < total * 6 / 10,
            "{first} + {second} steps"
        );
        let mut brake = start.clone();
        brake.step_within(ramp.0, ramp.1, h, total).unwrap();
        assert_eq!(brake.volume, end, "the step is those two runs");
        // 60 % of the total: enough for either span alone, not for both.
        for budget in [total - 1, total * 6 / 10] {
            let mut brake = start.clone();
            refused_for_more_than(brake.step_within(ramp.0, ramp.1, h, budget), budget);
            assert_eq!(brake, start);
        }
    }

    #[test]
    fn a_span_too_short_for_the_solver_costs_one_step() {
        // 1e-13 s whose ramp crosses the response force (20 N) at its middle: two spans, each
        // shorter than MIN_SOLVE_SPAN and taken in one classical Runge-Kutta step.
        let (pedal, slope, h) = (20.0 - 1e-3, 2e-3 / 1e-13, 1e-13);
        let start = HydraulicBrake::at_equilibrium(&Parameters::default(), pedal).unwrap();
        let mut brake = start.clone();
        brake.step_within(pedal, slope, h, 2).unwrap();
        assert_eq!(brake.pedal_force, pedal + slope * h);
        let mut brake = start.clone();
        refused_for_more_than(brake.step_within(pedal, slope, h, 1), 1);
        assert_eq!(brake, start);
    }

    #[test]
    fn a_span_too_short_for_the_solver_is_stepped_over_its_own_length() {
        // From an empty line at just below the run-out (270 N), 1e-13 s whose ramp crosses the
        // run-out at its middle: two spans of 5e-14 s. Over so short a step the flow stays
        // within 1e-5 of its start, so the volume taken in is the flow at the start times
        // 1e-13 s.
        let p = Parameters::default();
        let (pedal, slope, h) = (270.0 - 1e-3, 2e-3 / 1e-13, 1e-13);
        let mut brake = HydraulicBrake::from_state(&p, [0.0, pedal]).unwrap();
        brake.step(pedal, slope, h).unwrap();
        let hydraulics = Hydraulics::new(&p);
        let flow = hydraulics.volume_rate(hydraulics.master_cylinder_pressure(pedal), 0.0);
        assert!(flow > 1e-4, "{flow} m^3/s");
        let volume = brake.state()[0];
        assert!(
            (volume - flow * h).abs() < 1e-4 * flow * h,
            "{volume:e} m^3 vs {:e} m^3",
            flow * h
        );
    }
}
