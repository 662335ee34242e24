//! slugsin: Slugs' native format (prefix notation, `$ n ...` / `? i` memory
//! buffers), reader and writer.

use crate::error::ParseError;
use crate::formula::{BinOp, Formula, Lit, Node};
use crate::lines::{check_var_name, header, lines, Errors, Header, MAX_DEPTH};
use crate::spec::{Entry, Format, Origin, Section, Spec};
use crate::vars::{Symbol, VarId, VarKind, VarTable};
use std::collections::HashMap;
use std::fmt::Write;

pub fn parse(file: &str, text: &str) -> Result<Spec, ParseError> {
    let err = Errors { file, text };
    let mut spec = Spec::new(VarTable::new(), Format::Slugsin);
    let mut current: Option<Header> = None;
    let mut saw_header = false;
    let mut pending_limit: Option<(String, bool)> = None;
    for line in lines(text) {
        if line.text.is_empty() {
            continue;
        }
        if line.text.starts_with('#') {
            if let Some(Header::Formulas(s)) = current {
                // Slugs' compiler announces each integer range constraint
                // with this comment; the formula after it is that constraint.
                if let Some(limit) = line.text.strip_prefix("## Variable limits:") {
                    pending_limit = parse_limit_comment(limit);
                } else {
                    spec.push_comment(s, line.text);
                }
            }
            continue;
        }
        if line.text.starts_with('[') {
            match header(line.text) {
                Some(Header::Formulas(s)) if s.is_plus_only() => {
                    return Err(err.at(
                        line.offset,
                        line.text.len(),
                        format!("{} is a structuredslugsplus section; slugsin has [INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS] [SYS_LIVENESS]", line.text),
                    ))
                }
                Some(h) => {
                    current = Some(h);
                    saw_header = true;
                    continue;
                }
                None => {
                    return Err(err.at(
                        line.offset,
                        line.text.len(),
                        format!("unknown section {}: expected one of [INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS] [SYS_LIVENESS]", line.text),
                    ))
                }
            }
        }
        match current {
            None => {
                return Err(err.at(
                    line.offset,
                    line.text.len(),
                    "text before the first section: expected a section header such as [INPUT]",
                ))
            }
            Some(Header::Vars(kind)) => {
                let name = line.text;
                if name.contains(char::is_whitespace) {
                    return Err(err.at(
                        line.offset,
                        name.len(),
                        format!("expected one variable name per line in {}, found `{name}`", kind.section_name()),
                    ));
                }
                if name.ends_with('\'') {
                    return Err(err.at(
                        line.offset,
                        name.len(),
                        format!("`{name}`: a declared name may not end in a prime (a prime means the next value)"),
                    ));
                }
                check_var_name(name, true).map_err(|m| err.at(line.offset, name.len(), m))?;
                spec.vars
                    .add_bool(name, kind, line.number)
                    .map_err(|d| err.at(line.offset, name.len(), format!("variable `{}` is declared twice", d.0)))?;
            }
            Some(Header::Formulas(section)) => {
                let f = parse_formula(&err, &spec.vars, section, line.text, line.offset)?;
                let origin = match pending_limit.take() {
                    Some((name, primed)) => Origin::RangeLimit { name, primed },
                    None => Origin::Source { line: line.number, text: line.text.to_string() },
                };
                spec.push(section, f, origin);
            }
        }
    }
    if !saw_header {
        return Err(err.at(0, 1, "empty specification: expected a section header such as [INPUT]"));
    }
    group_int_bits(&mut spec.vars);
    Ok(spec)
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

enum Frame {
    Not,
    Bin(BinOp, Option<(Formula, usize)>),
    Buffer { want: usize, items: Vec<(Formula, usize)> },
}

/// Parses one prefix-notation formula. Iterative, so deep nesting cannot
/// overflow the stack.
pub fn parse_formula(
    err: &Errors,
    vars: &VarTable,
    section: Section,
    line: &str,
    offset: usize,
) -> Result<Formula, ParseError> {
    let mut stack: Vec<Frame> = Vec::new();
    let mut done: Option<Formula> = None;
    let too_deep = |at: usize, len: usize| err.at(at, len, format!("formula nested more than {MAX_DEPTH} levels deep"));
    let mut toks = tokens(line, offset).peekable();
    while let Some((tok, at)) = toks.next() {
        if done.is_some() {
            return Err(err.at(at, tok.len(), format!("stray text `{tok}` after a complete formula")));
        }
        if stack.len() > MAX_DEPTH {
            return Err(too_deep(at, tok.len()));
        }
        let (mut value, mut depth) = match tok {
            "!" => {
                stack.push(Frame::Not);
                continue;
            }
            "&" | "|" | "^" => {
                let op = match tok {
                    "&" => BinOp::And,
                    "|" => BinOp::Or,
                    _ => BinOp::Xor,
                };
                stack.push(Frame::Bin(op, None));
                continue;
            }
            "$" => {
                let Some((n, nat)) = toks.next() else {
                    return Err(err.at(at + 1, 1, "premature end of line: expected the element count after `$`"));
                };
                let want: usize = n.parse().ok().filter(|n| *n > 0).ok_or_else(|| {
                    err.at(nat, n.len(), format!("expected a positive element count after `$`, found `{n}`"))
                })?;
                stack.push(Frame::Buffer { want, items: Vec::new() });
                continue;
            }
            "?" => {
                let Some((n, nat)) = toks.next() else {
                    return Err(err.at(at + 1, 1, "premature end of line: expected an element index after `?`"));
                };
                let idx: usize = n
                    .parse()
                    .map_err(|_| err.at(nat, n.len(), format!("expected an element index after `?`, found `{n}`")))?;
                let buffer = stack.iter().rev().find_map(|f| match f {
                    Frame::Buffer { items, .. } => Some(items),
                    _ => None,
                });
                match buffer {
                    None => {
                        return Err(err.at(
                            at,
                            nat + n.len() - at,
                            "`?` outside a `$` memory buffer: nothing has been stored to recall",
                        ))
                    }
                    Some(items) => match items.get(idx) {
                        Some((f, d)) => (f.clone(), *d),
                        None => {
                            return Err(err.at(
                                at,
                                nat + n.len() - at,
                                format!(
                                    "`? {idx}` recalls an element that has not been stored yet ({} stored so far)",
                                    items.len()
                                ),
                            ))
                        }
                    },
                }
            }
            "0" => (Formula::ff(), 1),
            "1" => (Formula::tt(), 1),
            name => (variable(err, vars, section, name, at)?, 1),
        };
        // Feed the finished value into the open frames.
        loop {
            if depth > MAX_DEPTH {
                return Err(too_deep(at, tok.len()));
            }
            match stack.pop() {
                None => {
                    done = Some(value);
                    break;
                }
                Some(Frame::Not) => {
                    value = Formula::not(value);
                    depth += 1;
                }
                Some(Frame::Bin(op, None)) => {
                    stack.push(Frame::Bin(op, Some((value, depth))));
                    break;
                }
                Some(Frame::Bin(op, Some((left, ld)))) => {
                    value = Formula::bin(op, left, value);
                    depth = depth.max(ld) + 1;
                }
                Some(Frame::Buffer { want, mut items }) => {
                    items.push((value, depth));
                    if items.len() == want {
                        (value, depth) = items.pop().unwrap_or((Formula::tt(), 1));
                    } else {
                        stack.push(Frame::Buffer { want, items });
                        break;
                    }
                }
            }
        }
    }
    match done {
        Some(f) if stack.is_empty() => Ok(f),
        _ => {
            let missing: usize = stack
                .iter()
                .map(|f| match f {
                    Frame::Not => 1,
                    Frame::Bin(_, None) => 2,
                    Frame::Bin(_, Some(_)) => 1,
                    Frame::Buffer { want, items } => want - items.len(),
                })
                .sum();
            let at = offset + line.len();
            if stack.is_empty() {
                Err(err.at(offset, 1, "empty formula"))
            } else {
                Err(err.at(at, 1, format!("premature end of line: expected {missing} more operand(s)")))
            }
        }
    }
}

fn tokens(line: &str, offset: usize) -> impl Iterator<Item = (&str, usize)> {
    let base = line.as_ptr() as usize;
    line.split_whitespace().map(move |t| (t, offset + (t.as_ptr() as usize - base)))
}

fn variable(err: &Errors, vars: &VarTable, section: Section, tok: &str, at: usize) -> Result<Formula, ParseError> {
    let base = tok.trim_end_matches('\'');
    let primes = tok.len() - base.len();
    let id = match vars.lookup(base) {
        Some(Symbol::Bool(id)) => id,
        _ => {
            return Err(err.at(
                at,
                tok.len(),
                format!("unknown variable `{base}`: expected an operator (! & | ^ $ ?), 0, 1 or a variable declared in [INPUT] or [OUTPUT] above this line"),
            ))
        }
    };
    check_section_rule(err, vars, section, id, primes, tok, at)?;
    Ok(Formula::lit(id, primes as u8))
}

pub(crate) fn check_section_rule(
    err: &Errors,
    vars: &VarTable,
    section: Section,
    id: VarId,
    primes: usize,
    tok: &str,
    at: usize,
) -> Result<(), ParseError> {
    let kind = vars.kind(id);
    let ok = section.max_primes(kind).is_some_and(|m| primes <= m as usize);
    if ok {
        Ok(())
    } else {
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
}

/// Writes a spec as slugsin, the way Slugs reads it: integer comparisons
/// lowered to bits, hard sections merged into the transition sections,
/// repair sections dropped, shared sub-formulas as `$` buffers.
pub fn print(spec: &Spec) -> String {
    let lowered = spec.lowered();
    let vars = &lowered.vars;
    let mut out = String::new();
    // Slugs numbers BDD variables in file order, which fixes the strategy's
    // `variables` list: a slugsin source keeps its exact order (sections
    // repeated where kinds alternate); structured sources are written as
    // Slugs' compiler writes them, all inputs then all outputs.
    let mut runs: Vec<(VarKind, Vec<VarId>)> = Vec::new();
    if spec.format == Format::Slugsin {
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
    // Both headers always appear, as Slugs' compiler writes them.
    if !runs.iter().any(|(k, _)| *k == VarKind::Input) {
        runs.insert(0, (VarKind::Input, Vec::new()));
    }
    if !runs.iter().any(|(k, _)| *k == VarKind::Output) {
        runs.push((VarKind::Output, Vec::new()));
    }
    for (kind, ids) in runs {
        let _ = writeln!(out, "{}", kind.section_name());
        for id in ids {
            let _ = writeln!(out, "{}", vars.name(id));
        }
        out.push('\n');
    }
    for s in [
        Section::EnvInit,
        Section::SysInit,
        Section::EnvTrans,
        Section::SysTrans,
        Section::EnvLiveness,
        Section::SysLiveness,
    ] {
        let mut entries: Vec<&Entry> = lowered.entries(s).iter().collect();
        match s {
            Section::EnvTrans => entries.extend(lowered.entries(Section::EnvTransHard)),
            Section::SysTrans => entries.extend(lowered.entries(Section::SysTransHard)),
            _ => {}
        }
        if entries.is_empty() {
            continue;
        }
        let _ = writeln!(out, "{}", s.header());
        for e in entries {
            match e {
                Entry::Comment(c) => {
                    let _ = writeln!(out, "{c}");
                }
                Entry::Formula(f) => {
                    if let Origin::RangeLimit { name, primed } = &f.origin {
                        // The comment Slugs' compiler writes, which also lets
                        // this reader recognise the constraint again.
                        if let Some(Symbol::Int(int)) = vars.lookup(name) {
                            let iv = vars.int_var(int);
                            let p = if *primed { "'" } else { "" };
                            let _ = writeln!(out, "## Variable limits: {}<={name}{p}<={}", iv.min, iv.max);
                        }
                    }
                    let _ = writeln!(out, "{}", formula_to_slugsin(&f.formula, vars));
                }
            }
        }
        out.push('\n');
    }
    out
}

/// One formula in prefix notation. Nodes reached more than once are stored
/// in a single `$` buffer and recalled with `? i`. Integer comparisons must
/// have been lowered.
pub fn formula_to_slugsin(f: &Formula, vars: &VarTable) -> String {
    let mut uses: HashMap<*const Node, usize> = HashMap::new();
    count_uses(f, &mut uses);
    let mut shared: Vec<Formula> = Vec::new();
    collect_shared(f, &uses, &mut HashMap::new(), &mut shared);
    let mut slot: HashMap<*const Node, usize> = HashMap::new();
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

fn count_uses(f: &Formula, uses: &mut HashMap<*const Node, usize>) {
    // Iterative DFS counting parent edges; children of a node are counted once.
    let mut stack = vec![f.clone()];
    while let Some(n) = stack.pop() {
        let c = uses.entry(n.ptr()).or_insert(0);
        *c += 1;
        if *c > 1 {
            continue;
        }
        match n.node() {
            Node::Not(a) => stack.push(a.clone()),
            Node::Bin(_, a, b) => {
                stack.push(a.clone());
                stack.push(b.clone());
            }
            _ => {}
        }
    }
}

/// Shared non-leaf nodes in post-order (children before parents).
fn collect_shared(
    f: &Formula,
    uses: &HashMap<*const Node, usize>,
    seen: &mut HashMap<*const Node, ()>,
    out: &mut Vec<Formula>,
) {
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
        match n.node() {
            Node::Not(a) => stack.push((a.clone(), false)),
            Node::Bin(_, a, b) => {
                stack.push((b.clone(), false));
                stack.push((a.clone(), false));
            }
            _ => {}
        }
    }
}

fn write_prefix(f: &Formula, vars: &VarTable, slot: &HashMap<*const Node, usize>, out: &mut String) {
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
            Node::Var(Lit { var, primes }) => {
                out.push_str(vars.name(*var));
                for _ in 0..*primes {
                    out.push('\'');
                }
            }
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
