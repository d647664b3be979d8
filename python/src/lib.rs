//! `brakegroan._native`: the Python face of the native runner. Python hands over a whole batch
//! of runs in one call; the runs go without the GIL, and each comes back as a small dict (its
//! switches and peak slip velocity, or a recorded trace as bytes of f64).
#![forbid(unsafe_code)]

use groan_runner::classify::{Switches, Window};
use groan_runner::{Case, Coupling, Exchange, Kind, Output, Probe, Record, Signal, SystemCase};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::Path;
use std::sync::Mutex;

/// (value reference, "Real" | "Integer" | "Boolean")
type OutputSpec = (u32, String);
/// (value reference, "constant" | "tanh" | "samples", values)
type InputSpec = (u32, String, Vec<f64>);
/// (start values, inputs, start time, step, steps)
type CaseSpec = (Vec<(u32, f64)>, Vec<InputSpec>, f64, f64, usize);
/// (brake case, upstream case, (upstream output, brake input, "jacobi" | "gauss-seidel"))
type SystemCaseSpec = (CaseSpec, CaseSpec, (u32, u32, String));
/// (slip velocity, sticking, switch counter or None)
type ProbeSpec = (OutputSpec, OutputSpec, Option<OutputSpec>);

fn output((vr, kind): &OutputSpec) -> PyResult<Output> {
    let kind = match kind.as_str() {
        "Real" => Kind::Real,
        "Integer" => Kind::Integer,
        "Boolean" => Kind::Boolean,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown output type {other:?}"
            )));
        }
    };
    Ok(Output { vr: *vr, kind })
}

fn signal(kind: &str, values: &[f64]) -> PyResult<Signal> {
    match (kind, values) {
        ("constant", [v]) => Ok(Signal::Constant(*v)),
        ("tanh", [offset, amplitude, tau, t0]) => Ok(Signal::Tanh {
            offset: *offset,
            amplitude: *amplitude,
            tau: *tau,
            t0: *t0,
        }),
        ("cosine", [offset, amplitude, tau, t0]) => Ok(Signal::Cosine {
            offset: *offset,
            amplitude: *amplitude,
            tau: *tau,
            t0: *t0,
        }),
        ("samples", v) if !v.is_empty() => Ok(Signal::Samples(v.to_vec())),
        _ => Err(PyValueError::new_err(format!(
            "bad input signal {kind:?} with {} values",
            values.len()
        ))),
    }
}

fn case((start_values, inputs, start_time, step, steps): CaseSpec) -> PyResult<Case> {
    Ok(Case {
        start_values,
        inputs: inputs
            .iter()
            .map(|(vr, kind, values)| Ok((*vr, signal(kind, values)?)))
            .collect::<PyResult<_>>()?,
        start_time,
        step,
        steps,
    })
}

fn system_case(
    (brake, upstream, (output, input, exchange)): SystemCaseSpec,
) -> PyResult<SystemCase> {
    let exchange = match exchange.as_str() {
        "jacobi" => Exchange::Jacobi,
        "gauss-seidel" => Exchange::GaussSeidel,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown exchange {other:?} (jacobi, gauss-seidel)"
            )));
        }
    };
    Ok(SystemCase {
        brake: case(brake)?,
        upstream: case(upstream)?,
        coupling: Coupling {
            output,
            input,
            exchange,
        },
    })
}

fn probe_and_record(probe: &ProbeSpec, record: &[OutputSpec]) -> PyResult<(Probe, Record)> {
    Ok((
        Probe {
            slip_velocity: output(&probe.0)?,
            sticking: output(&probe.1)?,
            transitions: probe.2.as_ref().map(output).transpose()?,
        },
        Record {
            outputs: record.iter().map(output).collect::<PyResult<_>>()?,
        },
    ))
}

/// A run's outcome as the dict both engines return.
fn outcome_dict(py: Python<'_>, o: groan_runner::Outcome) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("initially_sticking", o.initially_sticking)?;
    let (times, states): (Vec<f64>, Vec<bool>) = o.switches.into_iter().unzip();
    d.set_item("switch_times", times)?;
    d.set_item("switch_to_sticking", states)?;
    d.set_item("max_abs_slip_velocity", o.max_abs_slip_velocity)?;
    d.set_item("transitions", o.transitions)?;
    d.set_item("steps_done", o.steps_done)?;
    d.set_item("wall", o.wall)?;
    d.set_item("error", o.error)?;
    let bytes: Vec<u8> = o.trace.iter().flat_map(|v| v.to_ne_bytes()).collect();
    d.set_item("trace", PyBytes::new(py, &bytes))?;
    Ok(d)
}

/// What runs a batch: one FMU or a coupled system.
trait Batch: Send {
    type Case: Sync;
    fn check(&mut self, case: &Self::Case) -> Option<String>;
    fn run(&mut self, case: &Self::Case, probe: &Probe, record: &Record) -> groan_runner::Outcome;
}

impl Batch for groan_runner::Runner {
    type Case = Case;
    fn check(&mut self, case: &Case) -> Option<String> {
        groan_runner::Runner::check(self, case)
    }
    fn run(&mut self, case: &Case, probe: &Probe, record: &Record) -> groan_runner::Outcome {
        groan_runner::Runner::run(self, case, probe, record)
    }
}

impl Batch for groan_runner::Coupled {
    type Case = SystemCase;
    fn check(&mut self, case: &SystemCase) -> Option<String> {
        groan_runner::Coupled::check(self, case)
    }
    fn run(&mut self, case: &SystemCase, probe: &Probe, record: &Record) -> groan_runner::Outcome {
        groan_runner::Coupled::run(self, case, probe, record)
    }
}

/// Each case's refusal or None, without the GIL.
fn check_all<B: Batch>(py: Python<'_>, inner: &Mutex<B>, cases: &[B::Case]) -> Vec<Option<String>> {
    py.detach(|| {
        let mut runner = inner.lock().unwrap_or_else(|e| e.into_inner());
        cases.iter().map(|c| runner.check(c)).collect()
    })
}

/// Runs the cases one after the other without the GIL; one outcome dict per case.
fn run_all<'py, B: Batch>(
    py: Python<'py>,
    inner: &Mutex<B>,
    cases: &[B::Case],
    probe: &ProbeSpec,
    record: &[OutputSpec],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let (probe, record) = probe_and_record(probe, record)?;
    let outcomes: Vec<_> = py.detach(|| {
        let mut runner = inner.lock().unwrap_or_else(|e| e.into_inner());
        cases
            .iter()
            .map(|c| runner.run(c, &probe, &record))
            .collect()
    });
    outcomes.into_iter().map(|o| outcome_dict(py, o)).collect()
}

/// One FMU binary loaded in this process, with one reusable instance.
#[pyclass]
struct Runner {
    inner: Mutex<groan_runner::Runner>,
}

#[pymethods]
impl Runner {
    /// Runner(library_path, guid, resource_uri)
    #[new]
    fn new(library: &str, guid: &str, resource_uri: &str) -> PyResult<Self> {
        let inner = groan_runner::Runner::new(Path::new(library), guid, resource_uri)
            .map_err(PyRuntimeError::new_err)?;
        Ok(Runner {
            inner: Mutex::new(inner),
        })
    }

    /// For each case, None if the FMU accepts its start values through initialization, else
    /// its refusal.
    fn check(&self, py: Python<'_>, cases: Vec<CaseSpec>) -> PyResult<Vec<Option<String>>> {
        let cases = cases.into_iter().map(case).collect::<PyResult<Vec<_>>>()?;
        Ok(check_all(py, &self.inner, &cases))
    }

    /// Runs the cases one after the other; `probe` = (slip velocity, sticking, switch counter
    /// or None), `record` = outputs to record at every communication point. Returns one dict
    /// per case.
    #[pyo3(signature = (cases, probe, record=Vec::new()))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        cases: Vec<CaseSpec>,
        probe: ProbeSpec,
        record: Vec<OutputSpec>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let cases = cases.into_iter().map(case).collect::<PyResult<Vec<_>>>()?;
        run_all(py, &self.inner, &cases, &probe, &record)
    }
}

/// Two FMU binaries coupled as one system (the brake fed the upstream FMU's output), each
/// loaded once in this process with one reusable instance.
#[pyclass]
struct SystemRunner {
    inner: Mutex<groan_runner::Coupled>,
}

#[pymethods]
impl SystemRunner {
    /// SystemRunner((brake library, guid, resource_uri, name), (upstream library, guid,
    /// resource_uri, name))
    #[new]
    fn new(
        brake: (String, String, String, String),
        upstream: (String, String, String, String),
    ) -> PyResult<Self> {
        let load = |(library, guid, uri, name): &(String, String, String, String)| {
            groan_runner::Runner::new(Path::new(library), guid, uri)
                .map_err(|e| PyRuntimeError::new_err(format!("{name}: {e}")))
        };
        Ok(SystemRunner {
            inner: Mutex::new(groan_runner::Coupled {
                brake: load(&brake)?,
                upstream: load(&upstream)?,
                brake_name: brake.3,
                upstream_name: upstream.3,
            }),
        })
    }

    /// For each case, None if both FMUs accept their start values through initialization,
    /// else the refusal, prefixed with the component's name.
    fn check(&self, py: Python<'_>, cases: Vec<SystemCaseSpec>) -> PyResult<Vec<Option<String>>> {
        let cases = cases
            .into_iter()
            .map(system_case)
            .collect::<PyResult<Vec<_>>>()?;
        Ok(check_all(py, &self.inner, &cases))
    }

    /// Runs the cases one after the other, observing (and recording) the brake; one dict per
    /// case, as Runner.run.
    #[pyo3(signature = (cases, probe, record=Vec::new()))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        cases: Vec<SystemCaseSpec>,
        probe: ProbeSpec,
        record: Vec<OutputSpec>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let cases = cases
            .into_iter()
            .map(system_case)
            .collect::<PyResult<Vec<_>>>()?;
        run_all(py, &self.inner, &cases, &probe, &record)
    }
}

/// classify(initially_sticking, switch_times, switch_to_sticking, start_time, stop_time,
/// steady_from): a run's class and metrics (docs/sweeps.md) as a dict; NaN or None where a
/// metric does not apply.
#[pyfunction]
fn classify<'py>(
    py: Python<'py>,
    initially_sticking: bool,
    switch_times: Vec<f64>,
    switch_to_sticking: Vec<bool>,
    start_time: f64,
    stop_time: f64,
    steady_from: f64,
) -> PyResult<Bound<'py, PyDict>> {
    if switch_times.len() != switch_to_sticking.len() {
        return Err(PyValueError::new_err(format!(
            "{} switch times but {} switch states",
            switch_times.len(),
            switch_to_sticking.len()
        )));
    }
    let m = groan_runner::classify::classify(
        Switches {
            initially_sticking,
            times: &switch_times,
            to_sticking: &switch_to_sticking,
        },
        Window {
            start_time,
            stop_time,
            steady_from,
        },
    );
    let d = PyDict::new(py);
    d.set_item("class", m.class.name())?;
    d.set_item(
        "ends",
        m.ends_sticking.map(|s| if s { "lock" } else { "sliding" }),
    )?;
    d.set_item("first_slip_time", m.first_slip_time)?;
    d.set_item("stops_per_period", m.stops_per_period)?;
    d.set_item("period", m.period)?;
    d.set_item("stick_slip_frequency", m.stick_slip_frequency)?;
    d.set_item("impulse_rate", m.impulse_rate)?;
    d.set_item("transient_length", m.transient_length)?;
    d.set_item("steady_start", m.steady_start)?;
    Ok(d)
}

/// write_system(hydraulics, brake_groan, out, force_output, pedal_input, vehicle): writes the
/// SSP archive `out` around the hydraulic FMU (the `brake-system` crate, the writer packaging
/// uses for BrakeSystem.ssp); a refusal raises ValueError with its reason, `out` untouched.
#[pyfunction]
#[pyo3(signature = (hydraulics, brake_groan, out, force_output, pedal_input, vehicle))]
fn write_system(
    py: Python<'_>,
    hydraulics: std::path::PathBuf,
    brake_groan: std::path::PathBuf,
    out: std::path::PathBuf,
    force_output: String,
    pedal_input: Option<String>,
    vehicle: String,
) -> PyResult<()> {
    let options = brake_system::Options {
        force_output,
        pedal_input,
        vehicle,
    };
    py.detach(|| brake_system::write(&hydraulics, &brake_groan, &out, &options))
        .map_err(PyValueError::new_err)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Runner>()?;
    m.add_class::<SystemRunner>()?;
    m.add_function(wrap_pyfunction!(classify, m)?)?;
    m.add_function(wrap_pyfunction!(write_system, m)?)
}
