//! The work of a BrakeGroan step, from its parameters: the random-call drivers skip runs of
//! steps that the solver would accept but that would take long (for speed only).
#![allow(dead_code)]

use brakegroan::physics::{self, Parameters};
use brakegroan::solver::MAX_PIECES_PER_STEP;

/// Internal pieces a step of `h` would take with these parameter values (in `PARAMETERS`
/// order): the solver cuts steps into pieces of 0.5 rad of the fastest mode.
pub fn internal_pieces(parameters: &[f64], h: f64) -> f64 {
    let [
        jd,
        jr,
        jb,
        jt,
        kd,
        kb,
        kt,
        cd,
        cb,
        ct,
        dd,
        dt,
        rb,
        mu_s,
        mu_k,
    ] = parameters
    else {
        return 0.0;
    };
    let p = Parameters {
        jd: *jd,
        jr: *jr,
        jb: *jb,
        jt: *jt,
        kd: *kd,
        kb: *kb,
        kt: *kt,
        cd: *cd,
        cb: *cb,
        ct: *ct,
        dd: *dd,
        dt: *dt,
        rb: *rb,
        mu_s: *mu_s,
        mu_k: *mu_k,
        // These runs leave the friction curve unused: Coulomb friction.
        friction_speed: physics::NO_CURVE_SPEEDS,
        friction_coefficient: [0.0; physics::CURVE_POINTS],
    };
    if p.validate().is_err() {
        return 0.0;
    }
    h * physics::spectral_radius(&p) / 0.5
}

/// Runs of steps longer than this many internal pieces are not attempted (see `do_step`).
pub const MAX_PIECES: f64 = 2e5;

/// Whether a run of up to `repeat` steps of `h` from parameters `parameters` (in `PARAMETERS`
/// order) is skipped: too long for a test, yet not refused by the solver (whose refusal beyond
/// `MAX_PIECES_PER_STEP` pieces is cheap and is made).
pub fn too_long(parameters: &[f64], h: f64, repeat: usize) -> bool {
    let per_step = internal_pieces(parameters, h.abs());
    per_step * repeat as f64 > MAX_PIECES && per_step < 2.0 * MAX_PIECES_PER_STEP
}
