//! `fmi3DoStep` with intermediate update and early return, over the version-independent
//! instance. The model reports each discrete event (a stick-slip switch) inside its step; its
//! solver always completes the step it was given, so an early return rewinds: the step runs
//! once in full with every event reported to the importer, and if the importer asked to stop at
//! one, the FMU goes back to the step's start and steps again, just far enough to take that
//! event. A model's step is deterministic, so the part before the event is the same motion up
//! to the rounding of a different step length.

use crate::instance::Instance;
use crate::log::{Category, LogFilter, Status};
use crate::model::{EventSink, Flow, Model};
use crate::state::FmuState;

/// How far from an event the shortened step may end (seconds): the step is lengthened by
/// doubling ulps until the solver takes the event, at most this much (the clock's rounding of
/// start + length can put the end an ulp before the event's time in the full step), or
/// [`EVENT_ULPS`] ulps of the event's time where those are more.
pub const EVENT_TOLERANCE: f64 = 1e-13;

/// The tolerance in ulps of the event's time: from about 450 s on, one ulp of time is more than
/// [`EVENT_TOLERANCE`], and a fixed tolerance would refuse every lengthened step.
pub const EVENT_ULPS: f64 = 16.0;

/// The tolerance for an event at `at`.
fn event_tolerance(at: f64) -> f64 {
    EVENT_TOLERANCE.max(EVENT_ULPS * f64::EPSILON * at.abs())
}

/// What the importer answered at an event (`fmi3IntermediateUpdateCallback`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    pub early_return_requested: bool,
    pub early_return_time: f64,
}

/// How a step ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub status: Status,
    /// The step stopped before its end, at the instance's time.
    pub early_return: bool,
    /// It stopped at an event (for event mode).
    pub at_event: bool,
}

/// What the steps of one instance reuse, so that a master stepping on with callbacks and early
/// return allowed allocates nothing per step once warm: the step's start (to rewind to), and
/// the lists of its events and event lines.
pub(crate) struct Scratch<P> {
    start: Option<FmuState<P>>,
    lines: Vec<(Option<&'static str>, String)>,
    events: Vec<(f64, usize)>,
}

impl<P> Default for Scratch<P> {
    fn default() -> Self {
        Scratch {
            start: None,
            lines: Vec::new(),
            events: Vec::new(),
        }
    }
}

/// The first pass: every event to the importer until one stops the step; event lines kept
/// back, so that those after the stop are never shown.
struct Reporting<'a> {
    ask: &'a mut dyn FnMut(f64) -> Answer,
    /// Whether the FMU may stop at an event (the importer allowed early return).
    can_stop: bool,
    /// Stop at every event (the importer uses event mode).
    stop_at_every_event: bool,
    start: f64,
    logging: bool,
    /// Which of the model's own categories pass (the instance's filter and XML list).
    filter: LogFilter,
    declared: &'static [(&'static str, &'static str)],
    /// The lines, each with its category (`None`: logEvents).
    lines: &'a mut Vec<(Option<&'static str>, String)>,
    /// Each event's time and the number of lines before it.
    events: &'a mut Vec<(f64, usize)>,
    /// The event the importer stopped at and the time to return at.
    stop: Option<(usize, f64)>,
}

impl EventSink for Reporting<'_> {
    fn logging(&self) -> bool {
        self.logging
    }
    fn log(&mut self, message: &str) {
        if self.logging {
            self.lines.push((None, message.to_string()));
        }
    }
    fn logging_in(&self, category: &'static str) -> bool {
        self.filter.passes_named(category, self.declared)
    }
    fn log_in(&mut self, category: &'static str, message: &str) {
        if self.logging_in(category) {
            self.lines.push((Some(category), message.to_string()));
        }
    }
    fn event(&mut self, time: f64) -> Flow {
        self.events.push((time, self.lines.len()));
        if self.stop.is_some() {
            return Flow::Stop;
        }
        let answer = (self.ask)(time);
        let requested = self.can_stop && answer.early_return_requested;
        if !(requested || (self.can_stop && self.stop_at_every_event)) {
            return Flow::Continue;
        }
        // An earlier return time is honoured (the rewind can reach it); a later one may be
        // replaced by the event's time (FMI 3.0 section 4.2: the FMU "may compute up to" it).
        let early = answer.early_return_time;
        let at = if requested && early >= self.start && early < time {
            early
        } else {
            time
        };
        self.stop = Some((self.events.len() - 1, at));
        Flow::Stop
    }
}

/// The shortened step: counts the events, shows and asks nothing (all was reported once).
#[derive(Default)]
struct Counting {
    times: Vec<f64>,
}

impl EventSink for Counting {
    fn logging(&self) -> bool {
        false
    }
    fn log(&mut self, _: &str) {}
    fn event(&mut self, time: f64) -> Flow {
        self.times.push(time);
        Flow::Continue
    }
}

/// Steps `instance` from `t` by `h`, asking the importer at each event through `ask`.
/// `can_stop`: early return allowed (it needs FMU states); `stop_at_every_event`: event mode.
pub(crate) fn step<M: Model>(
    instance: &mut Instance<M>,
    t: f64,
    h: f64,
    ask: &mut dyn FnMut(f64) -> Answer,
    scratch: &mut Scratch<M::Payload>,
    (can_stop, stop_at_every_event): (bool, bool),
) -> Outcome {
    let start_time = instance.time();
    if can_stop {
        instance.snapshot_into(&mut scratch.start);
    }
    let Scratch {
        start,
        lines,
        events,
    } = scratch;
    lines.clear();
    events.clear();
    let mut reporting = Reporting {
        ask,
        can_stop,
        stop_at_every_event,
        start: start_time,
        logging: instance.logs_events(),
        filter: instance.log_filter(),
        declared: M::description().log_categories,
        lines,
        events,
        stop: None,
    };
    let status = instance.do_step_into(t, h, &mut reporting);
    let stop = reporting.stop;
    // Events at the stop's instant are all taken (several switches can share one instant).
    let taken = match stop {
        Some((k, at)) if at == events[k].0 => {
            k + events[k..].iter().take_while(|e| e.0 == at).count()
        }
        Some((k, _)) => k,
        None => events.len(),
    };
    let shown = events.get(taken).map_or(lines.len(), |e| e.1);
    for (category, line) in &lines[..shown] {
        match category {
            Some(category) => instance.log_in(category, line),
            None => instance.log(Status::Ok, Category::Events, line),
        }
    }
    let full = Outcome {
        status,
        early_return: false,
        at_event: false,
    };
    let (Some((_, at)), Some(start), true) =
        (stop, start.as_ref(), can_stop && status <= Status::Warning)
    else {
        return full;
    };
    let end = instance.snapshot();
    match rewind(instance, start, start_time, at, &events[..taken]) {
        Ok(()) => Outcome {
            status,
            early_return: true,
            at_event: taken > 0 && at == events[taken - 1].0,
        },
        Err(reason) => {
            instance.restore(&end);
            instance.log(
                Status::Warning,
                Category::StatusWarning,
                &format!(
                    "fmi3DoStep: no early return at t = {at}: {reason}; the step was completed"
                ),
            );
            Outcome {
                status: Status::Warning,
                ..full
            }
        }
    }
}

/// From the step's start (`start`, at `now`) to `at`, through exactly the events `taken`.
fn rewind<M: Model>(
    instance: &mut Instance<M>,
    start: &crate::state::FmuState<M::Payload>,
    now: f64,
    at: f64,
    taken: &[(f64, usize)],
) -> Result<(), String> {
    let restore = |instance: &mut Instance<M>| match instance.restore(start) {
        Status::Ok => Ok(()),
        _ => Err("the step's start state cannot be restored".to_string()),
    };
    restore(instance)?;
    let at_event = taken.last().is_some_and(|e| e.0 == at);
    if at == now && !at_event {
        return Ok(());
    }
    // Before an event: exactly to `at`. At one: just far enough that the solver takes it.
    let ulp = (f64::EPSILON * at.abs()).max(1e-18);
    let tolerance = event_tolerance(at);
    let mut extra = 0.0;
    loop {
        let length = at - now + extra;
        if length <= 0.0 {
            extra = ulp;
            continue;
        }
        let mut counting = Counting::default();
        let status = instance.do_step_into(now, length, &mut counting);
        if status > Status::Warning {
            restore(instance)?;
            return Err(format!("the shortened step to t = {at} failed"));
        }
        let seen = counting.times.len();
        if seen == taken.len()
            && taken
                .iter()
                .zip(&counting.times)
                .all(|(e, t)| (e.0 - t).abs() <= tolerance)
        {
            return Ok(());
        }
        restore(instance)?;
        if !at_event || seen > taken.len() {
            return Err(format!(
                "the shortened step meets {seen} events where the full step met {}",
                taken.len()
            ));
        }
        extra = if extra == 0.0 { ulp } else { 2.0 * extra };
        if extra > tolerance {
            return Err(format!(
                "the shortened step does not reach the event within {tolerance:e} s"
            ));
        }
    }
}
