//! The Dormand–Prince 5(4) Runge–Kutta pair with step-size control, for a state of `N` values
//! held in a `[f64; N]`: nothing is allocated, one run lives on the stack.
//!
//! Coefficients: Dormand & Prince (1980), as tabulated in Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I* (2nd ed., 1993), Table II.5.2 ("DOPRI5"). The method has
//! the FSAL property (first same as last): the last stage of an accepted step is evaluated at
//! the step's end with the 5th-order solution and is the first stage of the next step, so an
//! accepted step costs 6 evaluations of the right-hand side. The step advances with the
//! 5th-order solution (local extrapolation); the difference to the embedded 4th-order solution
//! is the error estimate.
//!
//! Step-size control: the one of Hairer's Fortran code DOPRI5 (Hairer, Nørsett & Wanner,
//! section II.4, "Practical Error Estimation and Step Size Selection", with the stabilized (PI,
//! "Lund") controller of section IV.2 in Hairer & Wanner, *Solving ODEs II*), with that code's
//! defaults:
//!
//! * error norm `err = sqrt(1/N Σ (e_i / sk_i)²)`, `sk_i = atol + rtol · max(|y_i|, |y1_i|)`;
//! * a step is accepted when `err <= 1`; the new step is `h / fac` with
//!   `fac = clamp(err^(0.2 − 0.75 β) / err_old^β / safety, 1/10, 5)`, safety 0.9, β = 0.04
//!   and `err_old` the error of the last accepted step (at least 1e-4); no step grows after a
//!   rejection, and none is longer than the span;
//! * after a rejection the step is `h / min(5, err^(0.2 − 0.75 β) / safety)`;
//! * the initial step is Hairer's HINIT estimate (an explicit Euler step probes the second
//!   derivative), at most the span;
//! * the step that would come within 1 % of the end is stretched or shortened to end there;
//! * a run fails when the step falls below `10 · ε · |t|` (step-size underflow) and when it
//!   would take more than its step budget (accepted and rejected steps together).
//!
//! The stiffness test of DOPRI5 is left out.
#![forbid(unsafe_code)]

use std::fmt;

// The Butcher tableau: nodes c, coefficients a, 5th-order weights (the last row of a, FSAL) and
// error weights e = b − b̂ (5th minus embedded 4th order).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// The controller's constants: DOPRI5's defaults.
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
/// The exponent of the error: 1/5 for a 4th-order error estimate, less the PI share.
const EXPONENT: f64 = 0.2 - BETA * 0.75;
/// `1 / fac_min`: a new step is at least 1/5 of the last.
const SHRINK_LIMIT: f64 = 1.0 / 0.2;
/// `1 / fac_max`: a new step is at most 10 times the last.
const GROW_LIMIT: f64 = 1.0 / 10.0;
/// The smallest `err_old` remembered.
const ERR_OLD_FLOOR: f64 = 1e-4;
/// Rounding unit of the step-size underflow test.
const UROUND: f64 = f64::EPSILON;

/// The error tolerances of a run: a component's error is measured against
/// `absolute + relative · |y|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub relative: f64,
    pub absolute: f64,
}

/// The end of a successful run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run<const N: usize> {
    /// The solution at the end of the span.
    pub y: [f64; N],
    pub accepted: u32,
    pub rejected: u32,
    /// Evaluations of the right-hand side.
    pub evaluations: u32,
}

impl<const N: usize> Run<N> {
    /// Steps taken, accepted and rejected: what counts against the budget.
    pub fn steps(&self) -> u32 {
        self.accepted + self.rejected
    }
}

/// Why a run stopped before the end of its span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// The step budget is spent at `t`.
    TooManySteps { t: f64, steps: u32 },
    /// The step size fell below what `t` can resolve.
    StepSizeUnderflow { t: f64 },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::TooManySteps { t, steps } => {
                write!(f, "Stopped at x = {t}. Need more than {steps} steps.")
            }
            Failure::StepSizeUnderflow { t } => {
                write!(f, "Stopped at x = {t}. Step size underflow.")
            }
        }
    }
}

/// `y + h Σ w_j k_j`.
fn combine<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    std::array::from_fn(|i| y[i] + h * terms.iter().map(|(w, k)| w * k[i]).sum::<f64>())
}

/// Hairer's HINIT: a first step from the sizes of `y`, `f0 = f(t, y)` and the change of `f`
/// over an explicit Euler step, at most `h_max`, signed in the direction of integration.
fn initial_step<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N]) -> [f64; N],
    (t, y, f0): (f64, &[f64; N], &[f64; N]),
    direction: f64,
    h_max: f64,
    tol: Tolerances,
) -> f64 {
    let scale = |i: usize| tol.absolute + tol.relative * y[i].abs();
    let dnf: f64 = (0..N).map(|i| (f0[i] / scale(i)).powi(2)).sum();
    let dny: f64 = (0..N).map(|i| (y[i] / scale(i)).powi(2)).sum();
    let h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    let h = h.min(h_max) * direction;
    let y1 = combine(y, h, &[(1.0, f0)]);
    let f1 = f(t + h, &y1);
    let der2 = (0..N)
        .map(|i| ((f1[i] - f0[i]) / scale(i)).powi(2))
        .sum::<f64>()
        .sqrt()
        / h.abs();
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / 5.0)
    };
    (100.0 * h.abs()).min(h1).min(h_max) * direction
}

/// DOPRI5's step-size controller (module documentation).
struct Controller {
    err_old: f64,
    rejected_last: bool,
}

impl Controller {
    /// The next step after a step of `h` with error `err`: `Ok` when the step is accepted,
    /// `Err` when it is to be retried.
    fn judge(&mut self, err: f64, h: f64, h_max: f64) -> Result<f64, f64> {
        let fac11 = err.powf(EXPONENT);
        let fac = (fac11 / self.err_old.powf(BETA) / SAFETY).clamp(GROW_LIMIT, SHRINK_LIMIT);
        if err <= 1.0 {
            self.err_old = err.max(ERR_OLD_FLOOR);
            let mut h_new = (h / fac).abs().min(h_max);
            if self.rejected_last {
                h_new = h_new.min(h.abs());
            }
            self.rejected_last = false;
            Ok(h_new.copysign(h))
        } else {
            self.rejected_last = true;
            // min: a NaN error shrinks the step by the largest factor.
            Err(h / SHRINK_LIMIT.min(fac11 / SAFETY))
        }
    }
}

/// Integrates `y' = f(t, y)` from (`t0`, `y0`) to `t1` (either direction) under `tol`, in at
/// most `max_steps` steps (accepted and rejected together).
pub fn integrate<const N: usize>(
    mut f: impl FnMut(f64, &[f64; N]) -> [f64; N],
    (t0, t1): (f64, f64),
    y0: [f64; N],
    tol: Tolerances,
    max_steps: u32,
) -> Result<Run<N>, Failure> {
    let mut run = Run {
        y: y0,
        accepted: 0,
        rejected: 0,
        evaluations: 0,
    };
    if t1 == t0 {
        return Ok(run);
    }
    let direction = (t1 - t0).signum();
    let h_max = (t1 - t0).abs();
    let mut t = t0;
    let mut k1 = f(t, &run.y);
    let mut h = initial_step(&mut f, (t, &run.y, &k1), direction, h_max, tol);
    run.evaluations = 2;
    let mut controller = Controller {
        err_old: ERR_OLD_FLOOR,
        rejected_last: false,
    };
    loop {
        if run.steps() >= max_steps {
            return Err(Failure::TooManySteps {
                t,
                steps: run.steps(),
            });
        }
        if 0.1 * h.abs() <= UROUND * t.abs() {
            return Err(Failure::StepSizeUnderflow { t });
        }
        let last = (t + 1.01 * h - t1) * direction > 0.0;
        if last {
            h = t1 - t;
        }
        let y = &run.y;
        let k2 = f(t + C2 * h, &combine(y, h, &[(A21, &k1)]));
        let k3 = f(t + C3 * h, &combine(y, h, &[(A31, &k1), (A32, &k2)]));
        let k4 = f(
            t + C4 * h,
            &combine(y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
        );
        let k5 = f(
            t + C5 * h,
            &combine(y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
        );
        let k6 = f(
            t + h,
            &combine(
                y,
                h,
                &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
            ),
        );
        let y1 = combine(
            y,
            h,
            &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
        );
        let k7 = f(t + h, &y1);
        run.evaluations = run.evaluations.saturating_add(6);
        let estimate = combine(
            &[0.0; N],
            h,
            &[
                (E1, &k1),
                (E3, &k3),
                (E4, &k4),
                (E5, &k5),
                (E6, &k6),
                (E7, &k7),
            ],
        );
        let err = ((0..N)
            .map(|i| {
                let sk = tol.absolute + tol.relative * y[i].abs().max(y1[i].abs());
                (estimate[i] / sk).powi(2)
            })
            .sum::<f64>()
            / N as f64)
            .sqrt();
        match controller.judge(err, h, h_max) {
            Ok(h_new) => {
                run.accepted += 1;
                run.y = y1;
                k1 = k7;
                t += h;
                if last {
                    return Ok(run);
                }
                h = h_new;
            }
            Err(h_new) => {
                run.rejected += 1;
                h = h_new;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tolerances HydraulicBrake runs at, on its fluid volume (m^3).
    const USED: Tolerances = Tolerances {
        relative: crate::RELATIVE_TOLERANCE,
        absolute: crate::ABSOLUTE_TOLERANCE,
    };
    /// The same tolerances for a solution of order 1: the absolute one scaled as the volume at
    /// contact (3e-7 m^3) is to 1.
    const TIGHT: Tolerances = Tolerances {
        relative: crate::RELATIVE_TOLERANCE,
        absolute: crate::ABSOLUTE_TOLERANCE / 3e-7,
    };

    fn rel_error(computed: f64, exact: f64) -> f64 {
        (computed - exact).abs() / exact.abs()
    }

    #[test]
    fn the_tableau_is_consistent_of_order_5_with_an_embedded_order_4() {
        // Row sums equal the nodes, the weights sum to 1, and the 5th-order (4th-order
        // embedded) weights meet the quadrature order conditions sum b c^(q-1) = 1/q up to
        // q = 5 (4).
        let c = [0.0, C2, C3, C4, C5, 1.0, 1.0];
        let rows: [&[f64]; 6] = [
            &[A21],
            &[A31, A32],
            &[A41, A42, A43],
            &[A51, A52, A53, A54],
            &[A61, A62, A63, A64, A65],
            &[A71, 0.0, A73, A74, A75, A76],
        ];
        for (i, row) in rows.iter().enumerate() {
            assert!(
                (row.iter().sum::<f64>() - c[i + 1]).abs() < 1e-14,
                "row {i}"
            );
        }
        let b = [A71, 0.0, A73, A74, A75, A76, 0.0];
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        let b_hat: [f64; 7] = std::array::from_fn(|i| b[i] - e[i]);
        let quadrature =
            |w: &[f64; 7], q: i32| (0..7).map(|i| w[i] * c[i].powi(q - 1)).sum::<f64>();
        for q in 1..=5 {
            assert!(
                (quadrature(&b, q) - 1.0 / f64::from(q)).abs() < 1e-14,
                "b, q = {q}"
            );
        }
        for q in 1..=4 {
            assert!(
                (quadrature(&b_hat, q) - 1.0 / f64::from(q)).abs() < 1e-14,
                "b_hat, q = {q}"
            );
        }
        // The embedded solution is not 5th order, so the estimate measures something.
        assert!((quadrature(&b_hat, 5) - 0.2).abs() > 1e-6);
    }

    #[test]
    fn the_approach_to_equilibrium_at_the_tolerances_used() {
        // The model's equation near a held pedal: V' = (V_eq - V) / tau, with volumes and time
        // constants of the model's (contact at 3e-7 m^3, tau from 0.54 ms to 79 ms).
        let v_eq = 8e-7;
        for tau in [5.4e-4, 1.9e-3, 7.9e-2] {
            let f = |_: f64, v: &[f64; 1]| [(v_eq - v[0]) / tau];
            for v0 in [0.0, 3e-7, 1.2e-6] {
                for t1 in [0.3 * tau, 3.0 * tau, 30.0 * tau] {
                    let run = integrate(f, (0.0, t1), [v0], USED, 100_000).unwrap();
                    let exact = v_eq + (v0 - v_eq) * (-t1 / tau).exp();
                    // The local tolerance accumulates over the steps: within a few rtol.
                    assert!(
                        rel_error(run.y[0], exact) < 2e-9,
                        "tau {tau}, v0 {v0}, t1 {t1}: {} vs {exact}",
                        run.y[0]
                    );
                }
            }
        }
        // Pure decay over 20 time constants, where the absolute tolerance takes over.
        let k = 1.0 / 1.9e-3;
        let run = integrate(
            |_, v: &[f64; 1]| [-k * v[0]],
            (0.0, 20.0 / k),
            [3e-7],
            USED,
            100_000,
        )
        .unwrap();
        let exact = 3e-7 * (-20.0_f64).exp();
        assert!(
            (run.y[0] - exact).abs() < 2e-9 * exact + 1e-17,
            "{run:?} vs {exact}"
        );
        assert!(run.accepted > 5, "{run:?}");
    }

    #[test]
    fn riccati_equation_follows_its_tanh_solution() {
        // y' = a - b y^2, y(0) = 0: y = sqrt(a/b) tanh(sqrt(a b) t), nonlinear like the
        // model's stiffening caliper; at the model's scale, 8e-7 m^3 reached with tau = 2 ms.
        let (v_eq, tau): (f64, f64) = (8e-7, 2e-3);
        let (a, b) = (v_eq / tau, 1.0 / (tau * v_eq));
        let exact = |t: f64| (a / b).sqrt() * ((a * b).sqrt() * t).tanh();
        let f = |_: f64, y: &[f64; 1]| [a - b * y[0] * y[0]];
        for t1 in [1e-4, 1e-3, 5e-3, 2e-2] {
            let run = integrate(f, (0.0, t1), [0.0], USED, 100_000).unwrap();
            assert!(
                rel_error(run.y[0], exact(t1)) < 2e-9,
                "{t1}: {} vs {}",
                run.y[0],
                exact(t1)
            );
        }
        // Backwards from 6 ms to 2 ms alike.
        let run = integrate(f, (6e-3, 2e-3), [exact(6e-3)], USED, 100_000).unwrap();
        assert!(rel_error(run.y[0], exact(2e-3)) < 2e-9, "{run:?}");
    }

    #[test]
    fn a_time_dependent_system_of_two() {
        // The harmonic oscillator driven at another frequency: x'' = -w² x + cos(v t),
        // x(0) = x'(0) = 0, x = (cos(v t) - cos(w t)) / (w² - v²).
        let (w, v) = (3.0_f64, 1.0_f64);
        let f = |t: f64, y: &[f64; 2]| [y[1], -w * w * y[0] + (v * t).cos()];
        let t1 = 4.0;
        let run = integrate(f, (0.0, t1), [0.0, 0.0], TIGHT, 100_000).unwrap();
        let x = ((v * t1).cos() - (w * t1).cos()) / (w * w - v * v);
        let dx = (-v * (v * t1).sin() + w * (w * t1).sin()) / (w * w - v * v);
        // Amplitudes of 0.25 and 0.5: within a few times 1e-10 of them over 2 periods.
        assert!((run.y[0] - x).abs() < 1e-9, "{run:?} vs {x}");
        assert!((run.y[1] - dx).abs() < 1e-9, "{run:?} vs {dx}");
    }

    /// The error and the accepted steps of a run under `tol` relative and absolute tolerance.
    fn error_and_steps<const N: usize>(
        f: impl FnMut(f64, &[f64; N]) -> [f64; N],
        (t1, y0): (f64, [f64; N]),
        exact: f64,
        tol: f64,
    ) -> (f64, f64) {
        let tol = Tolerances {
            relative: tol,
            absolute: tol,
        };
        let run = integrate(f, (0.0, t1), y0, tol, 1_000_000).unwrap();
        ((run.y[0] - exact).abs(), f64::from(run.accepted))
    }

    #[test]
    fn the_error_shrinks_with_the_tolerance_as_a_5th_order_method_does() {
        // Error per step controlled: the global error is about proportional to the tolerance
        // and the number of steps grows as tol^(-1/5), so error ~ steps^(-5). Measured over
        // five decades of tolerance (1e-7 to 1e-12) on the Riccati equation and the driven
        // oscillator.
        let (a, b): (f64, f64) = (4.0, 0.25);
        let riccati = |tol| {
            let exact = (a / b).sqrt() * ((a * b).sqrt() * 2.0).tanh();
            error_and_steps(
                |_, y: &[f64; 1]| [a - b * y[0] * y[0]],
                (2.0, [0.0]),
                exact,
                tol,
            )
        };
        let (w, v): (f64, f64) = (3.0, 1.0);
        let oscillator = |tol| {
            let exact = ((v * 4.0).cos() - (w * 4.0).cos()) / (w * w - v * v);
            let f = |t: f64, y: &[f64; 2]| [y[1], -w * w * y[0] + (v * t).cos()];
            error_and_steps(f, (4.0, [0.0, 0.0]), exact, tol)
        };
        for (name, run) in [
            ("riccati", &riccati as &dyn Fn(f64) -> (f64, f64)),
            ("oscillator", &oscillator),
        ] {
            let (coarse_error, coarse_steps) = run(1e-7);
            let (fine_error, fine_steps) = run(1e-12);
            let error_decades = (coarse_error / fine_error).log10();
            let step_decades = (fine_steps / coarse_steps).log10();
            let order = error_decades / step_decades;
            assert!(
                (4.5..5.5).contains(&error_decades) && (4.5..6.0).contains(&order),
                "{name}: error {coarse_error:e} -> {fine_error:e}, steps {coarse_steps} -> \
                 {fine_steps}: order {order}"
            );
        }
    }

    #[test]
    fn one_step_has_the_local_error_of_5th_order() {
        // A single step of length h (the span, whatever the controller): the error of
        // y' = y over h falls by 2^6 = 64 when h halves (local error O(h^6)).
        let loose = Tolerances {
            relative: 1.0,
            absolute: 1.0,
        };
        let error = |h: f64| {
            let run = integrate(|_, y: &[f64; 1]| [y[0]], (0.0, h), [1.0], loose, 1).unwrap();
            assert_eq!(run.steps(), 1);
            (run.y[0] - h.exp()).abs()
        };
        let ratio = error(0.1) / error(0.05);
        assert!((55.0..72.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn fsal_costs_six_evaluations_per_step() {
        let run = integrate(|_, y: &[f64; 1]| [-y[0]], (0.0, 5.0), [1.0], TIGHT, 100_000).unwrap();
        assert_eq!(run.evaluations, 2 + 6 * run.steps(), "{run:?}");
    }

    #[test]
    fn the_step_budget_is_kept() {
        // Each step of y' = -1e6 y is bounded by stability at ~3.3e-6: 1 s needs ~3e5 steps.
        let f = |_: f64, y: &[f64; 1]| [-1e6 * y[0]];
        let failure = integrate(f, (0.0, 1.0), [1.0], TIGHT, 1000).unwrap_err();
        let Failure::TooManySteps { t, steps } = failure else {
            panic!("{failure:?}");
        };
        assert_eq!(steps, 1000);
        assert!(t > 0.0 && t < 0.01, "{t}");
        assert_eq!(
            failure.to_string(),
            format!("Stopped at x = {t}. Need more than 1000 steps.")
        );
        // A budget that suffices: the count it reports is within it.
        let run = integrate(f, (0.0, 1e-4), [1.0], TIGHT, 1000).unwrap();
        assert!(run.steps() <= 1000 && run.y[0].abs() < 1e-8, "{run:?}");
        assert_eq!(
            integrate(f, (0.0, 1e-3), [1.0], TIGHT, 0),
            Err(Failure::TooManySteps { t: 0.0, steps: 0 })
        );
    }

    #[test]
    fn rejected_steps_count_against_the_budget() {
        // y' = -1e6 y over 1e-3 s: the step hovers at the stability bound, and the controller
        // rejects some. The steps are counted from the evaluations (two to start, six a step).
        let f = |_: f64, y: &[f64; 1]| [-1e6 * y[0]];
        let mut evaluations = 0u32;
        let counted = |t: f64, y: &[f64; 1]| {
            evaluations += 1;
            f(t, y)
        };
        let run = integrate(counted, (0.0, 1e-3), [1.0], TIGHT, 100_000).unwrap();
        let steps = (evaluations - 2) / 6;
        assert_eq!((run.steps(), run.accepted + run.rejected), (steps, steps));
        assert!(run.rejected > 0, "{run:?}");
        // Just enough, one short, and the accepted steps alone.
        assert_eq!(integrate(f, (0.0, 1e-3), [1.0], TIGHT, steps), Ok(run));
        for budget in [steps - 1, run.accepted] {
            let failure = integrate(f, (0.0, 1e-3), [1.0], TIGHT, budget).unwrap_err();
            assert!(
                matches!(failure, Failure::TooManySteps { steps, .. } if steps == budget),
                "{failure:?}"
            );
        }
    }

    #[test]
    fn a_span_too_short_for_its_start_time_underflows() {
        // 1e-15 s after t = 1: a tenth of such a step is below the rounding of t.
        let failure = integrate(
            |_, y: &[f64; 1]| [y[0]],
            (1.0, 1.0 + 1e-15),
            [1.0],
            TIGHT,
            10,
        )
        .unwrap_err();
        assert_eq!(failure, Failure::StepSizeUnderflow { t: 1.0 });
        assert_eq!(
            failure.to_string(),
            "Stopped at x = 1. Step size underflow."
        );
        // A right-hand side that turns NaN is rejected until the step underflows.
        let failure = integrate(
            |t, y: &[f64; 1]| [if t > 0.5 { f64::NAN } else { y[0] }],
            (0.0, 1.0),
            [1.0],
            TIGHT,
            100_000,
        )
        .unwrap_err();
        let Failure::StepSizeUnderflow { t } = failure else {
            panic!("{failure:?}");
        };
        assert!(t <= 0.5 && t > 0.4, "{t}");
    }

    #[test]
    fn an_empty_span_takes_no_step() {
        let run = integrate(|_, _: &[f64; 1]| [1.0], (2.0, 2.0), [7.0], TIGHT, 0).unwrap();
        assert_eq!((run.y, run.steps(), run.evaluations), ([7.0], 0, 0));
    }

    #[test]
    fn a_state_at_rest_takes_the_initial_step_of_1e_6_and_grows() {
        // f = 0 everywhere: HINIT gives 1e-6, and each accepted step grows 10 times.
        let run = integrate(|_, _: &[f64; 1]| [0.0], (0.0, 1.0), [0.0], TIGHT, 100).unwrap();
        assert_eq!(run.y, [0.0]);
        // 1e-6, 1e-5, ..., 0.1, then the step of 1 (the span) is cut to the remaining 0.89.
        assert_eq!(run.rejected, 0);
        assert_eq!(run.accepted, 7, "{run:?}");
    }
}
