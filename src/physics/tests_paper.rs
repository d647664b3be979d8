//! The parameter sets as the paper prints them (Figure 3 caption for AT, with J_b = 0.189 as
//! the model notes explain; Figure 7 for MT): a changed or dropped field shows here even where
//! it moves the modes by less than the published rounding.

use super::Parameters;

#[test]
fn the_vehicles_are_the_papers_parameter_sets() {
    let at = [
        ("Jd", 9.54),
        ("Jr", 0.65),
        ("Jb", 0.189),
        ("Jt", 73.08),
        ("kd", 8788.0),
        ("kb", 68000.0),
        ("kt", 22000.0),
        ("cd", 1.15),
        ("cb", 4.53),
        ("ct", 13.0),
        ("dd", 23.9),
        ("dt", 200.0),
        ("rb", 0.12),
        ("mu_s", 0.6),
        ("mu_k", 0.4),
    ];
    assert_eq!(Parameters::AUTOMATIC.named(), at);
    // MT differs in the drive inertia, driveline stiffness, tire damping and both drags.
    let mt = at.map(|(name, value)| match name {
        "Jd" => (name, 1.19),
        "kd" => (name, 5385.8),
        "ct" => (name, 12.25),
        "dd" => (name, 6.14),
        "dt" => (name, 600.0),
        _ => (name, value),
    });
    assert_eq!(Parameters::MANUAL.named(), mt);
}
