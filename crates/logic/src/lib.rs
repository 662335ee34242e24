//! mend-logic: the shared vocabulary of mend. Formulas over current, next
//! and next-next variables, the variable table (with Slugs' integer
//! encoding), the [`Spec`] with every section of slugsin, structuredslugs
//! and structuredslugsplus, parsers and printers for the three formats, and
//! fast direct evaluation of formulas on bit-vector assignments.

#![warn(missing_docs)]

pub mod error;
pub mod eval;
pub mod formula;
mod lines;
pub mod print;
pub mod slugsin;
pub mod spec;
pub mod structured;
pub mod vars;

pub use error::{excerpt, Excerpt, ParseError, ReadError};
pub use eval::{Assignment, Compiled};
pub use formula::{BinOp, CmpOp, Formula, IntExpr, Lit, Node, NodeMap, NodeSet};
pub use print::PrintError;
pub use spec::{Entry, Format, Origin, Section, Spec, SpecFormula, Summary};
pub use vars::{IntId, IntVar, Symbol, VarId, VarKind, VarTable};

use std::path::Path;

/// Parses text in the given format. `file` only names the source in errors.
pub fn parse_str(file: &str, text: &str, format: Format) -> Result<Spec, ParseError> {
    match format {
        Format::Slugsin => slugsin::parse(file, text),
        Format::StructuredSlugs => structured::parse(file, text, false),
        Format::StructuredSlugsPlus => structured::parse(file, text, true),
    }
}

/// Parses raw bytes, reporting invalid UTF-8 with its position.
pub fn parse_bytes(file: &str, bytes: &[u8], format: Format) -> Result<Spec, ParseError> {
    let text = error::decode_utf8(file, bytes)?;
    parse_str(file, &text, format)
}

/// The format named by a file's extension, for error messages and CLIs.
pub fn detect_format(path: &Path) -> Option<Format> {
    Format::from_extension(path)
}

/// Reads and parses a spec file. `format` overrides the extension.
pub fn read_spec(path: &Path, format: Format) -> Result<Spec, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io { path: path.to_path_buf(), source })?;
    Ok(parse_bytes(&path.display().to_string(), &bytes, format)?)
}

/// Writes a spec in a format.
pub fn print(spec: &Spec, format: Format) -> Result<String, PrintError> {
    match format {
        Format::Slugsin => Ok(slugsin::print(spec)),
        Format::StructuredSlugs | Format::StructuredSlugsPlus => print::print_structured(spec),
    }
}
