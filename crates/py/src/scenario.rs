//! `mend.Scenario`: a robot task as the robotics user writes it (TOML, or
//! env_repair's files.json), compiled to a spec and grounding poses.

use crate::convert::py_to_json;
use crate::errors;
use crate::spec::PySpec;
use mend_world::{Placement, Poses, Scenario, State};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeSet;
use std::path::PathBuf;

/// A scenario: regions, objects, user inputs, skills and the task.
#[pyclass(module = "mend", name = "Scenario", frozen)]
pub struct PyScenario {
    pub scenario: Scenario,
    /// The file it was loaded from (a run's log records it).
    pub path: Option<PathBuf>,
}

fn props(s: &State) -> BTreeSet<String> {
    s.0.iter().filter(|(_, v)| **v).map(|(k, _)| k.clone()).collect()
}

#[pymethods]
impl PyScenario {
    /// Loads a `*.toml` scenario or an env_repair `files.json` (its
    /// relative paths resolved under `base_dir`, default: its folder).
    #[staticmethod]
    #[pyo3(signature = (path, base_dir=None))]
    fn load(py: Python<'_>, path: PathBuf, base_dir: Option<PathBuf>) -> PyResult<PyScenario> {
        let scenario = mend_world::load(&path, base_dir.as_deref()).map_err(|e| match e.kind {
            // A file that cannot be read is the OS's error, as for any file.
            mend_world::ErrorKind::Io if !path.exists() => PyFileNotFoundError::new_err(e.to_string()),
            mend_world::ErrorKind::Io => PyOSError::new_err(e.to_string()),
            _ => errors::scenario_error(py, &e),
        })?;
        Ok(PyScenario { scenario, path: Some(path) })
    }

    /// Parses scenario TOML text; `file` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, file="<string>"))]
    fn parse(py: Python<'_>, text: &str, file: &str) -> PyResult<PyScenario> {
        let scenario = mend_world::parse_scenario(file, text).map_err(|e| errors::scenario_error(py, &e))?;
        Ok(PyScenario { scenario, path: None })
    }

    /// The scenario's name (an env_repair folder's name when imported).
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// Each region's box, name -> (lower corner, upper corner), in
    /// declaration order; the end effector, which has no box, is left out.
    #[getter]
    fn regions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for r in &self.scenario.regions {
            if let Some(b) = r.aabb() {
                let lower: Vec<f64> = b.bounds.iter().map(|x| x.0).collect();
                let upper: Vec<f64> = b.bounds.iter().map(|x| x.1).collect();
                d.set_item(&r.name, (lower, upper))?;
            }
        }
        Ok(d)
    }

    /// Each region's type, name -> `"mobile"` (floor) or `"manipulation"`
    /// (tables, the end effector).
    #[getter]
    fn region_types<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for r in &self.scenario.regions {
            d.set_item(&r.name, r.kind.name())?;
        }
        Ok(d)
    }

    /// The objects: name, category (`"controllable"` or
    /// `"uncontrollable"`), type, locations and initial placement (a
    /// location's name or a pose).
    #[getter]
    fn objects<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.scenario
            .objects
            .iter()
            .map(|o| {
                let d = PyDict::new(py);
                d.set_item("name", &o.name)?;
                d.set_item("category", o.category.name())?;
                d.set_item("type", o.kind.name())?;
                d.set_item("locations", &o.locations)?;
                match &o.initial {
                    Some(Placement::Location(l)) => d.set_item("initial", l)?,
                    Some(Placement::Pose(p)) => d.set_item("initial", p)?,
                    None => d.set_item("initial", py.None())?,
                }
                Ok(d)
            })
            .collect()
    }

    /// The user inputs, name -> initial value.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for u in &self.scenario.user_inputs {
            d.set_item(&u.name, u.initial)?;
        }
        Ok(d)
    }

    /// The skills.
    #[getter]
    fn skills(&self) -> Vec<PySkill> {
        self.scenario.skills.iter().map(PySkill::of).collect()
    }

    /// The structuredslugsplus spec of the task.
    fn compile(&self, py: Python<'_>) -> PyResult<PySpec> {
        let compiled = mend_world::compile(&self.scenario).map_err(|e| errors::scenario_error(py, &e))?;
        Ok(PySpec { spec: compiled.spec })
    }

    /// The spec's text exactly as `mend compile` writes it (with the
    /// generator's comments and parentheses, which `Spec.to_string` does
    /// not keep).
    fn compiled_text(&self, py: Python<'_>) -> PyResult<String> {
        let compiled = mend_world::compile(&self.scenario).map_err(|e| errors::scenario_error(py, &e))?;
        Ok(compiled.text)
    }

    /// The true input propositions at `poses` (the protocol's `poses`:
    /// `{"objects": {name: [x, y, ...]}, "ee": [...], "user_inputs": {name: bool}}`).
    fn ground(&self, poses: &Bound<'_, PyAny>) -> PyResult<BTreeSet<String>> {
        let value = py_to_json(poses, "poses")?;
        let poses: Poses = serde_json::from_value(value).map_err(|e| PyValueError::new_err(format!("poses: {e}")))?;
        let state =
            mend_world::inverse_ground(&self.scenario, &poses).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(state.true_inputs)
    }

    fn __repr__(&self) -> String {
        let s = &self.scenario;
        format!(
            "<mend.Scenario {:?}: {} regions, {} objects, {} skills>",
            s.name,
            s.regions.len(),
            s.objects.len(),
            s.skills.len()
        )
    }
}

/// A skill: the symbolic states it goes through and the primitive that runs it.
#[pyclass(module = "mend", name = "Skill", frozen, get_all)]
pub struct PySkill {
    /// The name, also its output proposition.
    name: String,
    /// `"mobile"` or `"manipulation"`.
    skill_type: &'static str,
    /// `"move_base"`, `"pick"` or `"place"`.
    primitive: &'static str,
    /// The states it may start in, each the set of its true propositions.
    initial: Vec<BTreeSet<String>>,
    /// Its steps: (state, the states it may go to).
    steps: Vec<(BTreeSet<String>, Vec<BTreeSet<String>>)>,
    /// The states it ends in.
    finals: Vec<BTreeSet<String>>,
}

impl PySkill {
    fn of(s: &mend_world::Skill) -> PySkill {
        PySkill {
            name: s.name.clone(),
            skill_type: s.kind.name(),
            primitive: s.primitive.name(),
            initial: s.initial.iter().map(props).collect(),
            steps: s.steps.iter().map(|st| (props(&st.pre), st.posts.iter().map(props).collect())).collect(),
            finals: s.finals.iter().map(props).collect(),
        }
    }
}

#[pymethods]
impl PySkill {
    fn __repr__(&self) -> String {
        format!("<mend.Skill {} ({} {})>", self.name, self.skill_type, self.primitive)
    }
}
