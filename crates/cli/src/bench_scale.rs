//! `mend bench scale`: generated workspaces of growing size, each compiled,
//! synthesized and run in child processes with a time limit, as a table and
//! a log-log chart (time and peak BDD nodes against floor regions), so that
//! the growth curve is seen, not one point.

use crate::{bench_cmd, child, files};
use mend_world::generate::GridWorkspace;
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// Which workspaces to grow.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Family {
    /// A one-row corridor of N cells.
    Corridor,
    /// An N x 2 grid, a cone in row 1 moved onto row 0 while the robot drives.
    Strip,
    /// An N x N grid with 3 static obstacles, one object carried between two
    /// tables and 3 blockages of the route in use.
    Warehouse,
}

impl Family {
    /// The name as written on the command line.
    fn name(self) -> &'static str {
        match self {
            Family::Corridor => "corridor",
            Family::Strip => "strip",
            Family::Warehouse => "warehouse",
        }
    }

    fn workspace(self, n: usize) -> GridWorkspace {
        match self {
            Family::Corridor => GridWorkspace::grid(n, 1),
            Family::Strip => GridWorkspace { obstacles: 1, blockages: 1, ..GridWorkspace::grid(n, 2) },
            Family::Warehouse => GridWorkspace {
                obstacles: 3,
                carried: 1,
                blockages: 3.min(n.saturating_sub(2)),
                ..GridWorkspace::grid(n, n)
            },
        }
    }
}

/// `mend bench scale` arguments.
#[derive(clap::Args)]
pub struct ScaleArgs {
    /// The family of workspaces.
    #[arg(long, value_enum, default_value = "strip")]
    pub family: Family,
    /// The sizes N, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "5,10,20,40")]
    pub sizes: Vec<usize>,
    /// Task cycles of each `mend run` (0: no run, compile and synthesis only).
    #[arg(long, default_value_t = 3)]
    pub cycles: usize,
    /// Seconds each stage of each size may take (each runs in its own process, killed at the limit).
    #[arg(long, default_value_t = 60.0, value_parser = crate::numbers::seconds)]
    pub timeout: f64,
    /// Folder for the generated scenarios, specs and logs (default: a fresh one under the system's temp folder).
    #[arg(long, value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Write the chart (self-contained SVG) here.
    #[arg(long, value_name = "FILE.svg")]
    pub chart: Option<PathBuf>,
}

/// One size's figures.
struct Row {
    regions: usize,
    inputs: usize,
    compile: Stage,
    synth: Stage,
    peak: u64,
    run: Stage,
    /// How the run ended, when it did not complete its cycles in time.
    run_note: String,
    recoveries: Vec<RecoveryFigures>,
}

/// One recovery of a run, as its log tells it.
#[derive(Default)]
struct RecoveryFigures {
    /// Stage wall times, milliseconds, in pipeline order.
    relax: Option<f64>,
    realizability: Option<f64>,
    repair: Option<f64>,
    resynthesis: Option<f64>,
    verify: Option<f64>,
    /// Each new skill as `name: step, step, ...`.
    new_skills: Vec<String>,
}

impl RecoveryFigures {
    fn total_ms(&self) -> f64 {
        [self.relax, self.realizability, self.repair, self.resynthesis, self.verify].iter().flatten().sum()
    }
}

/// The recoveries logged in `log` (none when it cannot be read: the run
/// failed before writing it, and its row says why).
fn recoveries_of(log: &Path) -> Vec<RecoveryFigures> {
    let Ok(contents) = mend_run::read_log(log) else { return Vec::new() };
    let mut out = Vec::new();
    let mut skills = Vec::new();
    for e in contents.events {
        match e.kind {
            mend_run::EventKind::Repair { new_skills, .. } => {
                skills = new_skills.iter().map(|k| format!("{}: {}", k.name, k.path.join(", "))).collect();
            }
            mend_run::EventKind::RecoveryTimings {
                relax_ms,
                realizability_ms,
                repair_ms,
                resynthesis_ms,
                verify_ms,
            } => {
                out.push(RecoveryFigures {
                    relax: relax_ms,
                    realizability: realizability_ms,
                    repair: repair_ms,
                    resynthesis: resynthesis_ms,
                    verify: verify_ms,
                    new_skills: std::mem::take(&mut skills),
                });
            }
            _ => {}
        }
    }
    out
}

fn ms_cell(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.1}")).unwrap_or_else(|| "-".into())
}

/// A stage's wall time, or why it has none.
enum Stage {
    Done(f64),
    Failed(String),
    Skipped,
}

impl Stage {
    fn of(done: &child::Finished) -> Stage {
        match done.status {
            None => Stage::Failed("TIMEOUT".into()),
            Some(_) if done.succeeded() => Stage::Done(done.seconds),
            Some(s) => Stage::Failed(format!("exit {}: {}", s.code().unwrap_or(-1), done.first_error_line())),
        }
    }

    fn seconds(&self) -> Option<f64> {
        match self {
            Stage::Done(s) => Some(*s),
            _ => None,
        }
    }

    fn cell(&self) -> String {
        match self {
            Stage::Done(s) => format!("{s:.3}"),
            Stage::Failed(why) => why.chars().take(40).collect(),
            Stage::Skipped => "-".into(),
        }
    }
}

pub fn run(args: &ScaleArgs) -> miette::Result<()> {
    let exe = std::env::current_exe().into_diagnostic().wrap_err("cannot find the mend executable")?;
    let dir = match &args.keep {
        Some(d) => d.clone(),
        None => std::env::temp_dir().join(format!("mend-bench-scale-{}", std::process::id())),
    };
    std::fs::create_dir_all(&dir).into_diagnostic().wrap_err_with(|| format!("cannot create {}", dir.display()))?;
    let limit = Duration::from_secs_f64(args.timeout.max(0.0));
    outln!(
        "{:>6} {:>8} {:>8} {:>10} {:>10} {:>11} {:>10} {:>11} {:>9}  note",
        "N",
        "regions",
        "inputs",
        "compile s",
        "synth s",
        "peak nodes",
        "run s",
        "recoveries",
        "max ms"
    );
    let mut rows = Vec::new();
    for &n in &args.sizes {
        let row = measure(&exe, &dir, args, args.family.workspace(n), limit)?;
        let slowest = row.recoveries.iter().map(RecoveryFigures::total_ms).reduce(f64::max);
        outln!(
            "{n:>6} {:>8} {:>8} {:>10} {:>10} {:>11} {:>10} {:>11} {:>9}  {}",
            row.regions,
            row.inputs,
            row.compile.cell(),
            row.synth.cell(),
            row.peak,
            row.run.cell(),
            row.recoveries.len(),
            ms_cell(slowest),
            row.run_note
        );
        rows.push(row);
    }
    print_recoveries(&args.sizes, &rows);
    outln!("(scenarios, specs and logs in {})", dir.display());
    if let Some(path) = &args.chart {
        files::write_atomically(path, &chart(args.family, &rows))?;
        outln!("chart written to {}", path.display());
    }
    Ok(())
}

fn measure(exe: &Path, dir: &Path, args: &ScaleArgs, w: GridWorkspace, limit: Duration) -> miette::Result<Row> {
    let toml = w.to_toml().into_diagnostic()?;
    let scenario = dir.join(format!("{}.toml", w.name()));
    let inputs = mend_world::parse_scenario(&scenario.display().to_string(), &toml)
        .into_diagnostic()
        .wrap_err("the generated scenario does not load")?
        .propositions()
        .len();
    let spec = dir.join(format!("{}.structuredslugsplus", w.name()));
    files::write_atomically(&scenario, &toml)?;
    let mut compile = Command::new(exe);
    compile.arg("compile").arg(&scenario).arg("-o").arg(&spec);
    let compiled = child::run(compile, limit)?;
    let mut row = Row {
        regions: w.floor_regions(),
        inputs,
        compile: Stage::of(&compiled),
        synth: Stage::Skipped,
        peak: 0,
        run: Stage::Skipped,
        run_note: String::new(),
        recoveries: Vec::new(),
    };
    if row.compile.seconds().is_none() {
        return Ok(row);
    }
    let mut synth = Command::new(exe);
    synth.arg("synth").arg("--cooperativeGR1Strategy").arg("--timings").arg(&spec);
    let solved = child::run(synth, limit)?;
    row.peak = bench_cmd::peak_nodes(&solved.stderr);
    row.synth = match bench_cmd::synth_verdict(&solved).as_str() {
        "realizable" => Stage::Done(solved.seconds),
        other => Stage::Failed(other.to_string()),
    };
    if args.cycles == 0 || row.synth.seconds().is_none() {
        return Ok(row);
    }
    let log = dir.join(format!("{}.jsonl", w.name()));
    let mut run = Command::new(exe);
    run.arg("run").arg(&scenario).arg("--cycles").arg(args.cycles.to_string());
    run.arg("--log").arg(&log);
    let ran = child::run(run, limit)?;
    row.run = Stage::of(&ran);
    row.recoveries = recoveries_of(&log);
    // The summary line, e.g. `run finished: ok, 3 cycles completed`.
    row.run_note = ran
        .stdout
        .lines()
        .chain(ran.stderr.lines())
        .filter(|l| l.contains("run finished"))
        .map(|l| l.trim().to_string())
        .next_back()
        .unwrap_or_else(|| if ran.status.is_none() { "run killed at the limit".into() } else { String::new() });
    Ok(row)
}

/// Each recovery's stage times and new skills, size by size.
fn print_recoveries(sizes: &[usize], rows: &[Row]) {
    if rows.iter().all(|r| r.recoveries.is_empty()) {
        return;
    }
    outln!();
    outln!(
        "{:>6} {:>3} {:>9} {:>9} {:>9} {:>9} {:>9}  new skills",
        "N",
        "#",
        "relax ms",
        "check ms",
        "repair ms",
        "synth ms",
        "verify ms"
    );
    for (n, row) in sizes.iter().zip(rows) {
        for (i, r) in row.recoveries.iter().enumerate() {
            outln!(
                "{n:>6} {:>3} {:>9} {:>9} {:>9} {:>9} {:>9}  {}",
                i + 1,
                ms_cell(r.relax),
                ms_cell(r.realizability),
                ms_cell(r.repair),
                ms_cell(r.resynthesis),
                ms_cell(r.verify),
                if r.new_skills.is_empty() { "-".to_string() } else { r.new_skills.join("; ") }
            );
        }
    }
}

/// Log-log chart: compile + synthesis and the whole run against floor
/// regions, and peak BDD nodes on the right axis' own panel.
fn chart(family: Family, rows: &[Row]) -> String {
    let time: Vec<(f64, f64)> =
        rows.iter().filter_map(|r| Some((r.regions as f64, r.compile.seconds()? + r.synth.seconds()?))).collect();
    let run: Vec<(f64, f64)> = rows.iter().filter_map(|r| Some((r.regions as f64, r.run.seconds()?))).collect();
    let recovery: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            Some((r.regions as f64, r.recoveries.iter().map(RecoveryFigures::total_ms).reduce(f64::max)? / 1000.0))
        })
        .collect();
    let nodes: Vec<(f64, f64)> =
        rows.iter().filter(|r| r.peak > 0).map(|r| (r.regions as f64, r.peak as f64)).collect();
    let left = panel(
        0.0,
        "seconds",
        &[
            ("compile + synthesis", "#1f77b4", &time),
            ("mend run", "#d62728", &run),
            ("slowest recovery", "#9467bd", &recovery),
        ],
    );
    let right = panel(480.0, "peak BDD nodes", &[("synthesis", "#2ca02c", &nodes)]);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"960\" height=\"400\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <text x=\"480\" y=\"20\" text-anchor=\"middle\" font-size=\"15\">mend bench scale --family {}: against floor regions (log-log)</text>\n{left}{right}</svg>\n",
        family.name()
    )
}

/// A line of a chart: its name, colour and points.
type Series<'a> = (&'a str, &'a str, &'a [(f64, f64)]);

/// One log-log panel, 480 px wide, at `dx`.
fn panel(dx: f64, y_label: &str, series: &[Series<'_>]) -> String {
    let points: Vec<(f64, f64)> =
        series.iter().flat_map(|s| s.2.iter().copied()).filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
    let mut out = String::new();
    let (x0, y0, w, h) = (dx + 70.0, 50.0, 380.0, 280.0);
    out.push_str(&format!(
        "<rect x=\"{x0}\" y=\"{y0}\" width=\"{w}\" height=\"{h}\" fill=\"none\" stroke=\"#888\"/>\n"
    ));
    out.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">floor regions</text>\n",
        x0 + w / 2.0,
        y0 + h + 35.0
    ));
    out.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 {} {})\">{y_label}</text>\n",
        dx + 18.0,
        y0 + h / 2.0,
        dx + 18.0,
        y0 + h / 2.0
    ));
    if points.is_empty() {
        out.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">no data</text>\n",
            x0 + w / 2.0,
            y0 + h / 2.0
        ));
        return out;
    }
    let decades = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
        (lo.log10().floor(), hi.log10().ceil().max(lo.log10().floor() + 1.0))
    };
    let (xl, xh) = decades(&mut points.iter().map(|p| p.0));
    let (yl, yh) = decades(&mut points.iter().map(|p| p.1));
    let px = |x: f64| x0 + (x.log10() - xl) / (xh - xl) * w;
    let py = |y: f64| y0 + h - (y.log10() - yl) / (yh - yl) * h;
    for d in xl as i32..=xh as i32 {
        let x = px(10f64.powi(d));
        out.push_str(&format!("<line x1=\"{x:.1}\" y1=\"{y0}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#eee\"/>\n", y0 + h));
        out.push_str(&format!("<text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">1e{d}</text>\n", y0 + h + 16.0));
    }
    for d in yl as i32..=yh as i32 {
        let y = py(10f64.powi(d));
        out.push_str(&format!("<line x1=\"{x0}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#eee\"/>\n", x0 + w));
        out.push_str(&format!("<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">1e{d}</text>\n", x0 - 6.0, y + 4.0));
    }
    for (i, (name, colour, pts)) in series.iter().enumerate() {
        let path: Vec<String> = pts.iter().map(|(x, y)| format!("{:.1},{:.1}", px(*x), py(*y))).collect();
        out.push_str(&format!(
            "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" points=\"{}\"/>\n",
            path.join(" ")
        ));
        for (x, y) in pts.iter() {
            out.push_str(&format!("<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{colour}\"/>\n", px(*x), py(*y)));
        }
        let ly = y0 + 16.0 + 16.0 * i as f64;
        out.push_str(&format!("<text x=\"{}\" y=\"{ly}\" fill=\"{colour}\">{name}</text>\n", x0 + 10.0));
    }
    out
}
