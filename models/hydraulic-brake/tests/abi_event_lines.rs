//! The logEvents lines of the HydraulicBrake FMU, through the FMI 2.0 C ABI with a recording
//! logger, against what the outputs and the closed form say: the pads touch the disc in the
//! step in which `brakeNormalForce` (read through fmi2GetReal) first becomes positive and lift
//! off in the step in which it is 0 again; the booster reaches run-out in the step in which the
//! pedal force passes `F_r + F_a,max / ((G - 1) i_p)` (docs/hydraulic-brake.md, computed here
//! from the parameters read through fmi2GetReal) and leaves it in the step in which it falls
//! below. Each line names the step it happened in: its end, its start and the force after it.

#![allow(clippy::missing_safety_doc)]

// The C-ABI tests' importer, pointed at HydraulicBrake's exports.
#[allow(unused_imports)]
use fmi_test_support::alloc;
use hydraulic_brake::fmi2 as fmi;
use hydraulic_brake::model_description as md;

fmi_test_support::fmi2_exports!(HydraulicBrake: hydraulic_brake::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

/// One HydraulicBrake instance as the tests' importer holds it.
type Fmu = fmi_test_support::fmi2::Fmu<HydraulicBrake>;

use md::vr;

/// Communication step size.
const H: f64 = 1e-3;

/// A running instance with the pedal force `pedal` and the logEvents category on.
fn logging_events(pedal: f64) -> Fmu {
    let fmu = Fmu::running([pedal]);
    let categories = [c"logEvents".as_ptr()];
    fmu.ok(unsafe { fmi::fmi2SetDebugLogging(fmu.c, 1, 1, categories.as_ptr()) });
    fmu.take_messages();
    fmu
}

fn set_slope(fmu: &Fmu, slope: f64) {
    let (order, value) = ([1], [slope]);
    fmu.ok(unsafe {
        fmi::fmi2SetRealInputDerivatives(fmu.c, &vr::PEDAL_FORCE, 1, order.as_ptr(), value.as_ptr())
    });
}

/// One communication step as the importer saw it: where it started, the value of `vr` after
/// it (through fmi2GetReal) and the logEvents lines it brought.
struct Step {
    start: f64,
    value: f64,
    lines: Vec<String>,
}

/// `n` steps of `H` from `k0 H` on, reading `vr` after each.
fn steps(fmu: &Fmu, k0: usize, n: usize, vr: u32) -> Vec<Step> {
    (k0..k0 + n)
        .map(|k| {
            let start = k as f64 * H;
            fmu.ok(fmu.step(start, H));
            let lines = fmu.take_messages().into_iter();
            Step {
                start,
                value: fmu.get(&[vr])[0],
                lines: lines
                    .filter(|m| m.category == "logEvents")
                    .map(|m| m.text)
                    .collect(),
            }
        })
        .collect()
}

/// The number that follows `key` in `line`, up to the next space.
fn number_after(line: &str, key: &str) -> f64 {
    let at = line
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} not in {line:?}"))
        + key.len();
    let text = line[at..].split(' ').next().unwrap();
    text.parse()
        .unwrap_or_else(|_| panic!("{text:?} in {line:?}"))
}

/// The index of the first step whose value after it satisfies `after`.
fn first(steps: &[Step], after: impl Fn(f64) -> bool) -> usize {
    steps
        .iter()
        .position(|s| after(s.value))
        .expect("the change happens within the steps")
}

/// Every step's lines are those expected: one line saying `says` in step `at` and none in the
/// others. The line names the end and the start of that step and, after `now`, the value read
/// after it (printed to 6 decimals).
fn assert_one_line_in(steps: &[Step], at: usize, says: &str, now: &str) {
    for (k, s) in steps.iter().enumerate() {
        if k != at {
            assert!(s.lines.is_empty(), "step {k}: {:?}", s.lines);
        }
    }
    let step = &steps[at];
    let [line] = step.lines.as_slice() else {
        panic!("step {at} from t = {}: {:?}", step.start, step.lines);
    };
    assert!(line.contains(says), "{line}");
    assert!(line.starts_with("t = "), "{line}");
    let (end, start) = (number_after(line, "t = "), number_after(line, "from t = "));
    assert!(
        (end - (step.start + H)).abs() <= 1e-12,
        "end of step: {line}"
    );
    assert!((start - step.start).abs() <= 1e-12, "start of step: {line}");
    let printed = number_after(line, now);
    assert!(
        (printed - step.value).abs() <= 1e-6,
        "{} vs {line}",
        step.value
    );
}

#[test]
fn pads_touch_and_lift_off_in_the_steps_where_the_pad_force_leaves_and_reaches_zero() {
    // Released, then a firm pedal held: the caliper fills across the clearance for a few
    // milliseconds before the pads touch.
    let fmu = logging_events(0.0);
    assert_eq!(fmu.get(&[vr::BRAKE_NORMAL_FORCE]), [0.0]);
    fmu.ok(fmu.set(&[vr::PEDAL_FORCE], &[40.0]));
    let applying = steps(&fmu, 0, 60, vr::BRAKE_NORMAL_FORCE);
    let touch = first(&applying, |force| force > 0.0);
    assert!(
        touch >= 2,
        "touch in step {touch}: the clearance takes time"
    );
    assert!(applying[touch..].iter().all(|s| s.value > 0.0));
    assert_one_line_in(
        &applying,
        touch,
        "pads touch the disc",
        "pad normal force now ",
    );
    // Released: the pads lift once the caliper pressure falls below the seal's.
    fmu.ok(fmu.set(&[vr::PEDAL_FORCE], &[0.0]));
    let releasing = steps(&fmu, 60, 60, vr::BRAKE_NORMAL_FORCE);
    let lift = first(&releasing, |force| force == 0.0);
    assert!(
        lift >= 1,
        "lift in step {lift}: the line takes time to drain"
    );
    assert!(releasing[lift..].iter().all(|s| s.value == 0.0));
    assert_one_line_in(
        &releasing,
        lift,
        "pads lift off the disc",
        "pad normal force now ",
    );
}

#[test]
fn booster_run_out_lines_come_in_the_steps_where_the_pedal_crosses_the_run_out_force() {
    let fmu = logging_events(200.5);
    let p = |vr: u32| fmu.get(&[vr])[0];
    let run_out = p(vr::PEDAL_RESPONSE_FORCE)
        + p(vr::BOOSTER_MAX_ASSIST) / ((p(vr::BOOSTER_GAIN) - 1.0) * p(vr::PEDAL_RATIO));
    assert_eq!(
        run_out, 270.0,
        "docs/hydraulic-brake.md: 270 N with the defaults"
    );
    // Pressed on at 1000 N/s past run-out (the pads touch throughout: no pad lines), then
    // eased off at the same rate: the pedal force ends each step 1 N from where it began,
    // half a newton from the run-out force at the crossings.
    set_slope(&fmu, 1000.0);
    let pressing = steps(&fmu, 0, 100, vr::PEDAL_FORCE);
    let reached = first(&pressing, |pedal| pedal > run_out);
    assert_eq!(reached, 69, "from 269.5 N to 270.5 N");
    assert_one_line_in(&pressing, reached, "booster at run-out", "pedal force now ");
    set_slope(&fmu, -1000.0);
    let easing = steps(&fmu, 100, 100, vr::PEDAL_FORCE);
    let left = first(&easing, |pedal| pedal < run_out);
    assert_eq!(left, 30, "from 270.5 N to 269.5 N");
    assert_one_line_in(
        &easing,
        left,
        "booster below run-out again",
        "pedal force now ",
    );
}
