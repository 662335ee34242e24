//! `mend.Run`: the execution loop of `mend run` with the simulator or a
//! Python object as the robot, writing the same log and report.

use crate::convert::json_to_py;
use crate::errors::RobotError;
use crate::robot_link::{Commands, Link, Replies};
use crate::scenario::PyScenario;
use crate::work::interruptible;
use mend_run::{Event, EventKind, EventLog, Recorder, RunOptions, RunStatus, RunSummary, SimRobot, StdioRobot};
use mend_world::Scenario;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// A run of a scenario on a robot, set up once and started with `run()`.
#[pyclass(module = "mend", name = "Run", frozen)]
pub struct PyRun {
    scenario: Scenario,
    scenario_path: Option<PathBuf>,
    /// None: the simulator.
    robot: Option<Py<PyAny>>,
    log: Option<PathBuf>,
    report: Option<PathBuf>,
    options: RunOptions,
    seed: Option<u64>,
    on_event: Option<Py<PyAny>>,
    /// Every event of the last run.
    events: Mutex<Vec<Event>>,
}

/// How a run ended.
#[pyclass(module = "mend", name = "RunSummary", frozen, get_all)]
pub struct PyRunSummary {
    /// `"ok"` (the cycles asked for were done), `"timeout"` (the time
    /// limit), `"unrecoverable"` or `"stalled"`.
    status: &'static str,
    /// Why it was unrecoverable or stalled (None otherwise).
    reason: Option<String>,
    /// Task cycles completed.
    cycles: u64,
    /// Violations that set off a recovery.
    violations: usize,
    /// The skills the run's repairs added, by name.
    new_skills: Vec<String>,
    /// Each recovery's wall time, seconds.
    recovery_seconds: Vec<f64>,
    /// The robot's clock at the end, seconds.
    time: f64,
}

#[pymethods]
impl PyRunSummary {
    fn __repr__(&self) -> String {
        format!(
            "<mend.RunSummary {}: {} cycles, {} violations, new skills {:?}>",
            self.status, self.cycles, self.violations, self.new_skills
        )
    }
}

/// Where a run's events go: the log and the list kept for the report and
/// the summary (the run's [`Recorder`]), and the user's callback. The
/// first failure of each is raised when the run ends; the run goes on.
struct Sink<'a> {
    record: Recorder,
    on_event: Option<&'a Py<PyAny>>,
    callback_error: Option<PyErr>,
}

impl Sink<'_> {
    fn emit(&mut self, t: f64, kind: EventKind) {
        self.record.record(Event::new(t, kind));
        let (Some(callback), None, Some(e)) = (self.on_event, &self.callback_error, self.record.events.last()) else {
            return;
        };
        let value = serde_json::to_value(e).unwrap_or_default();
        let called = Python::attach(|py| callback.bind(py).call1((json_to_py(py, &value)?,)).map(drop));
        if let Err(err) = called {
            self.callback_error = Some(err);
        }
    }
}

#[pymethods]
impl PyRun {
    /// `robot`: `"sim"` (the simulator) or an object with the protocol's
    /// methods `read()`, `execute(command)`, `stop()` and optionally
    /// `feasible(question)` and `bye(status)`.
    #[new]
    #[pyo3(signature = (scenario, robot=None, log=None, report=None, until_time=None, cycles=None, seed=None, progress_timeout=None, on_event=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: PyRef<'_, PyScenario>,
        robot: Option<&Bound<'_, PyAny>>,
        log: Option<PathBuf>,
        report: Option<PathBuf>,
        until_time: Option<f64>,
        cycles: Option<u64>,
        seed: Option<u64>,
        progress_timeout: Option<f64>,
        on_event: Option<Py<PyAny>>,
    ) -> PyResult<PyRun> {
        let robot = match robot {
            None => None,
            Some(r) if r.extract::<String>().is_ok_and(|s| s == "sim") => None,
            Some(r) if r.extract::<String>().is_ok() => {
                return Err(PyValueError::new_err(format!("robot={r}: expected \"sim\" or a robot object")));
            }
            Some(r) => {
                for method in ["read", "execute", "stop"] {
                    if !r.hasattr(method)? {
                        return Err(PyValueError::new_err(format!(
                            "the robot has no method {method}(): a robot needs read(), execute(command) and stop()"
                        )));
                    }
                }
                Some(r.clone().unbind())
            }
        };
        for (name, v) in [("until_time", until_time), ("progress_timeout", progress_timeout)] {
            if v.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
                return Err(PyValueError::new_err(format!("{name} must be a positive number of seconds")));
            }
        }
        let s = &scenario.scenario;
        let log_dir = log.as_deref().map(folder).transpose()?;
        let options = RunOptions {
            until_time: until_time.unwrap_or(s.simulator.max_time),
            cycles,
            spec_out: log.as_ref().map(|l| absolute(&l.with_extension("spec.structuredslugsplus"))).transpose()?,
            log_dir,
            progress_timeout,
            ..RunOptions::default()
        };
        Ok(PyRun {
            scenario: s.clone(),
            scenario_path: scenario.path.clone(),
            robot,
            log,
            report,
            options,
            seed,
            on_event,
            events: Mutex::new(Vec::new()),
        })
    }

    /// Runs the loop until the cycles asked for, the time limit, an
    /// unrecoverable violation or a stall. Raises `mend.RobotError` when
    /// the robot failed the run (its exception as the cause), and
    /// KeyboardInterrupt on Ctrl-C; the log is complete either way.
    fn run(&self, py: Python<'_>) -> PyResult<PyRunSummary> {
        let log = self.log.as_deref().map(EventLog::create).transpose().map_err(os_error)?;
        let mut sink = Sink { record: Recorder::new(log), on_event: self.on_event.as_ref(), callback_error: None };
        self.started(&mut sink);
        let result = interruptible(py, |interrupt| self.drive(&mut sink, interrupt))?;
        let (result, raised) = result;
        let events = std::mem::take(&mut sink.record.events);
        if let Some(path) = &self.report {
            let html = mend_run::render_report(&self.scenario, &events);
            mend_run::write_atomically(path, &html).map_err(os_error)?;
        }
        let summary = self.summarize(result, raised, &events);
        *self.events.lock().unwrap_or_else(|e| e.into_inner()) = events;
        if let Some(e) = sink.record.log_error {
            return Err(os_error(e));
        }
        if let Some(e) = sink.callback_error {
            return Err(e);
        }
        summary
    }

    /// Every event of the last run, as its log line (a dict).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let events = self.events.lock().unwrap_or_else(|e| e.into_inner());
        events.iter().map(|e| json_to_py(py, &serde_json::to_value(e).unwrap_or_default())).collect()
    }
}

/// A run's result and the exception a Python robot raised, if any.
type Driven = (Result<RunSummary, mend_run::RunError>, Option<PyErr>);

impl PyRun {
    fn started(&self, sink: &mut Sink<'_>) {
        let (file, hash) = match &self.scenario_path {
            Some(p) => (
                mend_run::recorded_path(p, self.options.log_dir.as_deref()),
                std::fs::read(p).ok().map(|b| mend_run::content_hash(&b)),
            ),
            None => ("<string>".to_string(), None),
        };
        sink.emit(
            0.0,
            EventKind::RunStarted {
                scenario: self.scenario.name.clone(),
                scenario_file: self.scenario_path.as_ref().map(|_| file.clone()),
                spec: file,
                seed: self.seed.unwrap_or(self.scenario.simulator.seed),
                format: mend_run::LOG_FORMAT,
                scenario_hash: hash,
            },
        );
    }

    /// The loop on the simulator or the Python robot (then `bye` at the end).
    fn drive(&self, sink: &mut Sink<'_>, interrupt: &AtomicBool) -> Driven {
        let mut emit = |t: f64, kind: EventKind| sink.emit(t, kind);
        let Some(robot) = &self.robot else {
            let options = mend_sim::SimOptions { seed: self.seed, ..Default::default() };
            let mut sim = match SimRobot::new(&self.scenario, options) {
                Ok(sim) => sim,
                Err(e) => return (Err(mend_run::RunError::Other(format!("the simulator: {e}"))), None),
            };
            if let Some(p) = sim.base_pose() {
                use mend_run::Robot;
                emit(sim.now(), p);
            }
            return (mend_run::run(&self.scenario, &mut sim, &self.options, &mut emit), None);
        };
        let link = Python::attach(|py| Link::new(robot.clone_ref(py), interrupt));
        let mut wired = StdioRobot::new(&self.scenario, Replies::new(link.clone()), Commands(link.clone()));
        let result = mend_run::run(&self.scenario, &mut wired, &self.options, &mut emit);
        let raised = link.borrow_mut().raised.take();
        if interrupt.load(Ordering::Relaxed) || raised.is_some() {
            link.borrow().halt();
        } else {
            // A bye the robot fails is its own business: the run is over.
            let _ = wired.bye(RunStatus::of(&result));
        }
        (result, raised)
    }

    fn summarize(
        &self,
        result: Result<RunSummary, mend_run::RunError>,
        raised: Option<PyErr>,
        events: &[Event],
    ) -> PyResult<PyRunSummary> {
        let summary = match result {
            Ok(s) => s,
            Err(e) => {
                return Err(Python::attach(|py| {
                    if raised.as_ref().is_some_and(|r| r.is_instance_of::<PyKeyboardInterrupt>(py)) {
                        return raised.unwrap_or_else(|| PyKeyboardInterrupt::new_err(""));
                    }
                    let err = RobotError::new_err(format!("the run failed: {e}"));
                    err.set_cause(py, raised);
                    err
                }));
            }
        };
        let new_skills = events
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Repair { new_skills, .. } => Some(new_skills.iter().map(|s| s.name.clone())),
                _ => None,
            })
            .flatten()
            .collect();
        let reason = match &summary.status {
            RunStatus::Unrecoverable(why) | RunStatus::Stalled(why) => Some(why.clone()),
            _ => None,
        };
        Ok(PyRunSummary {
            status: summary.status.name(),
            reason,
            cycles: summary.cycles,
            violations: summary.violations,
            new_skills,
            recovery_seconds: summary.recovery_seconds,
            time: events.last().map_or(0.0, |e| e.t),
        })
    }
}

/// A log or report that cannot be written is the OS's error, as for any file.
fn os_error(e: mend_run::LogError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

fn absolute(p: &Path) -> PyResult<PathBuf> {
    Ok(std::path::absolute(p)?)
}

/// The folder of a log, absolute (the paths it records are relative to it).
fn folder(log: &Path) -> PyResult<PathBuf> {
    absolute(log.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")))
}
