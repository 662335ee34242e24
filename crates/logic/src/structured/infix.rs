//! The infix formula syntax of the structured formats: a lexer and a
//! recursive-descent parser with Slugs' precedence (`<->` binds loosest,
//! then `->`, `^`, `|`, `&`, unary operators and atoms), integer
//! comparisons and `next(...)`.

use crate::error::ParseError;
use crate::formula::{BinOp, CmpOp, Formula, IntExpr, MAX_LEFT_CHAIN};
use crate::lines::{Errors, Line, MAX_DEPTH, MAX_NESTING};
use crate::slugsin::check_section_rule;
use crate::spec::Section;
use crate::vars::{Symbol, VarKind, VarTable};

/// Parses one line holding an infix formula.
pub(super) fn parse_line(err: &Errors, vars: &VarTable, section: Section, line: &Line) -> Result<Formula, ParseError> {
    let toks = lex(err, line.text, line.offset)?;
    let end = line.offset + line.text.len();
    let mut p = Parser { err, vars, section, toks: &toks, pos: 0, depth: 0, end, next_primes: 0 };
    p.formula_line()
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

    /// One precedence level, left-associative. A long chain of `&` or `|`
    /// is built balanced ([`Formula::chain`]) and adds only logarithmic
    /// depth, so a conjunction of any length is accepted; every other
    /// chain is left-nested and adds a level per operand.
    fn binary_level(&mut self, ops: &[&str], op: BinOp, next: fn(&mut Self) -> PResult<Fd>) -> PResult<Fd> {
        let (first, mut deepest) = next(self)?;
        let mut items = vec![first];
        // Depth of the left-nested tree so far, and where it first passed
        // the limit (an error only if the chain stays short).
        let mut left_depth = deepest;
        let mut too_deep: Option<(usize, usize)> = None;
        while let Some(o) = self.peek_op() {
            if !ops.contains(&o) {
                break;
            }
            self.pos += 1;
            self.enter()?;
            let right = next(self);
            self.depth -= 1;
            let (right, rd) = right?;
            items.push(right);
            deepest = deepest.max(rd);
            left_depth = left_depth.max(rd) + 1;
            if left_depth > MAX_DEPTH && too_deep.is_none() {
                too_deep = Some(self.here());
            }
        }
        let n = items.len();
        // `->` is not associative, so only `&` and `|` may be regrouped.
        let balanced = matches!(op, BinOp::And | BinOp::Or) && n > MAX_LEFT_CHAIN;
        let depth = if !balanced {
            if let Some((at, len)) = too_deep {
                return Err(self.err.at(at, len, format!("formula nested more than {MAX_DEPTH} levels deep")));
            }
            left_depth
        } else {
            deepest + n.next_power_of_two().trailing_zeros() as usize
        };
        if depth > MAX_DEPTH {
            return self.fail(format!("formula nested more than {MAX_DEPTH} levels deep"));
        }
        let f = if balanced {
            // Through any grouping, as slugsin's reader and the printer
            // see a long chain, so that it prints and reads back the same.
            Formula::chain(op, items.iter().flat_map(|x| x.chain_operands(op, usize::MAX)).collect())
        } else {
            let mut it = items.into_iter();
            let first = it.next().unwrap_or_else(Formula::tt);
            it.fold(first, |a, b| Formula::bin(op, a, b))
        };
        Ok((f, depth))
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
                        check_section_rule(self.err, self.section, self.vars.kind(id), primes, &shown, tok.at)?;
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
                        let kind = self.vars.int_var(int).kind;
                        check_section_rule(self.err, self.section, kind, primes, w, tok.at)?;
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
