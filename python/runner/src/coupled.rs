//! Two FMUs run as one system: an upstream FMU (a brake's hydraulics) whose Real output is fed
//! to a Real input of the observed FMU (BrakeGroan's pad force) at every communication point,
//! both on the same grid. The exchange is the master's: [`Exchange::Jacobi`] steps both over
//! `[t, t + h]` from the values at `t` and then passes the output on, as OSP libcosim's
//! fixed-step algorithm does (the force reaches the brake one step late);
//! [`Exchange::GaussSeidel`] steps the upstream FMU first and gives the brake its output at
//! `t + h` for the same step.

use crate::{Case, Feed, Outcome, Probe, Record, Runner, Watch, check_step, text, timed};
use fmi_import::Instance;

/// The order in which the two FMUs step and exchange the coupled value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exchange {
    /// Both step from the values at `t`; the output at `t + h` is set for the next step.
    Jacobi,
    /// The upstream FMU steps first; its output at `t + h` is set on the brake, which then
    /// steps the same interval.
    GaussSeidel,
}

/// The coupled value: the upstream FMU's Real output `output` into the brake's Real input
/// `input`, exchanged in the order `exchange`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Coupling {
    pub output: u32,
    pub input: u32,
    pub exchange: Exchange,
}

/// One run of a system: each FMU's case (the same grid) and the coupled value.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemCase {
    pub brake: Case,
    pub upstream: Case,
    pub coupling: Coupling,
}

/// The brake FMU and the upstream FMU, each loaded once with a reusable instance, and their
/// names (the system's component names) for the messages of a failed run.
pub struct Coupled {
    pub brake: Runner,
    pub upstream: Runner,
    pub brake_name: String,
    pub upstream_name: String,
}

impl Coupled {
    /// Whether both FMUs accept their start values: the upstream FMU is initialized first,
    /// and the brake with the upstream's initial output as its coupled input.
    pub fn check(&mut self, case: &SystemCase) -> Option<String> {
        self.initialize(case).err()
    }

    fn initialize(
        &mut self,
        case: &SystemCase,
    ) -> Result<(&mut Instance, &mut Instance, f64), String> {
        let (brake, upstream, coupling) = (&case.brake, &case.upstream, &case.coupling);
        let up = self
            .upstream
            .initialize(upstream, &[])
            .map_err(|e| format!("{}: {e}", self.upstream_name))?;
        let mut value = [0.0];
        up.get_real(&[coupling.output], &mut value)
            .map_err(|e| format!("{}: {e}", self.upstream_name))?;
        let down = self
            .brake
            .initialize(brake, &[(coupling.input, value[0])])
            .map_err(|e| format!("{}: {e}", self.brake_name))?;
        Ok((down, up, value[0]))
    }

    /// Runs the system over the brake case's grid (the upstream case must have the same),
    /// observing the brake. Never panics on FMU errors: they end the run and are returned in
    /// [`Outcome::error`], prefixed with the component's name.
    pub fn run(&mut self, case: &SystemCase, probe: &Probe, record: &Record) -> Outcome {
        timed(|out| self.step_through(case, probe, record, out))
    }

    fn step_through(
        &mut self,
        case: &SystemCase,
        probe: &Probe,
        record: &Record,
        out: &mut Outcome,
    ) -> Result<(), String> {
        let (brake, upstream) = (&case.brake, &case.upstream);
        check_step(brake)?;
        let grid = |c: &Case| (c.start_time, c.step, c.steps);
        if grid(brake) != grid(upstream) {
            return Err(format!(
                "the two FMUs' grids differ: {:?} and {:?}",
                grid(brake),
                grid(upstream)
            ));
        }
        let mut down_feed = self.brake.feed(brake);
        let mut up_feed = self.upstream.feed(upstream);
        let result = self.step_with(case, probe, record, out, [&mut down_feed, &mut up_feed]);
        self.brake.keep(down_feed);
        self.upstream.keep(up_feed);
        result
    }

    fn step_with(
        &mut self,
        case: &SystemCase,
        probe: &Probe,
        record: &Record,
        out: &mut Outcome,
        [down_feed, up_feed]: [&mut Feed; 2],
    ) -> Result<(), String> {
        let (brake, coupling) = (&case.brake, &case.coupling);
        let (down_name, up_name) = (self.brake_name.clone(), self.upstream_name.clone());
        // (the message is made only when a call fails)
        let at = |name: &str, t: f64, e: fmi_import::Error| format!("{name}: at t = {t}: {e}");
        let (down, up, initial) = self.initialize(case)?;
        let mut watch = Watch::start(probe, record, down, out)?;
        let (output, input) = ([coupling.output], [coupling.input]);
        // The coupled value to set on the brake: in the Jacobi exchange, the upstream output
        // at the step's start.
        let mut held = [initial];
        for k in 0..brake.steps {
            let t = brake.start_time + k as f64 * brake.step;
            up_feed.set(up, k).map_err(|e| format!("{up_name}: {e}"))?;
            down_feed
                .set(down, k)
                .map_err(|e| format!("{down_name}: {e}"))?;
            match coupling.exchange {
                Exchange::Jacobi => {
                    down.set_real(&input, &held)
                        .map_err(|e| at(&down_name, t, e))?;
                    up.do_step(t, brake.step, true)
                        .map_err(|e| at(&up_name, t, e))?;
                    down.do_step(t, brake.step, true)
                        .map_err(|e| at(&down_name, t, e))?;
                    up.get_real(&output, &mut held)
                        .map_err(|e| at(&up_name, t, e))?;
                }
                Exchange::GaussSeidel => {
                    up.do_step(t, brake.step, true)
                        .map_err(|e| at(&up_name, t, e))?;
                    up.get_real(&output, &mut held)
                        .map_err(|e| at(&up_name, t, e))?;
                    down.set_real(&input, &held)
                        .map_err(|e| at(&down_name, t, e))?;
                    down.do_step(t, brake.step, true)
                        .map_err(|e| at(&down_name, t, e))?;
                }
            }
            watch.after_step(down, k, t, out)?;
        }
        watch.finish(down, out)?;
        up.terminate().map_err(|e| format!("{up_name}: {e}"))?;
        down.terminate().map_err(text)?;
        Ok(())
    }
}
