//! The prefix formula syntax of slugsin (`& a | b c`, `$ n ...` memory
//! buffers, `? i` recalls), read iteratively so that nesting cannot
//! overflow the stack. A chain of one operator (`& a & b & c ...`, or
//! `& & & a b c ...`) is not nesting: a long one is collected operand by
//! operand and built balanced ([`Formula::chain`]), never as a deep tree.

use crate::error::ParseError;
use crate::formula::{BinOp, Formula, Node, MAX_LEFT_CHAIN};
use crate::lines::{Errors, Line, MAX_DEPTH};
use crate::spec::Section;
use crate::vars::{Symbol, VarTable};
use std::collections::VecDeque;

use super::check_section_rule;

/// An operand read so far.
#[derive(Clone)]
enum Value {
    /// A formula, its tree depth, and how many operands the chain of `&`
    /// or `|` at its top has (1 when its top is another operator).
    Tree { f: Formula, depth: usize, links: usize },
    /// A chain of `op` longer than [`MAX_LEFT_CHAIN`] still growing, with
    /// a bound on its operands' depth.
    Chain { op: BinOp, items: VecDeque<Formula>, depth: usize },
}

impl Value {
    fn leaf(f: Formula) -> Self {
        Value::Tree { f, depth: 1, links: 1 }
    }

    fn tree(f: Formula, depth: usize) -> Self {
        let links = match f.node() {
            Node::Bin(op @ (BinOp::And | BinOp::Or), ..) => f.chain_operands(*op, MAX_LEFT_CHAIN).len(),
            _ => 1,
        };
        Value::Tree { f, depth, links }
    }

    /// Depth of the formula once built.
    fn depth(&self) -> usize {
        match self {
            Value::Tree { depth, .. } => *depth,
            Value::Chain { items, depth, .. } => depth + ceil_log2(items.len()),
        }
    }

    /// Operands of a chain of `op` this value would add.
    fn links(&self, op: BinOp) -> usize {
        match self {
            Value::Tree { f, links, .. } if matches!(f.node(), Node::Bin(o, ..) if *o == op) => *links,
            Value::Chain { op: o, items, .. } if *o == op => items.len(),
            _ => 1,
        }
    }

    /// The formula, a long chain built balanced.
    fn finish(self) -> (Formula, usize) {
        let depth = self.depth();
        match self {
            Value::Tree { f, .. } => (f, depth),
            Value::Chain { op, items, .. } => (Formula::chain(op, items.into()), depth),
        }
    }

    /// The operands of the chain of `op` this value adds, and a bound on
    /// their depth.
    fn into_operands(self, op: BinOp) -> (VecDeque<Formula>, usize) {
        match self {
            Value::Chain { op: o, items, depth } if o == op => (items, depth),
            Value::Tree { f, depth, .. } if matches!(f.node(), Node::Bin(o, ..) if *o == op) => {
                (f.chain_operands(op, usize::MAX).into(), depth)
            }
            other => {
                let (f, depth) = other.finish();
                (VecDeque::from([f]), depth)
            }
        }
    }

    /// `left op right`.
    fn join(op: BinOp, left: Value, right: Value) -> Value {
        let chains = matches!(op, BinOp::And | BinOp::Or);
        let long = chains && left.links(op) + right.links(op) > MAX_LEFT_CHAIN;
        if !long {
            let links = if chains { left.links(op) + right.links(op) } else { 1 };
            let (a, ad) = left.finish();
            let (b, bd) = right.finish();
            return Value::Tree { f: Formula::bin(op, a, b), depth: ad.max(bd) + 1, links };
        }
        let (mut l, ld) = left.into_operands(op);
        let (mut r, rd) = right.into_operands(op);
        // The shorter side moves, so a chain grows in linear time whichever
        // way it is written.
        let items = if l.len() >= r.len() {
            l.append(&mut r);
            l
        } else {
            while let Some(x) = l.pop_back() {
                r.push_front(x);
            }
            r
        };
        Value::Chain { op, items, depth: ld.max(rd) }
    }
}

fn ceil_log2(n: usize) -> usize {
    n.next_power_of_two().trailing_zeros() as usize
}

/// An operator of a prefix formula still waiting for operands.
enum Frame {
    Not,
    /// A binary operator and, once read, its left operand.
    Bin(BinOp, Option<Value>),
    /// A `$ want` memory buffer and the elements stored so far (built).
    Buffer {
        want: usize,
        items: Vec<Value>,
    },
}

impl Frame {
    /// Whether an operand of `self` that is `inner` is the same chain,
    /// which does not nest.
    fn continues(&self, inner: &Frame) -> bool {
        matches!((self, inner), (Frame::Bin(a, _), Frame::Bin(b, _)) if a == b && matches!(a, BinOp::And | BinOp::Or))
    }
}

/// One prefix formula being read: the operators still open, each with its
/// nesting level (a chain of one operator is one level), and, once the
/// outermost one is complete, the formula.
struct PrefixParser<'a> {
    err: &'a Errors<'a>,
    stack: Vec<(Frame, usize)>,
    done: Option<Formula>,
}

/// Parses one line holding a prefix-notation formula.
pub(crate) fn parse_formula(
    err: &Errors,
    vars: &VarTable,
    section: Section,
    line: &Line,
) -> Result<Formula, ParseError> {
    let mut p = PrefixParser { err, stack: Vec::new(), done: None };
    let mut toks = tokens(line.text, line.offset);
    while let Some((tok, at)) = toks.next() {
        if p.done.is_some() {
            return Err(err.at(at, tok.len(), format!("stray text `{tok}` after a complete formula")));
        }
        let operator = match tok {
            "!" => Some(Frame::Not),
            "&" => Some(Frame::Bin(BinOp::And, None)),
            "|" => Some(Frame::Bin(BinOp::Or, None)),
            "^" => Some(Frame::Bin(BinOp::Xor, None)),
            "$" => Some(Frame::Buffer { want: buffer_size(err, &mut toks, at)?, items: Vec::new() }),
            _ => None,
        };
        if let Some(frame) = operator {
            let level = match p.stack.last() {
                None => 1,
                Some((top, level)) if top.continues(&frame) => *level,
                Some((_, level)) => level + 1,
            };
            if level > MAX_DEPTH {
                return Err(too_deep(err, at, tok.len()));
            }
            p.stack.push((frame, level));
            continue;
        }
        let operand = match tok {
            "?" => p.recall(&mut toks, at)?,
            "0" => Value::leaf(Formula::ff()),
            "1" => Value::leaf(Formula::tt()),
            name => Value::leaf(variable(err, vars, section, name, at)?),
        };
        p.feed(operand, at, tok.len())?;
    }
    p.finish(line)
}

fn too_deep(err: &Errors, at: usize, len: usize) -> ParseError {
    err.at(at, len, format!("formula nested more than {MAX_DEPTH} levels deep"))
}

/// The element count after a `$` at `at`: a positive number.
fn buffer_size<'t>(
    err: &Errors,
    toks: &mut impl Iterator<Item = (&'t str, usize)>,
    at: usize,
) -> Result<usize, ParseError> {
    let Some((n, nat)) = toks.next() else {
        return Err(err.at(at + 1, 1, "premature end of line: expected the element count after `$`"));
    };
    n.parse()
        .ok()
        .filter(|n| *n > 0)
        .ok_or_else(|| err.at(nat, n.len(), format!("expected a positive element count after `$`, found `{n}`")))
}

impl PrefixParser<'_> {
    /// `? i` at `at`: element `i` of the innermost open `$` buffer.
    fn recall<'t>(&self, toks: &mut impl Iterator<Item = (&'t str, usize)>, at: usize) -> Result<Value, ParseError> {
        let err = self.err;
        let Some((n, nat)) = toks.next() else {
            return Err(err.at(at + 1, 1, "premature end of line: expected an element index after `?`"));
        };
        let idx: usize =
            n.parse().map_err(|_| err.at(nat, n.len(), format!("expected an element index after `?`, found `{n}`")))?;
        let buffer = self.stack.iter().rev().find_map(|(f, _)| match f {
            Frame::Buffer { items, .. } => Some(items),
            _ => None,
        });
        let Some(items) = buffer else {
            return Err(err.at(
                at,
                nat + n.len() - at,
                "`?` outside a `$` memory buffer: nothing has been stored to recall",
            ));
        };
        items.get(idx).cloned().ok_or_else(|| {
            err.at(
                at,
                nat + n.len() - at,
                format!("`? {idx}` recalls an element that has not been stored yet ({} stored so far)", items.len()),
            )
        })
    }

    /// Hands a finished operand (the token at `at`, `len` long, or what it
    /// completed) to the open operators, closing every one it completes.
    fn feed(&mut self, mut value: Value, at: usize, len: usize) -> Result<(), ParseError> {
        loop {
            if value.depth() > MAX_DEPTH {
                return Err(too_deep(self.err, at, len));
            }
            let Some((frame, level)) = self.stack.pop() else {
                self.done = Some(value.finish().0);
                return Ok(());
            };
            match frame {
                Frame::Not => {
                    let (f, depth) = value.finish();
                    value = Value::Tree { f: Formula::not(f), depth: depth + 1, links: 1 };
                }
                Frame::Bin(op, None) => {
                    self.stack.push((Frame::Bin(op, Some(value)), level));
                    return Ok(());
                }
                Frame::Bin(op, Some(left)) => value = Value::join(op, left, value),
                Frame::Buffer { want, mut items } => {
                    let (f, depth) = value.finish();
                    items.push(Value::tree(f, depth));
                    if items.len() < want {
                        self.stack.push((Frame::Buffer { want, items }, level));
                        return Ok(());
                    }
                    // A complete buffer stands for its last element.
                    value = items.pop().unwrap_or_else(|| Value::leaf(Formula::tt()));
                }
            }
        }
    }

    /// The formula at the end of the line, or what is missing.
    fn finish(self, line: &Line) -> Result<Formula, ParseError> {
        match self.done {
            Some(f) if self.stack.is_empty() => Ok(f),
            _ if self.stack.is_empty() => Err(self.err.at(line.offset, 1, "empty formula")),
            _ => {
                let missing: usize = self
                    .stack
                    .iter()
                    .map(|(f, _)| match f {
                        Frame::Not => 1,
                        Frame::Bin(_, None) => 2,
                        Frame::Bin(_, Some(_)) => 1,
                        Frame::Buffer { want, items } => want - items.len(),
                    })
                    .sum();
                let at = line.offset + line.text.len();
                Err(self.err.at(at, 1, format!("premature end of line: expected {missing} more operand(s)")))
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
    check_section_rule(err, section, vars.kind(id), primes, tok, at)?;
    Ok(Formula::lit(id, primes as u8))
}
