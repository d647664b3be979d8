//! Physics against the paper's published numbers and hand-checked states.

use super::*;

/// Agreement with a value as the paper prints it: within 1 %, or within half a unit of the
/// last printed digit (the table's own rounding).
fn agrees_with_published(computed: f64, published: &str) -> bool {
    let value: f64 = published.parse().unwrap();
    let decimals = published.split('.').nth(1).map_or(0, str::len);
    let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
    (computed - value).abs() <= (0.01 * value.abs()).max(half_unit)
}

fn check_modes(computed: &[Mode], frequencies: &[&str], dampings: &[&str], undamped_first: bool) {
    let modes: Vec<&Mode> = ModalAnalysis::oscillatory(computed).collect();
    assert_eq!(modes.len(), frequencies.len(), "{computed:?}");
    for (i, (mode, published)) in modes.iter().zip(frequencies).enumerate() {
        let f = if undamped_first && i == 0 {
            mode.undamped_hz
        } else {
            mode.damped_hz
        };
        assert!(
            agrees_with_published(f, published),
            "mode {i}: {f} Hz vs {published}"
        );
    }
    for (mode, published) in modes.iter().zip(dampings) {
        assert!(
            agrees_with_published(mode.damping_ratio, published),
            "damping {} vs {published}",
            mode.damping_ratio
        );
    }
}

#[test]
fn automatic_modes_match_the_paper() {
    let m = modal_analysis(&Parameters::AUTOMATIC);
    check_modes(
        &m.slipping,
        &["4.3", "34.5", "95.4"],
        &["0.05", "0.05", "0.02"],
        false,
    );
    check_modes(
        &m.sticking,
        &["2.4", "4.6", "54.6"],
        &["0.095", "0.045", "0.033"],
        false,
    );
    // Slipping adds a rigid-body rotation (eigenvalue 0) and its drag decay.
    let real: Vec<_> = m.slipping.iter().filter(|m| m.damped_hz == 0.0).collect();
    assert_eq!(real.len(), 2);
    assert!(real.iter().any(|m| m.undamped_hz < 1e-9));
}

#[test]
fn manual_modes_match_the_paper() {
    let m = modal_analysis(&Parameters::MANUAL);
    check_modes(&m.slipping, &["9.57", "33.1", "95.4"], &[], false);
    // The paper's first MT sticking mode (2.4 Hz) is the undamped frequency of a mode that
    // dt = 600 damps heavily (damped: 2.31 Hz).
    check_modes(&m.sticking, &["2.4", "10.4", "53.7"], &[], true);
}

#[test]
fn the_at_caption_jb_would_contradict_the_published_brake_mode() {
    // The Figure 3 caption prints Jb = 0.119; the published 95.4 Hz needs 0.189.
    let caption = Parameters {
        jb: 0.119,
        ..Parameters::AUTOMATIC
    };
    let m = modal_analysis(&caption);
    let top = ModalAnalysis::oscillatory(&m.slipping)
        .last()
        .unwrap()
        .damped_hz;
    assert!(!agrees_with_published(top, "95.4"), "{top}");
}

#[test]
fn static_equilibrium_balances_the_loads() {
    for p in [Parameters::AUTOMATIC, Parameters::MANUAL] {
        let (td, tv) = (76.8, 12.5);
        let x = static_equilibrium(&p, td, tv);
        let acc = sticking_accelerations(&p, &x, td, tv);
        for a in acc {
            assert!(a.abs() < 1e-9, "{acc:?}");
        }
        // At rest the pad carries the whole load and the brake mount reacts it: kb theta_b.
        let torque = sticking_torque(&p, &x);
        assert!((torque - (td + tv)).abs() < 1e-9, "{torque}");
        assert!((p.kb * x[index::BRAKE_ANGLE] - (td + tv)).abs() < 1e-9);
        // The slip line of paper Eq. 8: 76.8 / (0.12 * 0.6) = 1066.67 N for the AT load.
        assert!((slip_line(&p, 76.8, 0.0) - 76.8 / 0.072).abs() < 1e-9);
        // With both loads: the force whose static limit rb mu_s Fn is the torque at rest.
        assert!((slip_line(&p, td, tv) - torque / (p.rb * p.mu_s)).abs() < 1e-9);
    }
}

#[test]
fn sticking_system_is_the_constrained_slipping_system() {
    // With friction equal to the sticking torque, the slipping equations give rotor and brake
    // the same acceleration: Eq. 10 and Eq. 11 are consistent.
    let p = Parameters::AUTOMATIC;
    let mut x = State::from([0.01, 0.003, 0.002, -0.004, 0.3, 0.2, 0.2, -0.1]);
    x[index::BRAKE_SPEED] = x[index::ROTOR_SPEED];
    let t = sticking_torque(&p, &x);
    let slip = slipping_accelerations(&p, &x, 50.0, 10.0, t);
    let stick = sticking_accelerations(&p, &x, 50.0, 10.0);
    for i in 0..4 {
        assert!(
            (slip[i] - stick[i]).abs() < 1e-9 * (1.0 + stick[i].abs()),
            "{slip:?} {stick:?}"
        );
    }
    // The reduced system reproduces the full equations.
    let (y, offset) = reduce_sticking(&x);
    let system = sticking_system(&p);
    let rate = system.a * y + system.g * SVector::from([50.0, 10.0, offset, 900.0]);
    assert!((rate[3] - stick[0]).abs() < 1e-9 && (rate[4] - stick[1]).abs() < 1e-9);
    assert!((rate[5] - stick[3]).abs() < 1e-9);
    let (c, d) = sticking_torque_functional(&p);
    assert!((c.dot(&y) + d[2] * offset - t).abs() < 1e-9);
}

#[test]
fn friction_law_decides_at_zero_slip() {
    assert_eq!(zero_slip_contact(50.0, 60.0), Contact::Sticking);
    assert_eq!(zero_slip_contact(-60.0, 60.0), Contact::Sticking);
    assert_eq!(
        zero_slip_contact(70.0, 60.0),
        Contact::Slipping(Direction::Forward)
    );
    assert_eq!(
        zero_slip_contact(-70.0, 60.0),
        Contact::Slipping(Direction::Backward)
    );
    assert_eq!(effective_normal_force(-5.0), 0.0);
}

#[test]
fn parameters_outside_physics_are_named() {
    let bad = Parameters {
        kb: 0.0,
        ..Parameters::AUTOMATIC
    };
    assert_eq!(bad.validate().unwrap_err().name, "kb");
    let bad = Parameters {
        mu_s: 0.3,
        ..Parameters::AUTOMATIC
    };
    assert_eq!(bad.validate().unwrap_err().name, "mu_s");
    let bad = Parameters {
        cb: f64::NAN,
        ..Parameters::AUTOMATIC
    };
    assert_eq!(bad.validate().unwrap_err().rule, "must be finite");
    assert!(Parameters::MANUAL.validate().is_ok());
    // Finite and positive, but the equations overflow: named by the inertia concerned.
    let tiny = Parameters {
        jt: 1e-310,
        ..Parameters::AUTOMATIC
    };
    assert_eq!(tiny.validate().unwrap_err().name, "Jt");
    let huge = Parameters {
        kb: 1e300,
        ..Parameters::AUTOMATIC
    };
    assert_eq!(huge.validate().unwrap_err().name, "Jb");
}

/// Finite parameters that pass the overflow checks but whose eigenvalue iteration never
/// converged (it looped forever inside nalgebra's `complex_eigenvalues`): refused, naming the
/// inertia whose equations carry the largest coefficient (kd / Jd = 2.4e64 /s^2).
const SCALES_TOO_FAR_APART: Parameters = Parameters {
    jd: 9.037e-27,
    jt: 2.45e-32,
    kd: 2.162e38,
    kt: 3.716e10,
    dd: 9.448e29,
    dt: 8.302e24,
    ..Parameters::AUTOMATIC
};

#[test]
fn time_scales_too_far_apart_are_refused_in_bounded_time() {
    // The iteration is bounded by SWEEPS_PER_EIGENVALUE: it gives up instead of looping.
    assert_eq!(eigenvalues(&slipping_system(&SCALES_TOO_FAR_APART).a), None);
    let e = SCALES_TOO_FAR_APART.validate().unwrap_err();
    assert_eq!(e.name, "Jd");
    assert_eq!(e.value, 9.037e-27);
    assert!(e.to_string().contains("do not converge"), "{e}");
    // What the solver would use instead is an upper bound: the largest absolute row sum,
    // here the drive's row (kd + cd... over Jd), at least kd / Jd.
    let rho = spectral_radius(&SCALES_TOO_FAR_APART);
    assert!(rho >= 2.162e38 / 9.037e-27, "{rho}");
    assert!(rho.is_finite());
}

#[test]
fn the_bounded_eigenvalues_are_the_unbounded_ones_where_both_converge() {
    // The paper's vehicles: the same bits as nalgebra's unbounded iteration.
    for p in [Parameters::AUTOMATIC, Parameters::MANUAL] {
        let a = slipping_system(&p).a;
        let bounded = eigenvalues(&a).unwrap();
        let unbounded: Vec<_> = a.complex_eigenvalues().iter().copied().collect();
        assert_eq!(bounded, unbounded);
    }
}

#[test]
fn a_coefficient_at_the_bound_is_refused_naming_its_inertia() {
    // kd / Jd = 1e100 exactly: the bound is exclusive, so the drive's row is refused (the
    // rotor's, kd / Jr = 1.5e100, would be next).
    let p = Parameters {
        kd: MAX_COEFFICIENT,
        jd: 1.0,
        ..Parameters::AUTOMATIC
    };
    let e = p.validate().unwrap_err();
    assert_eq!((e.name, e.value), ("Jd", 1.0));
    assert!(e.rule.contains("overflow"), "{e}");
}

/// Slipping equations whose eigenvalue iteration does not converge while the sticking ones
/// (rotor and brake as one body) do: found by a random search over wide parameter ranges.
/// Either system failing is enough to refuse.
const SLIPPING_SCALES_TOO_FAR_APART: Parameters = Parameters {
    jd: 8.28628251784516e-16,
    jr: 4.403222630910031e-12,
    jb: 1.5263563428871385e-16,
    jt: 6.676435992850516e-11,
    kd: 712821711216227.8,
    kb: 2.820099953179607e23,
    kt: 7.776256468050142e18,
    cd: 384.719547675727,
    cb: 9.333691188304503e26,
    ct: 10996448852.871119,
    dd: 4.3491053854388105e24,
    dt: 1795515194.435286,
    ..Parameters::AUTOMATIC
};

#[test]
fn slipping_equations_alone_failing_to_converge_are_refused() {
    let p = SLIPPING_SCALES_TOO_FAR_APART;
    assert_eq!(eigenvalues(&slipping_system(&p).a), None);
    assert!(eigenvalues(&sticking_system(&p).a).is_some());
    let e = p.validate().unwrap_err();
    // the brake's row holds the largest coefficient, cb / Jb = 6.1e42 /s
    assert_eq!((e.name, e.value), ("Jb", p.jb));
    assert!(e.to_string().contains("do not converge"), "{e}");
}

/// The automatic vehicle with one damping (or mu_k) set to `value`.
fn with_damping(name: &str, value: f64) -> Parameters {
    let mut p = Parameters::AUTOMATIC;
    *match name {
        "cd" => &mut p.cd,
        "cb" => &mut p.cb,
        "ct" => &mut p.ct,
        "dd" => &mut p.dd,
        "dt" => &mut p.dt,
        _ => &mut p.mu_k,
    } = value;
    p
}

#[test]
fn zero_dampings_and_equal_friction_coefficients_are_physical() {
    // dampings and mu_k may be zero but not negative; mu_s may equal mu_k but not be less
    for name in ["cd", "cb", "ct", "dd", "dt", "mu_k"] {
        let zero = with_damping(name, 0.0);
        assert!(zero.validate().is_ok(), "{name} = 0: {:?}", zero.validate());
        let e = with_damping(name, -1e-9).validate().unwrap_err();
        assert_eq!((e.name, e.rule), (name, "must be >= 0"), "{name}");
    }
    let equal = Parameters {
        mu_s: Parameters::AUTOMATIC.mu_k,
        ..Parameters::AUTOMATIC
    };
    assert!(equal.validate().is_ok());
    let below = Parameters {
        mu_s: Parameters::AUTOMATIC.mu_k * (1.0 - f64::EPSILON),
        ..Parameters::AUTOMATIC
    };
    assert_eq!(below.validate().unwrap_err().rule, "must be >= mu_k");
}

/// Valid parameters (inertias from 1e-29 to 1e-10 kg m^2) whose slipping eigenvalues need more
/// than 40 QR sweeps: found by a random search over wide parameter ranges.
const SLOW_TO_CONVERGE: Parameters = Parameters {
    jd: 1.1942543119709165e-10,
    jr: 2.8151227975830625e-11,
    jb: 9.607833195963072e-15,
    jt: 1.8745662406513382e-29,
    kd: 4617841606.166656,
    kb: 1.045587433277134e30,
    kt: 2.6480648896062685e20,
    cd: 2.2362246286406979e18,
    cb: 0.010799742076337349,
    ct: 5.967625160254538e29,
    dd: 27.667742805035864,
    dt: 1.976845686046923e19,
    ..Parameters::AUTOMATIC
};

#[test]
fn the_sweep_bound_is_per_eigenvalue_as_lapack_counts_it() {
    // 30 max(10, n) sweeps for the 8 x 8 slipping matrix: 300, not 30 + 10
    use nalgebra::{DMatrix, linalg::Schur};
    let a = slipping_system(&SLOW_TO_CONVERGE).a;
    let dynamic = DMatrix::from_column_slice(8, 8, a.as_slice());
    assert!(Schur::try_new(dynamic, f64::EPSILON, 40).is_none());
    assert!(eigenvalues(&a).is_some());
    assert!(SLOW_TO_CONVERGE.validate().is_ok());
}

#[test]
fn a_zero_eigenvalue_is_a_mode_with_no_damping_ratio() {
    // a free rigid-body motion: |lambda| = 0, reported with ratio 0 rather than 0 / 0
    use nalgebra::Complex;
    let modes = modal::modes_of([Complex::new(0.0, 0.0), Complex::new(-2.0, 0.0)].into_iter());
    assert_eq!(modes.len(), 2);
    let zero = modes
        .iter()
        .find(|m| m.undamped_hz == 0.0)
        .expect("the zero mode");
    assert_eq!(zero.damping_ratio, 0.0);
    let real = modes
        .iter()
        .find(|m| m.undamped_hz > 0.0)
        .expect("the real mode");
    assert_eq!(real.damping_ratio, 1.0);
}
