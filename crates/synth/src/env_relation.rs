//! The environment's safety relation rho_e as a conjunction of clusters
//! with an early-quantification schedule (a partitioned transition
//! relation, as in Burch, Clarke and Long's image computation).
//!
//! Built from `[ENV_TRANS]`'s formulas, conjoined in file order into
//! clusters of at most [`CLUSTER_NODES`] nodes; a next-state variable is
//! quantified right after the last cluster that reads it. Where every
//! formula fits one cluster (most specs) the relation is one BDD and the
//! fixpoints use the fused `imp_forall` as before. Where the whole product
//! would be huge (factory_assembly 5x5: 1.96 million nodes and 0.75 s to
//! build from formulas of a few hundred nodes each) the fixpoints never
//! build it; what needs the product itself gets it on first use
//! ([`EnvRelation::whole`]). Every result is the same BDD either way.

use crate::SynthError;
use mend_bdd::BddManager;
use std::cell::OnceCell;

/// Largest cluster, in nodes: below it one conjunction costs less than
/// the quantification steps it would add.
pub const CLUSTER_NODES: usize = 1 << 13;

/// rho_e, clustered (see the module docs).
pub struct EnvRelation<M: BddManager> {
    clusters: Vec<M::Bdd>,
    /// Per cluster, the next-state variables read by no later cluster.
    after: Vec<Option<M::VarSet>>,
    /// The next-state variables no cluster reads.
    before: Option<M::VarSet>,
    /// Every next-state input, for the one-cluster case.
    post_in: M::VarSet,
    whole: OnceCell<M::Bdd>,
}

impl<M: BddManager> EnvRelation<M> {
    /// The conjunction of `parts` over next-state inputs `post_in_vars`
    /// (`post_in` their set), in clusters of at most `cluster_nodes` nodes
    /// (a part bigger than that is a cluster of its own).
    pub fn new(
        mgr: &M,
        parts: Vec<M::Bdd>,
        post_in_vars: &[u32],
        post_in: &M::VarSet,
        cluster_nodes: usize,
    ) -> Result<Self, SynthError> {
        let mut clusters: Vec<M::Bdd> = Vec::new();
        for part in parts {
            if mgr.is_true(&part) {
                continue;
            }
            if let Some(last) = clusters.last_mut() {
                let joined = mgr.and(last, &part)?;
                if mgr.node_count(&joined) <= cluster_nodes {
                    *last = joined;
                    continue;
                }
            }
            clusters.push(part);
        }
        if clusters.len() > 1 && clusters.iter().any(|c| mgr.is_false(c)) {
            clusters = vec![mgr.ff()];
        }
        Self::scheduled(mgr, clusters, post_in_vars, post_in)
    }

    /// One BDD, unclustered (repair's game builds its relation itself):
    /// every next-state input is quantified after it, so no schedule is
    /// computed.
    pub fn single(whole: M::Bdd, post_in: &M::VarSet) -> Self {
        EnvRelation {
            clusters: vec![whole.clone()],
            after: vec![Some(post_in.clone())],
            before: None,
            post_in: post_in.clone(),
            whole: OnceCell::from(whole),
        }
    }

    fn scheduled(
        mgr: &M,
        clusters: Vec<M::Bdd>,
        post_in_vars: &[u32],
        post_in: &M::VarSet,
    ) -> Result<Self, SynthError> {
        let mut last_reader: Vec<Option<usize>> = vec![None; post_in_vars.len()];
        for (i, c) in clusters.iter().enumerate() {
            let mut support = mgr.support(c);
            support.sort_unstable();
            for (k, v) in post_in_vars.iter().enumerate() {
                if support.binary_search(v).is_ok() {
                    last_reader[k] = Some(i);
                }
            }
        }
        let set_of = |vars: Vec<u32>| -> Result<Option<M::VarSet>, SynthError> {
            Ok(if vars.is_empty() { None } else { Some(mgr.varset(&vars)?) })
        };
        let pick = |want: Option<usize>| -> Vec<u32> {
            post_in_vars.iter().zip(&last_reader).filter(|(_, r)| **r == want).map(|(v, _)| *v).collect()
        };
        let after = (0..clusters.len()).map(|i| set_of(pick(Some(i)))).collect::<Result<_, _>>()?;
        let whole = OnceCell::new();
        match clusters.as_slice() {
            [] => drop(whole.set(mgr.tt())),
            [one] => drop(whole.set(one.clone())),
            _ => {}
        }
        Ok(EnvRelation { before: set_of(pick(None))?, after, clusters, post_in: post_in.clone(), whole })
    }

    /// How many clusters the relation has (1: one BDD).
    pub fn clusters(&self) -> usize {
        self.clusters.len()
    }

    /// The clusters, whose conjunction is rho_e.
    pub(crate) fn cluster_list(&self) -> &[M::Bdd] {
        &self.clusters
    }

    /// rho_e itself, built from the clusters on first use.
    pub fn whole(&self, mgr: &M) -> Result<M::Bdd, SynthError> {
        if let Some(w) = self.whole.get() {
            return Ok(w.clone());
        }
        let w = crate::encode::balanced(mgr, self.clusters.clone(), |a, b| mgr.and(a, b))?;
        let _ = self.whole.set(w.clone());
        Ok(w)
    }

    /// exists x'. (rho_e & f), quantifying each variable as soon as no
    /// cluster left reads it.
    pub fn exists_next(&self, mgr: &M, f: &M::Bdd) -> Result<M::Bdd, SynthError> {
        let mut acc = match &self.before {
            Some(vars) => mgr.exists(f, vars)?,
            None => f.clone(),
        };
        for (c, vars) in self.clusters.iter().zip(&self.after) {
            acc = match vars {
                Some(vars) => mgr.and_exists(&acc, c, vars)?,
                None => mgr.and(&acc, c)?,
            };
            if mgr.is_false(&acc) {
                break;
            }
        }
        Ok(acc)
    }

    /// forall x'. (rho_e -> s): the environment's every move lands in `s`.
    pub fn forall_next(&self, mgr: &M, s: &M::Bdd) -> Result<M::Bdd, SynthError> {
        match self.clusters.as_slice() {
            [] => Ok(mgr.forall(s, &self.post_in)?),
            [one] => Ok(mgr.imp_forall(one, s, &self.post_in)?),
            _ => Ok(mgr.not(&self.exists_next(mgr, &mgr.not(s)?)?)?),
        }
    }

    /// rho_e & `f`, cluster by cluster: cheap where `f` fixes the current
    /// state (a strategy's node), whatever the size of rho_e.
    pub fn and(&self, mgr: &M, f: &M::Bdd) -> Result<M::Bdd, SynthError> {
        if let Some(w) = self.whole.get() {
            return Ok(mgr.and(f, w)?);
        }
        let mut acc = f.clone();
        for c in &self.clusters {
            acc = mgr.and(&acc, c)?;
        }
        Ok(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_bdd::{BddOptions, OxiddManager};

    /// Variables 0..2n: `2k` is x_k, `2k + 1` is x_k'.
    fn relation_parts(m: &OxiddManager, n: u32, seed: u64) -> Vec<mend_bdd::OxiddBdd> {
        let mut r = seed;
        let mut next = move || {
            r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (r >> 33) as u32
        };
        (0..2 * n)
            .map(|_| {
                let (a, b, c) = (next() % n, next() % n, next() % n);
                let now = m.or(&m.var(2 * a).unwrap(), &m.not_var(2 * b).unwrap()).unwrap();
                let then = m.xor(&m.var(2 * c + 1).unwrap(), &m.var(2 * ((c + 1) % n) + 1).unwrap()).unwrap();
                m.imp(&now, &then).unwrap()
            })
            .collect()
    }

    /// Every cluster size, down to one part per cluster, gives the same
    /// images as the product in one BDD.
    #[test]
    fn clustered_images_equal_the_products() {
        let n = 6;
        let m = OxiddManager::new(2 * n, &BddOptions::small()).unwrap();
        let post: Vec<u32> = (0..n).map(|k| 2 * k + 1).collect();
        let post_set = m.varset(&post).unwrap();
        for seed in 0..8 {
            let parts = relation_parts(&m, n, seed);
            let whole = parts.iter().fold(m.tt(), |acc, p| m.and(&acc, p).unwrap());
            let single = EnvRelation::single(whole.clone(), &post_set);
            let targets: Vec<_> = relation_parts(&m, n, seed + 100)
                .into_iter()
                .map(|t| m.or(&t, &m.var(2 * (seed as u32 % n)).unwrap()).unwrap())
                .collect();
            for limit in [1, 4, 16, 1 << 20] {
                let clustered = EnvRelation::new(&m, parts.clone(), &post, &post_set, limit).unwrap();
                assert_eq!(clustered.whole(&m).unwrap(), whole, "seed {seed}, limit {limit}");
                for t in &targets {
                    let e = clustered.exists_next(&m, t).unwrap();
                    assert_eq!(e, single.exists_next(&m, t).unwrap(), "seed {seed}, limit {limit}");
                    assert_eq!(e, m.exists(&m.and(&whole, t).unwrap(), &post_set).unwrap());
                    let a = clustered.forall_next(&m, t).unwrap();
                    assert_eq!(a, m.imp_forall(&whole, t, &post_set).unwrap(), "seed {seed}, limit {limit}");
                    let fresh = EnvRelation::new(&m, parts.clone(), &post, &post_set, limit).unwrap();
                    assert_eq!(fresh.and(&m, t).unwrap(), m.and(&whole, t).unwrap());
                }
                if limit == 1 {
                    assert!(clustered.clusters() > 1, "seed {seed}: one part per cluster");
                }
            }
        }
    }
}
