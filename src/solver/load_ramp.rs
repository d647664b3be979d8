//! Loads over a communication step: held or ramping linearly, and where a ramping brake force
//! lifts the pads.

use crate::physics::Loads;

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
    pub(crate) fn friction_force(&self, tau: f64, length: f64) -> (f64, f64) {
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
    pub(crate) fn lift_off(&self, h: f64) -> Option<f64> {
        let tau = -self.start.normal_force / self.slope.normal_force;
        (tau > 0.0 && tau < h).then_some(tau)
    }
}
