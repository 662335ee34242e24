//! mend's errors as Python exceptions: one class per kind of failure a
//! caller handles differently, all under `mend.MendError`, each carrying
//! what a program needs to act on it (the position of a parse error, the
//! reason a violation cannot be recovered from) as attributes.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(mend, MendError, PyException, "Base class of every error mend raises.");
create_exception!(
    mend,
    ParseError,
    MendError,
    "A spec, triplet or list of moves that does not parse: `file`, `line`, `column` (1-based) and `message`."
);
create_exception!(
    mend,
    ScenarioError,
    MendError,
    "A scenario (TOML or env_repair files.json) that cannot be loaded or compiled: `file`, `line`, `column` (None when not known) and `message`."
);
create_exception!(
    mend,
    Unrealizable,
    MendError,
    "The spec has no winning strategy: `explanation` says why in plain words (None when none was found)."
);
create_exception!(mend, Unrecoverable, MendError, "No new skill makes the relaxed spec realizable: `reason` says why.");
create_exception!(
    mend,
    RobotError,
    MendError,
    "The robot failed the run (a method raised, a reply was malformed or missing); the Python exception that caused it, if any, is `__cause__`."
);
create_exception!(
    mend,
    SynthesisError,
    MendError,
    "Synthesis, repair or recovery gave no answer: out of memory, a time limit, or an internal error."
);

/// Registers the exception classes in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("MendError", py.get_type::<MendError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("Unrealizable", py.get_type::<Unrealizable>())?;
    m.add("Unrecoverable", py.get_type::<Unrecoverable>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("SynthesisError", py.get_type::<SynthesisError>())?;
    Ok(())
}

/// An exception of class `E` whose text is `text`, with `message` (what
/// is wrong, without the position) and the attributes `attrs` set on it.
pub fn with_attrs<'py, E: pyo3::PyTypeInfo>(
    py: Python<'py>,
    text: String,
    message: &str,
    attrs: Vec<(&str, Bound<'py, PyAny>)>,
) -> PyErr {
    let err = PyErr::from_type(py.get_type::<E>(), (text,));
    let value = err.value(py);
    let message = pyo3::types::PyString::new(py, message).into_any();
    for (name, v) in std::iter::once(("message", message)).chain(attrs) {
        if let Err(e) = value.setattr(name, v) {
            return e;
        }
    }
    err
}

/// A parse error with its position.
pub fn parse_error(py: Python<'_>, e: &mend_logic::ParseError) -> PyErr {
    let attrs = position(py, Some(&e.file), Some(e.line), Some(e.column));
    with_attrs::<ParseError>(py, format!("{}:{}:{}: {}", e.file, e.line, e.column, e.message), &e.message, attrs)
}

/// A scenario error with its position (scenario errors know the line, not
/// the column).
pub fn scenario_error(py: Python<'_>, e: &mend_world::WorldError) -> PyErr {
    let attrs = position(py, e.file.as_deref(), e.line, None);
    with_attrs::<ScenarioError>(py, e.to_string(), &e.message, attrs)
}

fn position<'py>(
    py: Python<'py>,
    file: Option<&str>,
    line: Option<usize>,
    column: Option<usize>,
) -> Vec<(&'static str, Bound<'py, PyAny>)> {
    let none = || py.None().into_bound(py);
    let int = |n: Option<usize>| n.and_then(|n| n.into_pyobject(py).ok()).map_or_else(none, |n| n.into_any());
    let file = file.and_then(|f| f.into_pyobject(py).ok()).map_or_else(none, |f| f.into_any());
    vec![("file", file), ("line", int(line)), ("column", int(column))]
}

/// Any other library error: its text, as a [`SynthesisError`].
pub fn synthesis_error(e: impl std::fmt::Display) -> PyErr {
    SynthesisError::new_err(e.to_string())
}
