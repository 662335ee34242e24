//! `mend recover SPEC --triplet T.json` (one whole recovery) and
//! `mend bench recovery` (the paper's four cases, timed).

use crate::diag;
use crate::repair_cmd::{parse_moves, Bar, Listed};
use mend_logic::{Format, Spec};
use mend_recover::repair::{AcceptAll, Feasibility, NewSkill, NoProgress, Step};
use mend_recover::{
    Controllable, Monitor, Recovered, Recovery, RecoveryConfig, RecoveryOutcome, StrategyTracker, Triplet,
};
use mend_world::Scenario;
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(clap::Args)]
pub struct RecoverArgs {
    /// The spec the robot was running.
    pub spec: PathBuf,
    /// The observed step (as for `mend monitor`).
    #[arg(long, value_name = "FILE")]
    pub triplet: PathBuf,
    /// Rank of the strategy node at the violation (the goal pursued comes first).
    #[arg(long)]
    pub rank: Option<usize>,
    /// The controllable inputs (as for `mend monitor`).
    #[arg(long, value_name = "FILE")]
    pub controllable: Option<PathBuf>,
    /// Physically feasible moves for new skills (as for `mend repair`).
    #[arg(long = "feasible-transitions", value_name = "FILE")]
    pub feasible_transitions: Option<PathBuf>,
    /// Write the recovered spec here (structuredslugsplus).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the new strategy here (Slugs' JSON).
    #[arg(long = "strategy-out", value_name = "FILE")]
    pub strategy_out: Option<PathBuf>,
    /// Print the wall time of every stage.
    #[arg(long)]
    pub timings: bool,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

fn read(path: &Path) -> miette::Result<String> {
    std::fs::read_to_string(path).map_err(|e| miette::miette!("cannot read {}: {e}", path.display()))
}

fn ms(d: Duration) -> String {
    format!("{:.1} ms", d.as_secs_f64() * 1e3)
}

pub fn recover(args: RecoverArgs) -> miette::Result<()> {
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let triplet = Triplet::from_json(&spec.vars, &read(&args.triplet)?)
        .map_err(|e| miette::miette!("{}: {e}", args.triplet.display()))?;
    let controllable = match &args.controllable {
        Some(p) => {
            Some(Controllable::from_json(&spec.vars, &read(p)?).map_err(|e| miette::miette!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    let recovery = Recovery::new(RecoveryConfig { controllable, ..Default::default() });
    let mut bar = Bar::new();
    let result = match &args.feasible_transitions {
        Some(p) => {
            let mut hook = Listed(parse_moves(&read(p)?));
            recovery.recover(&spec, &triplet, args.rank, None, &mut hook, &mut bar)
        }
        None => recovery.recover(&spec, &triplet, args.rank, None, &mut AcceptAll, &mut bar),
    };
    bar.finish();
    let out = result.map_err(|e| miette::miette!("{}: {e}", args.spec.display()))?;
    print_summary(&out, args.timings);
    let (Some(next), Some(strategy)) = (&out.spec, &out.strategy) else {
        std::process::exit(2);
    };
    if let Some(path) = &args.output {
        let text = mend_logic::print(next, Format::StructuredSlugsPlus).map_err(|e| miette::miette!("{e}"))?;
        crate::write_atomically(path, &text)?;
    }
    if let Some(path) = &args.strategy_out {
        crate::write_atomically(path, &strategy.to_json())?;
    }
    Ok(())
}

fn print_summary(out: &Recovered, timings: bool) {
    for v in &out.violated_text {
        println!("violated: {v}");
    }
    let t = &out.timings;
    println!("relaxed in {} ({} assumption(s))", ms(t.relax), out.relaxation.relaxed.len());
    match &out.outcome {
        RecoveryOutcome::Relaxed => println!("realizable after relaxation: no repair needed"),
        RecoveryOutcome::Repaired { skills, .. } => {
            println!("repaired in {}:", ms(t.repair));
            for s in skills {
                println!("  new skill {}: {}", s.name, s.path().join("; "));
            }
        }
        RecoveryOutcome::Unrecoverable { reason, .. } => {
            println!("unrecoverable: {reason}");
        }
    }
    if out.spec.is_some() {
        println!("resynthesized in {}", ms(t.resynthesis));
    }
    if timings {
        println!(
            "timings: monitor {}, relax {}, realizability {}, repair {}, resynthesis {}, verify {}, total {}",
            ms(t.monitor),
            ms(t.relax),
            ms(t.realizability),
            ms(t.repair),
            ms(t.resynthesis),
            ms(t.verify),
            ms(t.total())
        );
    }
}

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
pub fn bench_recovery() -> miette::Result<()> {
    println!(
        "{:<12} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10} {:>7}  new skills",
        "case", "monitor", "relax", "realiz.", "repair", "resynth", "total", "checks"
    );
    let mut current: Option<(String, Spec)> = None;
    for case in &CASES {
        let sc = mend_world::load(Path::new(case.scenario), None).map_err(|e| miette::miette!("{e}"))?;
        let spec = match &current {
            Some((name, s)) if *name == case.scenario => s.clone(),
            _ => mend_world::compile(&sc).map_err(|e| miette::miette!("{e}"))?.spec,
        };
        let path = PathBuf::from("tests/data/recover").join(case.triplet);
        let t =
            Triplet::from_json(&spec.vars, &read(&path)?).map_err(|e| miette::miette!("{}: {e}", path.display()))?;
        let names: Vec<String> = sc.propositions().into_iter().filter(|p| p.controllable).map(|p| p.name).collect();
        let ctrl = Controllable::from_names(&spec.vars, &names).map_err(|e| miette::miette!("{e}"))?;
        let config = RecoveryConfig { controllable: Some(ctrl.clone()), ..Default::default() };
        let mut solved = mend_recover::recovery::synthesize(&spec, &config).map_err(|e| miette::miette!("{e}"))?;
        let strategy = solved.strategy().map_err(|e| miette::miette!("{e}"))?;
        let tracker = StrategyTracker::new(&spec.vars, &strategy).map_err(|e| miette::miette!("{e}"))?;
        let node = (0..strategy.nodes.len())
            .find(|&n| tracker.inputs(n).ok() == Some(t.x.clone()) && tracker.outputs(n).ok() == Some(t.y.clone()))
            .ok_or_else(|| miette::miette!("{}: no strategy node runs the step's skill in its state", case.label))?;
        let monitor = Monitor::with_controllable(&spec, ctrl);
        let step = monitor.observe(&tracker, node, &t.x_next, None).map_err(|e| miette::miette!("{e}"))?;
        let out = Recovery::new(config)
            .recover(&spec, &step.triplet, Some(step.rank), None, &mut Reach(&sc), &mut NoProgress)
            .map_err(|e| miette::miette!("{}: {e}", case.label))?;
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
        println!(
            "{:<12} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10} {checks:>7}  {skills}",
            case.label,
            ms(tm.monitor),
            ms(tm.relax),
            ms(tm.realizability),
            ms(tm.repair),
            ms(tm.resynthesis + tm.verify),
            ms(tm.total())
        );
        current = out.spec.map(|s| (case.scenario.to_string(), s));
    }
    Ok(())
}
