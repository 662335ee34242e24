//! Line-level reading shared by all formats: trimming, comments, section
//! headers, and positions for errors.

use crate::error::{line_col, ParseError};
use crate::spec::Section;
use crate::vars::VarKind;

/// Deepest formula accepted (the deepest in Slugs' own examples is 55).
/// The limit keeps adversarial input from exhausting the stack in the
/// parsers and in every recursive pass over formulas.
pub const MAX_DEPTH: usize = 1000;

/// One physical line: 1-based number, byte offset of its trimmed start in
/// the file, and the trimmed text.
#[derive(Clone, Copy, Debug)]
pub struct Line<'a> {
    pub number: u32,
    pub offset: usize,
    pub text: &'a str,
}

pub fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    let mut offset = 0usize;
    text.split('\n').enumerate().map(move |(i, raw)| {
        let start = offset;
        offset += raw.len() + 1;
        let lead = raw.len() - raw.trim_start().len();
        Line { number: i as u32 + 1, offset: start + lead, text: raw.trim() }
    })
}

/// What a header switches to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Header {
    Vars(VarKind),
    Formulas(Section),
}

pub fn header(text: &str) -> Option<Header> {
    match text {
        "[INPUT]" | "[OBSERVABLE_INPUT]" | "[UNOBSERVABLE_INPUT]" | "[CONTROLLABLE_INPUT]" => {
            Some(Header::Vars(VarKind::Input))
        }
        "[OUTPUT]" => Some(Header::Vars(VarKind::Output)),
        _ => Section::from_header(text).map(Header::Formulas),
    }
}

/// Builds errors with positions in one file.
#[derive(Clone, Copy)]
pub struct Errors<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Errors<'_> {
    pub fn at(&self, offset: usize, len: usize, message: impl Into<String>) -> ParseError {
        let (line, column) = line_col(self.text, offset);
        ParseError { file: self.file.to_string(), line, column, offset, len: len.max(1), message: message.into() }
    }
}

/// A Boolean variable name as a file may declare it: one word, no primes
/// (a prime means "next"), nothing that would read as an operator.
pub fn check_var_name(name: &str, allow_at: bool) -> Result<(), String> {
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return Err("expected a variable name".into());
    };
    if !(first.is_ascii_alphabetic() || first == '_' || (allow_at && first == '.')) {
        return Err(format!("`{name}` is not a valid variable name: expected a letter or `_` first"));
    }
    for c in name.chars() {
        let ok = c.is_ascii_alphanumeric() || c == '_' || c == '.' || (allow_at && c == '@');
        if !ok {
            return Err(format!(
                "`{name}` is not a valid variable name: `{c}` may not appear in a name (letters, digits, `_` and `.` may)"
            ));
        }
    }
    Ok(())
}

/// Names that are operators or keywords in structuredslugs and so cannot be
/// variables there.
pub const KEYWORDS: [&str; 10] =
    ["X", "F", "G", "U", "W", "FALSE", "TRUE", "next", "LEASTSIGNIFICANTBITOVERWRITES", "R"];

/// Deepest parenthesis / unary-operator nesting the infix parser follows
/// (it recurses; the formula-depth limit above still applies to chains).
pub const MAX_NESTING: usize = 200;

/// What one format does with the lines the shared section walk hands it.
pub trait SectionReader {
    /// The section a header line switches to, or why this format refuses it.
    fn header(&self, text: &str) -> Result<Header, String>;
    /// A `#` comment inside a formula section.
    fn comment(&mut self, section: Section, text: &str);
    /// A line of an `[INPUT]` or `[OUTPUT]` section.
    fn declaration(&mut self, err: &Errors, kind: VarKind, line: &Line) -> Result<(), ParseError>;
    /// A line of a formula section.
    fn formula(&mut self, err: &Errors, section: Section, line: &Line) -> Result<(), ParseError>;
}

/// Walks a spec's lines, the part every format shares: blank lines are
/// skipped, comments outside formula sections dropped, headers switch the
/// section, and text before any header (or a file without one) is an error.
pub fn read_sections(err: &Errors, reader: &mut impl SectionReader) -> Result<(), ParseError> {
    let mut current: Option<Header> = None;
    for line in lines(err.text) {
        if line.text.is_empty() {
            continue;
        }
        if line.text.starts_with('#') {
            if let Some(Header::Formulas(s)) = current {
                reader.comment(s, line.text);
            }
            continue;
        }
        if line.text.starts_with('[') {
            let h = reader.header(line.text).map_err(|m| err.at(line.offset, line.text.len(), m))?;
            current = Some(h);
            continue;
        }
        match current {
            None => {
                return Err(err.at(
                    line.offset,
                    line.text.len(),
                    "text before the first section: expected a section header such as [INPUT]",
                ))
            }
            Some(Header::Vars(kind)) => reader.declaration(err, kind, &line)?,
            Some(Header::Formulas(section)) => reader.formula(err, section, &line)?,
        }
    }
    if current.is_none() {
        return Err(err.at(0, 1, "empty specification: expected a section header such as [INPUT]"));
    }
    Ok(())
}
