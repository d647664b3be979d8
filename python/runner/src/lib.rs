//! Runs an FMI 2.0 Co-Simulation FMU many times in one process: the library is loaded once,
//! one instance is reused between runs (`fmi2Reset`), inputs are set by value reference every
//! communication step from a [`Signal`], and each run is reduced while it steps to what a groan
//! map needs: the stick/slip switches seen at the communication points and the peak slip
//! velocity. A run can also record chosen outputs at every point ([`Record`]).
//!
//! Nothing here is specific to one model: the caller resolves names to value references.
#![forbid(unsafe_code)]

pub mod classify;
pub mod coupled;
pub mod signal;

pub use coupled::{Coupled, Coupling, Exchange, SystemCase};
pub use signal::{ANCHOR, Signal, tanh};

use fmi_import::{Instance, Library};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The type of an output variable, which decides the fmi2Get call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
}

/// An output by value reference and type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Output {
    pub vr: u32,
    pub kind: Kind,
}

/// One run: start values, inputs and the time grid `start + k * step`, k = 0..=steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Real start values (parameters, and inputs' initial values) set before initialization.
    pub start_values: Vec<(u32, f64)>,
    /// Real inputs, set at every communication point (constant ones once, before initialization).
    pub inputs: Vec<(u32, Signal)>,
    pub start_time: f64,
    pub step: f64,
    pub steps: usize,
}

/// What is observed of every run: the slip velocity (Real), the contact state (sticking:
/// Boolean, or an Integer/Real read as `!= 0`) and optionally a switch counter read at the end.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub slip_velocity: Output,
    pub sticking: Output,
    pub transitions: Option<Output>,
}

/// Outputs to record at every communication point (`brakegroan run`), in this order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    pub outputs: Vec<Output>,
}

/// What a run gives back.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    /// The contact state at the start time, after initialization.
    pub initially_sticking: bool,
    /// Each change of the contact state: the communication point that starts the step in
    /// which it happened, and the new state (true: slip -> stick).
    pub switches: Vec<(f64, bool)>,
    pub max_abs_slip_velocity: f64,
    /// The FMU's switch counter at the end, if the probe has one.
    pub transitions: Option<i64>,
    /// Communication steps completed.
    pub steps_done: usize,
    /// Seconds: instantiate or reset, initialization and stepping.
    pub wall: f64,
    /// Why the run failed (then the other fields hold what happened before).
    pub error: Option<String>,
    /// Row-major `(steps_done + 1) x outputs`, when recording.
    pub trace: Vec<f64>,
}

/// A loaded FMU and a reusable instance.
pub struct Runner {
    library: Arc<Library>,
    guid: String,
    resource_uri: String,
    instance: Option<Instance>,
    /// The instance has run since its last reset.
    used: bool,
    /// The varying inputs' values of the current run, kept to reuse their memory.
    tables: Vec<Vec<f64>>,
    /// What `tables` were sampled from: the signals and the grid (start, step, steps). A sweep
    /// that varies only parameters gives every run the same inputs, which are then sampled once.
    sampled: Option<(Vec<Signal>, (f64, f64, usize))>,
}

fn text(e: fmi_import::Error) -> String {
    e.to_string()
}

impl Runner {
    /// Loads the FMU's shared library (`binaries/<platform>/<model>.so`).
    pub fn new(library: &Path, guid: &str, resource_uri: &str) -> Result<Runner, String> {
        Ok(Runner {
            library: Library::load(library).map_err(text)?,
            guid: guid.to_owned(),
            resource_uri: resource_uri.to_owned(),
            instance: None,
            used: false,
            tables: Vec::new(),
            sampled: None,
        })
    }

    /// An instance in the instantiated state: the kept one after `fmi2Reset`, or a new one when
    /// there is none or the reset fails (an instance left in error may refuse it).
    fn fresh(&mut self) -> Result<&mut Instance, String> {
        if self.used {
            self.used = false;
            if let Some(instance) = self.instance.as_mut()
                && instance.reset().is_err()
            {
                self.instance = None;
            }
        }
        if self.instance.is_none() {
            self.instance = Some(
                Instance::new(
                    &self.library,
                    "groan-runner",
                    &self.guid,
                    &self.resource_uri,
                    false,
                )
                .map_err(text)?,
            );
        }
        self.used = true;
        Ok(self.instance.as_mut().expect("just made"))
    }

    /// Sets the start values and constant inputs, and initializes (up to exit from
    /// initialization mode). Separate so that a sweep can ask the FMU whether it accepts
    /// values before running anything.
    fn initialize(&mut self, case: &Case, extra: &[(u32, f64)]) -> Result<&mut Instance, String> {
        let instance = self.fresh()?;
        let (mut vrs, mut values): (Vec<u32>, Vec<f64>) =
            case.start_values.iter().chain(extra).copied().unzip();
        for (vr, signal) in &case.inputs {
            vrs.push(*vr);
            values.push(signal.at(0, case.start_time));
        }
        instance.set_real(&vrs, &values).map_err(text)?;
        let stop = case.start_time + case.step * case.steps as f64;
        instance
            .setup_experiment(None, case.start_time, Some(stop))
            .map_err(text)?;
        instance.enter_initialization_mode().map_err(text)?;
        instance.exit_initialization_mode().map_err(text)?;
        Ok(instance)
    }

    /// Whether the FMU accepts the case's start values: `None`, or the FMU's refusal.
    pub fn check(&mut self, case: &Case) -> Option<String> {
        self.initialize(case, &[]).err()
    }

    /// Runs one case, observing `probe` and recording `record`. Never panics on FMU errors:
    /// they end the run and are returned in [`Outcome::error`].
    pub fn run(&mut self, case: &Case, probe: &Probe, record: &Record) -> Outcome {
        timed(|out| self.step_through(case, probe, record, out))
    }

    fn step_through(
        &mut self,
        case: &Case,
        probe: &Probe,
        record: &Record,
        out: &mut Outcome,
    ) -> Result<(), String> {
        check_step(case)?;
        let mut feed = self.feed(case);
        let result = self.step_with(case, probe, record, out, &mut feed);
        self.keep(feed);
        result
    }

    /// The case's varying inputs, sampled on its grid (or the samples kept from the last run
    /// when its inputs and grid were the same). Give them back with [`Runner::keep`].
    fn feed(&mut self, case: &Case) -> Feed {
        let (vrs, varying): (Vec<u32>, Vec<&Signal>) = case
            .inputs
            .iter()
            .filter(|(_, s)| !matches!(s, Signal::Constant(_)))
            .map(|(vr, s)| (*vr, s))
            .unzip();
        let grid = (case.start_time, case.step, case.steps);
        let mut tables = std::mem::take(&mut self.tables);
        let same = self
            .sampled
            .as_ref()
            .is_some_and(|(signals, sampled_grid)| {
                *sampled_grid == grid && signals.iter().eq(varying.iter().copied())
            });
        if !same {
            tables.resize_with(varying.len(), Vec::new);
            for (table, signal) in tables.iter_mut().zip(&varying) {
                signal.sample(case.start_time, case.step, case.steps, table);
            }
            self.sampled = Some((varying.iter().map(|s| (*s).clone()).collect(), grid));
        }
        Feed {
            values: vec![0.0; vrs.len()],
            vrs,
            tables,
        }
    }

    fn keep(&mut self, feed: Feed) {
        self.tables = feed.tables;
    }

    fn step_with(
        &mut self,
        case: &Case,
        probe: &Probe,
        record: &Record,
        out: &mut Outcome,
        feed: &mut Feed,
    ) -> Result<(), String> {
        let instance = self.initialize(case, &[])?;
        let mut watch = Watch::start(probe, record, instance, out)?;
        for k in 0..case.steps {
            let t = case.start_time + k as f64 * case.step;
            feed.set(instance, k)?;
            instance
                .do_step(t, case.step, true)
                .map_err(|e| format!("at t = {t}: {e}"))?;
            watch.after_step(instance, k, t, out)?;
        }
        watch.finish(instance, out)?;
        instance.terminate().map_err(text)?;
        Ok(())
    }
}

/// The outcome of `run`, its error and its wall time.
fn timed(run: impl FnOnce(&mut Outcome) -> Result<(), String>) -> Outcome {
    let start = Instant::now();
    let mut outcome = Outcome::default();
    if let Err(e) = run(&mut outcome) {
        outcome.error = Some(e);
    }
    outcome.wall = start.elapsed().as_secs_f64();
    outcome
}

fn check_step(case: &Case) -> Result<(), String> {
    if case.step.is_finite() && case.step > 0.0 {
        Ok(())
    } else {
        Err(format!("communication step {} is not positive", case.step))
    }
}

/// The varying inputs of a run: one table of values per input, set at each communication point.
struct Feed {
    vrs: Vec<u32>,
    tables: Vec<Vec<f64>>,
    values: Vec<f64>,
}

impl Feed {
    /// Sets the inputs' values at communication point `k`.
    fn set(&mut self, instance: &mut Instance, k: usize) -> Result<(), String> {
        if self.vrs.is_empty() {
            return Ok(());
        }
        for (value, table) in self.values.iter_mut().zip(&self.tables) {
            *value = table[k];
        }
        instance.set_real(&self.vrs, &self.values).map_err(text)?;
        Ok(())
    }
}

/// Follows the observed FMU through a run: the contact state at every communication point,
/// its switches and the peak slip velocity, into the [`Outcome`].
struct Watch<'a> {
    reader: Reader<'a>,
    sticking: bool,
}

impl<'a> Watch<'a> {
    /// Reads the state after initialization.
    fn start(
        probe: &'a Probe,
        record: &'a Record,
        instance: &mut Instance,
        out: &mut Outcome,
    ) -> Result<Self, String> {
        let mut reader = Reader::new(probe, record);
        let sticking = reader.sample(instance, &mut out.trace)?;
        out.initially_sticking = sticking;
        out.max_abs_slip_velocity = reader.slip.abs();
        Ok(Watch { reader, sticking })
    }

    /// Reads the state after step `k`, which started at `t`.
    fn after_step(
        &mut self,
        instance: &mut Instance,
        k: usize,
        t: f64,
        out: &mut Outcome,
    ) -> Result<(), String> {
        let now = self.reader.sample(instance, &mut out.trace)?;
        out.steps_done = k + 1;
        out.max_abs_slip_velocity = out.max_abs_slip_velocity.max(self.reader.slip.abs());
        if now != self.sticking {
            out.switches.push((t, now));
            self.sticking = now;
        }
        Ok(())
    }

    /// Reads the switch counter at the end, if the probe has one.
    fn finish(&mut self, instance: &mut Instance, out: &mut Outcome) -> Result<(), String> {
        if let Some(counter) = self.reader.probe.transitions {
            out.transitions = Some(self.reader.integer(instance, counter)?);
        }
        Ok(())
    }
}

/// Reads the probe (and the recorded outputs) at a communication point.
struct Reader<'a> {
    probe: &'a Probe,
    record: &'a Record,
    slip: f64,
    real: [f64; 1],
    int: [i32; 1],
}

impl<'a> Reader<'a> {
    fn new(probe: &'a Probe, record: &'a Record) -> Self {
        Reader {
            probe,
            record,
            slip: 0.0,
            real: [0.0],
            int: [0],
        }
    }

    /// One output as f64 (Booleans 0/1).
    fn value(&mut self, instance: &mut Instance, output: Output) -> Result<f64, String> {
        let vr = [output.vr];
        match output.kind {
            Kind::Real => {
                instance.get_real(&vr, &mut self.real).map_err(text)?;
                Ok(self.real[0])
            }
            Kind::Integer => {
                instance.get_integer(&vr, &mut self.int).map_err(text)?;
                Ok(f64::from(self.int[0]))
            }
            Kind::Boolean => {
                instance.get_boolean(&vr, &mut self.int).map_err(text)?;
                Ok(f64::from(u8::from(self.int[0] != 0)))
            }
        }
    }

    fn integer(&mut self, instance: &mut Instance, output: Output) -> Result<i64, String> {
        Ok(self.value(instance, output)? as i64)
    }

    /// The slip velocity (kept in `self.slip`) and whether the contact sticks; appends the
    /// recorded outputs to `trace`.
    fn sample(&mut self, instance: &mut Instance, trace: &mut Vec<f64>) -> Result<bool, String> {
        self.slip = self.value(instance, self.probe.slip_velocity)?;
        let sticking = self.value(instance, self.probe.sticking)? != 0.0;
        for i in 0..self.record.outputs.len() {
            let v = self.value(instance, self.record.outputs[i])?;
            trace.push(v);
        }
        Ok(sticking)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_library_that_is_no_fmu_is_refused_by_name() {
        let e = Runner::new(Path::new("libc.so.6"), "", "")
            .err()
            .expect("refused");
        assert!(e.contains("has no fmi2Instantiate"), "{e}");
        let e = Runner::new(Path::new("/nonexistent/x.so"), "", "")
            .err()
            .expect("refused");
        assert!(e.starts_with("dlopen /nonexistent/x.so"), "{e}");
    }
}
