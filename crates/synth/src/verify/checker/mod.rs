//! The checker proper: edges, successors, initial cover and liveness of
//! one explicit strategy against one spec.

use super::*;

mod liveness;
use crate::encode::{Encoding, COPIES};
use crate::order::OrderChoice;
use crate::strategy::{Strategy, StrategyNode};
use crate::{Semantics, SynthError};
use mend_bdd::{BddManager, BddOptions};
use mend_logic::{Assignment, Compiled, Lit, Section, Spec, VarId, VarKind};
use std::collections::{HashMap, HashSet, VecDeque};
use std::time::Duration;

pub(super) struct Checker<'a, M: BddManager> {
    spec: &'a Spec,
    s: &'a Strategy,
    /// Spec variable of each strategy variable.
    perm: Vec<VarId>,
    /// Strategy positions of the inputs.
    inputs: Vec<usize>,
    enc: Encoding<M>,
    /// CSR edges: node u's successors are `succ[start[u]..start[u + 1]]`.
    start: Vec<usize>,
    succ: Vec<usize>,
}

impl<'a, M: BddManager> Checker<'a, M> {
    pub(super) fn new(spec: &'a Spec, s: &'a Strategy, bdd: &BddOptions) -> Result<Self, VerifyError> {
        let enc = Encoding::new(spec, bdd, &OrderChoice::default())?;
        Self::with_encoding(spec, s, enc)
    }

    /// On an encoding of `spec` made earlier (the variable order does not
    /// matter: the checker reads BDD variables through the encoding).
    pub(super) fn with_encoding(spec: &'a Spec, s: &'a Strategy, enc: Encoding<M>) -> Result<Self, VerifyError> {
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
        let inputs = (0..perm.len()).filter(|&p| spec.vars.kind(perm[p]) == VarKind::Input).collect();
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
        Ok(Checker { spec, s, perm, inputs, enc, start, succ })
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

    fn bdd_var(&self, p: usize, primes: u8) -> u32 {
        self.enc.bdd_var(Lit { var: self.perm[p], primes })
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
        let mut admissible_cache: HashMap<&[bool], f64> = HashMap::new();
        let mut dead_ends = 0;
        for u in 0..self.s.nodes.len() {
            let node = self.node(u);
            self.load(&mut a, &node.state, 0);
            let by_input = self.successors_by_input(u, &mut a, &env_trans)?;
            let admissible = match admissible_cache.get(node.state.as_slice()) {
                Some(c) => *c,
                None => {
                    let c = self.admissible_count(&node.state)?;
                    admissible_cache.insert(&node.state, c);
                    c
                }
            };
            if admissible == 0.0 {
                dead_ends += 1;
            }
            if admissible != node.trans.len() as f64 {
                return Err(self.missing_input(u, admissible, &by_input)?);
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

    /// The initial nodes' states as a BDD over the unprimed variables.
    fn check_coverage(&self, initial: &[usize], semantics: Semantics) -> Result<(), VerifyError> {
        let m = &self.enc.mgr;
        let mut init = m.ff();
        for &u in initial {
            let lits: Vec<(u32, bool)> =
                self.node(u).state.iter().enumerate().map(|(p, &v)| (self.bdd_var(p, 0), v)).collect();
            init = m.or(&init, &m.cube(&lits)?)?;
        }
        match semantics {
            Semantics::Standard => {
                let covered = m.exists(&init, &self.enc.pre_out)?;
                let bad = m.and(&self.enc.init_env, &m.not(&covered)?)?;
                let vars: Vec<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 0)).collect();
                if let Some(values) = m.cube_values(&bad, &vars)? {
                    return Err(VerifyError::InputNotCovered { inputs: self.input_valuation(values) });
                }
            }
            Semantics::Robotics => {
                let both = m.and(&self.enc.init_env, &self.enc.init_sys)?;
                let bad = m.and(&both, &m.not(&init)?)?;
                let vars: Vec<u32> = (0..self.perm.len()).map(|p| self.bdd_var(p, 0)).collect();
                if let Some(values) = m.cube_values(&bad, &vars)? {
                    return Err(VerifyError::StateNotCovered { state: self.valuation(&values) });
                }
            }
        }
        Ok(())
    }

    /// ρe with the current state fixed, over the next inputs only.
    fn next_inputs(&self, state: &[bool]) -> Result<M::Bdd, VerifyError> {
        let m = &self.enc.mgr;
        let lits: Vec<(u32, bool)> = state.iter().enumerate().map(|(p, &v)| (self.bdd_var(p, 0), v)).collect();
        let fixed = m.restrict(&self.enc.safety_env, &lits)?;
        let post_in: HashSet<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 1)).collect();
        let others: Vec<u32> = (0..m.num_vars()).filter(|v| !post_in.contains(v)).collect();
        Ok(m.exists(&fixed, &m.varset(&others)?)?)
    }

    /// Number of x' with ρe(x, y, x') for the node state (x, y).
    fn admissible_count(&self, state: &[bool]) -> Result<f64, VerifyError> {
        let m = &self.enc.mgr;
        let f = self.next_inputs(state)?;
        let total = m.num_vars();
        debug_assert_eq!(total as usize, self.perm.len() * COPIES as usize);
        let unused = total as usize - self.inputs.len();
        if total < f64::MAX_EXP as u32 {
            return Ok(m.sat_count(&f, total) / 2f64.powi(unused as i32));
        }
        // 2^total overflows a float (a 30 x 30 grid has 3 600 inputs): count
        // exactly and drop the unused variables' factor before converting.
        let exact = m.sat_count_exact(&f, total) >> unused;
        Ok(u64::try_from(&exact).map_or(f64::INFINITY, |c| c as f64))
    }

    /// The error for a node whose successors do not cover its admissible inputs.
    fn missing_input(
        &self,
        u: usize,
        admissible: f64,
        by_input: &HashMap<Vec<bool>, usize>,
    ) -> Result<VerifyError, VerifyError> {
        let m = &self.enc.mgr;
        let node = self.node(u);
        let f = self.next_inputs(&node.state)?;
        let mut answered = m.ff();
        for (input, &v) in by_input {
            let lits: Vec<(u32, bool)> =
                self.inputs.iter().zip(input).map(|(&p, &b)| (self.bdd_var(p, 1), b)).collect();
            let cube = m.cube(&lits)?;
            if m.is_false(&m.and(&f, &cube)?) {
                // Admissible by direct evaluation, not by the BDD: report it.
                return Ok(VerifyError::InputNotAdmissible {
                    node: u,
                    successor: v,
                    place: None,
                    from: self.valuation(&node.state),
                    to: self.valuation(&self.node(v).state),
                });
            }
            answered = m.or(&answered, &cube)?;
        }
        let vars: Vec<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 1)).collect();
        let values = m.cube_values(&m.and(&f, &m.not(&answered)?)?, &vars)?.ok_or_else(|| {
            SynthError::Internal(format!(
                "node {u}: {admissible} admissible inputs counted, {} answered, but none is missing",
                node.trans.len()
            ))
        })?;
        Ok(VerifyError::MissingInput {
            node: u,
            inputs: self.input_valuation(values),
            admissible,
            successors: node.trans.len(),
            state: self.valuation(&node.state),
        })
    }
}
