//! `mend.Spec`, `mend.Strategy` and synthesis: Slugs' formats in, Slugs'
//! JSON strategy out, byte for byte what `mend synth` writes.

use crate::errors::{self, Unrealizable};
use crate::work::interruptible;
use mend_bdd::OxiddManager;
use mend_logic::{Format, Section, Spec, Symbol, VarKind};
use mend_synth::{Semantics, SynthOptions};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A GR(1) specification (slugsin, structuredslugs or structuredslugsplus).
#[pyclass(module = "mend", name = "Spec", frozen)]
pub struct PySpec {
    pub spec: Spec,
}

/// A format named by the user: Slugs' names, or a file extension.
pub fn format_named(name: &str) -> PyResult<Format> {
    Format::from_name(name.trim_start_matches('.')).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown spec format {name:?}: expected \"slugsin\", \"structuredslugs\" or \"structuredslugsplus\""
        ))
    })
}

/// How a spec is synthesized: the CLI's `--cooperativeGR1Strategy` and
/// `--sysInitRoboticsSemantics` as one word.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Standard,
    Cooperative,
    Robotics,
}

impl Mode {
    pub fn named(name: &str) -> PyResult<Mode> {
        match name {
            "standard" => Ok(Mode::Standard),
            "cooperative" => Ok(Mode::Cooperative),
            "robotics" => Ok(Mode::Robotics),
            other => Err(PyValueError::new_err(format!(
                "unknown mode {other:?}: expected \"standard\", \"cooperative\" or \"robotics\""
            ))),
        }
    }

    pub fn semantics(self) -> Semantics {
        if self == Mode::Robotics {
            Semantics::Robotics
        } else {
            Semantics::Standard
        }
    }

    pub fn options(self) -> SynthOptions {
        SynthOptions { semantics: self.semantics(), cooperative: self == Mode::Cooperative, ..Default::default() }
    }
}

/// Loads a spec file: a read error as OSError, a parse error as
/// `mend.ParseError` with its position.
pub fn load_spec(py: Python<'_>, path: &PathBuf, format: Option<&str>) -> PyResult<Spec> {
    let format = match format {
        Some(f) => format_named(f)?,
        None => mend_logic::detect_format(path).ok_or_else(|| {
            PyValueError::new_err(format!(
                "cannot tell the format of {} from its extension: expected .slugsin, .structuredslugs or .structuredslugsplus, or pass format=",
                path.display()
            ))
        })?,
    };
    let bytes = std::fs::read(path)?;
    mend_logic::parse_bytes(&path.display().to_string(), &bytes, format).map_err(|e| errors::parse_error(py, &e))
}

/// A solved spec's outcome, computed on the worker thread: the strategy
/// and the explanation only where they were asked for.
struct Synthesized {
    realizable: bool,
    strategy: Option<mend_synth::Strategy>,
    explanation: Option<String>,
}

fn synthesize(spec: &Spec, mode: Mode, strategy: bool, explain: bool) -> Result<Synthesized, String> {
    let bdd = mend_synth::bdd_options_for(spec);
    let mut solved = mend_synth::solve::<OxiddManager>(spec, mode.options(), &bdd).map_err(|e| e.to_string())?;
    let realizable = solved.realizable;
    let mut out = Synthesized { realizable, strategy: None, explanation: None };
    if realizable && strategy {
        out.strategy = Some(solved.strategy().map_err(|e| e.to_string())?);
    }
    if !realizable && explain {
        out.explanation = solved.enc.explain(spec, mode.semantics()).map_err(|e| e.to_string())?.map(|e| e.to_string());
    }
    Ok(out)
}

impl PySpec {
    /// The strategy of `spec`, or `mend.Unrealizable` with the explanation.
    pub fn strategy_of(py: Python<'_>, spec: &Spec, mode: Mode) -> PyResult<PyStrategy> {
        let out = interruptible(py, |_| synthesize(spec, mode, true, true))?.map_err(errors::synthesis_error)?;
        match out.strategy {
            Some(strategy) => Ok(PyStrategy::new(spec, strategy)),
            None => Err(unrealizable(py, out.explanation)),
        }
    }
}

fn unrealizable(py: Python<'_>, explanation: Option<String>) -> PyErr {
    let text = match &explanation {
        Some(why) => format!("the specification is unrealizable: {why}"),
        None => "the specification is unrealizable".to_string(),
    };
    let value =
        explanation.and_then(|e| e.into_pyobject(py).ok()).map_or_else(|| py.None().into_bound(py), |e| e.into_any());
    errors::with_attrs::<Unrealizable>(py, text.clone(), &text, vec![("explanation", value)])
}

#[pymethods]
impl PySpec {
    /// Reads a spec file; the format comes from the extension unless given.
    #[staticmethod]
    #[pyo3(signature = (path, format=None))]
    fn load(py: Python<'_>, path: PathBuf, format: Option<&str>) -> PyResult<PySpec> {
        Ok(PySpec { spec: load_spec(py, &path, format)? })
    }

    /// Parses spec text; `file` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, format="structuredslugsplus", file="<string>"))]
    fn parse(py: Python<'_>, text: &str, format: &str, file: &str) -> PyResult<PySpec> {
        let spec = mend_logic::parse_str(file, text, format_named(format)?).map_err(|e| errors::parse_error(py, &e))?;
        Ok(PySpec { spec })
    }

    /// The format the spec was read in.
    #[getter]
    fn format(&self) -> &'static str {
        self.spec.format.name()
    }

    /// The input variables (the environment's), in declaration order.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        declared(&self.spec, VarKind::Input)
    }

    /// The output variables (the system's), in declaration order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        declared(&self.spec, VarKind::Output)
    }

    /// Each non-empty section's formulas as structuredslugs text, by header
    /// name without brackets (`"ENV_TRANS"`).
    #[getter]
    fn sections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for section in Section::ALL {
            let texts: Vec<String> = self
                .spec
                .formulas(section)
                .map(|f| mend_logic::print::formula_to_structured(&f.formula, &self.spec.vars))
                .collect();
            if !texts.is_empty() {
                d.set_item(section.header().trim_matches(['[', ']']), texts)?;
            }
        }
        Ok(d)
    }

    /// The spec as text in `format` (default: the one it was read in).
    #[pyo3(signature = (format=None))]
    fn to_string(&self, format: Option<&str>) -> PyResult<String> {
        let format = format.map(format_named).transpose()?.unwrap_or(self.spec.format);
        mend_logic::print(&self.spec, format).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn __str__(&self) -> PyResult<String> {
        self.to_string(None)
    }

    fn __repr__(&self) -> String {
        let s = self.spec.summary();
        format!("<mend.Spec {}: {} inputs, {} outputs>", s.format.name(), s.inputs, s.outputs)
    }

    /// Whether the spec is realizable in `mode` (`"standard"`,
    /// `"cooperative"` or `"robotics"`).
    #[pyo3(signature = (mode="standard"))]
    fn is_realizable(&self, py: Python<'_>, mode: &str) -> PyResult<bool> {
        let mode = Mode::named(mode)?;
        let out =
            interruptible(py, |_| synthesize(&self.spec, mode, false, false))?.map_err(errors::synthesis_error)?;
        Ok(out.realizable)
    }

    /// The explicit strategy (as `mend synth --explicitStrategy`); raises
    /// `mend.Unrealizable` with a plain-words explanation otherwise.
    #[pyo3(signature = (mode="standard"))]
    fn synthesize(&self, py: Python<'_>, mode: &str) -> PyResult<PyStrategy> {
        PySpec::strategy_of(py, &self.spec, Mode::named(mode)?)
    }

    /// Why the spec is unrealizable in `mode`, in plain words; None when it
    /// is realizable (or no reason was found).
    #[pyo3(signature = (mode="standard"))]
    fn explain(&self, py: Python<'_>, mode: &str) -> PyResult<Option<String>> {
        let mode = Mode::named(mode)?;
        let out = interruptible(py, |_| synthesize(&self.spec, mode, false, true))?.map_err(errors::synthesis_error)?;
        Ok(out.explanation)
    }
}

fn declared(spec: &Spec, kind: VarKind) -> Vec<String> {
    let vars = &spec.vars;
    vars.declarations()
        .iter()
        .filter_map(|s| match *s {
            Symbol::Bool(id) => (vars.kind(id) == kind).then(|| vars.name(id).to_string()),
            Symbol::Int(id) => {
                let v = vars.int_var(id);
                (v.kind == kind).then(|| v.name.clone())
            }
        })
        .collect()
}

/// An explicit strategy: Slugs' Mealy machine over full states.
#[pyclass(module = "mend", name = "Strategy", frozen)]
pub struct PyStrategy {
    pub strategy: mend_synth::Strategy,
    /// Per variable of the strategy, whether it is an input.
    is_input: Vec<bool>,
}

impl PyStrategy {
    pub fn new(spec: &Spec, strategy: mend_synth::Strategy) -> PyStrategy {
        let is_input = strategy
            .variables
            .iter()
            .map(|name| match spec.vars.lookup(name) {
                Some(Symbol::Bool(id)) => spec.vars.kind(id) == VarKind::Input,
                Some(Symbol::Int(id)) => spec.vars.int_var(id).kind == VarKind::Input,
                // An integer's bit (`x@0.0.5`): its integer says.
                None => name.split('@').next().and_then(|n| spec.vars.lookup(n)).is_some_and(|s| match s {
                    Symbol::Int(id) => spec.vars.int_var(id).kind == VarKind::Input,
                    Symbol::Bool(id) => spec.vars.kind(id) == VarKind::Input,
                }),
            })
            .collect();
        PyStrategy { strategy, is_input }
    }

    fn node(&self, i: usize) -> PyResult<PyStrategyNode> {
        let n = self.strategy.nodes.get(i).ok_or_else(|| {
            PyIndexError::new_err(format!("the strategy has {} nodes, no node {i}", self.strategy.nodes.len()))
        })?;
        let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
        for ((name, value), input) in self.strategy.variables.iter().zip(&n.state).zip(&self.is_input) {
            if *input { &mut inputs } else { &mut outputs }.push((name.clone(), *value));
        }
        Ok(PyStrategyNode { id: i, rank: n.rank, inputs, outputs, successors: n.trans.clone() })
    }
}

#[pymethods]
impl PyStrategy {
    /// Slugs' JSON layout, byte-identical to `mend synth --explicitStrategy --jsonOutput`.
    fn to_slugs_json(&self) -> String {
        self.strategy.to_json()
    }

    /// Slugs' text layout (`mend synth --explicitStrategy`).
    fn to_text(&self) -> String {
        self.strategy.to_text()
    }

    /// The strategy's Boolean variables, in Slugs' order (integers as their bits).
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.strategy.variables.clone()
    }

    /// Every node, by number.
    #[getter]
    fn nodes(&self) -> PyResult<Vec<PyStrategyNode>> {
        (0..self.strategy.nodes.len()).map(|i| self.node(i)).collect()
    }

    fn __len__(&self) -> usize {
        self.strategy.nodes.len()
    }

    fn __getitem__(&self, i: isize) -> PyResult<PyStrategyNode> {
        let n = self.strategy.nodes.len() as isize;
        let at = if i < 0 { i + n } else { i };
        if at < 0 {
            return Err(PyIndexError::new_err(format!("the strategy has {n} nodes, no node {i}")));
        }
        self.node(at as usize)
    }

    fn __repr__(&self) -> String {
        format!("<mend.Strategy: {} nodes>", self.strategy.nodes.len())
    }
}

/// One node of a strategy: a full state, the goal it pursues, and its successors.
#[pyclass(module = "mend", name = "StrategyNode", frozen)]
pub struct PyStrategyNode {
    /// The node's number.
    #[pyo3(get)]
    id: usize,
    /// The goal (index into the system liveness goals) it pursues.
    #[pyo3(get)]
    rank: usize,
    inputs: Vec<(String, bool)>,
    outputs: Vec<(String, bool)>,
    /// Successor node numbers, one per admissible next input.
    #[pyo3(get)]
    successors: Vec<usize>,
}

#[pymethods]
impl PyStrategyNode {
    /// The inputs' values, name -> bool (integers as their bits).
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        pairs(py, &self.inputs)
    }

    /// The outputs' values, name -> bool.
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        pairs(py, &self.outputs)
    }

    fn __repr__(&self) -> String {
        let on =
            |v: &[(String, bool)]| v.iter().filter(|(_, b)| *b).map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
        format!(
            "<mend.StrategyNode {} rank {}: inputs {{{}}}, outputs {{{}}}>",
            self.id,
            self.rank,
            on(&self.inputs),
            on(&self.outputs)
        )
    }
}

fn pairs<'py>(py: Python<'py>, values: &[(String, bool)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in values {
        d.set_item(k, v)?;
    }
    Ok(d)
}
