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
/// A step longer than this many internal pieces is refused, so that every step ends in bounded
/// time (about a second at ~100 ns a piece) whatever the parameters.
pub const MAX_PIECES_PER_STEP: f64 = 1e7;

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

/// Why a step could not be completed. The integrator's motion is left consistent at
/// [`SolverError::reached`] seconds into the step: the step can be reported as done that far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverError {
    /// More switches than [`MAX_SWITCHES_PER_PIECE`] allows; the motion is at the last switch,
    /// `at` into the step.
    Chattering { switches: usize, at: f64 },
    /// The step would need more than [`MAX_PIECES_PER_STEP`] internal pieces: the parameters
    /// are too stiff for this communication step to end in bounded time. Nothing was done.
    TooStiff { pieces: f64 },
    /// The state would leave the finite numbers after `at` into the step; the motion is the
    /// last finite one, at `at`.
    NonFinite { at: f64 },
}

impl SolverError {
    /// How far into the step the motion got (s): where it is left, consistent.
    pub fn reached(&self) -> f64 {
        match *self {
            SolverError::Chattering { at, .. } | SolverError::NonFinite { at } => at,
            SolverError::TooStiff { .. } => 0.0,
        }
    }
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
                write!(
                    f,
                    "the state would become non-finite after {at:e} s into the step"
                )
            }
            SolverError::TooStiff { pieces } => write!(
                f,
                "the step would need {pieces:e} internal pieces (at most {MAX_PIECES_PER_STEP:e}): \
                 the parameters are too stiff for this step size; use a smaller communication step"
            ),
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

    /// `phi x + gamma0 v0 + gamma1 v1` (pieces sum the same products through [`Response`]).
    #[cfg_attr(not(test), allow(dead_code))]
    fn apply(
        &self,
        x: &SVector<f64, N>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
    ) -> SVector<f64, N> {
        mat_vec(&self.phi, x) + mat_vec(&self.gamma0, v0) + mat_vec(&self.gamma1, v1)
    }
}

/// `m v`, rounded exactly as nalgebra's `m * v` rounds it (each row summed column by column,
/// `m[(i, j)] * v[j] + sum`), in a loop over fixed-size columns that the compiler vectorizes
/// across rows; nalgebra's generic product runs scalar.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn mat_vec<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    v: &SVector<f64, C>,
) -> SVector<f64, R> {
    let columns = &m.data.0;
    let v = &v.data.0[0];
    let mut y = [0.0; R];
    for i in 0..R {
        y[i] = columns[0][i] * v[0];
    }
    for j in 1..C {
        for i in 0..R {
            y[i] += columns[j][i] * v[j];
        }
    }
    SVector::from(y)
}

/// `a . b`, rounded exactly as nalgebra's `a.dot(&b)` rounds it (its special cases for 2, 3 and
/// 4 elements, else eight running sums over chunks of eight and a sequential tail), with the
/// products formed first: they then pair up in registers the way the vectors are stored, which
/// spares the processor reloading halves of a vector just written (a store-forwarding stall
/// that the library's loop order provokes here).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn dot<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    let (a, b) = (&a.data.0[0], &b.data.0[0]);
    let mut p = [0.0; N];
    for i in 0..N {
        p[i] = a[i] * b[i];
    }
    match N {
        2 => p[0] + p[1],
        3 => p[0] + p[1] + p[2],
        4 => (p[0] + p[2]) + (p[1] + p[3]),
        _ => {
            let mut acc = [0.0; 8];
            let mut i = 0;
            while N - i >= 8 {
                for k in 0..8 {
                    acc[k] += p[i + k];
                }
                i += 8;
            }
            let mut res = 0.0;
            res += acc[0] + acc[4];
            res += acc[1] + acc[5];
            res += acc[2] + acc[6];
            res += acc[3] + acc[7];
            for k in i..N {
                res += p[k];
            }
            res
        }
    }
}

/// How a watch's event functions decide a switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Crossing {
    /// A stick breaks away only where its torque exceeds the limit: an event function that
    /// merely reaches zero (zero torque against a zero limit) holds.
    Exceeds,
    /// Slip ends where the slip velocity reaches zero. A slip that starts at zero slip was just
    /// made by the friction law (|T| above rb mu_s Fn >= rb mu_k Fn), so its slip velocity
    /// cannot turn back at once: a rise of the event function there is rounding (it is exactly
    /// zero with mu_s = mu_k, where slip departs tangentially).
    Reaches,
}

/// An event function `e = c . x + d . v`: the contact holds while `e < 0`.
#[derive(Clone, Copy, Debug)]
struct EventFunction<const N: usize, const K: usize> {
    c: SVector<f64, N>,
    d: SVector<f64, K>,
}

/// The event functions one contact state watches, built once (not per piece), with what their
/// screening can share.
#[derive(Clone, Copy, Debug)]
struct Watch<const N: usize, const K: usize, const M: usize> {
    events: [EventFunction<N, K>; M],
    /// The rows of `A x + G v` the rates read (where some `c` is nonzero).
    rows: [bool; N],
    all_rows: bool,
    /// Whether event `m`'s `c` is event 0's negated: then `c_m . x` is `-(c_0 . x)` (rounding
    /// is symmetric), computed once.
    mirrored: [bool; M],
    crossing: Crossing,
}

/// A bound on how far the watched event functions can bend within a piece, for a system that
/// loses energy about its equilibrium (the sticking system: inertias, springs, dampers).
///
/// With the inputs that move the system held (the brake force does not move it), the deviation
/// `z = x - x_eq(v)` from the equilibrium obeys `z' = A z`; its energy norm `|z|_Q =
/// sqrt(z' Q z)` never grows (`A' Q + Q A <= 0`), and `e_m'' = c_m' A^2 z`, so over the whole
/// piece `|e_m''| <= |A'^2 c_m|_* |z(0)|_Q` (the dual norm `sqrt(w' Q^-1 w)`). An event function
/// below zero at both ends of a piece of length `L` by more than `L^2 / 8` times that bound
/// stays below zero in between: no crossing, which is what the rates and the polynomial would
/// conclude too, so they are skipped. Only the decision is taken from the bound; the state is
/// propagated as ever.
#[derive(Clone, Copy, Debug)]
struct Curvature<const N: usize, const K: usize, const M: usize> {
    /// `x_eq(v) = equilibrium v` (`-A^-1 G`).
    equilibrium: SMatrix<f64, N, K>,
    /// `Q`.
    energy: SMatrix<f64, N, N>,
    /// `|A'^2 c_m|_*`, a little inflated against rounding.
    sharpness: [f64; M],
    /// `|c_m|_*`, likewise: how far `e_m` can ever get from its value at the equilibrium, per
    /// unit of `|z|_Q`.
    reach: [f64; M],
    /// The inputs that move the system (a nonzero column of `G`): the bound needs them held.
    moving: [bool; K],
}

impl<const N: usize, const K: usize, const M: usize> Curvature<N, K, M> {
    /// The bound for `system` with energy matrix `energy`; `None` unless `energy` is positive
    /// definite and the system does lose energy in its norm (then the bound is not used).
    fn new(
        system: &LinearSystem<N, K>,
        energy: SMatrix<f64, N, N>,
        events: &[EventFunction<N, K>; M],
    ) -> Option<Self> {
        // Construction only: dynamically sized for nalgebra's decompositions.
        let dynamic = |m: &SMatrix<f64, N, N>| DMatrix::from_column_slice(N, N, m.as_slice());
        let inverse_energy = dynamic(&energy).cholesky()?.inverse();
        let a = dynamic(&system.a);
        let change = a.transpose() * dynamic(&energy) + dynamic(&energy) * &a;
        let change = (&change + change.transpose()) * 0.5;
        let scale = change.amax().max(f64::MIN_POSITIVE);
        // Bounded like every eigenvalue iteration here: no bound where it does not converge.
        let sweeps = physics::SWEEPS_PER_EIGENVALUE * N.max(10);
        let change = nalgebra::linalg::SymmetricEigen::try_new(change, f64::EPSILON, sweeps)?;
        if change.eigenvalues.max() > 1e-9 * scale {
            return None;
        }
        let g = DMatrix::from_column_slice(N, K, system.g.as_slice());
        let equilibrium = -(a.clone().try_inverse()? * g);
        let equilibrium = SMatrix::<f64, N, K>::from_column_slice(equilibrium.as_slice());
        let a2 = &a * &a;
        let dual_norm =
            |w: &DMatrix<f64>| w.dot(&(&inverse_energy * w)).max(0.0).sqrt() * (1.0 + 1e-6);
        let event = |m: usize| DMatrix::from_column_slice(N, 1, events[m].c.as_slice());
        let sharpness = std::array::from_fn(|m| dual_norm(&(a2.transpose() * event(m))));
        let reach = std::array::from_fn(|m| dual_norm(&event(m)));
        let moving = std::array::from_fn(|j| system.g.column(j).iter().any(|&g| g != 0.0));
        let bound = Curvature {
            equilibrium,
            energy,
            sharpness,
            reach,
            moving,
        };
        bound
            .sharpness
            .iter()
            .chain(&bound.reach)
            .all(|s| s.is_finite())
            .then_some(bound)
    }

    /// Whether no event function can reach zero in the piece of `length` from `x`, whose
    /// equilibrium is `x_eq` (the moving inputs held), given their values at its two ends.
    fn clears(
        &self,
        (x, x_eq): (&SVector<f64, N>, &SVector<f64, N>),
        length: f64,
        start: &[f64; M],
        end: &[f64; M],
    ) -> bool {
        let z = x - x_eq;
        let norm = dot(&z, &mat_vec(&self.energy, &z)).max(0.0).sqrt();
        let bend = 0.125 * length * length * norm;
        (0..M).all(|m| {
            let top = start[m].max(end[m]);
            // A margin far above the rounding of the values and of the polynomial.
            top + bend * self.sharpness[m] < -1e-9 * start[m].abs().max(end[m].abs())
        })
    }
}

impl<const N: usize, const K: usize, const M: usize> Watch<N, K, M> {
    fn new(events: [EventFunction<N, K>; M], crossing: Crossing) -> Self {
        let rows = std::array::from_fn(|i| events.iter().any(|f| f.c[i] != 0.0));
        Watch {
            events,
            rows,
            all_rows: rows.iter().all(|&r| r),
            mirrored: std::array::from_fn(|m| m > 0 && events[m].c == -events[0].c),
            crossing,
        }
    }

    /// The first crossing of event `f` in a piece whose trajectory is `taylor`.
    fn first_crossing(
        &self,
        taylor: &Taylor<N>,
        f: &EventFunction<N, K>,
        (v0, v1): (&SVector<f64, K>, &SVector<f64, K>),
        length: f64,
    ) -> Option<f64> {
        let p = taylor.functional(&f.c, &f.d, v0, v1);
        match self.crossing {
            Crossing::Exceeds => first_crossing(&p, length, true),
            Crossing::Reaches => first_crossing(&p.without_rise_at_zero(), length, false),
        }
    }

    /// `c_m . y` for every event.
    fn dots(&self, y: &SVector<f64, N>) -> [f64; M] {
        let first = dot(&self.events[0].c, y);
        std::array::from_fn(|m| match m {
            0 => first,
            _ if self.mirrored[m] => -first,
            _ => dot(&self.events[m].c, y),
        })
    }
}

/// `m v` for one fixed `m` (an input matrix), remembering the partial sums of its last product:
/// a `v` that agrees with the last one bit for bit in its first components (the loads, which
/// change seldom) resumes from their partial sum. The same sums in the same order as
/// [`mat_vec`], so the same bits.
#[derive(Clone, Copy, Debug)]
struct Response<const N: usize, const K: usize> {
    /// The last `v`, as bits; `None` before the first product.
    v: Option<[u64; K]>,
    /// `partial[j]`: the sum over columns `0..=j`.
    partial: [[f64; N]; K],
}

impl<const N: usize, const K: usize> Response<N, K> {
    const NONE: Self = Response {
        v: None,
        partial: [[0.0; N]; K],
    };

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn product(&mut self, m: &SMatrix<f64, N, K>, v: &SVector<f64, K>) -> SVector<f64, N> {
        let columns = &m.data.0;
        let v = &v.data.0[0];
        let bits = v.map(f64::to_bits);
        let known = match &self.v {
            Some(last) if *last == bits => return SVector::from(self.partial[K - 1]),
            Some(last) => last.iter().zip(&bits).take_while(|(a, b)| a == b).count(),
            None => 0,
        };
        let mut y = if known == 0 {
            let mut y = [0.0; N];
            for i in 0..N {
                y[i] = columns[0][i] * v[0];
            }
            self.partial[0] = y;
            y
        } else {
            self.partial[known - 1]
        };
        for j in known.max(1)..K {
            for i in 0..N {
                y[i] += columns[j][i] * v[j];
            }
            self.partial[j] = y;
        }
        self.v = Some(bits);
        // The sum from registers: reading it back from `partial` so soon would stall.
        SVector::from(y)
    }
}

/// Bit-for-bit equality of two vectors.
fn same_bits<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(p, q)| p.to_bits() == q.to_bits())
}

/// One contact state's linear system with its cached whole-piece propagator and the products
/// its pieces reuse.
#[derive(Clone, Debug)]
struct Dynamics<const N: usize, const K: usize> {
    system: LinearSystem<N, K>,
    propagator: Option<Propagator<N, K>>,
    /// `gamma0 v0` and `gamma1 v1` of the propagator (reset with it).
    ramp_start: Response<N, K>,
    ramp_slope: Response<N, K>,
    /// `G v` of the rates.
    input: Response<N, K>,
    /// The equilibrium `x_eq(v)` of a watch's [`Curvature`] (always the same matrix: it
    /// depends on the fixed parameters only).
    equilibrium: Response<N, K>,
    /// `A x` (in the watched rows) at the last piece end whose rate was computed: the next piece
    /// usually starts there.
    last_drift: Option<(SVector<f64, N>, SVector<f64, N>)>,
}

/// What the screening of a piece found.
enum Screening {
    /// No event function can cross: values below zero at both ends and no maximum between.
    Clear,
    /// No event function can cross: values below zero at both ends by more than they can bend.
    Bounded,
    /// A crossing is possible: the polynomial decides.
    Suspect,
}

impl Screening {
    fn of(suspect: bool) -> Self {
        if suspect {
            Screening::Suspect
        } else {
            Screening::Clear
        }
    }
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
            ramp_start: Response::NONE,
            ramp_slope: Response::NONE,
            input: Response::NONE,
            equilibrium: Response::NONE,
            last_drift: None,
        }
    }

    /// `A x` in the rows `watch` reads (the others zero), each to the bit of nalgebra's `a * x`:
    /// the full product when every row is read, else row by row in the order the
    /// matrix-vector product sums it (column by column).
    fn drift<const M: usize>(
        &self,
        x: &SVector<f64, N>,
        watch: &Watch<N, K, M>,
    ) -> SVector<f64, N> {
        let a = &self.system.a;
        if watch.all_rows {
            return mat_vec(a, x);
        }
        SVector::from_fn(|i, _| {
            if watch.rows[i] {
                (1..N).fold(a[(i, 0)] * x[0], |sum, j| a[(i, j)] * x[j] + sum)
            } else {
                0.0
            }
        })
    }

    /// `A x + G v` in the rows `watch` reads, to the bit of nalgebra's `a * x + g * v` there
    /// (the screening compares rates with zero only, so the other rows are left at zero).
    /// `A x` comes from the last piece end when `x` is that end; `keep` makes `x` the new one.
    fn rate<const M: usize>(
        &mut self,
        x: &SVector<f64, N>,
        v: &SVector<f64, K>,
        watch: &Watch<N, K, M>,
        keep: bool,
    ) -> SVector<f64, N> {
        let ax = match &self.last_drift {
            Some((at, ax)) if same_bits(at, x) => *ax,
            _ => {
                let ax = self.drift(x, watch);
                if keep {
                    self.last_drift = Some((*x, ax));
                }
                ax
            }
        };
        if watch.all_rows {
            return ax + self.input.product(&self.system.g, v);
        }
        let g = &self.system.g;
        SVector::from_fn(|i, _| {
            if watch.rows[i] {
                ax[i] + (1..K).fold(g[(i, 0)] * v[0], |sum, j| g[(i, j)] * v[j] + sum)
            } else {
                0.0
            }
        })
    }

    /// Whether any watched event function may cross zero in the piece from `(x, v0)` to
    /// `(end, v_end)`: it is at or above zero at an end, or it has a maximum in between (rising
    /// at the start and falling at the end). Rates are computed only when the values leave the
    /// question open, once per end for all the event functions; mirrored event functions share
    /// their `c . x`.
    fn suspect<const M: usize>(
        &mut self,
        watch: &Watch<N, K, M>,
        (x, v0): (&SVector<f64, N>, &SVector<f64, K>),
        (end, v_end): (&SVector<f64, N>, &SVector<f64, K>),
        v1: &SVector<f64, K>,
        (length, bound): (f64, Option<&Curvature<N, K, M>>),
    ) -> Screening {
        let end_dots = watch.dots(end);
        let start_dots = watch.dots(x);
        let mut start = [0.0; M];
        let mut finish = [0.0; M];
        for (m, f) in watch.events.iter().enumerate() {
            start[m] = start_dots[m] + dot(&f.d, v0);
            finish[m] = end_dots[m] + dot(&f.d, v_end);
            if start[m] >= 0.0 || finish[m] >= 0.0 {
                return Screening::Suspect;
            }
        }
        if let Some(curvature) = bound
            && (0..K).all(|j| !curvature.moving[j] || v1[j] == 0.0)
            && curvature.clears(
                (x, &self.equilibrium.product(&curvature.equilibrium, v0)),
                length,
                &start,
                &finish,
            )
        {
            return Screening::Bounded;
        }
        Screening::of(self.rates_suspect(watch, (x, v0), (end, v_end), v1))
    }

    /// The rest of [`Dynamics::suspect`]: a maximum between the ends?
    fn rates_suspect<const M: usize>(
        &mut self,
        watch: &Watch<N, K, M>,
        (x, v0): (&SVector<f64, N>, &SVector<f64, K>),
        (end, v_end): (&SVector<f64, N>, &SVector<f64, K>),
        v1: &SVector<f64, K>,
    ) -> bool {
        let start_rate = watch.dots(&self.rate(x, v0, watch, false));
        let rising: [bool; M] =
            std::array::from_fn(|m| start_rate[m] + dot(&watch.events[m].d, v1) > 0.0);
        if !rising.contains(&true) {
            return false;
        }
        let end_rate = watch.dots(&self.rate(end, v_end, watch, true));
        (0..M).any(|m| rising[m] && end_rate[m] + dot(&watch.events[m].d, v1) < 0.0)
    }

    /// Advances `x` by `length` (a whole piece when `whole`) with inputs `v0 + v1 s`, stopping
    /// at the first zero crossing of any of `watch`'s event functions.
    #[allow(clippy::too_many_arguments)]
    fn advance<const M: usize>(
        &mut self,
        x: &SVector<f64, N>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
        length: f64,
        whole: bool,
        watch: &Watch<N, K, M>,
        bound: Option<&Curvature<N, K, M>>,
    ) -> Piece<N> {
        let mut taylor = None;
        let end = if whole {
            if self.propagator.as_ref().is_none_or(|p| p.dt != length) {
                self.propagator = Some(Propagator::new(&self.system, length));
                self.ramp_start = Response::NONE;
                self.ramp_slope = Response::NONE;
            }
            match &self.propagator {
                // phi x + gamma0 v0 + gamma1 v1, as Propagator::apply sums it.
                Some(p) => {
                    mat_vec(&p.phi, x)
                        + self.ramp_start.product(&p.gamma0, v0)
                        + self.ramp_slope.product(&p.gamma1, v1)
                }
                None => unreachable!("the propagator was just built"),
            }
        } else {
            taylor
                .insert(Taylor::new(&self.system, x, v0, v1, length))
                .state(length)
        };
        let v_end = v0 + v1 * length;
        // Cheap screening from both ends; the polynomial is built only where a crossing may be.
        match self.suspect(watch, (x, v0), (&end, &v_end), v1, (length, bound)) {
            Screening::Clear => return Piece::Complete(end),
            Screening::Bounded => {
                // Debug builds check the bound's verdict against the full screening.
                #[cfg(debug_assertions)]
                if self.rates_suspect(watch, (x, v0), (&end, &v_end), v1) {
                    let taylor = Taylor::new(&self.system, x, v0, v1, length);
                    for f in &watch.events {
                        debug_assert_eq!(
                            watch.first_crossing(&taylor, f, (v0, v1), length),
                            None,
                            "bound cleared a crossing"
                        );
                    }
                }
                return Piece::Complete(end);
            }
            Screening::Suspect => {}
        }
        let taylor = taylor.get_or_insert_with(|| Taylor::new(&self.system, x, v0, v1, length));
        let first = watch
            .events
            .iter()
            .filter_map(|f| watch.first_crossing(taylor, f, (v0, v1), length))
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
    /// While sticking: `T_stick` against `+-rb mu_s Fn` (rebuilt when the friction changes).
    breakaway: Watch<STICK_STATES, STICK_INPUTS, 2>,
    /// How far those can bend within a piece (see [`Curvature`]).
    breakaway_bound: Option<Curvature<STICK_STATES, STICK_INPUTS, 2>>,
    /// While slipping forward and backward: the slip velocity reaching zero.
    stop: [Watch<STATES, SLIP_INPUTS, 1>; 2],
    max_piece: f64,
    /// The last step size and its division into internal pieces: `(h, pieces, piece length)`.
    division: (f64, usize, f64),
}

/// The sticking event functions: stick holds while `|T_stick| <= rb mu_s Fn`, one function per
/// sign.
fn breakaway_watch(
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
            },
            EventFunction {
                c: -torque.c,
                d: -torque.d - threshold,
            },
        ],
        Crossing::Exceeds,
    )
}

/// The energy matrix of the sticking system's reduced state `[theta_d, theta_b, theta_t, w_d,
/// w_rb, w_t]` about its equilibrium: `2 E = dq' K dq + w' J w` with the sticking stiffness
/// matrix of paper Eq. 8 and the inertias, rotor and brake together.
fn sticking_energy(p: &Parameters) -> SMatrix<f64, STICK_STATES, STICK_STATES> {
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
fn stop_watch(direction: Direction) -> Watch<STATES, SLIP_INPUTS, 1> {
    let s = direction.sign();
    let mut c = SVector::<f64, STATES>::zeros();
    c[index::ROTOR_SPEED] = -s;
    c[index::BRAKE_SPEED] = s;
    Watch::new(
        [EventFunction {
            c,
            d: SVector::zeros(),
        }],
        Crossing::Reaches,
    )
}

fn direction_index(direction: Direction) -> usize {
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
        let sticking_torque = EventFunction { c, d };
        let sticking = physics::sticking_system(parameters);
        let breakaway = breakaway_watch(&sticking_torque, parameters);
        // The threshold does not bend the event functions: one bound serves every rb mu_s.
        let breakaway_bound =
            Curvature::new(&sticking, sticking_energy(parameters), &breakaway.events);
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
        let old = self.parameters;
        self.parameters.rb = parameters.rb;
        self.parameters.mu_s = parameters.mu_s;
        self.parameters.mu_k = parameters.mu_k;
        // Importers set inputs before every step, and the parameters come along unchanged.
        if (parameters.rb, parameters.mu_s) != (old.rb, old.mu_s) {
            self.breakaway = breakaway_watch(&self.sticking_torque, &self.parameters);
        }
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
        if self.division.0 != h {
            let pieces = (h / self.max_piece).ceil().max(1.0);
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
    fn settled(&self, loads: &LoadRamp, h: f64) -> Option<State> {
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
        // A finite exponent keeps the exponential's squarings bounded (at most ~1100).
        if !scaled.iter().all(|v| v.is_finite()) {
            return None;
        }
        let phi = scaled.exp();
        let phi = SMatrix::<f64, STICK_STATES, STICK_STATES>::from_column_slice(phi.as_slice());
        let x = physics::expand_sticking(&(y_eq + phi * z), offset);
        x.iter().all(|v| v.is_finite()).then_some(x)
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
                let stop = &self.stop[direction_index(direction)];
                match self
                    .slipping
                    .advance(&self.motion.state, &v0, &v1, length, whole, stop, None)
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
