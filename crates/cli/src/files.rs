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
