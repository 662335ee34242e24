//! `mend compile` (scenario or env_repair folder -> spec), `mend ground`
//! (poses -> input state) and `mend gen` (a generated grid workspace).

use crate::diag::{load_scenario, world_error};
use crate::files;
use clap::Args;
use mend_world::{InputState, Poses, Scenario};
use miette::{IntoDiagnostic, WrapErr};
use std::path::PathBuf;

#[derive(Args)]
pub struct CompileArgs {
    /// A scenario (`*.toml`) or an env_repair `files.json`.
    pub input: PathBuf,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Folder env_repair's relative paths in `files.json` start from (its
    /// `scripts/` folder; default: the working folder, then the folder of
    /// `files.json`).
    #[arg(long)]
    pub base_dir: Option<PathBuf>,
    /// The initial input state, as the comma-separated inputs that are true
    /// (`--init ''`: all false). Default: the scenario's initial state.
    #[arg(long)]
    pub init: Option<String>,
}

/// `mend gen`: a grid workspace as scenario TOML.
#[derive(Args)]
pub struct GenArgs {
    /// Cells along x; the robot shuttles along row 0.
    #[arg(long)]
    pub width: usize,
    /// Rows of cells (1: a corridor).
    #[arg(long, default_value_t = 2)]
    pub height: usize,
    /// Static obstacles, parked off the route (in a corridor, each in a side room).
    #[arg(long, default_value_t = 0)]
    pub obstacles: usize,
    /// Objects carried back and forth between a table at each end of the route.
    #[arg(long, default_value_t = 0)]
    pub carried: usize,
    /// Disturbances that move an obstacle onto the route in use (at most one per obstacle).
    #[arg(long, default_value_t = 0)]
    pub blockages: usize,
    /// A table inside the grid covering cells X..X+W by Y..Y+H (off row 0),
    /// which the robot drives around: `--table-hole 1,1,2,2`.
    #[arg(long, value_name = "X,Y,W,H", value_delimiter = ',')]
    pub table_hole: Option<Vec<usize>>,
    /// In a corridor, a side room above corridor cells FROM..=TO, open to
    /// the corridor: a detour around a blockage between them.
    #[arg(long, value_name = "FROM,TO", value_delimiter = ',')]
    pub side_room: Option<Vec<usize>>,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn generate(args: GenArgs) -> miette::Result<()> {
    use mend_world::generate::{GridWorkspace, Hole, SideRoom};
    let table_hole = match args.table_hole.as_deref() {
        None => None,
        Some(&[x, y, width, height]) => Some(Hole { x, y, width, height }),
        Some(v) => return Err(miette::miette!("--table-hole takes X,Y,W,H (four numbers), not {} of them", v.len())),
    };
    let side_room = match args.side_room.as_deref() {
        None => None,
        Some(&[from, to]) => Some(SideRoom { from, to }),
        Some(v) => return Err(miette::miette!("--side-room takes FROM,TO (two numbers), not {} of them", v.len())),
    };
    let w = GridWorkspace {
        width: args.width,
        height: args.height,
        obstacles: args.obstacles,
        carried: args.carried,
        blockages: args.blockages,
        table_hole,
        side_room,
    };
    let text = w.to_toml().map_err(world_error)?;
    match args.output {
        Some(path) => files::write_atomically(&path, &text),
        None => {
            out!("{text}");
            Ok(())
        }
    }
}

#[derive(Args)]
pub struct GroundArgs {
    /// A scenario (`*.toml`) or an env_repair `files.json`.
    pub scenario: PathBuf,
    /// Poses as JSON: `{"objects": {"robot": [5, 1], ...}, "ee": [x, y, z], "user_inputs": {"empty": true}}`.
    #[arg(long)]
    pub poses: PathBuf,
    /// Print the input state as JSON (`{"true_inputs": [...]}`).
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub base_dir: Option<PathBuf>,
}

fn parse_init(scen: &Scenario, text: &str) -> miette::Result<InputState> {
    let names: Vec<&str> = text.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
    let known: Vec<String> = scen.propositions().into_iter().map(|p| p.name).collect();
    for n in &names {
        if !known.iter().any(|k| k == n) {
            return Err(miette::miette!("--init: `{n}` is not an input of {}", scen.name));
        }
    }
    Ok(InputState::from_true(names))
}

pub fn compile(args: CompileArgs) -> miette::Result<()> {
    let scen = load_scenario(&args.input, args.base_dir.as_deref())?;
    let init = match &args.init {
        Some(text) => parse_init(&scen, text)?,
        None => scen.initial_state().map_err(world_error)?,
    };
    let compiled = mend_world::compile_at(&scen, &init).map_err(world_error)?;
    match &args.output {
        Some(path) => {
            files::refuse_overwriting(&[("-o", path)], &[args.input.as_path()])?;
            files::write_atomically(path, &compiled.text)?;
            let s = compiled.spec.summary();
            eprintln!("wrote {}: {} inputs, {} skills", path.display(), s.inputs, s.outputs);
        }
        None => out!("{}", compiled.text),
    }
    Ok(())
}

pub fn ground(args: GroundArgs) -> miette::Result<()> {
    let scen = load_scenario(&args.scenario, args.base_dir.as_deref())?;
    let text = files::read(&args.poses)?;
    let poses: Poses = serde_json::from_str(&text).or_else(|e: serde_json::Error| {
        let at = format!("{}:{}:{}", args.poses.display(), e.line(), e.column());
        Err(e).into_diagnostic().wrap_err(at)
    })?;
    let state = mend_world::inverse_ground(&scen, &poses).map_err(|e| {
        let lines: Vec<String> = e.problems.iter().map(|p| format!("  {p}")).collect();
        miette::miette!("{}: the poses do not ground to an input state:\n{}", args.poses.display(), lines.join("\n"))
    })?;
    if args.json {
        let v = serde_json::json!({ "true_inputs": state.true_inputs });
        outln!("{v}");
    } else {
        // In [INPUT] order, so the output reads like the spec.
        for p in scen.propositions() {
            if state.is_true(&p.name) {
                outln!("{}", p.name);
            }
        }
    }
    Ok(())
}
