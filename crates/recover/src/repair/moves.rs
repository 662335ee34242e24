//! The single steps a new skill may take: an explicit relation over the
//! controllable inputs, given by whoever knows the workspace (the
//! scenario's adjacency and where each pick and place can be done from,
//! or a user's list of feasible transitions). Without one, a step is any
//! change the spec's hard constraints allow, which in a one-hot location
//! encoding lets a new skill jump between regions that do not touch.

mod list;

use super::context::SkillContext;
use super::game::Game;
use super::RepairError;
pub use list::MovesError;
use mend_bdd::BddManager;
use mend_logic::{Spec, Symbol, VarId};
use std::collections::BTreeSet;

/// One kind of step, as literals over input names: the step is allowed
/// from a state where `guard` and `from` hold to one where `to` holds, and
/// every controllable input that neither `from` nor `to` mentions keeps
/// its value (one base move, one pick, one place).
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Move {
    /// What holds before the step and is not changed by it (the region the
    /// base stands in for a pick); any input.
    pub guard: Vec<(String, bool)>,
    /// The controllable inputs the step changes, before it.
    pub from: Vec<(String, bool)>,
    /// The same inputs (or some of them), after it.
    pub to: Vec<(String, bool)>,
}

impl Move {
    /// `object` from `from` to `to` in env_repair's one-hot encoding
    /// (`p_<object>_<location>`), under `guard`.
    pub fn one_hot(object: &str, from: &str, to: &str, guard: Vec<(String, bool)>) -> Move {
        let (a, b) = (format!("p_{object}_{from}"), format!("p_{object}_{to}"));
        Move { guard, from: vec![(a.clone(), true), (b.clone(), false)], to: vec![(a, false), (b, true)] }
    }

    /// Symbols that are true before and after, as a plain (not one-hot)
    /// step: `x0 & y1 -> x1 & y1` sets `x0` false and `x1` true.
    pub(crate) fn plain(before: &[&str], after: &[&str]) -> Move {
        let (b, a): (BTreeSet<&str>, BTreeSet<&str>) =
            (before.iter().copied().collect(), after.iter().copied().collect());
        let changed: Vec<&str> = b.symmetric_difference(&a).copied().collect();
        Move {
            guard: b.intersection(&a).map(|n| (n.to_string(), true)).collect(),
            from: changed.iter().map(|n| (n.to_string(), b.contains(n))).collect(),
            to: changed.iter().map(|n| (n.to_string(), a.contains(n))).collect(),
        }
    }
}

/// The steps a new skill may take (see the module comment).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AllowedMoves {
    /// Every allowed kind of step.
    pub moves: Vec<Move>,
}

impl AllowedMoves {
    /// The moves of a feasible-transitions list: one step per line as
    /// repair describes steps (`base: x2 -> x4`, several objects joined
    /// with `, `; `x0&y1 -> x1&y1` for inputs not named after objects, `-`
    /// for none), `#` comments. A line that is neither is an error at its
    /// line and column.
    pub fn parse(text: &str) -> Result<AllowedMoves, MovesError> {
        Ok(AllowedMoves { moves: list::parse(text)?.into_iter().map(|(m, _)| m).collect() })
    }

    /// [`AllowedMoves::parse`], and every name must be one of `spec`'s
    /// inputs, every changed one controllable: a misspelt object or place
    /// was left out of the relation, and repair then found no way to go.
    pub fn parse_for(text: &str, spec: &Spec) -> Result<AllowedMoves, MovesError> {
        let lines = list::parse(text)?;
        let controllable = SkillContext::derive(spec).ok().map(|c| c.controllable);
        for (_, names) in &lines {
            for n in names {
                list::check_name(text, spec, controllable.as_deref(), n)?;
            }
        }
        Ok(AllowedMoves { moves: lines.into_iter().map(|(m, _)| m).collect() })
    }
}

/// A move with its names resolved to the spec's variables.
struct Resolved {
    guard: Vec<(VarId, bool)>,
    from: Vec<(VarId, bool)>,
    to: Vec<(VarId, bool)>,
}

/// `moves` as a relation over the inputs (x) and the controllable inputs'
/// next values (x'). A move naming a variable the spec does not have, or
/// changing one that is not controllable, can never be made and is left
/// out.
pub(crate) fn relation<M: BddManager>(game: &Game<M>, moves: &AllowedMoves) -> Result<M::Bdd, RepairError> {
    let m = game.m();
    let ctl = &game.ctx.controllable;
    let id = |n: &str| match game.spec.vars.lookup(n) {
        Some(Symbol::Bool(v)) => Some(v),
        _ => None,
    };
    let resolve = |lits: &[(String, bool)], controllable: bool| -> Option<Vec<(VarId, bool)>> {
        lits.iter().map(|(n, b)| id(n).filter(|v| !controllable || ctl.contains(v)).map(|v| (v, *b))).collect()
    };
    let index: std::collections::HashMap<VarId, usize> = ctl.iter().enumerate().map(|(k, v)| (*v, k)).collect();
    let group_of = |v: &VarId| index.get(v).and_then(|k| game.control_group(*k));
    let mut acc = m.ff();
    for mv in &moves.moves {
        let (Some(guard), Some(from), Some(to)) =
            (resolve(&mv.guard, false), resolve(&mv.from, true), resolve(&mv.to, true))
        else {
            continue;
        };
        let r = Resolved { guard, from, to };
        let changed: BTreeSet<VarId> = r.from.iter().chain(&r.to).map(|(v, _)| *v).collect();
        let lits = r.guard.iter().chain(&r.from).map(|l| (l, 0)).chain(r.to.iter().map(|l| (l, 1)));
        let mut parts = Vec::new();
        for ((v, b), primes) in lits {
            let l = game.enc.literal(mend_logic::Lit { var: *v, primes })?;
            parts.push(if *b { l } else { m.not(&l)? });
        }
        // A location group the move puts somewhere before and after is
        // fixed by that: its other members are false on both sides.
        let placed = |side: &[(VarId, bool)]| -> BTreeSet<usize> {
            side.iter().filter(|(_, b)| *b).filter_map(|(v, _)| group_of(v)).collect()
        };
        let fixed: BTreeSet<usize> = placed(&r.from).intersection(&placed(&r.to)).copied().collect();
        let kept = |k: usize| !changed.contains(&ctl[k]) && game.control_group(k).is_none_or(|g| !fixed.contains(&g));
        parts.push(game.controls_equal(kept, 0, 1)?);
        acc = m.or(&acc, &game.enc.conjoin(parts)?)?;
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feasible_transition_lines_become_moves() {
        let moves =
            AllowedMoves::parse("# base moves\nbase: x2 -> x4\nbase: x1 -> x2, cup: shelf -> ee\nx0&y1 -> x1&y1\n")
                .expect("parses");
        assert_eq!(moves.moves.len(), 3);
        assert_eq!(moves.moves[0], Move::one_hot("base", "x2", "x4", Vec::new()));
        assert_eq!(moves.moves[1].from.len(), 4);
        let plain = &moves.moves[2];
        assert_eq!(plain.guard, vec![("y1".to_string(), true)]);
        assert_eq!(plain.from, vec![("x0".to_string(), true), ("x1".to_string(), false)]);
        assert_eq!(plain.to, vec![("x0".to_string(), false), ("x1".to_string(), true)]);
        assert!(AllowedMoves::parse("base x2 x4").is_err());
    }
}
