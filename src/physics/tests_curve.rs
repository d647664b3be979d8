//! The friction curve: how the parameters describe it, what is refused, and its linearisation
//! about steady sliding.

use super::*;

fn with_curve(points: &[(f64, f64)]) -> Parameters {
    let mut p = Parameters::AUTOMATIC;
    for (i, &(u, mu)) in points.iter().enumerate() {
        p.friction_speed[i] = u;
        p.friction_coefficient[i] = mu;
    }
    p
}

const FALLING: [(f64, f64); 3] = [(0.0, 0.5), (0.05, 0.38), (0.2, 0.38)];

#[test]
fn no_point_used_is_coulomb_friction_with_mu_k() {
    let curve = Parameters::AUTOMATIC.friction_curve();
    assert!(curve.is_coulomb());
    assert_eq!(curve, FrictionCurve::coulomb(0.4));
    assert_eq!(curve.segment(0), (0.4, 0.0));
    for u in [0.0, 1e-3, 10.0] {
        assert_eq!(curve.at(u), 0.4);
    }
}

#[test]
fn the_curve_interpolates_its_points_and_holds_the_last() {
    let curve = with_curve(&FALLING).friction_curve();
    assert_eq!(curve.points(), 3);
    assert_eq!(curve.at(0.0), 0.5);
    assert!((curve.at(0.025) - 0.44).abs() < 1e-15);
    assert!((curve.at(0.05) - 0.38).abs() < 1e-15);
    assert_eq!(curve.at(7.0), 0.38);
    // segment j holds [u_j, u_j+1): a point belongs to the segment above it
    assert_eq!(curve.segment_of(0.0), 0);
    assert_eq!(curve.segment_of(0.049), 0);
    assert_eq!(curve.segment_of(0.05), 1);
    assert_eq!(curve.segment_of(0.3), 2);
    let (a, b) = curve.segment(0);
    assert!((b + 2.4).abs() < 1e-12 && (a - 0.5).abs() < 1e-15);
    assert_eq!(curve.segment(2), (0.38, 0.0));
    assert!((curve.steepest_slope() - 2.4).abs() < 1e-12);
    // the mu_k of a parameter set with a curve is not used
    let p = Parameters {
        mu_k: 0.1,
        ..with_curve(&FALLING)
    };
    assert_eq!(p.friction_curve(), curve);
    assert!(p.validate().is_ok());
}

#[test]
fn segments_away_from_zero_speed_interpolate_their_own_end_points() {
    // A falling then rising curve: segment 1 runs from (0.05, 0.38) to (0.2, 0.45), so
    // mu(0.1) = 0.38 + (0.1 - 0.05) / (0.2 - 0.05) * (0.45 - 0.38), written out by hand.
    let curve = with_curve(&[(0.0, 0.5), (0.05, 0.38), (0.2, 0.45), (0.5, 0.45)]).friction_curve();
    let (a, b) = curve.segment(1);
    let slope = (0.45 - 0.38) / (0.2 - 0.05);
    assert!((b - slope).abs() < 1e-13, "slope {b}");
    assert!((a - (0.38 - slope * 0.05)).abs() < 1e-14, "intercept {a}");
    assert!((curve.at(0.1) - (0.38 + 0.05 / 0.15 * 0.07)).abs() < 1e-15);
    // both ends of the segment are its points
    assert!((a + b * 0.05 - 0.38).abs() < 1e-15 && (a + b * 0.2 - 0.45).abs() < 1e-15);
}

#[test]
fn a_coefficient_of_zero_is_a_point_of_the_curve() {
    // ">= 0": a pad that loses all grip at speed is a curve, not an error.
    let p = with_curve(&[(0.0, 0.5), (0.1, 0.0)]);
    assert!(p.validate().is_ok(), "{:?}", p.validate());
    assert_eq!(p.friction_curve().at(0.3), 0.0);
}

#[test]
fn invalid_curves_are_refused_by_name() {
    let refused = |p: Parameters| {
        let e = p.validate().unwrap_err();
        (e.name, e.rule)
    };
    let mut p = with_curve(&FALLING);
    p.friction_speed[0] = 0.01;
    assert_eq!(refused(p).0, "frictionSpeed[1]");
    let mut p = with_curve(&FALLING);
    p.friction_speed[2] = 0.05;
    assert_eq!(
        refused(p),
        (
            "frictionSpeed[3]",
            "must be greater than the point before it"
        )
    );
    let mut p = with_curve(&FALLING);
    p.friction_coefficient[1] = -0.01;
    assert_eq!(refused(p), ("frictionCoefficient[2]", "must be >= 0"));
    let mut p = with_curve(&FALLING);
    p.friction_coefficient[2] = f64::INFINITY;
    assert_eq!(refused(p), ("frictionCoefficient[3]", "must be finite"));
    let mut p = with_curve(&FALLING);
    p.friction_speed[5] = 1.0;
    assert_eq!(refused(p).0, "frictionSpeed[6]");
    let mut p = with_curve(&FALLING);
    p.friction_speed[4] = f64::NAN;
    assert_eq!(refused(p).0, "frictionSpeed[5]");
    // the static coefficient may equal the curve's value at rest, not be below it
    let p = Parameters {
        mu_s: 0.5,
        ..with_curve(&FALLING)
    };
    assert!(p.validate().is_ok());
    let p = Parameters {
        mu_s: 0.5 * (1.0 - f64::EPSILON),
        ..with_curve(&FALLING)
    };
    assert_eq!(refused(p).0, "mu_s");
    // with a curve, mu_s below mu_k is fine: mu_k is not used
    let p = Parameters {
        mu_s: 0.5,
        mu_k: 0.55,
        ..with_curve(&FALLING)
    };
    assert!(p.validate().is_ok());
}

/// With a zero friction slope, steady sliding is the slipping system itself: the same modes.
#[test]
fn a_flat_curve_slides_with_the_slipping_modes() {
    let p = Parameters::AUTOMATIC;
    assert_eq!(sliding_modes(&p, 1000.0, 0.0), modal_analysis(&p).slipping);
    assert!(sliding_growth_rate(&p, 1000.0, 0.0) < 0.0);
    // a rising curve adds damping between rotor and pad: still stable
    assert!(sliding_growth_rate(&p, 1000.0, 1.0) < 0.0);
}

/// The friction slope acts as a damper `rb Fn slope` between rotor and pad. The pad's mode (the
/// brake on its mount, 95.4 Hz) is the one it destabilises: the rotor is held by the heavy
/// driveline, so the pad sees the brake mount's damper `cb` and the slope's, and its damping
/// crosses zero where they cancel, `rb Fn slope = -cb` (to within the coupling to the rotor).
#[test]
fn the_critical_slope_is_where_the_slope_cancels_the_brake_damping() {
    let p = Parameters::AUTOMATIC;
    let force = 1066.0;
    let (slope, hz) = critical_slope(&p, force, 100.0).expect("a falling curve destabilises");
    assert!(slope < 0.0);
    assert!(sliding_growth_rate(&p, force, slope * (1.0 - 1e-6)) <= 0.0);
    assert!(sliding_growth_rate(&p, force, slope * (1.0 + 1e-6)) > 0.0);
    assert!((hz - 95.4).abs() < 0.01 * 95.4, "{hz}");
    let damping = p.rb * force * slope;
    assert!((damping + p.cb).abs() < 0.01 * p.cb, "{damping}");
    // the product rb Fn slope is what matters: twice the force, half the slope
    let (half, _) = critical_slope(&p, 2.0 * force, 100.0).unwrap();
    assert!((half * 2.0 - slope).abs() < 1e-9 * slope.abs());
    // no falling slope of a frictionless brake destabilises anything
    assert_eq!(critical_slope(&p, 0.0, 100.0), None);
}

/// At the critical slope the modes of steady sliding hold one undamped oscillation, the pad's,
/// at the frequency the bisection reports; the same slope under the modes' own scaling (the
/// damper `rb Fn slope`) comes from twice the force and half the slope.
#[test]
fn the_sliding_modes_at_the_critical_slope_hold_an_undamped_pad_mode() {
    let p = Parameters::AUTOMATIC;
    let force = 1066.0;
    let (slope, hz) = critical_slope(&p, force, 100.0).unwrap();
    let modes = sliding_modes(&p, force, slope);
    let least = modes
        .iter()
        .filter(|m| m.damped_hz > 0.0)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .unwrap();
    assert!(least.damping_ratio.abs() < 1e-6, "{least:?}");
    assert!(
        (least.damped_hz - hz).abs() < 1e-6 * hz,
        "{least:?} against {hz}"
    );
    assert_eq!(sliding_modes(&p, 2.0 * force, 0.5 * slope), modes);
}
