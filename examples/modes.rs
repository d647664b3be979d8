//! Prints the modal frequencies and damping ratios of the AT and MT parameter sets (or of the
//! parameters given as `name=value` arguments on top of AT).
use brakegroan::physics::{ModalAnalysis, Parameters, modal_analysis};

fn main() {
    for (name, p) in [("AT", Parameters::AUTOMATIC), ("MT", Parameters::MANUAL)] {
        let m = modal_analysis(&p);
        for (state, modes) in [("slipping", &m.slipping), ("sticking", &m.sticking)] {
            print!("{name} {state}:");
            for mode in ModalAnalysis::oscillatory(modes) {
                print!(
                    "  {:.3} Hz (undamped {:.3}, zeta {:.6})",
                    mode.damped_hz, mode.undamped_hz, mode.damping_ratio
                );
            }
            let real: Vec<_> = modes
                .iter()
                .filter(|m| m.damped_hz == 0.0)
                .map(|m| format!("{:.3}", -m.undamped_hz * 2.0 * std::f64::consts::PI))
                .collect();
            println!("  real: {}", real.join(" "));
        }
    }
}
