//! `mend monitor`, `mend relax` and `mend bench monitor`.

use crate::bench_monitor::{monitor_bench, BenchOptions};
use crate::diag;
use mend_logic::{Format, Spec};
use mend_recover::{relax, Controllable, ControllableSource, Monitor, RelaxOptions, Scope, StrategyTracker, Triplet};
use std::path::{Path, PathBuf};

/// The spec `mend bench monitor` measures by default.
pub const DEFAULT_BENCH_SPEC: &str = "tests/data/fixtures/env_repair/three_violations/spec.structuredslugsplus";

#[derive(clap::Args)]
pub struct MonitorArgs {
    /// The spec whose environment safety assumptions are monitored.
    pub spec: PathBuf,
    /// The observed step: {"x": ..., "y": ..., "x_next": ...}, each an object of values or a list of true names.
    #[arg(long, value_name = "FILE")]
    pub triplet: PathBuf,
    /// The controllable inputs: a JSON list of names or env_repair's controllable_inputs.json
    /// (default: the inputs the skill assumptions mention).
    #[arg(long, value_name = "FILE")]
    pub controllable: Option<PathBuf>,
    /// The step ends a finished skill: check the skill assumptions even if no controllable input changed.
    #[arg(long)]
    pub skill_finished: bool,
    /// A strategy (Slugs' JSON) to follow: report whether X' leaves it at --node.
    #[arg(long, value_name = "FILE", requires = "node")]
    pub strategy: Option<PathBuf>,
    /// The strategy node the step starts from.
    #[arg(long, requires = "strategy")]
    pub node: Option<usize>,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

#[derive(clap::Args)]
pub struct RelaxArgs {
    /// The spec to relax.
    pub spec: PathBuf,
    /// The observed step (as for `mend monitor`).
    #[arg(long, value_name = "FILE")]
    pub triplet: PathBuf,
    /// Rank of the strategy node at the violation: the system goal pursued, moved to the front.
    #[arg(long)]
    pub rank: Option<usize>,
    /// The controllable inputs (as for `mend monitor`).
    #[arg(long, value_name = "FILE")]
    pub controllable: Option<PathBuf>,
    /// The step ends a finished skill: relax violated skill assumptions even if no controllable input changed.
    #[arg(long)]
    pub skill_finished: bool,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Output format (default: from the output's extension, else the input's format).
    #[arg(long, value_enum)]
    pub to: Option<crate::FormatArg>,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

fn read(path: &Path) -> miette::Result<String> {
    std::fs::read_to_string(path).map_err(|e| miette::miette!("cannot read {}: {e}", path.display()))
}

struct Loaded {
    spec: Spec,
    triplet: Triplet,
    controllable: Controllable,
}

fn load(spec: &Path, format: Option<crate::FormatArg>, triplet: &Path, ctrl: Option<&Path>) -> miette::Result<Loaded> {
    let spec = diag::load_spec(spec, format.map(Into::into))?;
    let triplet =
        Triplet::from_json(&spec.vars, &read(triplet)?).map_err(|e| miette::miette!("{}: {e}", triplet.display()))?;
    let controllable = match ctrl {
        Some(p) => {
            Controllable::from_json(&spec.vars, &read(p)?).map_err(|e| miette::miette!("{}: {e}", p.display()))?
        }
        None => Controllable::infer(&spec),
    };
    Ok(Loaded { spec, triplet, controllable })
}

fn describe_controllable(c: &Controllable, spec: &Spec) -> String {
    let names: Vec<&str> = c.names(&spec.vars).into_iter().collect();
    let how = match c.source {
        ControllableSource::Given => "given",
        ControllableSource::SkillAssumptions => "inferred from the skill assumptions",
        ControllableSource::AllInputs => "all inputs (no skill assumptions)",
    };
    format!("{} controllable inputs ({how})", names.len())
}

fn where_(a: &mend_recover::Assumption) -> String {
    match a.line {
        Some(l) => format!("{} line {l}", a.id.section.header()),
        None => format!("{} formula {}", a.id.section.header(), a.id.index + 1),
    }
}

pub fn monitor(args: MonitorArgs) -> miette::Result<()> {
    let l = load(&args.spec, args.format, &args.triplet, args.controllable.as_deref())?;
    let monitor = Monitor::with_controllable(&l.spec, l.controllable);
    let scope = if args.skill_finished { Some(Scope::Full) } else { None };
    let mut violated = Vec::new();
    let scope = monitor.check_into(&l.triplet, scope, &mut violated).map_err(|e| miette::miette!("{e}"))?;
    println!("{}", describe_controllable(monitor.controllable(), &l.spec));
    match scope {
        Scope::Full => println!("checked: all {} assumptions", monitor.assumptions().len()),
        Scope::HardOnly => println!(
            "checked: the hard assumptions only (no controllable input changed, so the skill is still running; --skill-finished checks all)"
        ),
    }
    if violated.is_empty() {
        println!("violated: none");
    } else {
        println!("violated: {}", violated.len());
        for id in &violated {
            if let Some(a) = monitor.assumption(*id) {
                println!("  {}: {}", where_(a), a.text);
            }
        }
    }
    let impossible = monitor.impossible(&l.triplet.x_next).map_err(|e| miette::miette!("{e}"))?;
    if !impossible.is_empty() {
        println!("X' is impossible on its own (it breaks {} state invariants):", impossible.len());
        for id in &impossible {
            if let Some(a) = monitor.assumption(*id) {
                println!("  {}: {}", where_(a), a.text);
            }
        }
    }
    if let (Some(path), Some(node)) = (&args.strategy, args.node) {
        let strategy = mend_synth::verify::parse_strategy_json(&read(path)?)
            .map_err(|e| miette::miette!("{}: {}", path.display(), e.0))?;
        let tracker = StrategyTracker::new(&l.spec.vars, &strategy).map_err(|e| miette::miette!("{e}"))?;
        let x = tracker.inputs(node).map_err(|e| miette::miette!("{e}"))?;
        let y = tracker.outputs(node).map_err(|e| miette::miette!("{e}"))?;
        if x != l.triplet.x || y != l.triplet.y {
            println!("note: the triplet's X and Y differ from node {node}'s state");
        }
        match tracker.successor(node, &l.triplet.x_next).map_err(|e| miette::miette!("{e}"))? {
            Some(next) => println!("strategy: node {node} -> node {next}"),
            None => println!("strategy: X' leaves the strategy (node {node} has no successor for it)"),
        }
    }
    Ok(())
}

pub fn relax_cmd(args: RelaxArgs) -> miette::Result<()> {
    let l = load(&args.spec, args.format, &args.triplet, args.controllable.as_deref())?;
    let monitor = Monitor::with_controllable(&l.spec, l.controllable.clone());
    let scope = if args.skill_finished { Some(Scope::Full) } else { None };
    let mut violated = Vec::new();
    monitor.check_into(&l.triplet, scope, &mut violated).map_err(|e| miette::miette!("{e}"))?;
    let r = relax(&l.spec, &violated, &l.triplet, &l.controllable, &RelaxOptions { rank: args.rank })
        .map_err(|e| miette::miette!("{e}"))?;
    let to: Format = match (args.to, &args.output) {
        (Some(f), _) => f.into(),
        (None, Some(p)) => Format::from_extension(p).unwrap_or(l.spec.format),
        (None, None) => l.spec.format,
    };
    let text = mend_logic::print(&r.spec, to).map_err(|e| miette::miette!("{e}"))?;
    match &args.output {
        Some(p) => crate::write_atomically(p, &text)?,
        None => print!("{text}"),
    }
    if r.relaxed.is_empty() {
        eprintln!("no assumption is violated: only [ENV_INIT] (and the goal order) changed");
    }
    for x in &r.relaxed {
        if let Some(a) = monitor.assumption(x.id) {
            let formula = if x.kind == mend_recover::Kind::Hard { 2 } else { 3 };
            eprintln!("relaxed {} (Formula {formula}): {}", where_(a), a.text);
        }
    }
    eprintln!("[ENV_INIT] is now the observed X' (Formula 4)");
    if r.rotation > 0 {
        eprintln!("system goals rotated: goal {} comes first", r.rotation + 1);
    }
    Ok(())
}

pub fn bench_monitor(spec: Option<&Path>) -> miette::Result<()> {
    let path = spec.map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from(DEFAULT_BENCH_SPEC));
    let spec = diag::load_spec(&path, None)?;
    let r = monitor_bench(&spec, &BenchOptions::default());
    println!("spec: {}", path.display());
    println!(
        "{} inputs, {} outputs; {} skill + {} hard assumptions; compiled in {:.1} us",
        r.inputs,
        r.outputs,
        r.skill_assumptions,
        r.hard_assumptions,
        r.compile_time.as_secs_f64() * 1e6
    );
    println!("{:<20} {:>9} {:>12} {:>14} {:>12}", "workload", "triplets", "ns/check", "checks/s", "violated/check");
    for w in &r.workloads {
        println!(
            "{:<20} {:>9} {:>12.1} {:>14.0} {:>12.2}",
            w.name,
            w.triplets,
            w.ns_per_check(),
            w.checks_per_second(),
            w.violations_per_check
        );
    }
    Ok(())
}
