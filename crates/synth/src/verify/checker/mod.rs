//! The checker proper: edges, successors, initial cover and liveness of
//! one explicit strategy against one spec.

use super::*;

mod liveness;
mod sets;
use crate::strategy::{Strategy, StrategyNode};
use crate::{Semantics, SynthError};
use mend_bdd::{BddManager, BddOptions};
use mend_logic::{Assignment, Compiled, Section, Spec, VarId, VarKind};
use sets::Sets;
use std::collections::{HashMap, HashSet, VecDeque};
use std::time::Duration;

pub(super) struct Checker<'a, M: BddManager> {
    spec: &'a Spec,
    s: &'a Strategy,
    /// Spec variable of each strategy variable.
    perm: Vec<VarId>,
    /// Strategy positions of the inputs.
    inputs: Vec<usize>,
    sets: Sets<M>,
    /// CSR edges: node u's successors are `succ[start[u]..start[u + 1]]`.
    start: Vec<usize>,
    succ: Vec<usize>,
}

impl<'a, M: BddManager> Checker<'a, M> {
    /// `bdd` sizes the manager of the checker's own BDDs ([`Sets`]).
    pub(super) fn new(spec: &'a Spec, s: &'a Strategy, bdd: &BddOptions) -> Result<Self, VerifyError> {
        let mut perm = Vec::with_capacity(s.variables.len());
        let mut seen = HashSet::new();
        for name in &s.variables {
            if !seen.insert(name.as_str()) {
                return Err(VerifyError::DuplicateVariable { name: name.clone() });
            }
            match spec.vars.lookup(name) {
                Some(mend_logic::Symbol::Bool(id)) => perm.push(id),
                _ => return Err(VerifyError::UnknownVariable { name: name.clone() }),
            }
        }
        if let Some((_, v)) = spec.vars.bools().find(|(_, v)| !seen.contains(v.name.as_str())) {
            return Err(VerifyError::MissingVariable { name: v.name.clone() });
        }
        let inputs: Vec<usize> = (0..perm.len()).filter(|&p| spec.vars.kind(perm[p]) == VarKind::Input).collect();
        let n = s.nodes.len();
        let mut start = Vec::with_capacity(n + 1);
        let mut succ = Vec::new();
        for (u, node) in s.nodes.iter().enumerate() {
            if node.state.len() != perm.len() {
                return Err(VerifyError::Malformed {
                    node: u,
                    what: format!("state has {} values for {} variables", node.state.len(), perm.len()),
                });
            }
            if let Some(t) = node.trans.iter().find(|&&t| t >= n) {
                return Err(VerifyError::Malformed {
                    node: u,
                    what: format!("successor {t} does not exist (the strategy has {n} nodes)"),
                });
            }
            start.push(succ.len());
            succ.extend_from_slice(&node.trans);
        }
        start.push(succ.len());
        let sets = Sets::new(spec, &perm, &inputs, bdd)?;
        Ok(Checker { spec, s, perm, inputs, sets, start, succ })
    }

    fn node(&self, u: usize) -> &StrategyNode {
        &self.s.nodes[u]
    }

    fn valuation(&self, state: &[bool]) -> Valuation {
        Valuation(self.s.variables.iter().cloned().zip(state.iter().copied()).collect())
    }

    fn input_valuation(&self, values: impl IntoIterator<Item = bool>) -> Valuation {
        Valuation(self.inputs.iter().map(|&p| self.s.variables[p].clone()).zip(values).collect())
    }

    fn load(&self, a: &mut Assignment, state: &[bool], primes: u8) {
        for (p, &v) in state.iter().enumerate() {
            a.set_var(self.perm[p], primes, v);
        }
    }

    fn edges(&self, u: usize) -> std::ops::Range<usize> {
        self.start[u]..self.start[u + 1]
    }

    pub(super) fn run(&self, opts: &VerifyOptions) -> Result<VerifyReport, VerifyError> {
        // 1. Initial nodes, and the initial states they cover.
        let initial = self.initial_nodes(opts.initial)?;
        self.check_coverage(&initial, opts.semantics)?;
        // 2 and 3, node by node.
        let dead_ends = self.check_transitions()?;
        let reachable = self.reachable(&initial);
        if opts.cooperative {
            self.check_no_reachable_dead_end(&reachable)?;
        }
        // 4. Goals on edges.
        let env_goals = goals(self.spec, Section::EnvLiveness);
        let sys_goals = goals(self.spec, Section::SysLiveness);
        let env_sat = self.goal_edges(&env_goals);
        let sys_sat = self.goal_edges(&sys_goals);
        let mut sccs_examined = 0;
        for ((_, place), sat) in sys_goals.iter().zip(&sys_sat) {
            sccs_examined += self.check_goal_cycles(&reachable, sat, &env_sat, *place)?;
        }
        if opts.cooperative {
            self.check_env_goals_reachable(&reachable, &env_goals, &env_sat)?;
        }
        Ok(VerifyReport {
            nodes: self.s.nodes.len(),
            edges: self.succ.len(),
            initial_nodes: initial.len(),
            reachable_nodes: reachable.iter().filter(|&&r| r).count(),
            dead_ends,
            env_goals: env_goals.len(),
            sys_goals: sys_goals.len(),
            sccs_examined,
            elapsed: Duration::ZERO,
        })
    }

    /// The initial nodes: inferred (rank 0, both initial conditions hold)
    /// or the first `k`, each of which must satisfy both.
    fn initial_nodes(&self, which: InitialNodes) -> Result<Vec<usize>, VerifyError> {
        let spec = self.spec;
        let n = self.s.nodes.len();
        let mut a = Assignment::new(spec.vars.len());
        let env_init = Conditions::new(spec, Section::EnvInit);
        let sys_init = Conditions::new(spec, Section::SysInit);
        let mut initial = Vec::new();
        match which {
            InitialNodes::Inferred => {
                for u in 0..n {
                    self.load(&mut a, &self.node(u).state, 0);
                    if self.node(u).rank == 0
                        && env_init.violated(spec, &a).is_none()
                        && sys_init.violated(spec, &a).is_none()
                    {
                        initial.push(u);
                    }
                }
            }
            InitialNodes::Prefix(k) => {
                if k > n {
                    return Err(VerifyError::InitialCount { asked: k, nodes: n });
                }
                for u in 0..k {
                    self.load(&mut a, &self.node(u).state, 0);
                    for c in [&env_init, &sys_init] {
                        if let Some(place) = c.violated(spec, &a) {
                            let place = place.unwrap_or(Place { section: Section::EnvInit, index: 0, line: None });
                            return Err(VerifyError::InitialViolates {
                                node: u,
                                place,
                                state: self.valuation(&self.node(u).state),
                            });
                        }
                    }
                    initial.push(u);
                }
            }
        }
        Ok(initial)
    }

    /// Every node's edges: admissible inputs, one successor per input and
    /// every admissible input answered, the system's safety kept. Returns
    /// the number of nodes without admissible inputs.
    fn check_transitions(&self) -> Result<usize, VerifyError> {
        let spec = self.spec;
        let mut a = Assignment::new(spec.vars.len());
        let env_trans = Conditions::new(spec, Section::EnvTrans);
        let sys_trans = Conditions::new(spec, Section::SysTrans);
        // Nodes that agree on what ρe reads of the current state (nodes of
        // different ranks often share a state) admit the same next inputs.
        let mut admissible_of: HashMap<Vec<bool>, M::Bdd> = HashMap::new();
        let mut dead_ends = 0;
        for u in 0..self.s.nodes.len() {
            let node = self.node(u);
            self.load(&mut a, &node.state, 0);
            let by_input = self.successors_by_input(u, &mut a, &env_trans)?;
            let key: Vec<bool> = self.sets.reads_now.iter().map(|&p| node.state[p]).collect();
            let admissible = match admissible_of.get(&key) {
                Some(f) => f.clone(),
                None => {
                    let f = self.sets.admissible(spec, &a)?;
                    admissible_of.insert(key, f.clone());
                    f
                }
            };
            if self.sets.mgr.is_false(&admissible) {
                dead_ends += 1;
            }
            // Both sets canonical: equal as BDDs iff the successors answer
            // exactly the admissible inputs.
            let answered = self.sets.union_of(&self.sets.input_vars, by_input.keys().map(Vec::as_slice))?;
            if answered != admissible {
                return Err(self.missing_input(u, &admissible, &by_input)?);
            }
            self.check_sys_safety(u, &mut a, &sys_trans)?;
        }
        Ok(dead_ends)
    }

    /// Node `u`'s successors by their inputs (`a` holds `u`'s state), each
    /// input admissible and answered once.
    fn successors_by_input(
        &self,
        u: usize,
        a: &mut Assignment,
        env_trans: &Conditions,
    ) -> Result<HashMap<Vec<bool>, usize>, VerifyError> {
        let node = self.node(u);
        let mut by_input: HashMap<Vec<bool>, usize> = HashMap::new();
        for &v in &node.trans {
            let target = &self.node(v).state;
            self.load(a, target, 1);
            if let Some(place) = env_trans.violated(self.spec, a) {
                return Err(VerifyError::InputNotAdmissible {
                    node: u,
                    successor: v,
                    place,
                    from: self.valuation(&node.state),
                    to: self.valuation(target),
                });
            }
            let input: Vec<bool> = self.inputs.iter().map(|&p| target[p]).collect();
            if let Some(&first) = by_input.get(&input) {
                return Err(VerifyError::DuplicateInput {
                    node: u,
                    first,
                    second: v,
                    inputs: self.input_valuation(input),
                });
            }
            by_input.insert(input, v);
        }
        Ok(by_input)
    }

    /// Every edge of node `u` keeps the system's safety (`a` holds `u`'s
    /// state).
    fn check_sys_safety(&self, u: usize, a: &mut Assignment, sys_trans: &Conditions) -> Result<(), VerifyError> {
        let node = self.node(u);
        for &v in &node.trans {
            let target = &self.node(v).state;
            self.load(a, target, 1);
            if let Some(place) = sys_trans.violated(self.spec, a) {
                let place = place.unwrap_or(Place { section: Section::SysTrans, index: 0, line: None });
                return Err(VerifyError::SysSafety {
                    node: u,
                    successor: v,
                    place,
                    from: self.valuation(&node.state),
                    to: self.valuation(target),
                });
            }
        }
        Ok(())
    }

    /// The initial nodes cover the admissible initial inputs (standard
    /// semantics) or states (robotics semantics).
    fn check_coverage(&self, initial: &[usize], semantics: Semantics) -> Result<(), VerifyError> {
        let sets = &self.sets;
        let m = &sets.mgr;
        match semantics {
            Semantics::Standard => {
                let inputs: Vec<Vec<bool>> =
                    initial.iter().map(|&u| self.inputs.iter().map(|&p| self.node(u).state[p]).collect()).collect();
                let covered = sets.union_of(&sets.input_vars, inputs.iter().map(Vec::as_slice))?;
                let bad = m.and(&sets.init_env, &m.not(&covered)?)?;
                if let Some(values) = m.cube_values(&bad, &sets.input_vars)? {
                    return Err(VerifyError::InputNotCovered { inputs: self.input_valuation(values) });
                }
            }
            Semantics::Robotics => {
                let init = sets.union_of(&sets.all_vars, initial.iter().map(|&u| self.node(u).state.as_slice()))?;
                let both = m.and(&sets.init_env, &sets.init_sys)?;
                let bad = m.and(&both, &m.not(&init)?)?;
                if let Some(values) = m.cube_values(&bad, &sets.all_vars)? {
                    return Err(VerifyError::StateNotCovered { state: self.valuation(&values) });
                }
            }
        }
        Ok(())
    }

    /// The error for a node whose successors do not answer exactly its
    /// admissible inputs `admissible` (every successor's input is
    /// admissible by direct evaluation).
    fn missing_input(
        &self,
        u: usize,
        admissible: &M::Bdd,
        by_input: &HashMap<Vec<bool>, usize>,
    ) -> Result<VerifyError, VerifyError> {
        let sets = &self.sets;
        let m = &sets.mgr;
        let node = self.node(u);
        for (input, &v) in by_input {
            let one = sets.union_of(&sets.input_vars, [input.as_slice()])?;
            if m.is_false(&m.and(admissible, &one)?) {
                // Admissible by direct evaluation, not by the BDD: report it.
                return Ok(VerifyError::InputNotAdmissible {
                    node: u,
                    successor: v,
                    place: None,
                    from: self.valuation(&node.state),
                    to: self.valuation(&self.node(v).state),
                });
            }
        }
        let answered = sets.union_of(&sets.input_vars, by_input.keys().map(Vec::as_slice))?;
        let count = sets.count_inputs(admissible);
        let values = m.cube_values(&m.and(admissible, &m.not(&answered)?)?, &sets.input_vars)?.ok_or_else(|| {
            SynthError::Internal(format!(
                "node {u}: {count} admissible inputs counted, {} answered, but none is missing",
                node.trans.len()
            ))
        })?;
        Ok(VerifyError::MissingInput {
            node: u,
            inputs: self.input_valuation(values),
            admissible: count,
            successors: node.trans.len(),
            state: self.valuation(&node.state),
        })
    }
}
