//! Helpers shared by the integration tests: the env_repair fixture, and
//! comparing specs section by section as BDDs.

#![allow(dead_code)]

use mend_bdd::{BddManager, OxiddManager};
use mend_logic::NodeMap;
use mend_logic::{Formula, Node, Section, Spec};
use mend_synth::{Encoding, OrderChoice};
use std::path::PathBuf;

/// A file of env_repair's `three_violations` input folder.
pub fn fixture(rel: &str) -> PathBuf {
    mend_test_support::data("fixtures/env_repair/three_violations").join(rel)
}

/// `f` with its variables renamed into `to`'s table (by name).
fn remap(f: &Formula, from: &Spec, to: &Spec) -> Result<Formula, String> {
    Ok(match f.node() {
        Node::Const(b) => Formula::constant(*b),
        Node::Var(l) => {
            let name = from.vars.name(l.var);
            match to.vars.lookup(name) {
                Some(mend_logic::Symbol::Bool(v)) => Formula::lit(v, l.primes),
                _ => return Err(format!("variable `{name}` is not in the other spec")),
            }
        }
        Node::Not(a) => Formula::not(remap(a, from, to)?),
        Node::Bin(op, a, b) => Formula::bin(*op, remap(a, from, to)?, remap(b, from, to)?),
        Node::Cmp(..) => return Err("integer comparison".into()),
    })
}

/// The sections whose conjunctions differ between `actual` and `expected`
/// (as BDDs over `expected`'s variables; liveness sections compared goal
/// by goal as Slugs reads them, in order).
pub fn differing_sections(actual: &Spec, expected: &Spec) -> Result<Vec<Section>, String> {
    // The heuristic order: with the declared one these mutual exclusions
    // take a minute to build.
    let enc: Encoding<OxiddManager> =
        Encoding::new(expected, &mend_synth::bdd_options_for(expected), &OrderChoice::Heuristic)
            .map_err(|e| e.to_string())?;
    let m = &enc.mgr;
    let mut memo = NodeMap::default();
    let mut out = Vec::new();
    for s in Section::ALL {
        let bdds = |spec: &Spec, memo: &mut NodeMap<_>| -> Result<Vec<_>, String> {
            let mut v = Vec::new();
            for f in spec.formulas(s) {
                if std::ptr::eq(spec, expected) {
                    v.push(enc.formula(&f.formula, memo).map_err(|e| e.to_string())?);
                } else {
                    // The memo is keyed by node address and a remapped
                    // formula is dropped after its translation, so it gets
                    // a memo of its own.
                    let g = remap(&f.formula, spec, expected)?;
                    v.push(enc.formula(&g, &mut NodeMap::default()).map_err(|e| e.to_string())?);
                }
            }
            Ok(v)
        };
        let a = bdds(actual, &mut memo)?;
        let e = bdds(expected, &mut memo)?;
        let same = if matches!(s, Section::SysLiveness | Section::EnvLiveness) {
            a == e
        } else {
            let conj = |v: &[_]| -> Result<_, String> {
                let mut acc = m.tt();
                for b in v {
                    acc = m.and(&acc, b).map_err(|e| e.to_string())?;
                }
                Ok(acc)
            };
            conj(&a)? == conj(&e)?
        };
        if !same {
            out.push(s);
        }
    }
    Ok(out)
}
