//! The recovery stages as Python calls: `Monitor`, `relax`, `repair` and
//! `recover`, on the same library calls `mend monitor`, `mend relax`,
//! `mend repair` and `mend recover` make.

use crate::convert::{json_to_py, true_names};
use crate::errors::{self, Unrecoverable};
use crate::scenario::PyScenario;
use crate::spec::{Mode, PySpec, PyStrategy};
use crate::work::interruptible;
use mend_logic::Spec;
use mend_recover::repair::{
    repair, AllowedMoves, Feasibility, NewSkill, NoProgress, RepairOptions, RepairOutcome, Step,
};
use mend_recover::{
    relax as relax_spec, Assumption, AssumptionId, Controllable, Kind, Monitor, RecoveryConfig, RecoveryOutcome,
    RelaxOptions, Triplet,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// An observed step from Python: `(x, y, x_next)` or `{"x": .., "y": .., "x_next": ..}`,
/// each part a set/list of the true propositions or a dict name -> bool.
pub fn triplet_of(spec: &Spec, step: &Bound<'_, PyAny>) -> PyResult<Triplet> {
    let parts: Vec<Bound<'_, PyAny>> = if let Ok(d) = step.cast::<PyDict>() {
        for k in d.keys() {
            let key: String = k.extract().unwrap_or_default();
            if !["x", "y", "x_next"].contains(&key.as_str()) {
                return Err(PyValueError::new_err(format!(
                    "the step: unexpected key {k}: expected \"x\", \"y\" and \"x_next\""
                )));
            }
        }
        ["x", "y", "x_next"]
            .iter()
            .map(|k| d.get_item(k)?.ok_or_else(|| PyValueError::new_err(format!("the step: {k:?} is missing"))))
            .collect::<PyResult<_>>()?
    } else if let Ok(t) = step.cast::<PyTuple>() {
        if t.len() != 3 {
            return Err(PyValueError::new_err(format!("the step: expected (x, y, x_next), got {} items", t.len())));
        }
        t.iter().collect()
    } else {
        return Err(PyTypeError::new_err("the step: expected a tuple (x, y, x_next) or a dict with keys x, y, x_next"));
    };
    triplet_from_parts(spec, &parts[0], &parts[1], &parts[2])
}

pub fn triplet_from_parts(
    spec: &Spec,
    x: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    x_next: &Bound<'_, PyAny>,
) -> PyResult<Triplet> {
    let (x, y, x_next) = (true_names(x, "x")?, true_names(y, "y")?, true_names(x_next, "x_next")?);
    Triplet::from_true_names(&spec.vars, &x, &y, &x_next).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// An environment safety assumption of a spec.
#[pyclass(module = "mend", name = "Assumption", frozen, get_all)]
pub struct PyAssumption {
    /// `"ENV_TRANS"` or `"ENV_TRANS_HARD"`.
    section: String,
    /// Its position among the section's formulas, 0 first.
    index: usize,
    /// The source line (None for generated formulas).
    line: Option<u32>,
    /// The formula as written.
    text: String,
    /// `"skill"` or `"hard"`: which disjunct relaxing it adds.
    kind: &'static str,
}

impl PyAssumption {
    fn of(a: &Assumption) -> PyAssumption {
        PyAssumption {
            section: a.id.section.header().trim_matches(['[', ']']).to_string(),
            index: a.id.index,
            line: a.line,
            text: a.text.clone(),
            kind: match a.kind {
                Kind::Skill => "skill",
                Kind::Hard => "hard",
            },
        }
    }
}

#[pymethods]
impl PyAssumption {
    fn __repr__(&self) -> String {
        let at = self.line.map(|l| format!(" (line {l})")).unwrap_or_default();
        format!("<mend.Assumption [{}] #{}{at}: {}>", self.section, self.index, self.text)
    }

    fn __str__(&self) -> String {
        self.text.clone()
    }
}

/// The environment safety monitor of a spec (Formula 1), compiled once.
#[pyclass(module = "mend", name = "Monitor", frozen)]
pub struct PyMonitor {
    spec: Spec,
    monitor: Monitor,
}

#[pymethods]
impl PyMonitor {
    #[new]
    fn new(spec: PyRef<'_, PySpec>) -> PyMonitor {
        PyMonitor { monitor: Monitor::new(&spec.spec), spec: spec.spec.clone() }
    }

    /// The assumptions the step (x, y, x_next) violates, in spec order
    /// (empty: the step is admitted).
    fn check(
        &self,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        x_next: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<PyAssumption>> {
        let t = triplet_from_parts(&self.spec, x, y, x_next)?;
        let ids = self.monitor.check(&t).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(ids.iter().filter_map(|id| self.monitor.assumption(*id)).map(PyAssumption::of).collect())
    }

    /// Every environment safety assumption the monitor checks.
    #[getter]
    fn assumptions(&self) -> Vec<PyAssumption> {
        self.monitor.assumptions().iter().map(PyAssumption::of).collect()
    }
}

/// A spec with violated assumptions relaxed (Formulas 2-4).
#[pyclass(module = "mend", name = "Relaxation", frozen)]
pub struct PyRelaxation {
    /// The relaxed spec.
    #[pyo3(get)]
    spec: Py<PySpec>,
    /// The relaxed assumptions' texts, before relaxing.
    #[pyo3(get)]
    relaxed: Vec<String>,
    /// How far the goals were rotated (0: not at all).
    #[pyo3(get)]
    rotation: usize,
}

/// Relaxes the assumptions the step violates (the monitor's set I) with
/// the step; `rank` is the goal the strategy pursued (the goals are rotated
/// to start there), None keeps the order.
#[pyfunction]
#[pyo3(signature = (spec, step, rank=None))]
pub fn relax(
    py: Python<'_>,
    spec: PyRef<'_, PySpec>,
    step: &Bound<'_, PyAny>,
    rank: Option<usize>,
) -> PyResult<PyRelaxation> {
    let spec = &spec.spec;
    let t = triplet_of(spec, step)?;
    let ctrl = Controllable::infer(spec);
    let monitor = Monitor::with_controllable(spec, ctrl.clone());
    let violated = monitor.check(&t).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let r = relax_spec(spec, &violated, &t, &ctrl, &RelaxOptions { rank })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let relaxed = r.relaxed.iter().filter_map(|x| monitor.assumption(x.id)).map(|a| a.text.clone()).collect();
    Ok(PyRelaxation { spec: Py::new(py, PySpec { spec: r.spec })?, relaxed, rotation: r.rotation })
}

/// A skill repair added.
#[pyclass(module = "mend", name = "NewSkill", frozen)]
pub struct PyNewSkill {
    pub skill: NewSkill,
}

#[pymethods]
impl PyNewSkill {
    /// The skill's name, also its output proposition (`"place4"`).
    #[getter]
    fn name(&self) -> &str {
        &self.skill.name
    }
    /// `"mobile"` or `"manipulation"`.
    #[getter]
    fn skill_type(&self) -> &str {
        &self.skill.skill_type
    }
    /// What executes it, in env_repair's words (`"move_base"`, `"pickup"`, `"dropoff"`).
    #[getter]
    fn primitive(&self) -> &str {
        &self.skill.primitive
    }
    /// The skill it was derived from.
    #[getter]
    fn derived_from(&self) -> &str {
        &self.skill.derived_from
    }
    /// Its transitions in words (`"robot: assm -> wlkwy"`).
    #[getter]
    fn path(&self) -> Vec<String> {
        self.skill.path().into_iter().map(String::from).collect()
    }
    /// Everything, as `mend repair --json` writes it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.skill).map_err(|e| PyValueError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }
    fn __repr__(&self) -> String {
        format!("<mend.NewSkill {}: {}>", self.skill.name, self.skill.path().join("; "))
    }
}

/// Repair's feasibility check: the scenario's geometry, then the user's
/// callable `feasible(skill, step) -> bool`. A callable that raises makes
/// every later step infeasible; the exception is raised when repair ends.
struct PyFeasibility {
    callable: Option<Py<PyAny>>,
    scenario: Option<mend_world::Scenario>,
    error: Option<PyErr>,
}

impl Feasibility for PyFeasibility {
    fn feasible(&mut self, skill: &NewSkill, step: &Step) -> bool {
        if self.scenario.as_ref().is_some_and(|s| !mend_run::feasible::geometrically_possible(s, step)) {
            return false;
        }
        let Some(callable) = &self.callable else { return true };
        if self.error.is_some() {
            return false;
        }
        let answer = Python::attach(|py| {
            let skill = json_to_py(py, &serde_json::to_value(skill).unwrap_or_default())?;
            let step = json_to_py(py, &serde_json::to_value(step).unwrap_or_default())?;
            callable.bind(py).call1((skill, step))?.is_truthy()
        });
        answer.unwrap_or_else(|e| {
            self.error = Some(e);
            false
        })
    }
}

impl PyFeasibility {
    fn new(callable: Option<Py<PyAny>>, scenario: Option<&PyScenario>) -> PyFeasibility {
        PyFeasibility { callable, scenario: scenario.map(|s| s.scenario.clone()), error: None }
    }

    fn moves(&self) -> Option<AllowedMoves> {
        self.scenario.as_ref().map(mend_run::feasible::scenario_moves)
    }

    fn raised(self) -> PyResult<()> {
        self.error.map_or(Ok(()), Err)
    }
}

/// The result of `repair`.
#[pyclass(module = "mend", name = "Repair", frozen, get_all)]
pub struct PyRepair {
    /// The new skills (empty: the spec was realizable already).
    skills: Vec<Py<PyNewSkill>>,
    /// The spec with the new skills.
    spec: Py<PySpec>,
}

fn unrecoverable(py: Python<'_>, reason: &mend_recover::repair::Unrecoverable) -> PyErr {
    let text = reason.to_string();
    let value = text.clone().into_pyobject(py).map(|s| s.into_any()).unwrap_or_else(|_| py.None().into_bound(py));
    errors::with_attrs::<Unrecoverable>(py, format!("unrecoverable: {text}"), &text, vec![("reason", value)])
}

/// New skills that make an unrealizable spec realizable (env_repair's
/// search); raises `mend.Unrecoverable` when there are none.
#[pyfunction(name = "repair")]
#[pyo3(signature = (spec, feasible=None, mode="cooperative", scenario=None, seed=42))]
pub fn repair_skills(
    py: Python<'_>,
    spec: PyRef<'_, PySpec>,
    feasible: Option<Py<PyAny>>,
    mode: &str,
    scenario: Option<PyRef<'_, PyScenario>>,
    seed: u64,
) -> PyResult<PyRepair> {
    let cooperative = cooperative(mode)?;
    let mut hook = PyFeasibility::new(feasible, scenario.as_deref());
    let opts = RepairOptions { seed, moves: hook.moves(), cooperative, ..Default::default() };
    let spec = &spec.spec;
    let outcome = interruptible(py, |_| repair(spec, &opts, &mut hook, &mut NoProgress))?;
    hook.raised()?;
    match outcome.map_err(errors::synthesis_error)? {
        RepairOutcome::Repaired { skills, spec, .. } => Ok(PyRepair {
            skills: skills.into_iter().map(|skill| Py::new(py, PyNewSkill { skill })).collect::<PyResult<_>>()?,
            spec: Py::new(py, PySpec { spec: *spec })?,
        }),
        RepairOutcome::Unrecoverable { reason, .. } => Err(unrecoverable(py, &reason)),
    }
}

fn cooperative(mode: &str) -> PyResult<bool> {
    match mode {
        "cooperative" => Ok(true),
        "standard" => Ok(false),
        other => {
            Err(PyValueError::new_err(format!("unknown mode {other:?}: expected \"cooperative\" or \"standard\"")))
        }
    }
}

/// One whole recovery.
#[pyclass(module = "mend", name = "Recovered", frozen, get_all)]
pub struct PyRecovered {
    /// `"relaxed"` (relaxing was enough) or `"repaired"` (new skills were added).
    outcome: &'static str,
    /// The violated assumptions (the set I).
    violated: Vec<Py<PyAssumption>>,
    /// The relaxed assumptions' texts.
    relaxed: Vec<String>,
    /// The new skills (empty when relaxing was enough).
    new_skills: Vec<Py<PyNewSkill>>,
    /// The spec to run next.
    spec: Py<PySpec>,
    /// Its strategy, verified.
    strategy: Py<PyStrategy>,
    /// Each stage's wall time in milliseconds.
    timings: Py<PyDict>,
}

/// Recovers from an observed step: monitor, relax, repair when the relaxed
/// spec is unrealizable, resynthesize and verify (`mend recover`). Raises
/// `mend.Unrecoverable` when no skill helps, and ValueError when the step
/// violates nothing.
#[pyfunction]
#[pyo3(signature = (spec, step, rank=None, feasible=None, scenario=None, mode="cooperative"))]
pub fn recover(
    py: Python<'_>,
    spec: PyRef<'_, PySpec>,
    step: &Bound<'_, PyAny>,
    rank: Option<usize>,
    feasible: Option<Py<PyAny>>,
    scenario: Option<PyRef<'_, PyScenario>>,
    mode: &str,
) -> PyResult<PyRecovered> {
    let is_cooperative = cooperative(mode)?;
    let spec = &spec.spec;
    let triplet = triplet_of(spec, step)?;
    let mut hook = PyFeasibility::new(feasible, scenario.as_deref());
    let mut config = RecoveryConfig::default();
    config.repair.moves = hook.moves();
    config.repair.cooperative = is_cooperative;
    config.synth = Mode::options(if is_cooperative { Mode::Cooperative } else { Mode::Standard });
    let recovery = mend_recover::Recovery::new(config);
    let out = interruptible(py, |_| recovery.recover(spec, &triplet, rank, None, &mut hook, &mut NoProgress))?;
    hook.raised()?;
    let out = out.map_err(|e| match e {
        mend_recover::RecoveryError::NoViolation => PyValueError::new_err(e.to_string()),
        e => errors::synthesis_error(e),
    })?;
    // The recovery's monitor named them; its assumptions, uncompiled, say
    // what they are.
    let assumptions = mend_recover::monitor::env_safety(spec);
    let assumption = |id: &AssumptionId| assumptions.iter().find(|a| a.id == *id);
    let violated = out
        .violated
        .iter()
        .filter_map(assumption)
        .map(|a| Py::new(py, PyAssumption::of(a)))
        .collect::<PyResult<_>>()?;
    let relaxed = out.relaxation.relaxed.iter().filter_map(|r| assumption(&r.id)).map(|a| a.text.clone()).collect();
    let (outcome, skills) = match out.outcome {
        RecoveryOutcome::Relaxed => ("relaxed", Vec::new()),
        RecoveryOutcome::Repaired { skills, .. } => ("repaired", skills),
        RecoveryOutcome::Unrecoverable { reason, .. } => return Err(unrecoverable(py, &reason)),
    };
    let (Some(next), Some(strategy)) = (out.spec, out.strategy) else {
        return Err(errors::synthesis_error("internal error: a recovered spec without a strategy"));
    };
    let t = &out.timings;
    let timings = PyDict::new(py);
    for (name, d) in [
        ("monitor", t.monitor),
        ("relax", t.relax),
        ("realizability", t.realizability),
        ("repair", t.repair),
        ("resynthesis", t.resynthesis),
        ("verify", t.verify),
        ("total", t.total()),
    ] {
        timings.set_item(name, d.as_secs_f64() * 1e3)?;
    }
    Ok(PyRecovered {
        outcome,
        violated,
        relaxed,
        new_skills: skills.into_iter().map(|skill| Py::new(py, PyNewSkill { skill })).collect::<PyResult<_>>()?,
        strategy: Py::new(py, PyStrategy::new(&next, strategy))?,
        spec: Py::new(py, PySpec { spec: next })?,
        timings: timings.unbind(),
    })
}
