//! Coulomb friction with static and kinetic coefficients (paper Eqs. 5-9).

/// Direction of slip: the sign of the slip velocity `w_r - w_b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Forward,
    Backward,
}

impl Direction {
    /// The direction a torque of this sign drives the rotor against the pad.
    pub fn of(torque: f64) -> Direction {
        if torque >= 0.0 {
            Direction::Forward
        } else {
            Direction::Backward
        }
    }

    /// +1 forward, -1 backward.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }
}

/// The state of the rotor-pad contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    Sticking,
    Slipping(Direction),
}

/// A negative normal force means the pads have lifted: no friction at all.
pub fn effective_normal_force(normal_force: f64) -> f64 {
    normal_force.max(0.0)
}

/// How far beyond `rb mu_s Fn` a sticking shear torque must go to break the stick, as a fraction
/// of the breakaway torque: 1024 ulps (2.3e-13). The exact friction law breaks away only when
/// the torque exceeds the limit; a stick held exactly on the slip line computes its torque from
/// a propagated state whose rounding drifts it off the exact value (by up to 77 ulps for the
/// paper's AT vehicle, measured over 5 s at steps of 1e-2, 1e-3 and 1e-4 s; the damping keeps
/// the drift bounded), which must not count as exceeding it. Physically nothing: a 2.3e-13
/// relative change of the brake force.
pub const BREAKAWAY_TOLERANCE: f64 = 1024.0 * f64::EPSILON;

/// Whether a sticking shear torque breaks the stick: it exceeds the breakaway torque
/// `rb mu_s Fn` by more than [`BREAKAWAY_TOLERANCE`] (strictly, so that zero torque at zero
/// force holds).
pub fn breaks_away(sticking_torque: f64, breakaway_torque: f64) -> bool {
    sticking_torque.abs() > breakaway_torque * (1.0 + BREAKAWAY_TOLERANCE)
}

/// The contact that follows once the slip velocity is zero (at a slip->stick instant or when a
/// stick is checked): the pair sticks unless the shear torque it would carry breaks away
/// ([`breaks_away`]); otherwise it slips in the direction of that torque.
pub fn zero_slip_contact(sticking_torque: f64, breakaway_torque: f64) -> Contact {
    if breaks_away(sticking_torque, breakaway_torque) {
        Contact::Slipping(Direction::of(sticking_torque))
    } else {
        Contact::Sticking
    }
}
