//! The standard fixpoint's controllable predecessor, split by the next
//! outputs the system's step relation determines.
//!
//! Where `sys_step` is `C(x, y, x', d') & L(r')`, the next outputs fall in
//! two kinds: `d'`, each a function of the current state and the next
//! inputs, and `r'`, read only by constraints of their own (such as Slugs'
//! range limits, `movx' <= 2`). One step of the fixpoint,
//!
//! ```text
//! forall x'. (rho_e -> exists y'. (sys_step & T))
//! ```
//!
//! is then, with `P_v = C[d' := v]` (disjoint, as `d'` is determined) and
//! `W_v = exists r'. (L & T[d' := v])`,
//!
//! ```text
//! forall x'. (rho_e -> \/_v P_v)  &  /\_v forall x'. (rho_e & P_v -> W_v)
//! ```
//!
//! (where rho_e holds, at most one `P_v` does, and both sides then ask for
//! its `W_v`). The first conjunct does not depend on `T` and is made once.
//! Each `W_v` reads only what `T` reads, while `exists y'. (sys_step & T)`
//! ties the current state to the next one through `C`: on
//! moving_obstacle, `obsmove'` says whether the obstacle stayed, and that
//! product was 1.7 times the size of `T` (1.2 million nodes on 128 x 128).
//! The result is the same BDD, so the iterates, the stored layers and the
//! strategies do not change; only the work to reach them does.

use crate::encode::Encoding;
use crate::SynthError;
use mend_bdd::BddManager;
use mend_logic::VarKind;

/// Most determined next-output bits split on: each case costs an
/// and-exists and an imp-forall of its own.
const MAX_SPLIT_BITS: usize = 3;

/// `sys_step` as its cases (see the module docs).
pub(crate) struct StepSplit<M: BddManager> {
    /// r': the next outputs only `local` reads.
    free: M::VarSet,
    /// L(r'), TRUE where no constraint reads r' alone.
    local: M::Bdd,
    /// Each value of d' that some state allows.
    cases: Vec<Case<M>>,
    /// forall x'. (rho_e -> exists d'. C): each move of the environment
    /// leaves the system a determined answer.
    answerable: M::Bdd,
}

/// One value v of the determined outputs d'.
struct Case<M: BddManager> {
    /// d' = v, as literals.
    literals: Vec<(u32, bool)>,
    /// rho_e & P_v: the environment's moves after which d' = v.
    relation: M::Bdd,
}

impl<M: BddManager> StepSplit<M> {
    /// How many cases the step is split into.
    pub(crate) fn cases(&self) -> usize {
        self.cases.len()
    }
}

impl<M: BddManager> Encoding<M> {
    /// The next-output bits `sys_step` reads that it also determines: for
    /// each, no assignment of the other variables allows both values. Stops
    /// at one more than [`MAX_SPLIT_BITS`] (Cinderella determines 24 of 27,
    /// and each test leaves nodes behind).
    fn determined_outputs(&self, outs: &[u32], support: &[u32]) -> Result<Vec<u32>, SynthError> {
        let m = &self.mgr;
        let mut determined = Vec::new();
        for &bit in outs.iter().filter(|b| support.contains(b)) {
            let others: Vec<u32> = outs.iter().copied().filter(|v| *v != bit).collect();
            let others = m.varset(&others)?;
            let allowed = |value: bool| -> Result<M::Bdd, SynthError> {
                Ok(m.exists(&m.restrict(&self.sys_step, &[(bit, value)])?, &others)?)
            };
            if m.is_false(&m.and(&allowed(true)?, &allowed(false)?)?) {
                determined.push(bit);
                if determined.len() > MAX_SPLIT_BITS {
                    break;
                }
            }
        }
        Ok(determined)
    }

    /// `sys_step` split by the next outputs it determines, or `None` where
    /// it determines none (or more than [`MAX_SPLIT_BITS`]), where its other
    /// next outputs are tied to the rest of the step, or where rho_e is
    /// kept in clusters (each case would need clusters of its own).
    pub(crate) fn step_split(&self) -> Result<Option<StepSplit<M>>, SynthError> {
        let m = &self.mgr;
        let rho_e = match self.env.cluster_list() {
            [] => m.tt(),
            [one] => one.clone(),
            _ => return Ok(None),
        };
        let outs = self.kind_vars(&self.post_vars, VarKind::Output);
        let support = m.support(&self.sys_step);
        let determined = self.determined_outputs(&outs, &support)?;
        if determined.is_empty() || determined.len() > MAX_SPLIT_BITS {
            return Ok(None);
        }
        let free_vars: Vec<u32> = outs.iter().copied().filter(|v| !determined.contains(v)).collect();
        let free = m.varset(&free_vars)?;
        let coupled = m.exists(&self.sys_step, &free)?;
        let tied: Vec<u32> = support.into_iter().filter(|v| !free_vars.contains(v)).collect();
        let local = m.exists(&self.sys_step, &m.varset(&tied)?)?;
        if m.and(&coupled, &local)? != self.sys_step {
            return Ok(None);
        }
        let mut cases = Vec::new();
        for code in 0..1u32 << determined.len() {
            let literals: Vec<(u32, bool)> =
                determined.iter().enumerate().map(|(i, bit)| (*bit, code >> i & 1 == 1)).collect();
            let guard = m.restrict(&coupled, &literals)?;
            if !m.is_false(&guard) {
                cases.push(Case { relation: m.and(&rho_e, &guard)?, literals });
            }
        }
        let some_answer = m.exists(&coupled, &m.varset(&determined)?)?;
        let answerable = self.env.forall_next(m, &some_answer)?;
        Ok(Some(StepSplit { free, local, cases, answerable }))
    }

    /// forall x'. (rho_e -> exists y'. (sys_step & target)), case by case.
    pub(crate) fn split_forall(&self, split: &StepSplit<M>, target: &M::Bdd) -> Result<M::Bdd, SynthError> {
        let m = &self.mgr;
        let mut all = split.answerable.clone();
        for Case { literals, relation } in &split.cases {
            let case = m.restrict(target, literals)?;
            let wanted = if m.is_true(&split.local) {
                m.exists(&case, &split.free)?
            } else {
                m.and_exists(&case, &split.local, &split.free)?
            };
            all = m.and(&all, &m.imp_forall(relation, &wanted, &self.post_in)?)?;
            if m.is_false(&all) {
                break;
            }
        }
        Ok(all)
    }
}

#[cfg(test)]
mod tests;
