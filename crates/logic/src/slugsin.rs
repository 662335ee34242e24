//! slugsin: Slugs' native format (prefix notation, `$ n ...` / `? i` memory
//! buffers), reader and writer.

use crate::error::ParseError;
use crate::formula::{BinOp, Formula, Lit, Node};
use crate::lines::{check_var_name, header, read_sections, Errors, Header, Line, SectionReader};
use crate::print::{write_primed, write_section};
use crate::spec::{Format, Origin, Section, Spec};
use crate::vars::{Symbol, VarId, VarKind, VarTable};
use crate::NodeMap;
use std::convert::Infallible;
use std::fmt::Write;

mod prefix;

pub(crate) use prefix::parse_formula;

/// Reads slugsin. `file` only names the source in errors.
pub fn parse(file: &str, text: &str) -> Result<Spec, ParseError> {
    let err = Errors { file, text };
    let mut reader = SlugsinReader { spec: Spec::new(VarTable::new(), Format::Slugsin), pending_limit: None };
    read_sections(&err, &mut reader)?;
    let mut spec = reader.spec;
    group_int_bits(&mut spec.vars);
    Ok(spec)
}

/// The section headers slugsin has, for error messages.
const SLUGSIN_SECTIONS: &str =
    "[INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS] [SYS_LIVENESS]";

/// The spec being read, and the integer range constraint announced by the
/// comment just read (the next formula is that constraint).
struct SlugsinReader {
    spec: Spec,
    pending_limit: Option<(String, bool)>,
}

impl SectionReader for SlugsinReader {
    fn header(&self, text: &str) -> Result<Header, String> {
        match header(text) {
            Some(Header::Formulas(s)) if s.is_plus_only() => {
                Err(format!("{text} is a structuredslugsplus section; slugsin has {SLUGSIN_SECTIONS}"))
            }
            Some(h) => Ok(h),
            None => Err(format!("unknown section {text}: expected one of {SLUGSIN_SECTIONS}")),
        }
    }

    fn comment(&mut self, section: Section, text: &str) {
        // Slugs' compiler announces each integer range constraint with this
        // comment; the formula after it is that constraint.
        if let Some(limit) = text.strip_prefix("## Variable limits:") {
            self.pending_limit = parse_limit_comment(limit);
        } else {
            self.spec.push_comment(section, text);
        }
    }

    fn declaration(&mut self, err: &Errors, kind: VarKind, line: &Line) -> Result<(), ParseError> {
        let name = line.text;
        let here = |m: String| err.at(line.offset, name.len(), m);
        if name.contains(char::is_whitespace) {
            return Err(here(format!(
                "expected one variable name per line in {}, found `{name}`",
                kind.section_name()
            )));
        }
        if name.ends_with('\'') {
            return Err(here(format!(
                "`{name}`: a declared name may not end in a prime (a prime means the next value)"
            )));
        }
        check_var_name(name, true).map_err(here)?;
        self.spec
            .vars
            .add_bool(name, kind, line.number)
            .map_err(|d| here(format!("variable `{}` is declared twice", d.0)))?;
        Ok(())
    }

    fn formula(&mut self, err: &Errors, section: Section, line: &Line) -> Result<(), ParseError> {
        let f = parse_formula(err, &self.spec.vars, section, line)?;
        let origin = match self.pending_limit.take() {
            Some((name, primed)) => Origin::RangeLimit { name, primed },
            None => Origin::Source { line: line.number, text: line.text.to_string() },
        };
        self.spec.push(section, f, origin);
        Ok(())
    }
}

/// `0<=arm1'<=2` -> ("arm1", primed).
fn parse_limit_comment(text: &str) -> Option<(String, bool)> {
    let mut parts = text.trim().split("<=");
    let (_, var, _) = (parts.next()?, parts.next()?, parts.next()?);
    let base = var.trim_end_matches('\'');
    Some((base.to_string(), base.len() != var.len()))
}

/// Recognises the bits Slugs' compiler writes for `x:MIN...MAX`
/// (`x@0.MIN.MAX`, `x@1`, ...) so integers keep their meaning in conversions.
fn group_int_bits(vars: &mut VarTable) {
    let mut groups = Vec::new();
    let all: Vec<(VarId, String)> = vars.bools().map(|(id, v)| (id, v.name.clone())).collect();
    for (i, (id, name)) in all.iter().enumerate() {
        let Some((base, rest)) = name.split_once('@') else {
            continue;
        };
        let mut parts = rest.split('.');
        let (Some("0"), Some(min), Some(max), None) = (parts.next(), parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        let (Ok(min), Ok(max)) = (min.parse::<u64>(), max.parse::<u64>()) else {
            continue;
        };
        if max < min || vars.lookup(base).is_some() {
            continue;
        }
        let nbits = crate::vars::IntVar::bit_count(min, max) as usize;
        let mut bits = vec![*id];
        for k in 1..nbits {
            match all.get(i + k) {
                Some((bid, bname)) if *bname == format!("{base}@{k}") && vars.kind(*bid) == vars.kind(*id) => {
                    bits.push(*bid)
                }
                _ => break,
            }
        }
        if bits.len() == nbits {
            groups.push((base.to_string(), min, max, bits));
        }
    }
    for (base, min, max, bits) in groups {
        let _ = vars.group_as_int(&base, min, max, bits);
    }
}

/// Whether a variable of `kind` with `primes` primes may appear in
/// `section`; else the error at `tok` (as written, at byte `at`).
pub(crate) fn check_section_rule(
    err: &Errors,
    section: Section,
    kind: VarKind,
    primes: usize,
    tok: &str,
    at: usize,
) -> Result<(), ParseError> {
    if section.max_primes(kind).is_some_and(|m| primes <= m as usize) {
        return Ok(());
    }
    let what = match kind {
        VarKind::Input => "input",
        VarKind::Output => "output",
    };
    Err(err.at(
        at,
        tok.len(),
        format!("{what} `{tok}` is not allowed in {section}: it may use {}", section.allowed_description()),
    ))
}

/// Writes a spec as slugsin, the way Slugs reads it: integer comparisons
/// lowered to bits, hard sections merged into the transition sections,
/// repair sections dropped, shared sub-formulas as `$` buffers.
pub fn print(spec: &Spec) -> String {
    let lowered = spec.lowered();
    let vars = &lowered.vars;
    let mut out = String::new();
    for (kind, ids) in declaration_runs(spec.format, vars) {
        let _ = writeln!(out, "{}", kind.section_name());
        for id in ids {
            let _ = writeln!(out, "{}", vars.name(id));
        }
        out.push('\n');
    }
    for s in Section::SLUGS {
        let written = write_section(&mut out, s, lowered.slugs_entries(s), |out, f| {
            if let Origin::RangeLimit { name, primed } = &f.origin {
                // The comment Slugs' compiler writes, which also lets this
                // reader recognise the constraint again.
                if let Some(Symbol::Int(int)) = vars.lookup(name) {
                    let iv = vars.int_var(int);
                    let p = if *primed { "'" } else { "" };
                    let _ = writeln!(out, "## Variable limits: {}<={name}{p}<={}", iv.min, iv.max);
                }
            }
            let _ = writeln!(out, "{}", formula_to_slugsin(&f.formula, vars));
            Ok::<(), Infallible>(())
        });
        let Ok(()) = written;
    }
    out
}

/// The `[INPUT]` / `[OUTPUT]` sections to write, each with its variables.
/// Slugs numbers BDD variables in file order, which fixes the strategy's
/// `variables` list: a slugsin source keeps its exact order (sections
/// repeated where kinds alternate); structured sources are written as
/// Slugs' compiler writes them, all inputs then all outputs. Both headers
/// always appear, as Slugs' compiler writes them.
fn declaration_runs(source: Format, vars: &VarTable) -> Vec<(VarKind, Vec<VarId>)> {
    let mut runs: Vec<(VarKind, Vec<VarId>)> = Vec::new();
    if source == Format::Slugsin {
        for (id, v) in vars.bools() {
            match runs.last_mut() {
                Some((k, ids)) if *k == v.kind => ids.push(id),
                _ => runs.push((v.kind, vec![id])),
            }
        }
    } else {
        for kind in [VarKind::Input, VarKind::Output] {
            runs.push((kind, vars.of_kind(kind)));
        }
    }
    if !runs.iter().any(|(k, _)| *k == VarKind::Input) {
        runs.insert(0, (VarKind::Input, Vec::new()));
    }
    if !runs.iter().any(|(k, _)| *k == VarKind::Output) {
        runs.push((VarKind::Output, Vec::new()));
    }
    runs
}

/// One formula in prefix notation. Nodes reached more than once are stored
/// in a single `$` buffer and recalled with `? i`. Integer comparisons must
/// have been lowered.
pub fn formula_to_slugsin(f: &Formula, vars: &VarTable) -> String {
    let mut uses: NodeMap<usize> = NodeMap::default();
    count_uses(f, &mut uses);
    let mut shared: Vec<Formula> = Vec::new();
    collect_shared(f, &uses, &mut NodeMap::default(), &mut shared);
    let mut slot: NodeMap<usize> = NodeMap::default();
    let mut out = String::new();
    if shared.is_empty() {
        write_prefix(f, vars, &slot, &mut out);
        return out;
    }
    let _ = write!(out, "$ {}", shared.len() + 1);
    for (i, s) in shared.iter().enumerate() {
        out.push(' ');
        write_prefix(s, vars, &slot, &mut out);
        slot.insert(s.ptr(), i);
    }
    out.push(' ');
    write_prefix(f, vars, &slot, &mut out);
    out
}

fn is_leaf(f: &Formula) -> bool {
    matches!(f.node(), Node::Const(_) | Node::Var(_))
}

fn count_uses(f: &Formula, uses: &mut NodeMap<usize>) {
    // Iterative DFS counting parent edges; children of a node are counted once.
    let mut stack = vec![f.clone()];
    while let Some(n) = stack.pop() {
        let c = uses.entry(n.ptr()).or_insert(0);
        *c += 1;
        if *c > 1 {
            continue;
        }
        stack.extend(n.children().cloned());
    }
}

/// Shared non-leaf nodes in post-order (children before parents).
fn collect_shared(f: &Formula, uses: &NodeMap<usize>, seen: &mut NodeMap<()>, out: &mut Vec<Formula>) {
    let mut stack = vec![(f.clone(), false)];
    while let Some((n, expanded)) = stack.pop() {
        if expanded {
            if !is_leaf(&n) && uses.get(&n.ptr()).copied().unwrap_or(0) > 1 && n.ptr() != f.ptr() {
                out.push(n);
            }
            continue;
        }
        if seen.insert(n.ptr(), ()).is_some() {
            continue;
        }
        stack.push((n.clone(), true));
        stack.extend(n.children().rev().map(|c| (c.clone(), false)));
    }
}

fn write_prefix(f: &Formula, vars: &VarTable, slot: &NodeMap<usize>, out: &mut String) {
    let mut stack = vec![f.clone()];
    let mut first = true;
    while let Some(n) = stack.pop() {
        if !first {
            out.push(' ');
        }
        first = false;
        if let Some(i) = slot.get(&n.ptr()) {
            let _ = write!(out, "? {i}");
            continue;
        }
        match n.node() {
            Node::Const(b) => out.push(if *b { '1' } else { '0' }),
            Node::Var(Lit { var, primes }) => write_primed(out, vars.name(*var), *primes),
            Node::Not(a) => {
                out.push('!');
                stack.push(a.clone());
            }
            Node::Bin(op, a, b) => {
                // slugsin has only & | ^: the others are rewritten.
                match op {
                    BinOp::And => out.push('&'),
                    BinOp::Or => out.push('|'),
                    BinOp::Xor => out.push('^'),
                    BinOp::Implies => {
                        out.push_str("| !");
                        stack.push(b.clone());
                        stack.push(a.clone());
                        continue;
                    }
                    BinOp::Iff => {
                        out.push_str("! ^");
                    }
                }
                stack.push(b.clone());
                stack.push(a.clone());
            }
            Node::Cmp(..) => out.push_str("0 # unlowered comparison"),
        }
    }
}
