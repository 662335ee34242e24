//! structuredslugs and structuredslugsplus readers: infix formulas with
//! Slugs' precedence, integer variables (structuredslugs), double primes and
//! the repair sections (structuredslugsplus).

use crate::error::ParseError;
use crate::formula::{BinOp, CmpOp, Formula, IntExpr};
use crate::lines::{check_var_name, header, lines, Errors, Header, KEYWORDS, MAX_DEPTH, MAX_NESTING};
use crate::slugsin::{self, check_section_rule};
use crate::spec::{Format, Origin, Section, Spec};
use crate::vars::{IntId, Symbol, VarKind, VarTable};

pub fn parse(file: &str, text: &str, plus: bool) -> Result<Spec, ParseError> {
    let err = Errors { file, text };
    let format = if plus { Format::StructuredSlugsPlus } else { Format::StructuredSlugs };
    let mut spec = Spec::new(VarTable::new(), format);
    let mut current: Option<Header> = None;
    let mut saw_header = false;
    for line in lines(text) {
        if line.text.is_empty() {
            continue;
        }
        if line.text.starts_with('#') {
            if let Some(Header::Formulas(s)) = current {
                spec.push_comment(s, line.text);
            }
            continue;
        }
        if line.text.starts_with('[') {
            match header(line.text) {
                Some(h) => {
                    current = Some(h);
                    saw_header = true;
                    continue;
                }
                None => {
                    // The repair sections are accepted in both structured formats,
                    // as env_repair's compiler accepts them.
                    let known = "[INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [ENV_TRANS_HARD] [SYS_TRANS] [SYS_TRANS_HARD] [ENV_LIVENESS] [SYS_LIVENESS] [CHANGE_CONS] [NOT_ALLOWED_REPAIR] [CHANGE_REPAIR_CONS]";
                    return Err(err.at(
                        line.offset,
                        line.text.len(),
                        format!("unknown section {}: expected one of {known}", line.text),
                    ));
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
            Some(Header::Vars(kind)) => declare(&err, &mut spec.vars, kind, line.text, line.offset, line.number, plus)?,
            Some(Header::Formulas(section)) => {
                let f = if !plus && (line.text.contains('$') || looks_like_slugsin(&spec.vars, line.text)) {
                    slugsin::parse_formula(&err, &spec.vars, section, line.text, line.offset)?
                } else {
                    let toks = lex(&err, line.text, line.offset)?;
                    let mut p = Parser {
                        err: &err,
                        vars: &spec.vars,
                        section,
                        toks: &toks,
                        pos: 0,
                        depth: 0,
                        end: line.offset + line.text.len(),
                        next_primes: 0,
                    };
                    p.formula_line()?
                };
                spec.push(section, f, Origin::Source { line: line.number, text: line.text.to_string() });
            }
        }
    }
    if !saw_header {
        return Err(err.at(0, 1, "empty specification: expected a section header such as [INPUT]"));
    }
    add_range_constraints(&mut spec);
    Ok(spec)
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

fn declare(
    err: &Errors,
    vars: &mut VarTable,
    kind: VarKind,
    text: &str,
    offset: usize,
    line: u32,
    plus: bool,
) -> Result<(), ParseError> {
    let dup =
        |d: crate::vars::DuplicateName| err.at(offset, text.len(), format!("variable `{}` is declared twice", d.0));
    if let Some((name, range)) = text.split_once(':') {
        let name = name.trim();
        if plus {
            return Err(err.at(offset, text.len(), format!("integer variable `{text}`: structuredslugsplus has Boolean variables only (use structuredslugs for integers)")));
        }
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
        vars.add_int(name, kind, min, max, line).map_err(dup)?;
    } else {
        check_decl_name(err, text, offset)?;
        vars.add_bool(text, kind, line).map_err(dup)?;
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

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Num(u64),
    Op(&'static str),
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    at: usize,
    len: usize,
}

// Longest first, so `<->` wins over `<-`/`<` and `-->` over `->`.
const OPS: [&str; 26] = [
    "<-->", "-->", "<->", "->", "<=", ">=", "!=", "<>", "[]", "&&", "||", "/\\", "\\/", "&", "|", "!", "~", "^", "(",
    ")", "[", "]", "=", "<", ">", "+",
];

fn lex(err: &Errors, line: &str, offset: usize) -> Result<Vec<Token>, ParseError> {
    let bytes = line.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    let ident_start = |c: u8| c.is_ascii_alphabetic() || c == b'_' || c == b'.' || c == b'@' || c == b'\'';
    let ident_char = |c: u8| ident_start(c) || c.is_ascii_digit();
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if ident_start(c) {
            while i < bytes.len() && ident_char(bytes[i]) {
                i += 1;
            }
            out.push(Token { tok: Tok::Ident(line[start..i].to_string()), at: offset + start, len: i - start });
            continue;
        }
        if c.is_ascii_digit() {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            let digits = &line[start..i];
            let v = digits
                .parse::<u64>()
                .map_err(|_| err.at(offset + start, i - start, format!("number `{digits}` is too large")))?;
            out.push(Token { tok: Tok::Num(v), at: offset + start, len: i - start });
            continue;
        }
        if c == b'#' {
            return Err(err.at(offset + i, 1, "`#` starts a comment only at the beginning of a line"));
        }
        match OPS.iter().find(|op| line[i..].starts_with(**op)) {
            Some(op) => {
                out.push(Token { tok: Tok::Op(op), at: offset + i, len: op.len() });
                i += op.len();
            }
            None => {
                let ch = line[i..].chars().next().unwrap_or('?');
                let what = match ch {
                    '*' => "multiplication `*` is not supported by Slugs' structuredslugs".to_string(),
                    '-' => "`-` (subtraction or negative numbers) is not supported: expected `->`".to_string(),
                    _ => format!("unexpected character `{ch}`"),
                };
                return Err(err.at(offset + i, ch.len_utf8(), what));
            }
        }
    }
    Ok(out)
}

struct Parser<'a> {
    err: &'a Errors<'a>,
    vars: &'a VarTable,
    section: Section,
    toks: &'a [Token],
    pos: usize,
    depth: usize,
    end: usize,
    /// Primes added by enclosing `next(...)`.
    next_primes: u8,
}

type PResult<T> = Result<T, ParseError>;
/// A parsed formula and its depth.
type Fd = (Formula, usize);

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.tok)
    }

    fn peek_op(&self) -> Option<&'static str> {
        match self.peek() {
            Some(Tok::Op(o)) => Some(o),
            _ => None,
        }
    }

    fn here(&self) -> (usize, usize) {
        match self.toks.get(self.pos) {
            Some(t) => (t.at, t.len),
            None => (self.end, 1),
        }
    }

    fn fail<T>(&self, msg: impl Into<String>) -> PResult<T> {
        let (at, len) = self.here();
        Err(self.err.at(at, len, msg))
    }

    fn found(&self) -> String {
        match self.toks.get(self.pos) {
            None => "the end of the line".into(),
            Some(t) => match &t.tok {
                Tok::Ident(s) => format!("`{s}`"),
                Tok::Num(n) => format!("`{n}`"),
                Tok::Op(o) => format!("`{o}`"),
            },
        }
    }

    fn formula_line(&mut self) -> PResult<Formula> {
        if self.toks.is_empty() {
            return self.fail("empty formula");
        }
        let (f, _) = self.iff()?;
        if self.pos < self.toks.len() {
            let found = self.found();
            return self.fail(format!("expected an operator (& | -> <->) or the end of the line, found {found}"));
        }
        Ok(f)
    }

    fn enter(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return self.fail(format!("formula nested more than {MAX_NESTING} levels deep"));
        }
        Ok(())
    }

    fn binary_level(&mut self, ops: &[&str], op: BinOp, next: fn(&mut Self) -> PResult<Fd>) -> PResult<Fd> {
        let (mut left, mut ld) = next(self)?;
        while let Some(o) = self.peek_op() {
            if !ops.contains(&o) {
                break;
            }
            self.pos += 1;
            self.enter()?;
            let right = next(self);
            self.depth -= 1;
            let (right, rd) = right?;
            left = Formula::bin(op, left, right);
            ld = ld.max(rd) + 1;
            if ld > MAX_DEPTH {
                return self.fail(format!("formula nested more than {MAX_DEPTH} levels deep"));
            }
        }
        Ok((left, ld))
    }

    fn iff(&mut self) -> PResult<Fd> {
        self.binary_level(&["<->", "<-->"], BinOp::Iff, Self::imp)
    }

    fn imp(&mut self) -> PResult<Fd> {
        self.binary_level(&["->", "-->"], BinOp::Implies, Self::xor)
    }

    fn xor(&mut self) -> PResult<Fd> {
        self.binary_level(&["^"], BinOp::Xor, Self::or)
    }

    fn or(&mut self) -> PResult<Fd> {
        self.binary_level(&["|", "||", "\\/"], BinOp::Or, Self::and)
    }

    fn and(&mut self) -> PResult<Fd> {
        let f = self.binary_level(&["&", "&&", "/\\"], BinOp::And, Self::unary)?;
        if let Some(Tok::Ident(w)) = self.peek() {
            if w == "U" || w == "W" || w == "R" {
                return self.fail(format!(
                    "temporal operator `{w}` is not part of GR(1): a formula here is a state or transition predicate"
                ));
            }
        }
        Ok(f)
    }

    fn unary(&mut self) -> PResult<Fd> {
        self.enter()?;
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self) -> PResult<Fd> {
        match self.peek() {
            Some(Tok::Op("!" | "~")) => {
                self.pos += 1;
                let (f, d) = self.unary()?;
                Ok((Formula::not(f), d + 1))
            }
            Some(Tok::Op(o @ ("<>" | "[]"))) => {
                let o = *o;
                self.fail(format!(
                    "temporal operator `{o}` is not part of GR(1): sections already mean always / always eventually"
                ))
            }
            Some(Tok::Ident(w)) if (w == "next" || w == "X") && self.vars.lookup(w).is_none() => {
                self.pos += 1;
                if self.next_primes > 0 && self.section.max_primes(VarKind::Input) < Some(2) {
                    return self.fail("nested `next`: a transition formula looks at most one step ahead");
                }
                self.next_primes += 1;
                let r = self.unary();
                self.next_primes -= 1;
                r
            }
            Some(Tok::Ident(w)) if (w == "F" || w == "G") && self.vars.lookup(w).is_none() => {
                let w = w.clone();
                self.fail(format!(
                    "temporal operator `{w}` is not part of GR(1): sections already mean always / always eventually"
                ))
            }
            _ => self.atom(),
        }
    }

    fn atom(&mut self) -> PResult<Fd> {
        let Some(tok) = self.toks.get(self.pos).cloned() else {
            return self.fail("premature end of line: expected a variable, TRUE, FALSE, `!` or `(`");
        };
        match &tok.tok {
            Tok::Ident(w) if w == "TRUE" => {
                self.pos += 1;
                Ok((Formula::tt(), 1))
            }
            Tok::Ident(w) if w == "FALSE" => {
                self.pos += 1;
                Ok((Formula::ff(), 1))
            }
            Tok::Op(open @ ("(" | "[")) => {
                let close = if *open == "(" { ")" } else { "]" };
                if *open == "(" && self.paren_is_numeric() {
                    return Ok((self.comparison()?, 1));
                }
                self.pos += 1;
                let f = self.iff()?;
                if self.peek_op() != Some(close) {
                    let found = self.found();
                    return self.fail(format!(
                        "expected `{close}` to close the `{open}` opened at column {}, found {found}",
                        self.column_of(tok.at)
                    ));
                }
                self.pos += 1;
                Ok(f)
            }
            Tok::Num(_) => Ok((self.comparison()?, 1)),
            Tok::Ident(w) => {
                let (base, primes) = split_primes(w);
                match self.vars.lookup(base) {
                    Some(Symbol::Bool(id)) => {
                        let primes = primes + self.next_primes as usize;
                        if primes > 2 {
                            return self.fail(format!("`{w}` has more than two primes"));
                        }
                        let shown = format!("{base}{}", "'".repeat(primes));
                        check_section_rule(self.err, self.vars, self.section, id, primes, &shown, tok.at)?;
                        self.pos += 1;
                        Ok((Formula::lit(id, primes as u8), 1))
                    }
                    Some(Symbol::Int(_)) => Ok((self.comparison()?, 1)),
                    None => self.fail(format!(
                        "unknown variable `{base}`: expected a variable declared in [INPUT] or [OUTPUT]"
                    )),
                }
            }
            Tok::Op(_) => {
                let found = self.found();
                self.fail(format!("expected a variable, TRUE, FALSE, `!` or `(`, found {found}"))
            }
        }
    }

    fn column_of(&self, at: usize) -> usize {
        crate::error::line_col(self.err.text, at).1
    }

    /// Whether the `(` at the cursor opens a number expression: it does
    /// when its matching `)` is followed by a comparison or `+`.
    fn paren_is_numeric(&self) -> bool {
        let mut depth = 0usize;
        for (i, t) in self.toks.iter().enumerate().skip(self.pos) {
            match t.tok {
                Tok::Op("(") => depth += 1,
                Tok::Op(")") => {
                    depth -= 1;
                    if depth == 0 {
                        return matches!(
                            self.toks.get(i + 1).map(|t| &t.tok),
                            Some(Tok::Op("=" | "!=" | "<" | "<=" | ">" | ">=" | "+"))
                        );
                    }
                }
                _ => {}
            }
        }
        false
    }

    fn comparison(&mut self) -> PResult<Formula> {
        let lhs = self.num_expr()?;
        let op = match self.peek_op() {
            Some("=") => CmpOp::Eq,
            Some("!=") => CmpOp::Ne,
            Some("<") => CmpOp::Lt,
            Some("<=") => CmpOp::Le,
            Some(">") => CmpOp::Gt,
            Some(">=") => CmpOp::Ge,
            _ => {
                let found = self.found();
                return self
                    .fail(format!("expected a comparison (= != < <= > >=) after a number expression, found {found}"));
            }
        };
        self.pos += 1;
        let rhs = self.num_expr()?;
        Ok(Formula::cmp(op, lhs, rhs))
    }

    fn num_expr(&mut self) -> PResult<IntExpr> {
        self.enter()?;
        let r = (|| {
            let a = self.num_atom()?;
            if self.peek_op() == Some("+") {
                self.pos += 1;
                let b = self.num_expr()?;
                return Ok(IntExpr::Add(Box::new(a), Box::new(b)));
            }
            Ok(a)
        })();
        self.depth -= 1;
        r
    }

    fn num_atom(&mut self) -> PResult<IntExpr> {
        let Some(tok) = self.toks.get(self.pos).cloned() else {
            return self.fail("premature end of line: expected a number or an integer variable");
        };
        match &tok.tok {
            Tok::Num(n) => {
                self.pos += 1;
                Ok(IntExpr::Lit(*n))
            }
            Tok::Op("(") => {
                self.pos += 1;
                let e = self.num_expr()?;
                if self.peek_op() != Some(")") {
                    let found = self.found();
                    return self.fail(format!("expected `)` to close the number expression, found {found}"));
                }
                self.pos += 1;
                Ok(e)
            }
            Tok::Ident(w) if (w == "next" || w == "X") && self.vars.lookup(w).is_none() => {
                self.pos += 1;
                self.next_primes += 1;
                let r = self.num_atom();
                self.next_primes -= 1;
                r
            }
            Tok::Ident(w) => {
                let (base, primes) = split_primes(w);
                match self.vars.lookup(base) {
                    Some(Symbol::Int(int)) => {
                        let primes = primes + self.next_primes as usize;
                        let iv = self.vars.int_var(int);
                        let kind = iv.kind;
                        let ok = self.section.max_primes(kind).is_some_and(|m| primes <= m as usize);
                        if !ok {
                            let what = if kind == VarKind::Input { "input" } else { "output" };
                            return self.fail(format!(
                                "{what} `{w}` is not allowed in {}: it may use {}",
                                self.section,
                                self.section.allowed_description()
                            ));
                        }
                        self.pos += 1;
                        Ok(IntExpr::Var { int, primes: primes as u8 })
                    }
                    Some(Symbol::Bool(_)) => self.fail(format!(
                        "`{w}` is a Boolean variable, but a number or an integer variable is expected here"
                    )),
                    None => self.fail(format!(
                        "unknown variable `{base}`: expected an integer variable declared as `{base}:MIN...MAX`"
                    )),
                }
            }
            Tok::Op(_) => {
                let found = self.found();
                self.fail(format!("expected a number or an integer variable, found {found}"))
            }
        }
    }
}

fn split_primes(w: &str) -> (&str, usize) {
    let base = w.trim_end_matches('\'');
    (base, w.len() - base.len())
}
