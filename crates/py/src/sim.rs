//! `mend.SimRobot`: mend's simulator as a ready robot object with the
//! protocol's methods, for trying a robot program's side against the world
//! `mend run` simulates (and for tests: a run through it tells the story a
//! `"sim"` run tells).

use crate::convert::py_to_json;
use crate::scenario::PyScenario;
use mend_run::{EventKind, ReadingError, Robot, SimRobot, SkillStatus};
use mend_sim::{Action, SimOptions};
use mend_world::State;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use std::sync::Mutex;

/// mend's simulator as a robot object with the protocol's methods: give
/// it to `mend.Run` as the robot, or drive it from a robot program.
#[pyclass(module = "mend", name = "SimRobot", frozen)]
pub struct PySimRobot {
    robot: Mutex<SimRobot>,
    /// Every input proposition of the scenario: a question's states name
    /// only the true ones.
    props: Vec<String>,
}

impl PySimRobot {
    fn with<T>(&self, f: impl FnOnce(&mut SimRobot) -> T) -> T {
        f(&mut self.robot.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

fn field<'a>(command: &'a Value, key: &str) -> PyResult<&'a str> {
    command
        .get(key)
        .and_then(Value::as_str)
        .ok_or_else(|| PyValueError::new_err(format!("the command has no string field {key:?}")))
}

/// The leg an `execute` command asks for (its `primitive`, `regions`,
/// `object` and `from` or `on`).
fn action_of(command: &Value) -> PyResult<Action> {
    let primitive = field(command, "primitive")?;
    let regions: Option<Vec<String>> = command
        .get("regions")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).map(String::from).collect());
    let table = if primitive == "pick" { "from" } else { "on" };
    let text = |key: &str| command.get(key).and_then(Value::as_str);
    Action::from_parts(primitive, regions.as_deref(), text("object"), text(table)).ok_or_else(|| {
        PyValueError::new_err(format!(
            "the command does not spell a {primitive:?} action: move_base needs \"regions\", pick \"object\" and \"from\", place \"object\" and \"on\""
        ))
    })
}

#[pymethods]
impl PySimRobot {
    /// A new simulated world for `scenario` (`seed`: the scenario's by default).
    #[new]
    #[pyo3(signature = (scenario, seed=None))]
    fn new(scenario: PyRef<'_, PyScenario>, seed: Option<u64>) -> PyResult<PySimRobot> {
        let s = &scenario.scenario;
        let robot = SimRobot::new(s, SimOptions { seed, ..Default::default() })
            .map_err(|e| PyValueError::new_err(format!("the simulator: {e}")))?;
        Ok(PySimRobot { robot: Mutex::new(robot), props: s.propositions().into_iter().map(|p| p.name).collect() })
    }

    /// One simulator step, then the reading: `time`, the true `inputs`
    /// (left out on a sensor dropout), the `skill` and the disturbances
    /// that fired as `events`.
    fn read<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (now, inputs, status, events) = self.with(|r| {
            let events = r.advance();
            (r.now(), r.inputs(), r.finished(), events)
        });
        let d = PyDict::new(py);
        d.set_item("time", now)?;
        match inputs {
            Ok(state) => d.set_item("inputs", state.true_inputs.into_iter().collect::<Vec<_>>())?,
            Err(ReadingError::Missing(_) | ReadingError::Ungroundable(_)) => {}
            Err(e @ ReadingError::Lost(_)) => return Err(PyRuntimeError::new_err(e.to_string())),
        }
        let skill = PyDict::new(py);
        let (name, state, reason) = match status {
            SkillStatus::Idle => (None, "idle", None),
            SkillStatus::Running(n) => (Some(n), "running", None),
            SkillStatus::Finished(n) => (Some(n), "finished", None),
            SkillStatus::Failed { skill, reason } => (Some(skill), "failed", Some(reason)),
        };
        skill.set_item("name", name)?;
        skill.set_item("status", state)?;
        if let Some(r) = reason {
            skill.set_item("reason", r)?;
        }
        d.set_item("skill", skill)?;
        let said: Vec<String> = events
            .into_iter()
            .filter_map(|e| match e {
                EventKind::Disturbance { name, effects } => Some(format!("{name}: {}", effects.join(", "))),
                _ => None,
            })
            .collect();
        d.set_item("events", said)?;
        Ok(d)
    }

    /// Starts the leg the `execute` command names.
    fn execute(&self, command: &Bound<'_, PyAny>) -> PyResult<()> {
        let command = py_to_json(command, "the command")?;
        let action = action_of(&command)?;
        let skill = field(&command, "skill")?.to_string();
        self.with(|r| r.start_action(&skill, action)).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Stops the running skill where it is.
    fn stop(&self) {
        self.with(|r| r.stop());
    }

    /// The motion planner's answer to a `feasible` question (None: it has
    /// nothing to say, as for arm moves).
    fn feasible(&self, question: &Bound<'_, PyAny>) -> PyResult<Option<bool>> {
        let q = py_to_json(question, "the question")?;
        let state = |key: &str| -> PyResult<State> {
            let listed: Vec<&str> = q
                .get(key)
                .and_then(Value::as_array)
                .ok_or_else(|| PyValueError::new_err(format!("the question has no list {key:?}")))?
                .iter()
                .filter_map(Value::as_str)
                .collect();
            Ok(State(self.props.iter().map(|p| (p.clone(), listed.contains(&p.as_str()))).collect()))
        };
        let (pre, post) = (state("pre")?, state("post")?);
        Ok(self.with(|r| r.transition_feasible(&pre, &post)))
    }

    /// The simulated poses now, as a reading's `poses`.
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.with(|r| serde_json::to_value(r.simulator().poses()).unwrap_or_default());
        crate::convert::json_to_py(py, &poses)
    }

    /// Seconds of simulated time.
    #[getter]
    fn time(&self) -> f64 {
        self.with(|r| r.now())
    }
}
