//! Propagation of the piecewise-linear stick-slip system and exact location of its switches.
//!
//! Between switches the equations are linear with inputs that are constant or ramp linearly over
//! a communication step, so the solution is exact: a matrix exponential of the system augmented
//! with its inputs, cached per piece length, carries the state over whole pieces; a Taylor
//! polynomial of the same solution locates a switch inside a piece to the last bit of time and
//! carries the state from it. Accuracy therefore does not depend on tolerances or on the
//! importer's step (see docs/model.md).

mod instant;
mod taylor;

use crate::physics::{
    self, Contact, Direction, LinearSystem, Loads, Parameters, SLIP_INPUTS, STATES, STICK_INPUTS,
    STICK_STATES, State, index,
};
use nalgebra::{DMatrix, SMatrix, SVector};
use taylor::{Taylor, first_crossing};

/// Internal pieces are at most this many radians of the fastest eigenvalue long.
const PIECE_PHASE: f64 = 0.5;
/// A step that switches more than this often per internal piece is chattering: its switches no
/// longer resolve the dynamics, and the step is refused rather than looping.
pub const MAX_SWITCHES_PER_PIECE: usize = 16;

/// Loads at the start of a communication step and their rates of change over it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadRamp {
    pub start: Loads,
    pub slope: Loads,
}

impl LoadRamp {
    /// Loads held constant over the step.
    pub fn constant(loads: Loads) -> Self {
        LoadRamp {
            start: loads,
            slope: Loads::default(),
        }
    }

    /// The loads at `tau` into the step.
    pub fn at(&self, tau: f64) -> Loads {
        Loads {
            normal_force: self.start.normal_force + self.slope.normal_force * tau,
            drive_torque: self.start.drive_torque + self.slope.drive_torque * tau,
            slope_torque: self.start.slope_torque + self.slope.slope_torque * tau,
        }
    }

    /// The effective normal force at `tau` and its slope over the piece `[tau, tau + length]`,
    /// which never straddles a lift-off: zero while the pads are lifted.
    fn friction_force(&self, tau: f64, length: f64) -> (f64, f64) {
        let middle = self.start.normal_force + self.slope.normal_force * (tau + 0.5 * length);
        if middle > 0.0 {
            (
                self.start.normal_force + self.slope.normal_force * tau,
                self.slope.normal_force,
            )
        } else {
            (0.0, 0.0)
        }
    }

    /// Where a ramping normal force changes sign inside `(0, h)`: the friction law has a kink.
    fn lift_off(&self, h: f64) -> Option<f64> {
        let tau = -self.start.normal_force / self.slope.normal_force;
        (tau > 0.0 && tau < h).then_some(tau)
    }
}

/// What happened at a switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwitchKind {
    /// Stick -> slip: the shear torque exceeded the breakaway torque.
    Breakaway(Direction),
    /// Slip -> stick: the slip velocity reached zero and the brake holds.
    Stick,
    /// The slip velocity reached zero but the brake cannot hold: slip goes on the other way.
    Reversal(Direction),
}

/// A switch, `offset` seconds into the step, with the friction torque that decided it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    pub offset: f64,
    pub kind: SwitchKind,
    /// The sticking shear torque at the instant (N.m).
    pub torque: f64,
    /// The breakaway torque `rb mu_s Fn` at the instant (N.m).
    pub breakaway_torque: f64,
}

/// Why a step could not be completed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverError {
    /// More switches than [`MAX_SWITCHES_PER_PIECE`] allows.
    Chattering { switches: usize, at: f64 },
    /// The state left the finite numbers.
    NonFinite { at: f64 },
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::Chattering { switches, at } => write!(
                f,
                "stick-slip chattering: {switches} switches by {at:e} s into the step \
                 (at most {MAX_SWITCHES_PER_PIECE} per internal piece)"
            ),
            SolverError::NonFinite { at } => {
                write!(f, "the state became non-finite {at:e} s into the step")
            }
        }
    }
}

/// `exp` of the input-augmented system over one piece length: `x(dt) = phi x + gamma0 v0 +
/// gamma1 v1` for inputs `v0 + v1 s`.
#[derive(Clone, Copy, Debug)]
struct Propagator<const N: usize, const K: usize> {
    dt: f64,
    phi: SMatrix<f64, N, N>,
    gamma0: SMatrix<f64, N, K>,
    gamma1: SMatrix<f64, N, K>,
}

impl<const N: usize, const K: usize> Propagator<N, K> {
    fn new(system: &LinearSystem<N, K>, dt: f64) -> Self {
        let size = N + 2 * K;
        let mut m = DMatrix::<f64>::zeros(size, size);
        m.view_mut((0, 0), (N, N)).copy_from(&system.a);
        m.view_mut((0, N), (N, K)).copy_from(&system.g);
        for i in 0..K {
            m[(N + i, N + K + i)] = 1.0;
        }
        let e = (m * dt).exp();
        Propagator {
            dt,
            phi: e.fixed_view::<N, N>(0, 0).into_owned(),
            gamma0: e.fixed_view::<N, K>(0, N).into_owned(),
            gamma1: e.fixed_view::<N, K>(0, N + K).into_owned(),
        }
    }

    fn apply(
        &self,
        x: &SVector<f64, N>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
    ) -> SVector<f64, N> {
        self.phi * x + self.gamma0 * v0 + self.gamma1 * v1
    }
}

/// An event function `e = c . x + d . v`: the contact holds while `e < 0`.
#[derive(Clone, Copy, Debug)]
struct EventFunction<const N: usize, const K: usize> {
    c: SVector<f64, N>,
    d: SVector<f64, K>,
}

/// One contact state's linear system with its cached whole-piece propagator.
#[derive(Clone, Debug)]
struct Dynamics<const N: usize, const K: usize> {
    system: LinearSystem<N, K>,
    propagator: Option<Propagator<N, K>>,
}

/// The outcome of advancing over one piece.
enum Piece<const N: usize> {
    Complete(SVector<f64, N>),
    /// An event function crossed zero at `offset` into the piece, in `state`.
    Crossed {
        offset: f64,
        state: SVector<f64, N>,
    },
}

impl<const N: usize, const K: usize> Dynamics<N, K> {
    fn new(system: LinearSystem<N, K>) -> Self {
        Dynamics {
            system,
            propagator: None,
        }
    }

    fn value_and_rate(
        &self,
        f: &EventFunction<N, K>,
        x: &SVector<f64, N>,
        v: &SVector<f64, K>,
        v1: &SVector<f64, K>,
    ) -> (f64, f64) {
        let rate = self.system.a * x + self.system.g * v;
        (f.c.dot(x) + f.d.dot(v), f.c.dot(&rate) + f.d.dot(v1))
    }

    /// Advances `x` by `length` (a whole piece when `whole`) with inputs `v0 + v1 s`, stopping
    /// at the first zero crossing of any of `events`.
    fn advance(
        &mut self,
        x: &SVector<f64, N>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
        length: f64,
        whole: bool,
        events: &[EventFunction<N, K>],
    ) -> Piece<N> {
        let mut taylor = None;
        let end = if whole {
            let propagator = match self.propagator {
                Some(p) if p.dt == length => p,
                _ => *self
                    .propagator
                    .insert(Propagator::new(&self.system, length)),
            };
            propagator.apply(x, v0, v1)
        } else {
            taylor
                .insert(Taylor::new(&self.system, x, v0, v1, length))
                .state(length)
        };
        let v_end = v0 + v1 * length;
        // Cheap screening from both ends; the polynomial is built only where a crossing may be.
        let suspect = |f: &EventFunction<N, K>| {
            let (ea, ra) = self.value_and_rate(f, x, v0, v1);
            let (eb, rb) = self.value_and_rate(f, &end, &v_end, v1);
            ea >= 0.0 || eb >= 0.0 || (ra > 0.0 && rb < 0.0)
        };
        if !events.iter().any(suspect) {
            return Piece::Complete(end);
        }
        let taylor = taylor.get_or_insert_with(|| Taylor::new(&self.system, x, v0, v1, length));
        let first = events
            .iter()
            .filter_map(|f| first_crossing(&taylor.functional(&f.c, &f.d, v0, v1), length))
            .min_by(f64::total_cmp);
        match first {
            Some(offset) => Piece::Crossed {
                offset,
                state: taylor.state(offset),
            },
            None => Piece::Complete(end),
        }
    }
}

/// Everything that evolves: the state, the contact and the switch count. Small and plain, so
/// that a step can be undone and an FMU state saved by copying it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub state: State,
    pub contact: Contact,
    /// Stick <-> slip switches since the start (reversals excluded).
    pub transitions: u64,
}

/// The stick-slip integrator: the motion and both contact states' dynamics.
#[derive(Clone, Debug)]
pub struct Integrator {
    parameters: Parameters,
    motion: Motion,
    slipping: Dynamics<STATES, SLIP_INPUTS>,
    sticking: Dynamics<STICK_STATES, STICK_INPUTS>,
    sticking_torque: EventFunction<STICK_STATES, STICK_INPUTS>,
    max_piece: f64,
}

impl Integrator {
    /// At rest and sticking in the static equilibrium under `loads` (paper Eq. 8).
    /// The inertias, stiffnesses and dampings are fixed from here on; friction coefficients and
    /// brake radius are taken from the parameters passed to each step.
    pub fn at_equilibrium(parameters: &Parameters, loads: &Loads) -> Self {
        let (c, d) = physics::sticking_torque_functional(parameters);
        Integrator {
            parameters: *parameters,
            motion: Motion {
                state: physics::static_equilibrium(
                    parameters,
                    loads.drive_torque,
                    loads.slope_torque,
                ),
                contact: Contact::Sticking,
                transitions: 0,
            },
            slipping: Dynamics::new(physics::slipping_system(parameters)),
            sticking: Dynamics::new(physics::sticking_system(parameters)),
            sticking_torque: EventFunction { c, d },
            max_piece: PIECE_PHASE / physics::spectral_radius(parameters),
        }
    }

    pub fn state(&self) -> &State {
        &self.motion.state
    }

    pub fn contact(&self) -> Contact {
        self.motion.contact
    }

    /// Stick <-> slip switches since the start (reversals excluded).
    pub fn transitions(&self) -> u64 {
        self.motion.transitions
    }

    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Puts back a motion taken from [`Integrator::motion`] (undoing a step, restoring a state).
    pub fn set_motion(&mut self, motion: Motion) {
        self.motion = motion;
    }

    /// The friction-law parameters currently in force.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The longest internal piece (s).
    pub fn max_piece(&self) -> f64 {
        self.max_piece
    }

    /// Tunable parameters (friction coefficients, brake radius) for the steps that follow.
    pub fn set_friction(&mut self, parameters: &Parameters) {
        self.parameters.rb = parameters.rb;
        self.parameters.mu_s = parameters.mu_s;
        self.parameters.mu_k = parameters.mu_k;
    }

    fn breakaway_torque(&self, normal_force: f64) -> f64 {
        self.parameters.rb * self.parameters.mu_s * physics::effective_normal_force(normal_force)
    }

    /// Resolves a stick that cannot hold under `loads` right now (the start of a run whose brake
    /// is below the slip line): the switch happens at this instant.
    pub fn resolve_contact(&mut self, loads: &Loads, on_switch: &mut dyn FnMut(Switch)) {
        if self.motion.contact == Contact::Sticking {
            let torque = physics::sticking_torque(&self.parameters, &self.motion.state);
            let breakaway_torque = self.breakaway_torque(loads.normal_force);
            if let Contact::Slipping(direction) =
                physics::zero_slip_contact(torque, breakaway_torque)
            {
                self.motion.contact = Contact::Slipping(direction);
                self.motion.transitions += 1;
                on_switch(Switch {
                    offset: 0.0,
                    kind: SwitchKind::Breakaway(direction),
                    torque,
                    breakaway_torque,
                });
            }
        }
    }

    /// Advances the state by `h` under `loads`, switching at the exact instants the friction law
    /// requires, however many there are.
    pub fn step(
        &mut self,
        loads: &LoadRamp,
        h: f64,
        on_switch: &mut dyn FnMut(Switch),
    ) -> Result<(), SolverError> {
        let pieces = (h / self.max_piece).ceil().max(1.0);
        let piece = h / pieces;
        let pieces = pieces as usize;
        let kink = loads.lift_off(h);
        let switch_limit = MAX_SWITCHES_PER_PIECE * (pieces + 1);
        let mut switches = 0;
        let mut tau = 0.0;
        for i in 0..pieces {
            let piece_end = if i + 1 == pieces {
                h
            } else {
                (i + 1) as f64 * piece
            };
            let mut whole = kink.is_none_or(|k| k <= tau || k >= piece_end);
            while tau < piece_end {
                let target = match kink {
                    Some(k) if k > tau && k < piece_end => k,
                    _ => piece_end,
                };
                let length = if whole { piece } else { target - tau };
                match self.advance_piece(loads, tau, length, whole) {
                    None => tau = target,
                    Some(offset) => {
                        tau += offset;
                        whole = false;
                        self.switch(loads, tau, on_switch);
                        switches += 1;
                        if switches > switch_limit {
                            return Err(SolverError::Chattering { switches, at: tau });
                        }
                    }
                }
                if !self.motion.state.iter().all(|v| v.is_finite()) {
                    return Err(SolverError::NonFinite { at: tau });
                }
            }
        }
        Ok(())
    }

    /// Advances from `tau` by `length` in the current contact; returns the offset of a switch.
    fn advance_piece(
        &mut self,
        loads: &LoadRamp,
        tau: f64,
        length: f64,
        whole: bool,
    ) -> Option<f64> {
        let now = loads.at(tau);
        let rate = loads.slope;
        let (force, force_rate) = loads.friction_force(tau, length);
        match self.motion.contact {
            Contact::Slipping(direction) => {
                let s = direction.sign();
                let kinetic = s * self.parameters.rb * self.parameters.mu_k;
                let v0 = SVector::from([now.drive_torque, now.slope_torque, kinetic * force]);
                let v1 =
                    SVector::from([rate.drive_torque, rate.slope_torque, kinetic * force_rate]);
                // Slip ends when s (w_r - w_b) reaches zero from above.
                let mut c = SVector::<f64, STATES>::zeros();
                c[index::ROTOR_SPEED] = -s;
                c[index::BRAKE_SPEED] = s;
                let stop = EventFunction {
                    c,
                    d: SVector::zeros(),
                };
                match self
                    .slipping
                    .advance(&self.motion.state, &v0, &v1, length, whole, &[stop])
                {
                    Piece::Complete(x) => {
                        self.motion.state = x;
                        None
                    }
                    Piece::Crossed { offset, state } => {
                        self.motion.state = state;
                        Some(offset)
                    }
                }
            }
            Contact::Sticking => {
                let (y, offset_angle) = physics::reduce_sticking(&self.motion.state);
                let v0 = SVector::from([now.drive_torque, now.slope_torque, offset_angle, force]);
                let v1 = SVector::from([rate.drive_torque, rate.slope_torque, 0.0, force_rate]);
                // Stick holds while |T_stick| <= rb mu_s Fn: two event functions, one per sign.
                let threshold =
                    SVector::from([0.0, 0.0, 0.0, self.parameters.rb * self.parameters.mu_s]);
                let t = self.sticking_torque;
                let forward = EventFunction {
                    c: t.c,
                    d: t.d - threshold,
                };
                let backward = EventFunction {
                    c: -t.c,
                    d: -t.d - threshold,
                };
                match self
                    .sticking
                    .advance(&y, &v0, &v1, length, whole, &[forward, backward])
                {
                    Piece::Complete(y) => {
                        self.motion.state = physics::expand_sticking(&y, offset_angle);
                        None
                    }
                    Piece::Crossed { offset, state } => {
                        self.motion.state = physics::expand_sticking(&state, offset_angle);
                        Some(offset)
                    }
                }
            }
        }
    }

    /// Applies the friction law at a located crossing `tau` into the step.
    fn switch(&mut self, loads: &LoadRamp, tau: f64, on_switch: &mut dyn FnMut(Switch)) {
        let breakaway_torque = self.breakaway_torque(loads.at(tau).normal_force);
        let (kind, torque) = match self.motion.contact {
            Contact::Sticking => {
                let torque = physics::sticking_torque(&self.parameters, &self.motion.state);
                let direction = Direction::of(torque);
                self.motion.contact = Contact::Slipping(direction);
                self.motion.transitions += 1;
                (SwitchKind::Breakaway(direction), torque)
            }
            Contact::Slipping(_) => {
                // Zero slip: rotor and pad share one speed (momentum-conserving merge of the
                // last rounding differences), then the friction law decides.
                let (jr, jb) = (self.parameters.jr, self.parameters.jb);
                let common = (jr * self.motion.state[index::ROTOR_SPEED]
                    + jb * self.motion.state[index::BRAKE_SPEED])
                    / (jr + jb);
                self.motion.state[index::ROTOR_SPEED] = common;
                self.motion.state[index::BRAKE_SPEED] = common;
                let torque = physics::sticking_torque(&self.parameters, &self.motion.state);
                match physics::zero_slip_contact(torque, breakaway_torque) {
                    Contact::Sticking => {
                        self.motion.contact = Contact::Sticking;
                        self.motion.transitions += 1;
                        (SwitchKind::Stick, torque)
                    }
                    Contact::Slipping(direction) => {
                        self.motion.contact = Contact::Slipping(direction);
                        (SwitchKind::Reversal(direction), torque)
                    }
                }
            }
        };
        on_switch(Switch {
            offset: tau,
            kind,
            torque,
            breakaway_torque,
        });
    }

    /// Angular accelerations `[drive, rotor, brake, tire]` and the friction torque at the pad
    /// under `loads`, in the current contact.
    pub fn accelerations_and_friction(&self, loads: &Loads) -> ([f64; 4], f64) {
        let p = &self.parameters;
        match self.motion.contact {
            Contact::Slipping(direction) => {
                let friction = direction.sign()
                    * p.rb
                    * p.mu_k
                    * physics::effective_normal_force(loads.normal_force);
                (
                    physics::slipping_accelerations(
                        p,
                        &self.motion.state,
                        loads.drive_torque,
                        loads.slope_torque,
                        friction,
                    ),
                    friction,
                )
            }
            Contact::Sticking => (
                physics::sticking_accelerations(
                    p,
                    &self.motion.state,
                    loads.drive_torque,
                    loads.slope_torque,
                ),
                physics::sticking_torque(p, &self.motion.state),
            ),
        }
    }
}

#[cfg(test)]
mod tests;
