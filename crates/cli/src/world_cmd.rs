//! `mend compile` (scenario or env_repair folder -> spec) and `mend ground`
//! (poses -> input state).

use clap::Args;
use mend_world::{InputState, Poses, Scenario, WorldError};
use miette::{Diagnostic, NamedSource, SourceSpan};
use std::path::{Path, PathBuf};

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

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(mend::scenario))]
struct ScenarioDiagnostic {
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("{label}")]
    span: SourceSpan,
    label: String,
}

/// A world error, with the offending line shown when the file is readable.
fn report(e: WorldError) -> miette::Report {
    let (Some(file), Some(line)) = (&e.file, e.line) else {
        return miette::miette!("{e}");
    };
    let Ok(text) = std::fs::read_to_string(file) else {
        return miette::miette!("{e}");
    };
    let start: usize = text.split_inclusive('\n').take(line.saturating_sub(1)).map(str::len).sum();
    let len = text[start.min(text.len())..].lines().next().map_or(0, str::len);
    miette::Report::new(ScenarioDiagnostic {
        message: e.to_string(),
        src: NamedSource::new(file.clone(), text.clone()),
        span: (start.min(text.len()), len).into(),
        label: e.entry.clone().unwrap_or_else(|| "here".into()),
    })
}

fn load(path: &Path, base_dir: Option<&Path>) -> miette::Result<Scenario> {
    mend_world::load(path, base_dir).map_err(report)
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
    let scen = load(&args.input, args.base_dir.as_deref())?;
    let init = match &args.init {
        Some(text) => parse_init(&scen, text)?,
        None => scen.initial_state().map_err(report)?,
    };
    let compiled = mend_world::compile_at(&scen, &init).map_err(report)?;
    match &args.output {
        Some(path) => {
            write_atomically(path, &compiled.text)?;
            let s = compiled.spec.summary();
            eprintln!("wrote {}: {} inputs, {} skills", path.display(), s.inputs, s.outputs);
        }
        None => print!("{}", compiled.text),
    }
    Ok(())
}

pub fn ground(args: GroundArgs) -> miette::Result<()> {
    let scen = load(&args.scenario, args.base_dir.as_deref())?;
    let text = std::fs::read_to_string(&args.poses)
        .map_err(|e| miette::miette!("cannot read {}: {e}", args.poses.display()))?;
    let poses: Poses = serde_json::from_str(&text)
        .map_err(|e| miette::miette!("{}:{}:{}: {e}", args.poses.display(), e.line(), e.column()))?;
    let state = mend_world::inverse_ground(&scen, &poses).map_err(|e| {
        let lines: Vec<String> = e.problems.iter().map(|p| format!("  {p}")).collect();
        miette::miette!("{}: the poses do not ground to an input state:\n{}", args.poses.display(), lines.join("\n"))
    })?;
    if args.json {
        let v = serde_json::json!({ "true_inputs": state.true_inputs });
        println!("{v}");
    } else {
        // In [INPUT] order, so the output reads like the spec.
        for p in scen.propositions() {
            if state.is_true(&p.name) {
                println!("{}", p.name);
            }
        }
    }
    Ok(())
}

/// Writes via a temporary file and a rename, so a failed run never leaves a
/// half-written spec behind.
fn write_atomically(path: &Path, text: &str) -> miette::Result<()> {
    let tmp = path.with_extension("mend-tmp");
    std::fs::write(&tmp, text).map_err(|e| miette::miette!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| miette::miette!("cannot write {}: {e}", path.display()))
}
