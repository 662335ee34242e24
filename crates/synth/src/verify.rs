//! An independent strategy checker: does an explicit strategy (mend's, or
//! one read from `slugs --explicitStrategy --jsonOutput`) win the GR(1) game
//! a spec describes?
//!
//! The checker shares no code with the solver's fixpoints (`fixpoint.rs`)
//! or with strategy extraction. Every edge is judged by evaluating the
//! spec's formulas (as written, integer comparisons included) directly with
//! [`mend_logic::Compiled`] on an [`Assignment`] holding the source state at
//! primes 0 and the target state at primes 1. BDDs (built by
//! [`Encoding`], i.e. only the formula translation) are used where
//! enumeration would explode: counting the admissible next inputs of a node
//! and checking that the initial nodes cover every admissible initial input.
//!
//! # What is checked
//!
//! A strategy is a graph of nodes, each a full valuation `(x, y)` of the
//! unprimed variables. Variables are matched by name between
//! [`Strategy::variables`] and the spec (a name missing on either side is
//! an error). Ranks are ignored except to find the initial nodes.
//!
//! 1. **Initial nodes.** With [`InitialNodes::Inferred`] (the default) the
//!    initial nodes are *all nodes of rank 0 whose state satisfies
//!    θe ∧ θs*. Slugs numbers all winning initial pairs `(x, y)` first, with
//!    rank 0, and a node found later by its breadth-first search with rank 0
//!    and a state satisfying θe ∧ θs would have been one of them (nodes are
//!    keyed by state and rank), so for Slugs' and mend's output this is
//!    exactly the set of initial nodes. It is also sound for any strategy:
//!    every node counted as initial is checked as a possible start.
//!    [`InitialNodes::Prefix`]`(k)` takes nodes `0..k` instead, each of which
//!    must satisfy θe ∧ θs. The initial nodes must *cover*: under
//!    [`Semantics::Standard`] every input valuation `x` with θe(x) is the
//!    input part of some initial node; under [`Semantics::Robotics`]
//!    (`--sysInitRoboticsSemantics`) every `(x, y)` with θe ∧ θs is the state
//!    of some initial node.
//! 2. **One successor per admissible input.** For every node `(x, y)`, the
//!    input parts of its successors are pairwise distinct, each satisfies
//!    ρe(x, y, x') (`[ENV_TRANS]` and `[ENV_TRANS_HARD]`), and there are as
//!    many of them as there are x' with ρe(x, y, x') (a BDD sat count), so
//!    the two sets are equal. A node without admissible input has no
//!    successors.
//! 3. **System safety.** Every edge satisfies ρs(x, y, x', y')
//!    (`[SYS_TRANS]` and `[SYS_TRANS_HARD]`).
//! 4. **Liveness.** Goals are transition predicates over (x, y, x', y'),
//!    evaluated on edges; an empty liveness section is one goal TRUE. For
//!    each system goal Gⱼ, the edges satisfying Gⱼ are dropped and the
//!    strongly connected components of the rest (the part reachable from
//!    the initial nodes) are computed. A component with an internal edge
//!    that contains, for every environment goal Aᵢ, an internal edge
//!    satisfying Aᵢ carries a play on which every Aᵢ holds infinitely often
//!    and Gⱼ never again: the strategy loses, and the error gives a witness
//!    cycle. Conversely, every infinite play eventually stays in one
//!    component and uses its internal edges, so no such component means
//!    every play satisfies the GR(1) implication.
//!
//! Conditions 2 and 3 are checked on every node, reachable or not (Slugs'
//! and mend's nodes are all reachable); condition 4 on the reachable part.
//!
//! # Cooperative strategies
//!
//! Strategies of `--cooperativeGR1Strategy` use ranks `0..n+m` (the extra
//! ranks `n+k` pursue environment goal k). They satisfy the standard
//! conditions 1-4: `tests/verify.rs` checks every cooperative strategy of the
//! benchmark corpus, mend's and Slugs' own JSON, several of which use the
//! environment ranks. Why condition 4 holds:
//!
//! * a play that eventually stays at a system rank j without meeting Gⱼ is
//!   answered by goal j's layers from then on. A layer of the block
//!   (Y iteration r, environment goal i) moves onto Gⱼ, into a lower Y
//!   layer, or stays inside the block's X while violating Aᵢ. The extra
//!   cooperative fixpoint only restricts *which* X states it may move to,
//!   and every X state of the block is answered for every input by the
//!   block's last layer, so the block index never grows and it stays the
//!   same only while Aᵢ fails: the play is not fair;
//! * a play that eventually stays at an environment rank `n+k` never takes
//!   a transition satisfying the appended goal `A_k ∨ ¬towards_k`, hence
//!   none satisfying A_k: not fair either.
//!
//! So a cooperative strategy is winning in the standard sense and condition
//! 4 is the same in both modes. What the cooperative construction adds is
//! checked separately, with [`VerifyOptions::cooperative`]:
//!
//! * **no environment dead end**: every reachable node has at least one
//!   admissible next input (the system only moves where ρe still allows the
//!   environment a move, Slugs' `nonDead`), so no play is won because the
//!   environment is stuck;
//! * **environment goals stay cooperatively reachable**: from every
//!   reachable node and for every environment goal Aᵢ, some path of the
//!   strategy graph (some sequence of environment choices) reaches an edge
//!   satisfying Aᵢ (at an environment rank the strategy follows
//!   `towards_k` whenever the environment does), so no play is won by making
//!   an environment assumption impossible. With condition 4 this also makes
//!   every system goal reachable from every node.
//!
//! Every cooperative strategy of the corpus passes both. Standard strategies
//! may fail them and still be winning: on the corpus, the standard
//! strategies of env_repair's `three_violations` (a single initial node
//! without any admissible input: a vacuous win; the spec is unrealizable in
//! cooperative mode) and of `error_resilience_exampleA` reach environment
//! dead ends, and `fastslow_ICRA`'s has reachable nodes from which an
//! environment goal can never be met.
//!
//! Standard strategies may fail these extra checks and still be winning.
//! `--simpleRecovery` strategies ignore ρe and θe and are not checkable here.

use crate::encode::{Encoding, COPIES};
use crate::order::OrderChoice;
use crate::strategy::{Strategy, StrategyNode};
use crate::{Semantics, SynthError};
use mend_bdd::{BddManager, BddOptions, OxiddManager};
use mend_logic::{Assignment, Compiled, Formula, Lit, Section, Spec, VarId, VarKind};
use std::collections::{HashMap, HashSet, VecDeque};
use std::fmt;
use std::time::{Duration, Instant};

/// Which nodes a play may start in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InitialNodes {
    /// Every node of rank 0 whose state satisfies θe ∧ θs (for Slugs' and
    /// mend's strategies exactly the nodes Slugs lists first).
    #[default]
    Inferred,
    /// Nodes `0..k`; each must satisfy θe ∧ θs.
    Prefix(usize),
}

/// What to check.
#[derive(Clone, Debug, Default)]
pub struct VerifyOptions {
    /// How the initial nodes must cover the initial conditions.
    pub semantics: Semantics,
    /// Also check what `--cooperativeGR1Strategy` guarantees: no reachable
    /// environment dead end, every environment goal reachable from every
    /// reachable node.
    pub cooperative: bool,
    pub initial: InitialNodes,
}

/// Counts of what was checked.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VerifyReport {
    pub nodes: usize,
    pub edges: usize,
    pub initial_nodes: usize,
    /// Nodes reachable from the initial nodes.
    pub reachable_nodes: usize,
    /// Nodes without an admissible next input (environment dead ends).
    pub dead_ends: usize,
    pub env_goals: usize,
    pub sys_goals: usize,
    /// Strongly connected components with at least one internal edge,
    /// summed over the system goals.
    pub sccs_examined: usize,
    pub elapsed: Duration,
}

impl fmt::Display for VerifyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "strategy is winning: {} nodes ({} reachable, {} initial, {} environment dead ends), {} edges, \
             {} system and {} environment goals, {} SCCs examined, {:.3} s",
            self.nodes,
            self.reachable_nodes,
            self.initial_nodes,
            self.dead_ends,
            self.edges,
            self.sys_goals,
            self.env_goals,
            self.sccs_examined,
            self.elapsed.as_secs_f64()
        )
    }
}

/// Variable values, printed `name=0/1` in the strategy's variable order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Valuation(pub Vec<(String, bool)>);

impl Valuation {
    pub fn get(&self, name: &str) -> Option<bool> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

impl fmt::Display for Valuation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (n, v)) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{n}={}", u8::from(*v))?;
        }
        Ok(())
    }
}

/// Where a formula is: its section and, when it was written in a file, its line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Place {
    pub section: Section,
    /// 0-based index among the section's formulas (for liveness: the goal number).
    pub index: usize,
    pub line: Option<u32>,
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{} formula #{} (line {l})", self.section, self.index),
            None => write!(f, "{} formula #{}", self.section, self.index),
        }
    }
}

fn show_cycle(cycle: &[usize], states: &[Valuation]) -> String {
    let mut s = cycle.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" -> ");
    if let Some(first) = cycle.first() {
        s.push_str(&format!(" -> {first}"));
    }
    for (n, v) in cycle.iter().zip(states).take(8) {
        s.push_str(&format!("\n  node {n}: {v}"));
    }
    if cycle.len() > 8 {
        s.push_str(&format!("\n  ... ({} more nodes)", cycle.len() - 8));
    }
    s
}

/// Why a strategy is not winning (or cannot be checked).
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error("variable `{name}` is in the strategy but not a Boolean variable of the spec")]
    UnknownVariable { name: String },
    #[error("variable `{name}` of the spec is missing from the strategy's variables")]
    MissingVariable { name: String },
    #[error("variable `{name}` appears twice in the strategy's variables")]
    DuplicateVariable { name: String },
    #[error("node {node}: {what}")]
    Malformed { node: usize, what: String },
    #[error("{asked} initial nodes asked for, but the strategy has only {nodes} nodes")]
    InitialCount { asked: usize, nodes: usize },
    #[error("initial node {node} violates the initial condition {place}: {state}")]
    InitialViolates { node: usize, place: Place, state: Valuation },
    #[error(
        "no initial node for the admissible initial input {inputs} (every input satisfying [ENV_INIT] needs an \
         initial node with a state satisfying [ENV_INIT] and [SYS_INIT])"
    )]
    InputNotCovered { inputs: Valuation },
    #[error(
        "no initial node for the initial state {state}, which satisfies [ENV_INIT] and [SYS_INIT] \
         (robotics semantics: every such state must be an initial node)"
    )]
    StateNotCovered { state: Valuation },
    #[error(
        "edge {node} -> {successor}: the successor's input is not admissible, it violates the environment \
         safety {}\n  from {from}\n  to   {to}", place.map_or("[ENV_TRANS] (by its BDD; direct evaluation disagrees)".to_string(), |p| p.to_string())
    )]
    InputNotAdmissible { node: usize, successor: usize, place: Option<Place>, from: Valuation, to: Valuation },
    #[error(
        "node {node}: successors {first} and {second} have the same input {inputs} (a strategy answers each input \
         once)"
    )]
    DuplicateInput { node: usize, first: usize, second: usize, inputs: Valuation },
    #[error(
        "node {node} has no successor for the admissible next input {inputs} ({admissible} admissible inputs, {} \
         successors)\n  state {state}",
        successors
    )]
    MissingInput { node: usize, inputs: Valuation, admissible: f64, successors: usize, state: Valuation },
    #[error("edge {node} -> {successor} violates the system safety {place}\n  from {from}\n  to   {to}")]
    SysSafety { node: usize, successor: usize, place: Place, from: Valuation, to: Valuation },
    #[error(
        "reachable cycle on which every environment liveness assumption holds but system liveness {goal} never \
         does (the system loses this play): {}",
        show_cycle(cycle, states)
    )]
    LosingCycle { goal: Place, cycle: Vec<usize>, states: Vec<Valuation> },
    #[error(
        "cooperative: reachable node {node} is an environment dead end (no admissible next input)\n  state {state}"
    )]
    DeadEnd { node: usize, state: Valuation },
    #[error(
        "cooperative: from reachable node {node} no path of the strategy reaches an edge satisfying environment \
         liveness {goal}\n  state {state}"
    )]
    EnvGoalUnreachable { node: usize, goal: Place, state: Valuation },
    #[error(transparent)]
    Synth(#[from] SynthError),
}

impl From<mend_bdd::BddError> for VerifyError {
    fn from(e: mend_bdd::BddError) -> Self {
        VerifyError::Synth(SynthError::Bdd(e))
    }
}

/// Checks that `strategy` wins the game of `spec` (oxidd backend, BDD
/// settings from [`crate::bdd_options_for`]).
pub fn verify(spec: &Spec, strategy: &Strategy, opts: &VerifyOptions) -> Result<VerifyReport, VerifyError> {
    verify_with::<OxiddManager>(spec, strategy, opts, &crate::bdd_options_for(spec))
}

/// [`verify`] with a chosen BDD backend and settings.
pub fn verify_with<M: BddManager>(
    spec: &Spec,
    strategy: &Strategy,
    opts: &VerifyOptions,
    bdd: &BddOptions,
) -> Result<VerifyReport, VerifyError> {
    let start = Instant::now();
    let mut report = Checker::<M>::new(spec, strategy, bdd)?.run(opts)?;
    report.elapsed = start.elapsed();
    Ok(report)
}

/// A section's formulas compiled for direct evaluation: their conjunction
/// (fast path) and each one alone (to name the violated one). The
/// transition sections include their `_HARD` parts, as Slugs sees them.
struct Conditions {
    all: Compiled,
    parts: Vec<(Compiled, Place)>,
}

impl Conditions {
    fn new(spec: &Spec, section: Section) -> Self {
        let mut parts = Vec::new();
        let mut formulas = Vec::new();
        let mut sections = vec![section];
        if hard(section) != section {
            sections.push(hard(section));
        }
        for s in sections {
            for (index, f) in spec.formulas(s).enumerate() {
                parts.push((Compiled::new(&f.formula), Place { section: s, index, line: f.line() }));
                formulas.push(f.formula.clone());
            }
        }
        Conditions { all: Compiled::new(&Formula::and_all(formulas)), parts }
    }

    /// `None` if every formula holds, else the first violated one.
    fn violated(&self, spec: &Spec, a: &Assignment) -> Option<Option<Place>> {
        if self.all.eval(&spec.vars, a) {
            return None;
        }
        Some(self.parts.iter().find(|(c, _)| !c.eval(&spec.vars, a)).map(|(_, p)| *p))
    }
}

fn hard(section: Section) -> Section {
    match section {
        Section::EnvTrans => Section::EnvTransHard,
        Section::SysTrans => Section::SysTransHard,
        s => s,
    }
}

/// Liveness goals (one TRUE goal for an empty section).
fn goals(spec: &Spec, section: Section) -> Vec<(Compiled, Place)> {
    let mut out: Vec<(Compiled, Place)> = spec
        .formulas(section)
        .enumerate()
        .map(|(index, f)| (Compiled::new(&f.formula), Place { section, index, line: f.line() }))
        .collect();
    if out.is_empty() {
        out.push((Compiled::new(&Formula::tt()), Place { section, index: 0, line: None }));
    }
    out
}

struct Checker<'a, M: BddManager> {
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
    fn new(spec: &'a Spec, s: &'a Strategy, bdd: &BddOptions) -> Result<Self, VerifyError> {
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
        let enc = Encoding::new(spec, bdd, &OrderChoice::default())?;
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

    fn run(&self, opts: &VerifyOptions) -> Result<VerifyReport, VerifyError> {
        let spec = self.spec;
        let n = self.s.nodes.len();
        let mut a = Assignment::new(spec.vars.len());

        // 1. Initial nodes.
        let env_init = Conditions::new(spec, Section::EnvInit);
        let sys_init = Conditions::new(spec, Section::SysInit);
        let mut initial = Vec::new();
        match opts.initial {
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
        self.check_coverage(&initial, opts.semantics)?;

        // 2 and 3, node by node.
        let env_trans = Conditions::new(spec, Section::EnvTrans);
        let sys_trans = Conditions::new(spec, Section::SysTrans);
        let mut admissible_cache: HashMap<&[bool], f64> = HashMap::new();
        let mut dead_ends = 0;
        for u in 0..n {
            let node = self.node(u);
            self.load(&mut a, &node.state, 0);
            let mut by_input: HashMap<Vec<bool>, usize> = HashMap::new();
            for &v in &node.trans {
                let target = &self.node(v).state;
                self.load(&mut a, target, 1);
                if let Some(place) = env_trans.violated(spec, &a) {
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
            for &v in &node.trans {
                let target = &self.node(v).state;
                self.load(&mut a, target, 1);
                if let Some(place) = sys_trans.violated(spec, &a) {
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
        }

        // Reachable part.
        let mut reachable = vec![false; n];
        let mut queue: VecDeque<usize> = initial.iter().copied().collect();
        for &u in &initial {
            reachable[u] = true;
        }
        while let Some(u) = queue.pop_front() {
            for &v in &self.succ[self.edges(u)] {
                if !reachable[v] {
                    reachable[v] = true;
                    queue.push_back(v);
                }
            }
        }
        if opts.cooperative {
            if let Some(u) = (0..n).find(|&u| reachable[u] && self.node(u).trans.is_empty()) {
                return Err(VerifyError::DeadEnd { node: u, state: self.valuation(&self.node(u).state) });
            }
        }

        // 4. Goals on edges.
        let env_goals = goals(spec, Section::EnvLiveness);
        let sys_goals = goals(spec, Section::SysLiveness);
        let eval_goals = |gs: &[(Compiled, Place)]| -> Vec<Vec<bool>> {
            let mut out = vec![vec![false; self.succ.len()]; gs.len()];
            let mut a = Assignment::new(spec.vars.len());
            for u in 0..n {
                self.load(&mut a, &self.node(u).state, 0);
                for e in self.edges(u) {
                    self.load(&mut a, &self.node(self.succ[e]).state, 1);
                    for (g, (c, _)) in gs.iter().enumerate() {
                        out[g][e] = c.eval(&spec.vars, &a);
                    }
                }
            }
            out
        };
        let env_sat = eval_goals(&env_goals);
        let sys_sat = eval_goals(&sys_goals);
        let mut sccs_examined = 0;
        for (j, (_, place)) in sys_goals.iter().enumerate() {
            let keep = |e: usize| !sys_sat[j][e];
            let (comp, count) = self.sccs(&reachable, &keep);
            // Components with an internal edge, and which env goals their internal edges meet.
            let mut internal = vec![false; count];
            let mut all_env = vec![true; count];
            let mut witness: Vec<Vec<usize>> = vec![Vec::new(); count];
            for u in (0..n).filter(|&u| reachable[u]) {
                for e in self.edges(u) {
                    if keep(e) && comp[self.succ[e]] == comp[u] {
                        internal[comp[u]] = true;
                    }
                }
            }
            for sat in &env_sat {
                let mut met = vec![None; count];
                for u in (0..n).filter(|&u| reachable[u]) {
                    for e in self.edges(u) {
                        if keep(e) && sat[e] && comp[self.succ[e]] == comp[u] && met[comp[u]].is_none() {
                            met[comp[u]] = Some(e);
                        }
                    }
                }
                for c in 0..count {
                    match met[c] {
                        Some(e) => witness[c].push(e),
                        None => all_env[c] = false,
                    }
                }
            }
            sccs_examined += internal.iter().filter(|&&b| b).count();
            if let Some(c) = (0..count).find(|&c| internal[c] && all_env[c]) {
                let cycle = self.witness_cycle(&comp, c, &witness[c], &keep);
                let states = cycle.iter().map(|&u| self.valuation(&self.node(u).state)).collect();
                return Err(VerifyError::LosingCycle { goal: *place, cycle, states });
            }
        }

        // Cooperative: every environment goal reachable from every reachable node.
        if opts.cooperative {
            let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
            for u in (0..n).filter(|&u| reachable[u]) {
                for &v in &self.succ[self.edges(u)] {
                    pred[v].push(u);
                }
            }
            for (i, (_, place)) in env_goals.iter().enumerate() {
                let mut can = vec![false; n];
                let mut queue = VecDeque::new();
                for u in (0..n).filter(|&u| reachable[u]) {
                    if self.edges(u).any(|e| env_sat[i][e]) {
                        can[u] = true;
                        queue.push_back(u);
                    }
                }
                while let Some(v) = queue.pop_front() {
                    for &u in &pred[v] {
                        if !can[u] {
                            can[u] = true;
                            queue.push_back(u);
                        }
                    }
                }
                if let Some(u) = (0..n).find(|&u| reachable[u] && !can[u]) {
                    return Err(VerifyError::EnvGoalUnreachable {
                        node: u,
                        goal: *place,
                        state: self.valuation(&self.node(u).state),
                    });
                }
            }
        }

        Ok(VerifyReport {
            nodes: n,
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
        Ok(m.sat_count(&f, total) / 2f64.powi((total as usize - self.inputs.len()) as i32))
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

    /// Tarjan's SCCs (iterative) of the active nodes over the kept edges.
    /// Returns each node's component (usize::MAX when inactive) and the count.
    fn sccs(&self, active: &[bool], keep: &impl Fn(usize) -> bool) -> (Vec<usize>, usize) {
        let n = active.len();
        const NONE: usize = usize::MAX;
        let mut index = vec![NONE; n];
        let mut low = vec![0; n];
        let mut on_stack = vec![false; n];
        let mut comp = vec![NONE; n];
        let mut stack = Vec::new();
        let mut calls: Vec<(usize, usize)> = Vec::new();
        let mut next_index = 0;
        let mut count = 0;
        for root in (0..n).filter(|&u| active[u]) {
            if index[root] != NONE {
                continue;
            }
            calls.push((root, self.start[root]));
            index[root] = next_index;
            low[root] = next_index;
            next_index += 1;
            stack.push(root);
            on_stack[root] = true;
            while let Some(&mut (u, ref mut e)) = calls.last_mut() {
                if *e < self.start[u + 1] {
                    let edge = *e;
                    *e += 1;
                    if !keep(edge) {
                        continue;
                    }
                    let v = self.succ[edge];
                    if index[v] == NONE {
                        index[v] = next_index;
                        low[v] = next_index;
                        next_index += 1;
                        stack.push(v);
                        on_stack[v] = true;
                        calls.push((v, self.start[v]));
                    } else if on_stack[v] {
                        low[u] = low[u].min(index[v]);
                    }
                } else {
                    calls.pop();
                    if let Some(&(parent, _)) = calls.last() {
                        low[parent] = low[parent].min(low[u]);
                    }
                    if low[u] == index[u] {
                        while let Some(w) = stack.pop() {
                            on_stack[w] = false;
                            comp[w] = count;
                            if w == u {
                                break;
                            }
                        }
                        count += 1;
                    }
                }
            }
        }
        (comp, count)
    }

    /// A cycle inside component `c` over kept edges through every edge of
    /// `through` (nodes in order; the last node leads back to the first).
    fn witness_cycle(&self, comp: &[usize], c: usize, through: &[usize], keep: &impl Fn(usize) -> bool) -> Vec<usize> {
        let source = |e: usize| self.start.partition_point(|&s| s <= e) - 1;
        let first = source(through[0]);
        let mut cycle = vec![first];
        let mut at = first;
        for &e in through {
            let path = self.path(comp, c, at, source(e), keep);
            cycle.extend_from_slice(&path[1..]);
            at = self.succ[e];
            cycle.push(at);
        }
        let back = self.path(comp, c, at, first, keep);
        cycle.extend_from_slice(&back[1..]);
        cycle.pop(); // the first node again
        cycle
    }

    /// Shortest path from `from` to `to` inside component `c` (both ends included).
    fn path(&self, comp: &[usize], c: usize, from: usize, to: usize, keep: &impl Fn(usize) -> bool) -> Vec<usize> {
        let mut prev: HashMap<usize, usize> = HashMap::new();
        let mut queue = VecDeque::from([from]);
        prev.insert(from, from);
        while let Some(u) = queue.pop_front() {
            if u == to {
                break;
            }
            for e in self.edges(u) {
                let v = self.succ[e];
                if keep(e) && comp[v] == c && !prev.contains_key(&v) {
                    prev.insert(v, u);
                    queue.push_back(v);
                }
            }
        }
        let mut path = vec![to];
        let mut at = to;
        while at != from {
            at = prev[&at];
            path.push(at);
        }
        path.reverse();
        path
    }
}

/// An error reading a strategy in Slugs' JSON layout.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("strategy JSON: {0}")]
pub struct StrategyJsonError(pub String);

impl Strategy {
    /// Reads `slugs --explicitStrategy --jsonOutput` (and [`Strategy::to_json`]).
    pub fn from_json(text: &str) -> Result<Strategy, StrategyJsonError> {
        parse_strategy_json(text)
    }
}

/// Reads a strategy in Slugs' JSON layout: `variables` (names), and `nodes`,
/// an object from decimal ids `0..n` to `{"rank", "state", "trans"}`.
/// States are 0/1 (or booleans), one per variable; successors must exist.
pub fn parse_strategy_json(text: &str) -> Result<Strategy, StrategyJsonError> {
    use serde_json::Value;
    let err = |m: String| StrategyJsonError(m);
    let top: Value =
        serde_json::from_str(text).map_err(|e| err(format!("line {} column {}: {e}", e.line(), e.column())))?;
    let top = top.as_object().ok_or_else(|| err("the top level is not an object".into()))?;
    let variables = top
        .get("variables")
        .ok_or_else(|| err("no \"variables\" field".into()))?
        .as_array()
        .ok_or_else(|| err("\"variables\" is not an array".into()))?
        .iter()
        .enumerate()
        .map(|(i, v)| v.as_str().map(str::to_string).ok_or_else(|| err(format!("variable #{i} is not a string"))))
        .collect::<Result<Vec<_>, _>>()?;
    let nodes = top
        .get("nodes")
        .ok_or_else(|| err("no \"nodes\" field".into()))?
        .as_object()
        .ok_or_else(|| err("\"nodes\" is not an object".into()))?;
    let mut out: Vec<Option<StrategyNode>> = vec![None; nodes.len()];
    let count = nodes.len();
    for (key, node) in nodes {
        let id: usize = key
            .parse()
            .ok()
            .filter(|_| key.bytes().all(|b| b.is_ascii_digit()))
            .ok_or_else(|| err(format!("node id \"{key}\" is not a decimal number")))?;
        if id >= count {
            return Err(err(format!("node id {id} is out of range: ids must be 0..{count} ({count} nodes)")));
        }
        let node = node.as_object().ok_or_else(|| err(format!("node {id} is not an object")))?;
        let field = |name: &str| node.get(name).ok_or_else(|| err(format!("node {id} has no \"{name}\"")));
        let rank =
            field("rank")?.as_u64().ok_or_else(|| err(format!("node {id}: \"rank\" is not a non-negative integer")))?
                as usize;
        let state = field("state")?
            .as_array()
            .ok_or_else(|| err(format!("node {id}: \"state\" is not an array")))?
            .iter()
            .enumerate()
            .map(|(k, v)| match v {
                Value::Bool(b) => Ok(*b),
                Value::Number(x) if x.as_u64() == Some(0) => Ok(false),
                Value::Number(x) if x.as_u64() == Some(1) => Ok(true),
                _ => Err(err(format!("node {id}: state value #{k} is {v}, not 0 or 1"))),
            })
            .collect::<Result<Vec<bool>, _>>()?;
        if state.len() != variables.len() {
            return Err(err(format!(
                "node {id}: \"state\" has {} values for {} variables",
                state.len(),
                variables.len()
            )));
        }
        let trans = field("trans")?
            .as_array()
            .ok_or_else(|| err(format!("node {id}: \"trans\" is not an array")))?
            .iter()
            .map(|v| {
                v.as_u64()
                    .map(|t| t as usize)
                    .filter(|&t| t < count)
                    .ok_or_else(|| err(format!("node {id}: successor {v} is not a node id (0..{count})")))
            })
            .collect::<Result<Vec<usize>, _>>()?;
        out[id] = Some(StrategyNode { rank, state, trans });
    }
    let nodes = out
        .into_iter()
        .enumerate()
        .map(|(i, n)| n.ok_or_else(|| err(format!("node {i} is missing"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Strategy { variables, nodes })
}
