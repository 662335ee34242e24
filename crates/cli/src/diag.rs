//! Turns library errors into miette diagnostics that point into the file.

use miette::{Diagnostic, NamedSource, SourceSpan};
use std::path::Path;

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(mend::parse))]
pub struct SourceError {
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("here")]
    span: SourceSpan,
}

/// A parse error shown with the offending line underlined; the message
/// also carries `file:line:column` for editors and scripts.
pub fn parse_error(e: &mend_logic::ParseError, bytes: &[u8]) -> miette::Report {
    let text = String::from_utf8_lossy(bytes).into_owned();
    let offset = e.offset.min(text.len());
    let len = e.len.min(text.len().saturating_sub(offset));
    miette::Report::new(SourceError {
        message: format!("{}:{}:{}: {}", e.file, e.line, e.column, e.message),
        src: NamedSource::new(e.file.clone(), text),
        span: (offset, len).into(),
    })
}

pub fn format_for(path: &Path, explicit: Option<mend_logic::Format>) -> miette::Result<mend_logic::Format> {
    if let Some(f) = explicit {
        return Ok(f);
    }
    mend_logic::detect_format(path).ok_or_else(|| {
        miette::miette!(
            "cannot tell the format of {} from its extension: expected .slugsin, .structuredslugs or .structuredslugsplus, or pass --format",
            path.display()
        )
    })
}

/// Reads and parses a spec, with diagnostics for every failure.
pub fn load_spec(path: &Path, explicit: Option<mend_logic::Format>) -> miette::Result<mend_logic::Spec> {
    let format = format_for(path, explicit)?;
    let bytes = std::fs::read(path).map_err(|e| miette::miette!("cannot read {}: {e}", path.display()))?;
    mend_logic::parse_bytes(&path.display().to_string(), &bytes, format).map_err(|e| parse_error(&e, &bytes))
}
