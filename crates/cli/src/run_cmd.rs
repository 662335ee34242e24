//! `mend run SCENARIO`: the paper's Algorithm 1 on the simulated workspace,
//! printing a readable timeline, with an optional event log and report.

use clap::Args;
use mend_run::{Event, EventKind, EventLog, RunOptions, RunStatus, SimRobot, TimelineOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct RunArgs {
    /// The scenario (`*.toml`).
    pub scenario: PathBuf,
    /// Write every event as JSON lines (flushed per event).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Write a self-contained HTML report of the run.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Stop after this much simulated time, seconds (default: the scenario's `max_time`).
    #[arg(long, conflicts_with = "cycles")]
    pub until_time: Option<f64>,
    /// Stop after this many completed task cycles.
    #[arg(long)]
    pub cycles: Option<u64>,
    /// Where the spec with every repair so far is written after each recovery
    /// (default: next to the log, `<log>.spec.structuredslugsplus`).
    #[arg(long)]
    pub spec_out: Option<PathBuf>,
    /// Seed of the simulator's random choices (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also print every observed step.
    #[arg(long)]
    pub verbose: bool,
}

/// Exit code 0: done; 2: unrecoverable; errors are 1 (through miette).
pub fn run(args: RunArgs) -> miette::Result<i32> {
    let scenario = mend_world::load(&args.scenario, None).map_err(|e| miette::miette!("{e}"))?;
    let mut sim_options = mend_sim::SimOptions::default();
    if let Some(seed) = args.seed {
        sim_options.seed = Some(seed);
    }
    let mut robot = SimRobot::new(&scenario, sim_options).map_err(|e| miette::miette!("the simulator: {e}"))?;
    let mut log = match &args.log {
        Some(p) => Some(EventLog::create(p).map_err(|e| miette::miette!("{e}"))?),
        None => None,
    };
    let spec_out =
        args.spec_out.clone().or_else(|| args.log.as_ref().map(|l| l.with_extension("spec.structuredslugsplus")));
    let options = RunOptions {
        until_time: args.until_time.unwrap_or(scenario.simulator.max_time),
        cycles: args.cycles,
        spec_out,
        ..RunOptions::default()
    };
    let mut events: Vec<Event> = Vec::new();
    let mut log_error = None;
    let shown = TimelineOptions { steps: args.verbose, poses: false };
    let mut emit = |t: f64, kind: EventKind| {
        let e = Event::new(t, kind);
        let line = mend_run::format_timeline_with(std::slice::from_ref(&e), shown);
        print!("{line}");
        if let Some(l) = log.as_mut() {
            if let Err(err) = l.write(&e) {
                log_error.get_or_insert(err);
            }
        }
        events.push(e);
    };
    emit(
        0.0,
        EventKind::RunStarted {
            scenario: scenario.name.clone(),
            scenario_file: Some(args.scenario.display().to_string()),
            spec: args.scenario.display().to_string(),
            seed: args.seed.unwrap_or(scenario.simulator.seed),
            format: mend_run::LOG_FORMAT,
        },
    );
    if let Some(p) = robot.base_pose() {
        emit(0.0, p);
    }
    let result = mend_run::run(&scenario, &mut robot, &options, &mut emit);
    if let Some(e) = log_error {
        return Err(miette::miette!("writing the log: {e}"));
    }
    if let Some(path) = &args.report {
        let html = mend_run::render_report(&scenario, &events);
        mend_run::write_atomically(path, &html).map_err(|e| miette::miette!("{e}"))?;
        eprintln!("report written to {}", path.display());
    }
    let summary = result.map_err(|e| miette::miette!("{e}"))?;
    let secs: Vec<String> = summary.recovery_seconds.iter().map(|s| format!("{:.0} ms", s * 1e3)).collect();
    println!(
        "{} violation(s), {} recovery(ies) [{}], {} task cycle(s)",
        summary.violations,
        summary.recovery_seconds.len(),
        secs.join(", "),
        summary.cycles
    );
    Ok(match summary.status {
        RunStatus::Done | RunStatus::TimeLimit => 0,
        RunStatus::Unrecoverable(_) => 2,
    })
}
