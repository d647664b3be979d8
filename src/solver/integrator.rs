//! The stick-slip integrator: steps, pieces and switches, and the friction law at each switch.

use super::{
    Crossing, Curvature, Dynamics, EventFunction, LoadRamp, Piece, SolverError, Switch, SwitchKind,
    Watch,
};
use crate::physics::{
    self, Contact, Direction, FrictionCurve, LinearSystem, Loads, Parameters, SLIP_INPUTS, STATES,
    STICK_INPUTS, STICK_STATES, State, index,
};
use nalgebra::{DMatrix, SMatrix, SVector};

/// Internal pieces are at most this many radians of the fastest eigenvalue long.
pub(crate) const PIECE_PHASE: f64 = 0.5;
/// A step that switches more than this often per internal piece is chattering: its switches no
/// longer resolve the dynamics, and the step is refused rather than looping.
pub const MAX_SWITCHES_PER_PIECE: usize = 16;
/// A step longer than this many internal pieces is refused, so that every step ends in bounded
/// time (about a second at ~100 ns a piece) whatever the parameters.
pub const MAX_PIECES_PER_STEP: f64 = 1e7;

/// Everything that evolves: the state, the contact and the switch count. Small and plain, so
/// that a step can be undone and an FMU state saved by copying it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub state: State,
    pub contact: Contact,
    /// Stick <-> slip switches since the start (reversals excluded).
    pub transitions: u64,
    /// While slipping: the friction curve's segment the slip speed is in (0 at zero slip).
    pub segment: usize,
    /// Crossings of a friction curve's points since the start.
    pub curve_crossings: u64,
}

impl Motion {
    /// Sticking in `state`, nothing counted yet.
    pub fn sticking(state: State) -> Self {
        Motion {
            state,
            contact: Contact::Sticking,
            transitions: 0,
            segment: 0,
            curve_crossings: 0,
        }
    }
}

/// The stick-slip integrator: the motion and both contact states' dynamics.
#[derive(Clone, Debug)]
pub struct Integrator {
    pub(crate) parameters: Parameters,
    pub(crate) motion: Motion,
    pub(crate) slipping: Dynamics<STATES, SLIP_INPUTS>,
    pub(crate) sticking: Dynamics<STICK_STATES, STICK_INPUTS>,
    pub(crate) sticking_torque: EventFunction<STICK_STATES, STICK_INPUTS>,
    /// While sticking: `T_stick` against `+-rb mu_s Fn` (rebuilt when the friction changes).
    pub(crate) breakaway: Watch<STICK_STATES, STICK_INPUTS, 2>,
    /// How far those can bend within a piece (see [`Curvature`]).
    pub(crate) breakaway_bound: Option<Curvature<STICK_STATES, STICK_INPUTS, 2>>,
    /// While slipping forward and backward: the slip velocity reaching zero.
    pub(crate) stop: [Watch<STATES, SLIP_INPUTS, 1>; 2],
    pub(crate) max_piece: f64,
    /// The last step size and its division into internal pieces: `(h, pieces, piece length)`.
    pub(crate) division: (f64, usize, f64),
    /// The longest piece that division was made for (`max_piece` but for a friction slope).
    pub(crate) division_limit: f64,
    /// The kinetic friction law.
    pub(crate) curve: FrictionCurve,
    /// A curve's slipping watches: per segment, per direction, its two ends.
    pub(crate) curve_watches: Vec<[Watch<STATES, SLIP_INPUTS, 2>; 2]>,
    /// Per segment with a friction slope: the slipping dynamics for a held normal force, and
    /// that force (their propagator depends on it).
    pub(crate) curve_dynamics: Vec<Option<(f64, Dynamics<STATES, SLIP_INPUTS>)>>,
}

/// The watches of a friction curve's segments: slipping in direction `s` in segment `j`, the
/// slip speed `s (w_r - w_b)` falls to point `j` (for `j = 0`: slip ends) or rises to point
/// `j + 1` (never, in the last segment).
pub(crate) fn curve_watches(curve: &FrictionCurve) -> Vec<[Watch<STATES, SLIP_INPUTS, 2>; 2]> {
    (0..curve.points())
        .map(|j| {
            [Direction::Forward, Direction::Backward].map(|direction| {
                let s = direction.sign();
                let mut c = SVector::<f64, STATES>::zeros();
                c[index::ROTOR_SPEED] = -s;
                c[index::BRAKE_SPEED] = s;
                let lower = EventFunction {
                    c,
                    d: SVector::zeros(),
                    offset: curve.speed(j),
                };
                let upper = if j + 1 < curve.points() {
                    EventFunction {
                        c: -c,
                        d: SVector::zeros(),
                        offset: -curve.speed(j + 1),
                    }
                } else {
                    EventFunction {
                        c: SVector::zeros(),
                        d: SVector::zeros(),
                        offset: -1.0,
                    }
                };
                Watch::new([lower, upper], Crossing::Passes)
            })
        })
        .collect()
}

/// The sticking event functions: stick holds while `|T_stick| <= rb mu_s Fn`, one function per
/// sign.
pub(crate) fn breakaway_watch(
    torque: &EventFunction<STICK_STATES, STICK_INPUTS>,
    parameters: &Parameters,
) -> Watch<STICK_STATES, STICK_INPUTS, 2> {
    // Breakaway needs the torque beyond the limit by the tolerance the friction law allows.
    let limit = parameters.rb * parameters.mu_s * (1.0 + physics::BREAKAWAY_TOLERANCE);
    let threshold = SVector::from([0.0, 0.0, 0.0, limit]);
    Watch::new(
        [
            EventFunction {
                c: torque.c,
                d: torque.d - threshold,
                offset: 0.0,
            },
            EventFunction {
                c: -torque.c,
                d: -torque.d - threshold,
                offset: 0.0,
            },
        ],
        Crossing::Exceeds,
    )
}

/// The energy matrix of the sticking system's reduced state `[theta_d, theta_b, theta_t, w_d,
/// w_rb, w_t]` about its equilibrium: `2 E = dq' K dq + w' J w` with the sticking stiffness
/// matrix of paper Eq. 8 and the inertias, rotor and brake together.
pub(crate) fn sticking_energy(p: &Parameters) -> SMatrix<f64, STICK_STATES, STICK_STATES> {
    let mut q = SMatrix::<f64, STICK_STATES, STICK_STATES>::zeros();
    let stiffness = [
        [p.kd, -p.kd, 0.0],
        [-p.kd, p.kd + p.kt + p.kb, -p.kt],
        [0.0, -p.kt, p.kt],
    ];
    for (i, row) in stiffness.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            q[(i, j)] = k;
        }
    }
    q[(3, 3)] = p.jd;
    q[(4, 4)] = p.jr + p.jb;
    q[(5, 5)] = p.jt;
    q
}

/// The slipping event function: slip in direction `s` ends when `s (w_r - w_b)` reaches zero
/// from above.
pub(crate) fn stop_watch(direction: Direction) -> Watch<STATES, SLIP_INPUTS, 1> {
    let s = direction.sign();
    let mut c = SVector::<f64, STATES>::zeros();
    c[index::ROTOR_SPEED] = -s;
    c[index::BRAKE_SPEED] = s;
    Watch::new(
        [EventFunction {
            c,
            d: SVector::zeros(),
            offset: 0.0,
        }],
        Crossing::Reaches,
    )
}

pub(crate) fn direction_index(direction: Direction) -> usize {
    match direction {
        Direction::Forward => 0,
        Direction::Backward => 1,
    }
}

impl Integrator {
    /// At rest and sticking in the static equilibrium under `loads` (paper Eq. 8).
    /// The inertias, stiffnesses and dampings are fixed from here on; friction coefficients and
    /// brake radius are taken from the parameters passed to each step.
    pub fn at_equilibrium(parameters: &Parameters, loads: &Loads) -> Self {
        let (c, d) = physics::sticking_torque_functional(parameters);
        let sticking_torque = EventFunction { c, d, offset: 0.0 };
        let sticking = physics::sticking_system(parameters);
        let breakaway = breakaway_watch(&sticking_torque, parameters);
        // The threshold does not bend the event functions: one bound serves every rb mu_s.
        let breakaway_bound =
            Curvature::new(&sticking, sticking_energy(parameters), &breakaway.events);
        Integrator {
            parameters: *parameters,
            motion: Motion::sticking(physics::static_equilibrium(
                parameters,
                loads.drive_torque,
                loads.slope_torque,
            )),
            slipping: Dynamics::new(physics::slipping_system(parameters)),
            sticking: Dynamics::new(sticking),
            sticking_torque,
            breakaway,
            breakaway_bound,
            stop: [
                stop_watch(Direction::Forward),
                stop_watch(Direction::Backward),
            ],
            max_piece: PIECE_PHASE / physics::spectral_radius(parameters),
            division: (f64::NAN, 0, 0.0),
            division_limit: f64::NAN,
            curve: parameters.friction_curve(),
            curve_watches: Vec::new(),
            curve_dynamics: Vec::new(),
        }
        .with_curve_caches()
    }

    /// The watches and caches of the current friction curve.
    fn with_curve_caches(mut self) -> Self {
        self.rebuild_curve_caches();
        self
    }

    fn rebuild_curve_caches(&mut self) {
        if self.curve.is_coulomb() {
            self.curve_watches.clear();
            self.curve_dynamics.clear();
        } else {
            self.curve_watches = curve_watches(&self.curve);
            self.curve_dynamics = vec![None; self.curve.points()];
        }
    }

    /// The friction curve in force.
    pub fn friction_curve(&self) -> &FrictionCurve {
        &self.curve
    }

    /// Crossings of the friction curve's points since the start.
    pub fn curve_crossings(&self) -> u64 {
        self.motion.curve_crossings
    }

    /// The longest internal piece under `loads` over a step of `h`: a friction slope adds its
    /// own rate, `rb Fn |b| (1/Jr + 1/Jb)` at the step's largest force, to the spectral radius.
    fn piece_limit(&self, loads: &LoadRamp, h: f64) -> f64 {
        let force = physics::effective_normal_force(loads.start.normal_force)
            .max(physics::effective_normal_force(loads.at(h).normal_force));
        let p = &self.parameters;
        let rate = p.rb * force * self.curve.steepest_slope() * (1.0 / p.jr + 1.0 / p.jb);
        if rate > 0.0 && rate.is_finite() {
            PIECE_PHASE / (PIECE_PHASE / self.max_piece + rate)
        } else {
            self.max_piece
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
        if self.motion.segment >= self.curve.points() {
            self.locate_segment();
        }
    }

    /// The friction-law parameters currently in force.
    pub fn parameters(&self) -> &Parameters {
        &self.parameters
    }

    /// The longest internal piece (s).
    pub fn max_piece(&self) -> f64 {
        self.max_piece
    }

    /// Tunable parameters (friction coefficients and curve, brake radius) for the steps that
    /// follow.
    pub fn set_friction(&mut self, parameters: &Parameters) {
        let old = self.parameters;
        self.parameters.rb = parameters.rb;
        self.parameters.mu_s = parameters.mu_s;
        self.parameters.mu_k = parameters.mu_k;
        self.parameters.friction_speed = parameters.friction_speed;
        self.parameters.friction_coefficient = parameters.friction_coefficient;
        // Importers set inputs before every step, and the parameters come along unchanged.
        if (parameters.rb, parameters.mu_s) != (old.rb, old.mu_s) {
            self.breakaway = breakaway_watch(&self.sticking_torque, &self.parameters);
        }
        let curve = self.parameters.friction_curve();
        if curve != self.curve {
            self.curve = curve;
            self.rebuild_curve_caches();
            self.locate_segment();
        }
    }

    /// Puts the segment where the slip speed is (after the curve or the motion changed).
    fn locate_segment(&mut self) {
        self.motion.segment = match self.motion.contact {
            Contact::Slipping(direction) => self
                .curve
                .segment_of(direction.sign() * physics::slip_velocity(&self.motion.state)),
            Contact::Sticking => 0,
        };
    }

    pub(crate) fn breakaway_torque(&self, normal_force: f64) -> f64 {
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
                self.motion.segment = 0;
                self.motion.transitions = self.motion.transitions.saturating_add(1);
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
        let limit = if self.curve.is_coulomb() {
            self.max_piece
        } else {
            self.piece_limit(loads, h)
        };
        if self.division.0 != h || self.division_limit != limit {
            let pieces = (h / limit).ceil().max(1.0);
            if pieces.is_nan() || pieces > MAX_PIECES_PER_STEP {
                return match self.settled(loads, h) {
                    Some(state) => {
                        self.motion.state = state;
                        Ok(())
                    }
                    None => Err(SolverError::TooStiff { pieces }),
                };
            }
            self.division = (h, pieces as usize, h / pieces);
            self.division_limit = limit;
        }
        let (_, pieces, piece) = self.division;
        let kink = loads.lift_off(h);
        let switch_limit = MAX_SWITCHES_PER_PIECE * (pieces + 1);
        let mut switches = 0;
        let mut tau = 0.0;
        // Where the motion was last finite.
        let mut reached = 0.0;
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
                let last_finite = self.motion;
                match self.advance_piece(loads, tau, length, whole) {
                    None => tau = target,
                    Some((offset, event)) => {
                        tau += offset;
                        whole = false;
                        self.switch(loads, tau, event, on_switch);
                        switches += 1;
                        if switches > switch_limit {
                            return Err(SolverError::Chattering { switches, at: tau });
                        }
                    }
                }
                if !self.motion.state.iter().all(|v| v.is_finite()) {
                    self.motion = last_finite;
                    return Err(SolverError::NonFinite { at: reached });
                }
                reached = tau;
            }
        }
        Ok(())
    }

    /// The state `h` later of a stick that provably holds for good under loads constant over the
    /// step, or `None`. The energy about the equilibrium never grows (see [`Curvature`]), so
    /// each breakaway event function stays within `|c_m|_* |z|_Q` of its value at rest; if that
    /// keeps it below zero by far more than rounding, nothing can switch at any horizon and the
    /// linear sticking motion `x_eq + exp(A h) (x - x_eq)` is the answer: a settled stick needs
    /// no pieces, however long the step.
    pub(crate) fn settled(&self, loads: &LoadRamp, h: f64) -> Option<State> {
        if self.motion.contact != Contact::Sticking || loads.slope != Loads::default() {
            return None;
        }
        let bound = self.breakaway_bound.as_ref()?;
        let (y, offset) = physics::reduce_sticking(&self.motion.state);
        let now = loads.start;
        let force = physics::effective_normal_force(now.normal_force);
        let v = SVector::from([now.drive_torque, now.slope_torque, offset, force]);
        let y_eq = bound.equilibrium * v;
        let z = y - y_eq;
        let energy = z.dot(&(bound.energy * z)).max(0.0).sqrt();
        let holds = self
            .breakaway
            .events
            .iter()
            .zip(&bound.reach)
            .all(|(f, reach)| {
                let at_rest = f.c.dot(&y_eq) + f.d.dot(&v);
                let size = f.c.abs().dot(&y_eq.abs()) + f.d.abs().dot(&v.abs());
                at_rest + reach * energy < -1e-9 * size
            });
        if !holds {
            return None;
        }
        let a = &self.sticking.system.a;
        let scaled = DMatrix::from_column_slice(STICK_STATES, STICK_STATES, a.as_slice()) * h;
        // Bounded work for any finite exponent (at most 1024 squarings).
        let phi = super::expm::exp(scaled)?;
        let phi = SMatrix::<f64, STICK_STATES, STICK_STATES>::from_column_slice(phi.as_slice());
        let z_end = phi * z;
        // The energy cannot grow: an exponential over so long a horizon that rounding made it
        // grow (an undamped mode turned 1e40 radians) is no answer, and the step is refused.
        let energy_end = z_end.dot(&(bound.energy * z_end)).max(0.0).sqrt();
        if energy_end.is_nan() || energy_end > energy * (1.0 + 1e-9) + f64::MIN_POSITIVE {
            return None;
        }
        let x = physics::expand_sticking(&(y_eq + z_end), offset);
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// Advances from `tau` by `length` in the current contact; returns the offset of a switch
    /// and which of the watch's event functions crossed.
    pub(crate) fn advance_piece(
        &mut self,
        loads: &LoadRamp,
        tau: f64,
        length: f64,
        whole: bool,
    ) -> Option<(f64, usize)> {
        let now = loads.at(tau);
        let rate = loads.slope;
        let (force, force_rate) = loads.friction_force(tau, length);
        match self.motion.contact {
            Contact::Slipping(direction) if !self.curve.is_coulomb() => {
                let piece = self.advance_on_curve(
                    direction,
                    (now, rate),
                    (force, force_rate),
                    length,
                    whole,
                );
                match piece {
                    Piece::Complete(x) => {
                        self.motion.state = x;
                        None
                    }
                    Piece::Crossed {
                        offset,
                        state,
                        event,
                    } => {
                        self.motion.state = state;
                        Some((offset, event))
                    }
                }
            }
            Contact::Slipping(direction) => {
                let s = direction.sign();
                let kinetic = s * self.parameters.rb * self.parameters.mu_k;
                let v0 = SVector::from([now.drive_torque, now.slope_torque, kinetic * force]);
                let v1 =
                    SVector::from([rate.drive_torque, rate.slope_torque, kinetic * force_rate]);
                let stop = &self.stop[direction_index(direction)];
                match self
                    .slipping
                    .advance(&self.motion.state, &v0, &v1, length, whole, stop, None)
                {
                    Piece::Complete(x) => {
                        self.motion.state = x;
                        None
                    }
                    Piece::Crossed { offset, state, .. } => {
                        self.motion.state = state;
                        Some((offset, 0))
                    }
                }
            }
            Contact::Sticking => {
                let (y, offset_angle) = physics::reduce_sticking(&self.motion.state);
                let v0 = SVector::from([now.drive_torque, now.slope_torque, offset_angle, force]);
                let v1 = SVector::from([rate.drive_torque, rate.slope_torque, 0.0, force_rate]);
                match self.sticking.advance(
                    &y,
                    &v0,
                    &v1,
                    length,
                    whole,
                    &self.breakaway,
                    self.breakaway_bound.as_ref(),
                ) {
                    Piece::Complete(y) => {
                        self.motion.state = physics::expand_sticking(&y, offset_angle);
                        None
                    }
                    Piece::Crossed {
                        offset,
                        state,
                        event,
                    } => {
                        self.motion.state = physics::expand_sticking(&state, offset_angle);
                        Some((offset, event))
                    }
                }
            }
        }
    }

    /// One piece of slip on the friction curve, in the current segment: the friction torque
    /// `s rb Fn (a + b s v) = s rb Fn a + rb Fn b v` is the kinetic input plus a slope term in
    /// the system matrix. Held force: that system's own cached propagator; ramping force: the
    /// slope term ramps too, and the coupled polynomial carries the piece.
    fn advance_on_curve(
        &mut self,
        direction: Direction,
        (now, rate): (Loads, Loads),
        (force, force_rate): (f64, f64),
        length: f64,
        whole: bool,
    ) -> Piece<STATES> {
        let j = self.motion.segment;
        let rb = self.parameters.rb;
        let (a, b) = self.curve.segment(j);
        let kinetic = direction.sign() * rb * a;
        let v0 = SVector::from([now.drive_torque, now.slope_torque, kinetic * force]);
        let v1 = SVector::from([rate.drive_torque, rate.slope_torque, kinetic * force_rate]);
        let watch = &self.curve_watches[j][direction_index(direction)];
        let x = self.motion.state;
        if b == 0.0 || (force == 0.0 && force_rate == 0.0) {
            return self
                .slipping
                .advance(&x, &v0, &v1, length, whole, watch, None);
        }
        if force_rate == 0.0 {
            let cache = &mut self.curve_dynamics[j];
            return match cache {
                Some((held, dynamics)) if held.to_bits() == force.to_bits() => {
                    dynamics.advance(&x, &v0, &v1, length, whole, watch, None)
                }
                _ => {
                    let system = LinearSystem {
                        a: physics::friction_sloped(&self.slipping.system, rb * b * force),
                        g: self.slipping.system.g,
                    };
                    // The first piece at a new force takes the polynomial: an exponential pays
                    // off only once the force is held for further pieces (a force set anew at
                    // every step, as the paper's, never builds one).
                    let dynamics = &mut cache.insert((force, Dynamics::new(system))).1;
                    dynamics.advance(&x, &v0, &v1, length, false, watch, None)
                }
            };
        }
        let system = LinearSystem {
            a: physics::friction_sloped(&self.slipping.system, rb * b * force),
            g: self.slipping.system.g,
        };
        let zero = LinearSystem {
            a: SMatrix::zeros(),
            g: self.slipping.system.g,
        };
        let ramp = physics::friction_sloped(&zero, rb * b * force_rate);
        Dynamics::advance_coupled(&system, &ramp, &x, &v0, &v1, length, watch)
    }

    /// Applies the friction law at a located crossing `tau` into the step, of the watch's
    /// event function `event`.
    pub(crate) fn switch(
        &mut self,
        loads: &LoadRamp,
        tau: f64,
        event: usize,
        on_switch: &mut dyn FnMut(Switch),
    ) {
        let breakaway_torque = self.breakaway_torque(loads.at(tau).normal_force);
        if let Contact::Slipping(direction) = self.motion.contact
            && !(event == 0 && self.motion.segment == 0)
        {
            // A point of the friction curve: the slip goes on, in the next segment.
            let from = self.motion.segment;
            let (to, point) = if event == 0 {
                (from - 1, from)
            } else {
                (from + 1, from + 1)
            };
            self.motion.segment = to;
            self.motion.curve_crossings = self.motion.curve_crossings.saturating_add(1);
            let force = physics::effective_normal_force(loads.at(tau).normal_force);
            on_switch(Switch {
                offset: tau,
                kind: SwitchKind::CurvePoint {
                    point,
                    direction,
                    rising: event == 1,
                },
                torque: direction.sign()
                    * self.parameters.rb
                    * self.curve.coefficient(point)
                    * force,
                breakaway_torque,
            });
            return;
        }
        self.motion.segment = 0;
        let (kind, torque) = match self.motion.contact {
            Contact::Sticking => {
                let torque = physics::sticking_torque(&self.parameters, &self.motion.state);
                let direction = Direction::of(torque);
                self.motion.contact = Contact::Slipping(direction);
                self.motion.transitions = self.motion.transitions.saturating_add(1);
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
                        self.motion.transitions = self.motion.transitions.saturating_add(1);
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

    /// The kinetic friction torque while slipping in `direction` under normal force `force`:
    /// `s rb mu_k Fn`, or on a curve `s rb Fn mu(u)` in the current segment.
    #[inline]
    pub fn kinetic_torque(&self, direction: Direction, force: f64) -> f64 {
        let p = &self.parameters;
        let force = physics::effective_normal_force(force);
        if self.curve.is_coulomb() {
            return direction.sign() * p.rb * p.mu_k * force;
        }
        let (a, b) = self.curve.segment(self.motion.segment);
        let v = physics::slip_velocity(&self.motion.state);
        direction.sign() * p.rb * force * a + p.rb * force * b * v
    }

    /// Angular accelerations `[drive, rotor, brake, tire]` and the friction torque at the pad
    /// under `loads`, in the current contact.
    pub fn accelerations_and_friction(&self, loads: &Loads) -> ([f64; 4], f64) {
        let p = &self.parameters;
        match self.motion.contact {
            Contact::Slipping(direction) => {
                let friction = self.kinetic_torque(direction, loads.normal_force);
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
