//! Taylor expansion of a linear trajectory over one short piece, and the location of the first
//! zero crossing of a linear functional of it.
//!
//! Within a piece of length `L` with `rho L <= 1/2` (`rho` the spectral radius) the series
//! converges to machine precision in about twenty terms, so the trajectory and any event function
//! become polynomials: cheap to evaluate, differentiate and solve exactly.

use crate::physics::LinearSystem;
use nalgebra::SVector;

/// The most terms kept; convergence normally stops the series well before.
pub const MAX_TERMS: usize = 40;

/// Scaled derivatives `x^(j)(0) / j!` of `x' = A x + G (v0 + v1 s)` at a piece start.
pub struct Taylor<const N: usize> {
    terms: [SVector<f64, N>; MAX_TERMS],
    len: usize,
}

impl<const N: usize> Taylor<N> {
    /// Expands the trajectory from `x0` with inputs `v0 + v1 s`, accurate over `[0, horizon]`.
    pub fn new<const K: usize>(
        system: &LinearSystem<N, K>,
        x0: &SVector<f64, N>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
        horizon: f64,
    ) -> Self {
        let mut terms = [SVector::<f64, N>::zeros(); MAX_TERMS];
        terms[0] = *x0;
        let mut largest = x0.amax();
        let mut small_in_a_row = 0;
        let mut len = 1;
        let mut power = 1.0;
        while len < MAX_TERMS {
            let j = len;
            let mut next = system.a * terms[j - 1];
            match j {
                1 => next += system.g * v0,
                2 => next += system.g * v1,
                _ => {}
            }
            next /= j as f64;
            terms[j] = next;
            len += 1;
            power *= horizon;
            let size = next.amax() * power;
            largest = largest.max(size);
            // Stop after three negligible terms: one small term can be a zero of an oscillation.
            if size <= 1e-18 * largest {
                small_in_a_row += 1;
                if small_in_a_row == 3 {
                    break;
                }
            } else {
                small_in_a_row = 0;
            }
        }
        Taylor { terms, len }
    }

    /// The state at `s` (Horner).
    pub fn state(&self, s: f64) -> SVector<f64, N> {
        let mut x = self.terms[self.len - 1];
        for j in (0..self.len - 1).rev() {
            x = x * s + self.terms[j];
        }
        x
    }

    /// The polynomial `c . x(s) + d . (v0 + v1 s)`.
    pub fn functional<const K: usize>(
        &self,
        c: &SVector<f64, N>,
        d: &SVector<f64, K>,
        v0: &SVector<f64, K>,
        v1: &SVector<f64, K>,
    ) -> Polynomial {
        let mut coefficients = [0.0; MAX_TERMS];
        for (coefficient, term) in coefficients.iter_mut().zip(&self.terms[..self.len]) {
            *coefficient = c.dot(term);
        }
        coefficients[0] += d.dot(v0);
        coefficients[1] += d.dot(v1);
        Polynomial {
            coefficients,
            len: self.len.max(2),
        }
    }
}

/// A real polynomial of degree below [`MAX_TERMS`].
#[derive(Clone, Copy)]
pub struct Polynomial {
    coefficients: [f64; MAX_TERMS],
    len: usize,
}

impl Polynomial {
    pub fn eval(&self, s: f64) -> f64 {
        self.coefficients[..self.len]
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * s + c)
    }

    pub fn derivative(&self) -> Polynomial {
        let mut coefficients = [0.0; MAX_TERMS];
        for j in 1..self.len {
            coefficients[j - 1] = self.coefficients[j] * j as f64;
        }
        Polynomial {
            coefficients,
            len: (self.len - 1).max(1),
        }
    }
}

/// Samples per piece when looking for a crossing; with `rho L <= 1/2` they are about 1/200 of
/// the fastest period apart, so no crossing and return can hide between two of them.
const SAMPLES: usize = 16;

/// The first `s` in `[0, length]` where `p` reaches zero from below, to machine precision; the
/// returned point has `p(s) >= 0` or is the last representable point before it.
/// A piece that starts at or above zero and rising crosses at 0.
pub fn first_crossing(p: &Polynomial, length: f64) -> Option<f64> {
    let dp = p.derivative();
    let (mut a, mut pa, mut da) = (0.0, p.eval(0.0), dp.eval(0.0));
    if pa > 0.0 || (pa == 0.0 && da > 0.0) {
        return Some(0.0);
    }
    for i in 1..=SAMPLES {
        let b = if i == SAMPLES {
            length
        } else {
            length * i as f64 / SAMPLES as f64
        };
        let (pb, db) = (p.eval(b), dp.eval(b));
        if pb >= 0.0 {
            // Where p starts at zero (just switched) and dips first, search from its minimum.
            let low = if pa < 0.0 { a } else { bisect(&dp, a, b) };
            return Some(bisect(p, low, b));
        }
        if da > 0.0 && db < 0.0 {
            // A maximum between the samples: does it touch zero?
            let peak = bisect(&dp, a, b);
            if p.eval(peak) >= 0.0 {
                let low = if pa < 0.0 {
                    a
                } else {
                    a.max(bisect(&dp, a, peak))
                };
                return Some(bisect(p, low, peak));
            }
        }
        (a, pa, da) = (b, pb, db);
    }
    None
}

/// Bisection for the crossing of `f` from below (`f(low) < 0 <= f(high)`, or the reverse sign
/// pattern for a derivative's root): returns the upper end once the bracket is one ulp wide.
fn bisect(f: &Polynomial, mut low: f64, mut high: f64) -> f64 {
    let rising = f.eval(low) <= f.eval(high);
    // Illinois-safeguarded bisection would be faster; plain bisection takes at most ~64 rounds
    // of a cheap polynomial and is exact to the last bit.
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        let value = f.eval(mid);
        if (value >= 0.0) == rising {
            high = mid;
        } else {
            low = mid;
        }
    }
    high
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(c: &[f64]) -> Polynomial {
        let mut coefficients = [0.0; MAX_TERMS];
        coefficients[..c.len()].copy_from_slice(c);
        Polynomial {
            coefficients,
            len: c.len(),
        }
    }

    #[test]
    fn crossing_of_a_line_is_exact() {
        // p(s) = s - 0.3 crosses at 0.3.
        let s = first_crossing(&poly(&[-0.3, 1.0]), 1.0).unwrap();
        assert!((s - 0.3).abs() <= 1e-16, "{s}");
    }

    #[test]
    fn a_dip_and_return_within_one_sample_is_found() {
        // p(s) = -(s - c)^2 + 1e-6 with c midway between the samples 8/16 and 9/16: negative at
        // every sample, positive only within 1e-3 of c.
        let c = 8.5 / 16.0;
        let p = poly(&[-c * c + 1e-6, 2.0 * c, -1.0]);
        let s = first_crossing(&p, 1.0).unwrap();
        assert!((s - (c - 1e-3)).abs() < 1e-12, "{s}");
    }

    #[test]
    fn start_at_zero_and_falling_is_not_a_crossing() {
        // p(s) = -s: starts at zero going down.
        assert_eq!(first_crossing(&poly(&[0.0, -1.0]), 1.0), None);
        // p(s) = -s + 2 s^2: starts at zero, dips, comes back at 0.5.
        let s = first_crossing(&poly(&[0.0, -1.0, 2.0]), 1.0).unwrap();
        assert!((s - 0.5).abs() < 1e-15, "{s}");
    }

    #[test]
    fn positive_start_crosses_at_once() {
        assert_eq!(first_crossing(&poly(&[1e-20, -1.0]), 1.0), Some(0.0));
        assert_eq!(first_crossing(&poly(&[0.0, 1.0]), 1.0), Some(0.0));
    }
}
