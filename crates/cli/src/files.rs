//! Every file the CLI reads or writes goes through here, so each failure
//! names the file and keeps the operating system's reason as its cause.

use miette::{IntoDiagnostic, WrapErr};
use std::path::Path;

/// The contents of a text file.
pub fn read(path: &Path) -> miette::Result<String> {
    std::fs::read_to_string(path).into_diagnostic().wrap_err_with(|| format!("cannot read {}", path.display()))
}

/// The contents of a file, byte for byte (specs: the parser reports
/// invalid UTF-8 itself, with its position).
pub fn read_bytes(path: &Path) -> miette::Result<Vec<u8>> {
    std::fs::read(path).into_diagnostic().wrap_err_with(|| format!("cannot read {}", path.display()))
}

/// Writes a whole file atomically (`mend_run::atomic`): a failed run never
/// leaves a half-written spec behind.
pub fn write_atomically(path: &Path, text: &str) -> miette::Result<()> {
    mend_run::atomic::write_file_atomically(path, text.as_bytes())
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", path.display()))
}

/// Refuses outputs that would overwrite one of the command's inputs (or
/// another of its outputs): `--log` naming the scenario replaced the
/// scenario with a log. `outputs` are (flag, path) pairs.
pub fn refuse_overwriting(outputs: &[(&str, &Path)], inputs: &[&Path]) -> miette::Result<()> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        // A file that does not exist yet is no input; two new outputs are
        // the same when their names are.
        _ => a == b,
    };
    for (k, (flag, out)) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|i| same(out, i)) {
            return Err(miette::miette!(
                "{flag} {}: that is an input of this command ({}); write the output elsewhere",
                out.display(),
                input.display()
            ));
        }
        if let Some((other, _)) = outputs[..k].iter().find(|(_, o)| same(out, o)) {
            return Err(miette::miette!(
                "{flag} and {other} both name {}: give each output its own file",
                out.display()
            ));
        }
    }
    Ok(())
}
