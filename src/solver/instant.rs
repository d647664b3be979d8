//! The motion at one instant: whether its contact holds, and its time derivatives (for output
//! derivatives).

use super::{Integrator, LoadRamp};
use crate::physics::{self, Contact, Loads, State};
use nalgebra::SVector;

impl Integrator {
    /// Whether the contact is consistent with `loads` right now: a stick whose shear torque
    /// exceeds the breakaway torque does not hold (the next step breaks it at its start).
    pub fn holds(&self, loads: &Loads) -> bool {
        let p = self.parameters();
        self.contact() != Contact::Sticking
            || !physics::breaks_away(
                physics::sticking_torque(p, self.state()),
                p.rb * p.mu_s * physics::effective_normal_force(loads.normal_force),
            )
    }

    /// First and second time derivatives of the state, and the rate of the pad's friction
    /// torque, at `tau` into a step with loads `ramp`, in the current contact.
    pub fn rates(&self, ramp: &LoadRamp, tau: f64) -> (State, State, f64) {
        let now = ramp.at(tau);
        let rate = ramp.slope;
        let (force, force_rate) = ramp.friction_force(tau, 0.0);
        let p = self.parameters();
        match self.contact() {
            Contact::Slipping(direction) if !self.curve.is_coulomb() => {
                let (a, b) = self.curve.segment(self.motion.segment);
                let kinetic = direction.sign() * p.rb * a;
                let system = &self.slipping.system;
                let sloped = physics::friction_sloped(system, p.rb * b * force);
                let zero = physics::LinearSystem {
                    a: nalgebra::SMatrix::zeros(),
                    g: system.g,
                };
                let ramp = physics::friction_sloped(&zero, p.rb * b * force_rate);
                let v0 = SVector::from([now.drive_torque, now.slope_torque, kinetic * force]);
                let v1 =
                    SVector::from([rate.drive_torque, rate.slope_torque, kinetic * force_rate]);
                let first = sloped * self.state() + system.g * v0;
                let second = sloped * first + system.g * v1 + ramp * self.state();
                let v = physics::slip_velocity(self.state());
                let slip_rate =
                    first[physics::index::ROTOR_SPEED] - first[physics::index::BRAKE_SPEED];
                let torque_rate =
                    kinetic * force_rate + p.rb * b * (force_rate * v + force * slip_rate);
                (first, second, torque_rate)
            }
            Contact::Slipping(direction) => {
                let kinetic = direction.sign() * p.rb * p.mu_k;
                let system = &self.slipping.system;
                let v0 = SVector::from([now.drive_torque, now.slope_torque, kinetic * force]);
                let v1 =
                    SVector::from([rate.drive_torque, rate.slope_torque, kinetic * force_rate]);
                let first = system.a * self.state() + system.g * v0;
                let second = system.a * first + system.g * v1;
                (first, second, kinetic * force_rate)
            }
            Contact::Sticking => {
                let (y, offset) = physics::reduce_sticking(self.state());
                let system = &self.sticking.system;
                let v0 = SVector::from([now.drive_torque, now.slope_torque, offset, force]);
                let v1 = SVector::from([rate.drive_torque, rate.slope_torque, 0.0, force_rate]);
                let first = system.a * y + system.g * v0;
                let second = system.a * first + system.g * v1;
                // The offset is constant while sticking: its rate is zero.
                let torque_rate = self.sticking_torque.c.dot(&first);
                (
                    physics::expand_sticking(&first, 0.0),
                    physics::expand_sticking(&second, 0.0),
                    torque_rate,
                )
            }
        }
    }
}
