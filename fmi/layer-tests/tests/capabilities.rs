//! The optional capabilities of the modelDescription, refused by the layer for a model that
//! declares none of them, through both C ABIs. The standards' rules:
//! - FMI 2.0, section 2.1.8: the FMU-state functions "can only be called if the capability flag
//!   canGetAndSetFMUstate = true", and serialization "only if canSerializeFMUstate = true";
//!   FMI 3.0, section 2.2.6.4 says the same of canGetAndSetFMUState and canSerializeFMUState.
//! - FMI 2.0, section 4.2.1: `fmi2SetRealInputDerivatives` needs canInterpolateInputs, and
//!   `fmi2GetRealOutputDerivatives` an order up to maxOutputDerivativeOrder.
//! - FMI 2.0, section 4.3.1: a communication step that differs from the last one needs
//!   canHandleVariableCommunicationStepSize (this model declares it: the steps below vary).
//!
//! A refusal is an error status with a message under logStatusError naming the function and the
//! flag, and it changes nothing: the instance steps on as before.

use fmi_layer_tests::Accumulator;
use fmi_layer_tests::model_description::{self as md, vr};
use fmi_test_support::fmi2::{self, ERROR, Fmi2Exports, Fmu, OK};
use fmi_test_support::fmi3::{self, Fmu3};
use std::ffi::c_char;
use std::ptr::null_mut;

fmi_test_support::fmi2_exports!(Exports: fmi_layer_tests::fmi2,
    guid = md::GUID, inputs = &md::group::INPUTS);

/// The output after the steps below, from the model's equation `y' = gain u` with the start
/// gain 1: the refusals in between must not have changed it.
fn expected_y(u: f64, steps: &[f64]) -> f64 {
    steps.iter().map(|h| u * h).sum()
}

#[test]
fn fmi2_refuses_the_fmu_state_functions_of_a_model_without_them_and_steps_on() {
    let fmu = Fmu::<Exports>::running([2.0]);
    let f = Exports::FUNCTIONS;
    fmu.ok(fmu.step(0.0, 0.1));
    unsafe {
        let mut state = null_mut();
        let status = (f.get_fmu_state)(fmu.c, &mut state);
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2GetFMUstate",
            &["canGetAndSetFMUstate is false"],
        );
        assert!(state.is_null(), "no state may be handed out");
        let status = (f.set_fmu_state)(fmu.c, null_mut());
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2SetFMUstate",
            &["canGetAndSetFMUstate is false"],
        );
        let status = (f.free_fmu_state)(fmu.c, &mut state);
        fmi2::assert_refused(&fmu, status, "fmi2FreeFMUstate", &["canGetAndSetFMUstate"]);
        // A serialized state is a state: without states the first flag is the one missing.
        let mut size = 7usize;
        let status = (f.serialized_fmu_state_size)(fmu.c, null_mut(), &mut size);
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2SerializedFMUstateSize",
            &["canGetAndSetFMUstate"],
        );
        assert_eq!(size, 7, "a refused call writes nothing");
        let mut bytes = [0u8; 4];
        let status =
            (f.serialize_fmu_state)(fmu.c, null_mut(), bytes.as_mut_ptr() as *mut c_char, 4);
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2SerializeFMUstate",
            &["canGetAndSetFMUstate"],
        );
        let status = (f.de_serialize_fmu_state)(
            fmu.c,
            bytes.as_ptr() as *const c_char,
            bytes.len(),
            &mut state,
        );
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2DeSerializeFMUstate",
            &["canGetAndSetFMUstate"],
        );
        assert!(state.is_null());
    }
    fmu.ok(fmu.step(0.1, 0.25));
    assert_eq!(fmu.get(&[vr::Y]), [expected_y(2.0, &[0.1, 0.25])]);
}

#[test]
fn fmi2_refuses_input_and_output_derivatives_the_model_does_not_declare() {
    let fmu = Fmu::<Exports>::running([2.0]);
    let f = Exports::FUNCTIONS;
    unsafe {
        let order = 1;
        let slope = 5.0;
        let status = (f.set_real_input_derivatives)(fmu.c, &vr::U, 1, &order, &slope);
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2SetRealInputDerivatives",
            &["canInterpolateInputs is false"],
        );
        let mut value = f64::NAN;
        let status = (f.get_real_output_derivatives)(fmu.c, &vr::Y, 1, &order, &mut value);
        fmi2::assert_refused(
            &fmu,
            status,
            "fmi2GetRealOutputDerivatives",
            &["maxOutputDerivativeOrder is 0"],
        );
        assert!(value.is_nan(), "a refused call writes nothing");
    }
    // The refused slope did not reach the input: the step integrates u = 2 held.
    fmu.ok(fmu.step(0.0, 0.5));
    assert_eq!(fmu.get(&[vr::Y]), [expected_y(2.0, &[0.5])]);
}

#[test]
fn fmi3_refuses_the_fmu_state_functions_of_a_model_without_them_and_steps_on() {
    use fmi_layer::fmi3 as f3;
    let fmu = Fmu3::<Accumulator>::running(&[3.0], false, None);
    assert_eq!(fmu.step(0.0, 0.2).status, OK);
    unsafe {
        let mut state = null_mut();
        let status = f3::fmi3GetFMUState::<Accumulator>(fmu.c, &mut state);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3GetFMUState",
            &["canGetAndSetFMUState is false"],
        );
        assert!(state.is_null());
        let status = f3::fmi3SetFMUState::<Accumulator>(fmu.c, null_mut());
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3SetFMUState",
            &["canGetAndSetFMUState is false"],
        );
        let status = f3::fmi3FreeFMUState::<Accumulator>(fmu.c, &mut state);
        fmi3::assert_refused(&fmu, status, "fmi3FreeFMUState", &["canGetAndSetFMUState"]);
        let mut size = 7usize;
        let status = f3::fmi3SerializedFMUStateSize::<Accumulator>(fmu.c, null_mut(), &mut size);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3SerializedFMUStateSize",
            &["canGetAndSetFMUState"],
        );
        assert_eq!(size, 7);
        let mut bytes = [0u8; 4];
        let status =
            f3::fmi3SerializeFMUState::<Accumulator>(fmu.c, null_mut(), bytes.as_mut_ptr(), 4);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3SerializeFMUState",
            &["canGetAndSetFMUState"],
        );
        let status = f3::fmi3DeserializeFMUState::<Accumulator>(
            fmu.c,
            bytes.as_ptr(),
            bytes.len(),
            &mut state,
        );
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3DeserializeFMUState",
            &["canGetAndSetFMUState"],
        );
        assert!(state.is_null());
    }
    assert_eq!(fmu.step(0.2, 0.3).status, OK);
    assert_eq!(fmu.get(&[vr::Y]), [expected_y(3.0, &[0.2, 0.3])]);
}

#[test]
fn a_refused_call_status_is_an_error_not_fatal() {
    // FMI 2.0 section 2.1.3: fmi2Error leaves the instance usable for a new run after
    // fmi2Reset; a capability refusal must not be fmi2Fatal, after which only a free is allowed.
    let fmu = Fmu::<Exports>::running([1.0]);
    let mut state = null_mut();
    let status = unsafe { (Exports::FUNCTIONS.get_fmu_state)(fmu.c, &mut state) };
    assert_eq!(status, ERROR);
    fmu.ok(unsafe { (Exports::FUNCTIONS.reset)(fmu.c) });
}

#[test]
fn fmi3_states_without_serialization_get_and_set_but_refuse_to_serialize() {
    use fmi_layer::fmi3 as f3;
    use fmi_layer_tests::StatesOnly;
    type M = Accumulator<StatesOnly>;
    let fmu = Fmu3::<M>::running(&[3.0], false, None);
    assert_eq!(fmu.step(0.0, 0.2).status, OK);
    unsafe {
        let mut state = null_mut();
        fmu.ok(f3::fmi3GetFMUState::<M>(fmu.c, &mut state));
        assert!(!state.is_null());
        let mut size = 7usize;
        let status = f3::fmi3SerializedFMUStateSize::<M>(fmu.c, state, &mut size);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3SerializedFMUStateSize",
            &["canSerializeFMUState is false"],
        );
        assert_eq!(size, 7);
        let mut bytes = [0u8; 4];
        let status = f3::fmi3SerializeFMUState::<M>(fmu.c, state, bytes.as_mut_ptr(), 4);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3SerializeFMUState",
            &["canSerializeFMUState is false"],
        );
        let mut other = null_mut();
        let status = f3::fmi3DeserializeFMUState::<M>(fmu.c, bytes.as_ptr(), 4, &mut other);
        fmi3::assert_refused(
            &fmu,
            status,
            "fmi3DeserializeFMUState",
            &["canSerializeFMUState is false"],
        );
        // The state itself works: a step taken and undone leaves y as it was at 0.2 s.
        assert_eq!(fmu.step(0.2, 0.3).status, OK);
        fmu.ok(f3::fmi3SetFMUState::<M>(fmu.c, state));
        assert_eq!(fmu.get(&[vr::Y]), [expected_y(3.0, &[0.2])]);
        fmu.ok(f3::fmi3FreeFMUState::<M>(fmu.c, &mut state));
        assert!(state.is_null());
    }
}
