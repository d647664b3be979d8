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

/// The contact that follows once the slip velocity is zero (at a slip->stick instant or when a
/// stick is checked): the pair sticks while the shear torque it would carry does not exceed the
/// breakaway torque `rb mu_s Fn`; otherwise it slips in the direction of that torque.
pub fn zero_slip_contact(sticking_torque: f64, breakaway_torque: f64) -> Contact {
    if sticking_torque.abs() <= breakaway_torque {
        Contact::Sticking
    } else {
        Contact::Slipping(Direction::of(sticking_torque))
    }
}
