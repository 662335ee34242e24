//! Writers for structuredslugs and structuredslugsplus, with the fewest
//! parentheses that parse back to the same tree under Slugs' precedence.

use crate::formula::MAX_LEFT_CHAIN;
use crate::formula::{BinOp, Formula, IntExpr, Lit, Node};
use crate::spec::{Entry, Origin, Section, Spec, SpecFormula};
use crate::vars::{Symbol, VarKind, VarTable};
use crate::NodeMap;
use std::fmt::Write;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
/// Why a spec cannot be written in a structured format.
pub enum PrintError {
    #[error("variable `{0}` cannot be written in structured syntax (it is a keyword there, or has a character such as `@` that names may not have): convert to slugsin instead")]
    /// A variable name the structured syntax cannot carry.
    BadName(String),
    #[error("a formula is too large to write without sharing ({0} nodes once expanded): convert to slugsin, which keeps shared sub-formulas")]
    /// A formula whose tree (sharing expanded) would be this many nodes.
    TooLarge(u128),
}

/// Formulas whose expanded tree is larger than this are refused rather
/// than written out exponentially.
const MAX_TREE: u128 = 2_000_000;

/// Writes a spec as structuredslugs or structuredslugsplus, which are
/// written alike (both declare integers as `x:MIN...MAX` and carry the
/// repair sections): declarations in their order, every section with its
/// comments, integer range constraints left out (reading adds them again).
pub fn print_structured(spec: &Spec) -> Result<String, PrintError> {
    let vars = &spec.vars;
    let mut out = String::new();
    // Declarations keep their order (it fixes the BDD and strategy
    // variable order); sections repeat where kinds alternate.
    let mut open: Option<VarKind> = None;
    for d in vars.declarations() {
        let (kind, line) = match *d {
            Symbol::Bool(id) => {
                let v = vars.bool_var(id);
                if crate::lines::check_var_name(&v.name, false).is_err()
                    || crate::lines::KEYWORDS.contains(&v.name.as_str())
                {
                    return Err(PrintError::BadName(v.name.clone()));
                }
                (v.kind, v.name.clone())
            }
            Symbol::Int(int) => {
                let iv = vars.int_var(int);
                (iv.kind, format!("{}:{}...{}", iv.name, iv.min, iv.max))
            }
        };
        if open != Some(kind) {
            if open.is_some() {
                out.push('\n');
            }
            let _ = writeln!(out, "{}", kind.section_name());
            open = Some(kind);
        }
        let _ = writeln!(out, "{line}");
    }
    if open.is_some() {
        out.push('\n');
    }
    let declared = |k: VarKind| {
        vars.declarations().iter().any(|d| match *d {
            Symbol::Bool(id) => vars.kind(id) == k,
            Symbol::Int(int) => vars.int_var(int).kind == k,
        })
    };
    for kind in [VarKind::Input, VarKind::Output] {
        if !declared(kind) {
            let _ = writeln!(out, "{}\n", kind.section_name());
        }
    }
    // Both structured formats carry the repair sections (env_repair's
    // compiler reads them in either).
    let sections: Vec<(Section, Vec<&Entry>)> =
        Section::ALL.iter().map(|s| (*s, spec.entries(*s).iter().collect())).collect();
    for (s, entries) in sections {
        let printable: Vec<&Entry> = entries
            .into_iter()
            .filter(|e| !matches!(e, Entry::Formula(f) if matches!(f.origin, Origin::RangeLimit { .. })))
            .collect();
        write_section(&mut out, s, printable, |out, f| {
            let size = tree_size(&f.formula);
            if size > MAX_TREE {
                return Err(PrintError::TooLarge(size));
            }
            let _ = writeln!(out, "{}", formula_to_structured(&f.formula, vars));
            Ok(())
        })?;
    }
    Ok(out)
}

/// Writes one formula section, header, comments and a blank line after,
/// with `formula` writing each formula line; nothing when it is empty.
pub(crate) fn write_section<E>(
    out: &mut String,
    section: Section,
    entries: Vec<&Entry>,
    mut formula: impl FnMut(&mut String, &SpecFormula) -> Result<(), E>,
) -> Result<(), E> {
    if entries.is_empty() {
        return Ok(());
    }
    let _ = writeln!(out, "{}", section.header());
    for e in entries {
        match e {
            Entry::Comment(c) => {
                let _ = writeln!(out, "{c}");
            }
            Entry::Formula(f) => formula(out, f)?,
        }
    }
    out.push('\n');
    Ok(())
}

/// A variable name followed by its primes (`x''`), as every format writes it.
pub(crate) fn write_primed(out: &mut String, name: &str, primes: u8) {
    out.push_str(name);
    for _ in 0..primes {
        out.push('\'');
    }
}

/// Size of the formula written as a tree (shared nodes counted each time).
pub fn tree_size(f: &Formula) -> u128 {
    let mut memo = NodeMap::default();
    fn go(f: &Formula, memo: &mut NodeMap<u128>) -> u128 {
        if let Some(v) = memo.get(&f.ptr()) {
            return *v;
        }
        let v = match f.node() {
            Node::Not(a) => 1 + go(a, memo),
            Node::Bin(_, a, b) => (1 + go(a, memo)).saturating_add(go(b, memo)),
            _ => 1,
        };
        memo.insert(f.ptr(), v);
        v
    }
    go(f, &mut memo)
}

fn prec(op: BinOp) -> u8 {
    match op {
        BinOp::Iff => 1,
        BinOp::Implies => 2,
        BinOp::Xor => 3,
        BinOp::Or => 4,
        BinOp::And => 5,
    }
}

fn op_str(op: BinOp) -> &'static str {
    match op {
        BinOp::Iff => "<->",
        BinOp::Implies => "->",
        BinOp::Xor => "^",
        BinOp::Or => "|",
        BinOp::And => "&",
    }
}

/// Precedence of a formula's top operator; atoms and unary bind tightest.
fn level(f: &Formula) -> u8 {
    match f.node() {
        Node::Bin(op, _, _) => prec(*op),
        _ => 10,
    }
}

/// One formula in infix syntax, with the fewest parentheses that parse back
/// to the same tree.
pub fn formula_to_structured(f: &Formula, vars: &VarTable) -> String {
    let mut out = String::new();
    write_infix(f, vars, &mut out);
    out
}

fn write_infix(f: &Formula, vars: &VarTable, out: &mut String) {
    write_node(f, vars, false, out)
}

/// Writes `f`; `short` says that `f` is inside a chain of its operator
/// already known to be short, so that the chain is measured once, not at
/// every link.
fn write_node(f: &Formula, vars: &VarTable, short: bool, out: &mut String) {
    match f.node() {
        Node::Bin(op @ (BinOp::And | BinOp::Or), a, b) => {
            if !short {
                let operands = f.chain_operands(*op, MAX_LEFT_CHAIN);
                if operands.len() > MAX_LEFT_CHAIN {
                    return write_flat(*op, &f.chain_operands(*op, usize::MAX), vars, out);
                }
            }
            write_bin(*op, a, b, vars, out);
        }
        Node::Bin(op, a, b) => write_bin(*op, a, b, vars, out),
        _ => write_leaf(f, vars, out),
    }
}

/// A long chain (more than [`MAX_LEFT_CHAIN`] operands) as one flat list,
/// `a & b & c & ...`: the parsers build such a chain balanced, so it reads
/// back as the tree it was printed from, however it was grouped.
fn write_flat(op: BinOp, operands: &[Formula], vars: &VarTable, out: &mut String) {
    let p = prec(op);
    for (i, x) in operands.iter().enumerate() {
        if i > 0 {
            let _ = write!(out, " {} ", op_str(op));
        }
        wrap(x, vars, level(x) < p, out);
    }
}

fn write_bin(op: BinOp, a: &Formula, b: &Formula, vars: &VarTable, out: &mut String) {
    let p = prec(op);
    // Every level is left-associative: a right operand of equal
    // precedence needs parentheses, a left one does not.
    let paren_a = level(a) < p;
    let paren_b = level(b) <= p;
    // Within a short chain every sub-chain of the same operator is short.
    let short = |x: &Formula| matches!(x.node(), Node::Bin(o, ..) if *o == op);
    wrap_short(a, vars, paren_a, short(a), out);
    let _ = write!(out, " {} ", op_str(op));
    wrap_short(b, vars, paren_b, short(b), out);
}

fn write_leaf(f: &Formula, vars: &VarTable, out: &mut String) {
    match f.node() {
        Node::Const(true) => out.push_str("TRUE"),
        Node::Const(false) => out.push_str("FALSE"),
        Node::Var(Lit { var, primes }) => write_primed(out, vars.name(*var), *primes),
        Node::Not(a) => {
            out.push('!');
            if level(a) < 10 {
                out.push('(');
                write_infix(a, vars, out);
                out.push(')');
            } else {
                write_infix(a, vars, out);
            }
        }
        Node::Bin(op, a, b) => write_bin(*op, a, b, vars, out),
        Node::Cmp(op, a, b) => {
            write_int(a, vars, out);
            let _ = write!(out, " {} ", op.symbol());
            write_int(b, vars, out);
        }
    }
}

fn wrap(f: &Formula, vars: &VarTable, paren: bool, out: &mut String) {
    wrap_short(f, vars, paren, false, out)
}

/// `f`, in parentheses when `paren`; `short` as in [`write_node`], passed
/// on only to an operand of the same operator.
fn wrap_short(f: &Formula, vars: &VarTable, paren: bool, short: bool, out: &mut String) {
    if paren {
        out.push('(');
    }
    write_node(f, vars, short, out);
    if paren {
        out.push(')');
    }
}

fn write_int(e: &IntExpr, vars: &VarTable, out: &mut String) {
    match e {
        IntExpr::Lit(v) => {
            let _ = write!(out, "{v}");
        }
        IntExpr::Var { int, primes } => write_primed(out, &vars.int_var(*int).name, *primes),
        IntExpr::Add(a, b) => {
            // `+` is right-recursive in Slugs' grammar: a left sum needs parentheses.
            if matches!(**a, IntExpr::Add(..)) {
                out.push('(');
                write_int(a, vars, out);
                out.push(')');
            } else {
                write_int(a, vars, out);
            }
            out.push_str(" + ");
            write_int(b, vars, out);
        }
    }
}
