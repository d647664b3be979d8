//! The inputs of a run: an input's value at every communication point, held over the step
//! that starts there, from a constant, a smooth tanh release, a half-cosine release or a table
//! of samples.

/// An input's value at the communication point `t`, held over the step that starts there.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    Constant(f64),
    /// `offset - amplitude * tanh((t - t0) / tau)`: a smooth release (or apply, amplitude < 0).
    Tanh {
        offset: f64,
        amplitude: f64,
        tau: f64,
        t0: f64,
    },
    /// `offset - amplitude * (1 - cos(pi s)) / 2`, `s = (t - t0) / tau` clamped to [0, 1]: a
    /// release from `offset` by `amplitude` eased over `tau` seconds from `t0`, then held.
    Cosine {
        offset: f64,
        amplitude: f64,
        tau: f64,
        t0: f64,
    },
    /// One value per communication point, the last one held after the table ends.
    Samples(Vec<f64>),
}

impl Signal {
    /// The value at communication point `k` (time `t`).
    pub fn at(&self, k: usize, t: f64) -> f64 {
        match self {
            Signal::Constant(v) => *v,
            Signal::Tanh {
                offset,
                amplitude,
                tau,
                t0,
            } => offset - amplitude * tanh((t - t0) / tau),
            Signal::Cosine {
                offset,
                amplitude,
                tau,
                t0,
            } => {
                let s = ((t - t0) / tau).clamp(0.0, 1.0);
                offset - amplitude * (0.5 * (1.0 - (std::f64::consts::PI * s).cos()))
            }
            Signal::Samples(v) => v.get(k).or(v.last()).copied().unwrap_or(f64::NAN),
        }
    }

    /// The values at the points `start + k * step`, k = 0..=steps, into `out`. A release that
    /// starts at or before `start` has `exp(-2x)` advance by one factor per step, anchored on
    /// an exact `exp` every [`ANCHOR`] steps: the force is then within 1e-15 of its tanh
    /// times beta (below one ulp of a brake force) for a tenth of libm's cost.
    pub fn sample(&self, start: f64, step: f64, steps: usize, out: &mut Vec<f64>) {
        out.clear();
        match self {
            Signal::Tanh {
                offset,
                amplitude,
                tau,
                t0,
            } if start >= *t0 => {
                let factor = (-2.0 * step / tau).exp();
                let mut e = 0.0;
                for k in 0..=steps {
                    let x = (start + k as f64 * step - t0) / tau;
                    e = if k % ANCHOR == 0 {
                        decay(x)
                    } else {
                        e * factor
                    };
                    out.push(offset - amplitude * tanh_of(e, x));
                }
            }
            _ => out.extend((0..=steps).map(|k| self.at(k, start + k as f64 * step))),
        }
    }
}

/// Steps between exact exponentials in [`Signal::sample`].
pub const ANCHOR: usize = 16;

/// exp(-2|x|).
fn decay(x: f64) -> f64 {
    (-2.0 * x.abs()).exp()
}

/// tanh(x) from e = exp(-2|x|).
fn tanh_of(e: f64, x: f64) -> f64 {
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

/// tanh(x) from one exp, within 2.3e-16 of libm (relative near 0 it is coarser, which a force
/// offset of hundreds of newtons never shows). The fmpy engine evaluates the same expressions,
/// so both engines set bit-identical inputs.
pub fn tanh(x: f64) -> f64 {
    tanh_of(decay(x), x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tanh_signal_is_the_release_formula() {
        let s = Signal::Tanh {
            offset: 100.0,
            amplitude: 30.0,
            tau: 0.4,
            t0: 0.0,
        };
        assert_eq!(s.at(0, 0.0), 100.0);
        // tanh(1) = 0.7615941559557649 (Abramowitz & Stegun 4.5)
        assert!((s.at(4, 0.4) - (100.0 - 30.0 * 0.761_594_155_955_764_9)).abs() < 1e-12);
    }

    #[test]
    fn cosine_signal_eases_from_offset_by_amplitude_and_holds() {
        let s = Signal::Cosine {
            offset: 30.0,
            amplitude: 20.0,
            tau: 0.5,
            t0: 0.1,
        };
        assert_eq!(s.at(0, 0.0), 30.0);
        assert_eq!(s.at(0, 0.1), 30.0);
        // halfway through: cos(pi / 2) = 0, half the depth
        assert!((s.at(0, 0.35) - 20.0).abs() < 1e-12);
        assert_eq!(s.at(0, 0.6), 10.0);
        assert_eq!(s.at(0, 5.0), 10.0);
    }

    #[test]
    fn samples_hold_their_last_value() {
        let s = Signal::Samples(vec![1.0, 2.0]);
        assert_eq!((s.at(0, 0.0), s.at(1, 0.1), s.at(7, 0.7)), (1.0, 2.0, 2.0));
        assert!(Signal::Samples(vec![]).at(0, 0.0).is_nan());
    }

    #[test]
    fn tanh_is_libm_tanh_to_one_ulp_of_one() {
        for i in -4000..=4000 {
            let x = f64::from(i) * 5e-3;
            assert!((tanh(x) - x.tanh()).abs() <= f64::EPSILON, "{x}");
        }
        assert_eq!((tanh(0.0), tanh(50.0), tanh(-50.0)), (0.0, 1.0, -1.0));
    }

    #[test]
    fn sampled_release_is_the_formula_below_an_ulp_of_the_force() {
        let s = Signal::Tanh {
            offset: 1081.67,
            amplitude: 30.0,
            tau: 0.4,
            t0: 0.0,
        };
        let mut table = Vec::new();
        s.sample(0.0, 1e-4, 20_000, &mut table);
        assert_eq!(table.len(), 20_001);
        assert_eq!(table[0], s.at(0, 0.0));
        for (k, v) in table.iter().enumerate() {
            let exact = 1081.67 - 30.0 * (k as f64 * 1e-4 / 0.4).tanh();
            assert!(
                (v - exact).abs() <= 1081.67 * f64::EPSILON,
                "{k}: {v} {exact}"
            );
        }
        // a release that starts later is sampled point by point
        let later = Signal::Tanh {
            offset: 1.0,
            amplitude: 1.0,
            tau: 0.1,
            t0: 0.05,
        };
        later.sample(0.0, 0.01, 10, &mut table);
        assert_eq!(table[2], later.at(2, 0.02));
    }
}
