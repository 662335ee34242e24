//! The `mend` Python package's native module (`mend._mend`): the pipeline
//! of mend (specs, synthesis, monitor, relax, repair, recovery, scenarios
//! and runs) as Python objects. The package's `__init__.py` re-exports it;
//! the type stubs beside it (`python/mend/_mend.pyi`) document every
//! public name.
//!
//! Nothing here panics on input: every library error becomes one of the
//! exception classes of [`errors`], and a panic inside a worker thread
//! becomes `mend.SynthesisError`.

mod convert;
mod errors;
mod recover;
mod robot_link;
mod run;
mod scenario;
mod sim;
mod spec;
mod work;

use pyo3::prelude::*;

#[pymodule]
fn _mend(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<spec::PySpec>()?;
    m.add_class::<spec::PyStrategy>()?;
    m.add_class::<spec::PyStrategyNode>()?;
    m.add_class::<recover::PyMonitor>()?;
    m.add_class::<recover::PyAssumption>()?;
    m.add_class::<recover::PyRelaxation>()?;
    m.add_class::<recover::PyNewSkill>()?;
    m.add_class::<recover::PyRepair>()?;
    m.add_class::<recover::PyRecovered>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<scenario::PySkill>()?;
    m.add_class::<run::PyRun>()?;
    m.add_class::<run::PyRunSummary>()?;
    m.add_class::<sim::PySimRobot>()?;
    m.add_function(wrap_pyfunction!(recover::relax, m)?)?;
    m.add_function(wrap_pyfunction!(recover::repair_skills, m)?)?;
    m.add_function(wrap_pyfunction!(recover::recover, m)?)?;
    Ok(())
}
