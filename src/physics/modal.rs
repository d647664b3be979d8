//! Modal analysis of the slipping and sticking linear systems: the validation targets of the
//! paper are their damped natural frequencies and damping ratios.

use super::{Parameters, slipping_system, sticking_system};
use std::f64::consts::PI;

/// One vibration mode (a complex-conjugate eigenvalue pair) or one real (rigid-body or
/// overdamped) eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Damped natural frequency |Im lambda| / 2 pi (Hz); zero for a real eigenvalue.
    pub damped_hz: f64,
    /// Undamped natural frequency |lambda| / 2 pi (Hz).
    pub undamped_hz: f64,
    /// Damping ratio -Re lambda / |lambda| (1 for a real negative eigenvalue).
    pub damping_ratio: f64,
}

/// Modes of both contact states, oscillatory ones sorted by frequency, real ones after them.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalAnalysis {
    pub slipping: Vec<Mode>,
    pub sticking: Vec<Mode>,
}

impl ModalAnalysis {
    /// Oscillatory modes only.
    pub fn oscillatory(modes: &[Mode]) -> impl Iterator<Item = &Mode> {
        modes.iter().filter(|m| m.damped_hz > 0.0)
    }
}

fn modes_of(eigenvalues: impl Iterator<Item = nalgebra::Complex<f64>>) -> Vec<Mode> {
    let mut modes: Vec<Mode> = eigenvalues
        // One of each conjugate pair; real eigenvalues are kept once each.
        .filter(|l| l.im >= 0.0)
        .map(|l| {
            let magnitude = l.norm();
            Mode {
                damped_hz: l.im / (2.0 * PI),
                undamped_hz: magnitude / (2.0 * PI),
                damping_ratio: if magnitude > 0.0 {
                    -l.re / magnitude
                } else {
                    0.0
                },
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        (a.damped_hz == 0.0)
            .cmp(&(b.damped_hz == 0.0))
            .then(a.damped_hz.total_cmp(&b.damped_hz))
            .then(a.undamped_hz.total_cmp(&b.undamped_hz))
    });
    modes
}

/// Eigen-decomposition of the slipping (8x8) and sticking (6x6) system matrices.
pub fn modal_analysis(p: &Parameters) -> ModalAnalysis {
    ModalAnalysis {
        slipping: modes_of(
            slipping_system(p)
                .a
                .complex_eigenvalues()
                .into_iter()
                .copied(),
        ),
        sticking: modes_of(
            sticking_system(p)
                .a
                .complex_eigenvalues()
                .into_iter()
                .copied(),
        ),
    }
}

/// The largest eigenvalue magnitude of either contact state (rad/s): the fastest the state can
/// change, which bounds the solver's internal piece length.
pub fn spectral_radius(p: &Parameters) -> f64 {
    let slip = slipping_system(p).a.complex_eigenvalues();
    let stick = sticking_system(p).a.complex_eigenvalues();
    slip.iter()
        .chain(stick.iter())
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}
