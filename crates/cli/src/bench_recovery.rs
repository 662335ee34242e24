//! `mend bench recovery`: the paper's four recoveries, timed stage by stage.

use crate::recover_cmd::ms;
use crate::{diag, files};
use mend_logic::Spec;
use mend_recover::repair::{Feasibility, NewSkill, NoProgress, Step};
use mend_recover::{
    Controllable, Monitor, Recovered, Recovery, RecoveryConfig, RecoveryOutcome, StrategyTracker, Triplet,
};
use mend_world::Scenario;
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

/// What a motion planner would answer, from a scenario's geometry alone
/// (the benchmark has no simulator): see `mend_run::feasible`.
pub struct Reach<'a>(pub &'a Scenario);

impl Feasibility for Reach<'_> {
    fn feasible(&mut self, _: &NewSkill, step: &Step) -> bool {
        mend_run::feasible::geometrically_possible(self.0, step)
    }
}

/// One case of `mend bench recovery`.
struct Case {
    label: &'static str,
    scenario: &'static str,
    triplet: &'static str,
}

const CASES: [Case; 4] = [
    Case { label: "Example 1", scenario: "examples/example1.toml", triplet: "example1_violation.json" },
    Case { label: "Violation 1", scenario: "examples/factory.toml", triplet: "factory_violation1.json" },
    Case { label: "Violation 2", scenario: "examples/factory.toml", triplet: "factory_violation2.json" },
    Case { label: "Violation 3", scenario: "examples/factory.toml", triplet: "factory_violation3.json" },
];

/// The paper's cases, each from the strategy node running the paper's
/// skill; the factory's violations in sequence on the accumulated spec.
pub fn run() -> miette::Result<()> {
    outln!(
        "{:<12} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10} {:>7}  new skills",
        "case",
        "monitor",
        "relax",
        "realiz.",
        "repair",
        "resynth",
        "total",
        "checks"
    );
    let mut current: Option<(String, Spec)> = None;
    for case in &CASES {
        let scenario = diag::load_scenario(Path::new(case.scenario), None)?;
        let spec = match &current {
            Some((name, s)) if *name == case.scenario => s.clone(),
            _ => mend_world::compile(&scenario).map_err(diag::world_error)?.spec,
        };
        let out = recover_case(case, &scenario, &spec)?;
        print_row(case, &out);
        current = out.spec.map(|s| (case.scenario.to_string(), s));
    }
    Ok(())
}

/// Runs the strategy of `spec` to the node where the case's step starts,
/// observes the step there and recovers from it.
fn recover_case(case: &Case, scenario: &Scenario, spec: &Spec) -> miette::Result<Recovered> {
    let path = PathBuf::from("tests/data/recover").join(case.triplet);
    let t = Triplet::from_json(&spec.vars, &files::read(&path)?)
        .into_diagnostic()
        .wrap_err_with(|| path.display().to_string())?;
    let names: Vec<String> = scenario.propositions().into_iter().filter(|p| p.controllable).map(|p| p.name).collect();
    let ctrl = Controllable::from_names(&spec.vars, &names).into_diagnostic()?;
    let config = RecoveryConfig { controllable: Some(ctrl.clone()), ..Default::default() };
    let mut solved = mend_recover::recovery::synthesize(spec, &config).into_diagnostic()?;
    let strategy = solved.strategy().into_diagnostic()?;
    let tracker = StrategyTracker::new(&spec.vars, &strategy).into_diagnostic()?;
    let node = (0..strategy.nodes.len())
        .find(|&n| tracker.inputs(n).ok() == Some(t.x.clone()) && tracker.outputs(n).ok() == Some(t.y.clone()))
        .ok_or_else(|| miette::miette!("{}: no strategy node runs the step's skill in its state", case.label))?;
    let monitor = Monitor::with_controllable(spec, ctrl);
    let step = monitor.observe(&tracker, node, &t.x_next, None).into_diagnostic()?;
    Recovery::new(config)
        .recover(spec, &step.triplet, Some(step.rank), None, &mut Reach(scenario), &mut NoProgress)
        .into_diagnostic()
        .wrap_err(case.label)
}

fn print_row(case: &Case, out: &Recovered) {
    let tm = &out.timings;
    let checks = match &out.outcome {
        RecoveryOutcome::Repaired { stats, .. } | RecoveryOutcome::Unrecoverable { stats, .. } => {
            stats.realizability_checks
        }
        RecoveryOutcome::Relaxed => 0,
    };
    let skills = match &out.outcome {
        RecoveryOutcome::Repaired { skills, .. } => {
            skills.iter().map(|s| format!("{}: {}", s.name, s.path().join("; "))).collect::<Vec<_>>().join(" | ")
        }
        RecoveryOutcome::Relaxed => "(relaxed only)".into(),
        RecoveryOutcome::Unrecoverable { reason, .. } => format!("unrecoverable: {reason}"),
    };
    outln!(
        "{:<12} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10} {checks:>7}  {skills}",
        case.label,
        ms(tm.monitor),
        ms(tm.relax),
        ms(tm.realizability),
        ms(tm.repair),
        ms(tm.resynthesis + tm.verify),
        ms(tm.total())
    );
}
