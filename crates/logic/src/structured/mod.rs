//! structuredslugs and structuredslugsplus readers: infix formulas with
//! Slugs' precedence, integer variables (in both formats, as env_repair's
//! own structuredslugsplus files use them), double primes and the repair
//! sections.

use crate::error::ParseError;
use crate::formula::{CmpOp, Formula, IntExpr};
use crate::lines::{check_var_name, header, read_sections, Errors, Header, Line, SectionReader, KEYWORDS};
use crate::slugsin;
use crate::spec::{Format, Origin, Section, Spec};
use crate::vars::{IntId, Symbol, VarKind, VarTable};

mod infix;

/// Reads structuredslugs (`plus` false) or structuredslugsplus (`plus`
/// true). `file` only names the source in errors.
pub fn parse(file: &str, text: &str, plus: bool) -> Result<Spec, ParseError> {
    let err = Errors { file, text };
    let format = if plus { Format::StructuredSlugsPlus } else { Format::StructuredSlugs };
    let mut reader = StructuredReader { spec: Spec::new(VarTable::new(), format), plus };
    read_sections(&err, &mut reader)?;
    let mut spec = reader.spec;
    add_range_constraints(&mut spec);
    Ok(spec)
}

/// The spec being read and which of the two structured formats it is.
struct StructuredReader {
    spec: Spec,
    plus: bool,
}

impl SectionReader for StructuredReader {
    fn header(&self, text: &str) -> Result<Header, String> {
        // The repair sections are accepted in both structured formats,
        // as env_repair's compiler accepts them.
        header(text).ok_or_else(|| {
            let known = "[INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [ENV_TRANS_HARD] [SYS_TRANS] [SYS_TRANS_HARD] [ENV_LIVENESS] [SYS_LIVENESS] [CHANGE_CONS] [NOT_ALLOWED_REPAIR] [CHANGE_REPAIR_CONS]";
            format!("unknown section {text}: expected one of {known}")
        })
    }

    fn comment(&mut self, section: Section, text: &str) {
        self.spec.push_comment(section, text);
    }

    fn declaration(&mut self, err: &Errors, kind: VarKind, line: &Line) -> Result<(), ParseError> {
        declare(err, &mut self.spec.vars, kind, line)
    }

    fn formula(&mut self, err: &Errors, section: Section, line: &Line) -> Result<(), ParseError> {
        let vars = &self.spec.vars;
        let f = if !self.plus && (line.text.contains('$') || looks_like_slugsin(vars, line.text)) {
            slugsin::parse_formula(err, vars, section, line)?
        } else {
            infix::parse_line(err, vars, section, line)?
        };
        self.spec.push(section, f, Origin::Source { line: line.number, text: line.text.to_string() });
        Ok(())
    }
}

/// Slugs' compiler limits integers whose range is not a power of two:
/// inputs in ENV_INIT and ENV_TRANS (primed), outputs in SYS_INIT and SYS_TRANS.
pub fn add_range_constraints(spec: &mut Spec) {
    let limits: Vec<(IntId, VarKind, String, u64)> = spec
        .vars
        .ints()
        .filter(|(_, v)| v.needs_range_constraint())
        .map(|(id, v)| (id, v.kind, v.name.clone(), v.max))
        .collect();
    for (int, kind, name, max) in limits {
        let (init, trans) = match kind {
            VarKind::Input => (Section::EnvInit, Section::EnvTrans),
            VarKind::Output => (Section::SysInit, Section::SysTrans),
        };
        for (section, primes) in [(trans, 1u8), (init, 0u8)] {
            let f = Formula::cmp(CmpOp::Le, IntExpr::Var { int, primes }, IntExpr::Lit(max));
            spec.push(section, f, Origin::RangeLimit { name: name.clone(), primed: primes == 1 });
        }
    }
}

/// One declaration line: `name`, or `name:MIN...MAX` (both structured
/// formats: env_repair's own structuredslugsplus files declare integers).
fn declare(err: &Errors, vars: &mut VarTable, kind: VarKind, line: &Line) -> Result<(), ParseError> {
    let (text, offset) = (line.text, line.offset);
    let dup =
        |d: crate::vars::DuplicateName| err.at(offset, text.len(), format!("variable `{}` is declared twice", d.0));
    if let Some((name, range)) = text.split_once(':') {
        let name = name.trim();
        check_decl_name(err, name, offset)?;
        let range_at = offset + text.find(':').map_or(0, |i| i + 1);
        let bad = |m: String| err.at(range_at, text.len() + offset - range_at, m);
        let Some((lo, hi)) = range.split_once("...") else {
            return Err(bad(format!("bad integer range `{}`: expected MIN...MAX, e.g. `x:0...7`", range.trim())));
        };
        let parse_bound = |s: &str| -> Result<u64, ParseError> {
            let s = s.trim();
            if s.starts_with('-') {
                return Err(bad(format!(
                    "bad integer range: negative bound `{s}` (Slugs supports ranges of non-negative integers only)"
                )));
            }
            s.parse::<u64>().map_err(|_| bad(format!("bad integer range: `{s}` is not a non-negative integer")))
        };
        let (min, max) = (parse_bound(lo)?, parse_bound(hi)?);
        if max < min {
            return Err(bad(format!("bad integer range {min}...{max}: the maximum is below the minimum")));
        }
        if max - min >= 1 << 20 {
            return Err(bad(format!("integer range {min}...{max} is too wide (more than 2^20 values)")));
        }
        vars.add_int(name, kind, min, max, line.number).map_err(dup)?;
    } else {
        check_decl_name(err, text, offset)?;
        vars.add_bool(text, kind, line.number).map_err(dup)?;
    }
    Ok(())
}

fn check_decl_name(err: &Errors, name: &str, offset: usize) -> Result<(), ParseError> {
    if name.contains(char::is_whitespace) {
        return Err(err.at(offset, name.len(), format!("expected one variable per line, found `{name}`")));
    }
    if name.contains('\'') {
        return Err(err.at(
            offset,
            name.len(),
            format!("`{name}`: a declared name may not contain a prime (a prime means the next value)"),
        ));
    }
    if KEYWORDS.contains(&name) {
        return Err(err.at(
            offset,
            name.len(),
            format!("`{name}` is a keyword of structuredslugs and cannot name a variable"),
        ));
    }
    check_var_name(name, false).map_err(|m| err.at(offset, name.len(), m))
}

/// Slugs' compiler passes lines through unchanged when they already are
/// slugsin: only `! & | ^ 0 1` and declared Booleans, and a well-formed
/// prefix expression.
fn looks_like_slugsin(vars: &VarTable, line: &str) -> bool {
    let mut depth: i64 = 0;
    for tok in line.split_whitespace().rev() {
        match tok {
            "!" => {
                if depth < 1 {
                    return false;
                }
            }
            "&" | "|" | "^" => {
                if depth < 2 {
                    return false;
                }
                depth -= 1;
            }
            "0" | "1" => depth += 1,
            name => match vars.lookup(name.trim_end_matches('\'')) {
                Some(Symbol::Bool(_)) => depth += 1,
                _ => return false,
            },
        }
    }
    depth == 1
}
