//! Runs a paper scenario on the core (no FMI) and prints its switches: `scenario AT|MT [h]`.
use brakegroan::physics::{Loads, Parameters, slip_velocity};
use brakegroan::solver::{Integrator, LoadRamp};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let manual = args.get(1).is_some_and(|a| a == "MT");
    let h: f64 = args.get(2).map_or(1e-4, |a| a.parse().unwrap());
    let p = if manual {
        Parameters::MANUAL
    } else {
        Parameters::AUTOMATIC
    };
    let (td, tv) = if manual { (0.0, 76.8) } else { (76.8, 0.0) };
    let slip_line = brakegroan::physics::slip_line(&p, td, tv);
    let force = |t: f64| slip_line + 15.0 - 30.0 * (t / 0.4).tanh();
    let loads = |t: f64| Loads {
        normal_force: force(t),
        drive_torque: td,
        slope_torque: tv,
    };
    let mut integrator = Integrator::at_equilibrium(&p, &loads(0.0));
    let n = (2.0 / h).round() as usize;
    let mut max_slip: f64 = 0.0;
    let mut switches = Vec::new();
    let start = std::time::Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        integrator
            .step(&LoadRamp::constant(loads(t)), h, &mut |s| {
                switches.push((t + s.offset, s.kind))
            })
            .unwrap();
        max_slip = max_slip.max(slip_velocity(integrator.state()).abs());
    }
    let elapsed = start.elapsed();
    println!(
        "switches {} transitions {} max slip {max_slip:.6} in {elapsed:?}",
        switches.len(),
        integrator.transitions()
    );
    for (t, kind) in switches.iter().take(6) {
        println!("  {t:.9} {kind:?}");
    }
    let sticks: Vec<f64> = switches
        .iter()
        .filter(|s| matches!(s.1, brakegroan::solver::SwitchKind::Stick))
        .map(|s| s.0)
        .filter(|&t| t > 1.2)
        .collect();
    let intervals: Vec<String> = sticks
        .windows(2)
        .map(|w| format!("{:.5}", w[1] - w[0]))
        .collect();
    println!("stop intervals after 1.2 s: {}", intervals.join(" "));
    println!(
        "final slip velocity {:.12e}",
        slip_velocity(integrator.state())
    );
}
