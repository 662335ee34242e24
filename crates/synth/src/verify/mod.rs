//! An independent strategy checker: does an explicit strategy (mend's, or
//! one read from `slugs --explicitStrategy --jsonOutput`) win the GR(1) game
//! a spec describes?
//!
//! The checker shares no code with the solver's fixpoints (`fixpoint.rs`),
//! its encoding ([`crate::Encoding`], binary location codes included) or
//! strategy extraction. Every edge is judged by evaluating the spec's
//! formulas (as written, integer comparisons included) directly with
//! [`mend_logic::Compiled`] on an [`Assignment`] holding the source state at
//! primes 0 and the target state at primes 1. BDDs of its own, one variable
//! per strategy variable, are used where enumeration would explode: the set
//! of admissible next inputs of a node (ρe's formulas translated with the
//! node's state substituted) and the admissible initial inputs or states.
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
//!    ρe(x, y, x') (`[ENV_TRANS]` and `[ENV_TRANS_HARD]`), and, as a set,
//!    they are the BDD of the x' with ρe(x, y, x') (BDDs are canonical: the
//!    comparison is of two handles). A node without admissible input has no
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

use crate::strategy::Strategy;
use crate::{Semantics, SynthError};
use mend_bdd::{BddManager, BddOptions, OxiddManager};
use mend_logic::{Assignment, Compiled, Formula, Section, Spec};
use std::fmt;
use std::time::{Duration, Instant};

mod checker;
use checker::Checker;

pub use crate::strategy_json::{parse_strategy_json, StrategyJsonError};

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
    /// Which nodes are the initial ones.
    pub initial: InitialNodes,
}

/// Counts of what was checked.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VerifyReport {
    /// Nodes of the strategy.
    pub nodes: usize,
    /// Edges of the strategy.
    pub edges: usize,
    /// Initial nodes (given or inferred).
    pub initial_nodes: usize,
    /// Nodes reachable from the initial nodes.
    pub reachable_nodes: usize,
    /// Nodes without an admissible next input (environment dead ends).
    pub dead_ends: usize,
    /// Environment liveness assumptions checked.
    pub env_goals: usize,
    /// System liveness guarantees checked.
    pub sys_goals: usize,
    /// Strongly connected components with at least one internal edge,
    /// summed over the system goals.
    pub sccs_examined: usize,
    /// Wall time of the check.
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
    /// The value of variable `name`, if the valuation has it.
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
    /// The section the formula is in.
    pub section: Section,
    /// 0-based index among the section's formulas (for liveness: the goal number).
    pub index: usize,
    /// 1-based source line, when it was read from a file.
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
    /// A strategy variable the spec does not declare as a Boolean.
    UnknownVariable {
        /// The strategy's name for it.
        name: String,
    },
    #[error("variable `{name}` of the spec is missing from the strategy's variables")]
    /// A Boolean variable of the spec the strategy does not list.
    MissingVariable {
        /// The spec's name for it.
        name: String,
    },
    #[error("variable `{name}` appears twice in the strategy's variables")]
    /// A variable the strategy lists twice.
    DuplicateVariable {
        /// Its name.
        name: String,
    },
    #[error("node {node}: {what}")]
    /// A node that is not well formed (state length, successor numbers).
    Malformed {
        /// The node.
        node: usize,
        /// What is wrong with it.
        what: String,
    },
    #[error("{asked} initial nodes asked for, but the strategy has only {nodes} nodes")]
    /// More initial nodes asked for ([`InitialNodes::Prefix`]) than there are nodes.
    InitialCount {
        /// How many were asked for.
        asked: usize,
        /// How many nodes the strategy has.
        nodes: usize,
    },
    #[error("initial node {node} violates the initial condition {place}: {state}")]
    /// A given initial node violates an initial condition.
    InitialViolates {
        /// The node.
        node: usize,
        /// The formula it violates.
        place: Place,
        /// Its state.
        state: Valuation,
    },
    #[error(
        "no initial node for the admissible initial input {inputs} (every input satisfying [ENV_INIT] needs an \
         initial node with a state satisfying [ENV_INIT] and [SYS_INIT])"
    )]
    /// Standard semantics: an admissible initial input without an initial node.
    InputNotCovered {
        /// The input.
        inputs: Valuation,
    },
    #[error(
        "no initial node for the initial state {state}, which satisfies [ENV_INIT] and [SYS_INIT] \
         (robotics semantics: every such state must be an initial node)"
    )]
    /// Robotics semantics: an admissible initial state without an initial node.
    StateNotCovered {
        /// The state.
        state: Valuation,
    },
    #[error(
        "edge {node} -> {successor}: the successor's input is not admissible, it violates the environment \
         safety {}\n  from {from}\n  to   {to}", place.map_or("[ENV_TRANS] (by its BDD; direct evaluation disagrees)".to_string(), |p| p.to_string())
    )]
    /// An edge whose next input violates the environment's safety.
    InputNotAdmissible {
        /// The edge's source node.
        node: usize,
        /// The edge's target node.
        successor: usize,
        /// The formula violated (`None`: only the BDD says so).
        place: Option<Place>,
        /// The source state.
        from: Valuation,
        /// The target state.
        to: Valuation,
    },
    #[error(
        "node {node}: successors {first} and {second} have the same input {inputs} (a strategy answers each input \
         once)"
    )]
    /// Two successors of a node with the same input.
    DuplicateInput {
        /// The node.
        node: usize,
        /// The first successor with that input.
        first: usize,
        /// The second one.
        second: usize,
        /// The input.
        inputs: Valuation,
    },
    #[error(
        "node {node} has no successor for the admissible next input {inputs} ({admissible} admissible inputs, {} \
         successors)\n  state {state}",
        successors
    )]
    /// An admissible next input a node has no successor for.
    MissingInput {
        /// The node.
        node: usize,
        /// The input left unanswered.
        inputs: Valuation,
        /// How many next inputs are admissible there.
        admissible: f64,
        /// How many successors the node has.
        successors: usize,
        /// The node's state.
        state: Valuation,
    },
    #[error("edge {node} -> {successor} violates the system safety {place}\n  from {from}\n  to   {to}")]
    /// An edge that violates the system's safety.
    SysSafety {
        /// The edge's source node.
        node: usize,
        /// The edge's target node.
        successor: usize,
        /// The formula violated.
        place: Place,
        /// The source state.
        from: Valuation,
        /// The target state.
        to: Valuation,
    },
    #[error(
        "reachable cycle on which every environment liveness assumption holds but system liveness {goal} never \
         does (the system loses this play): {}",
        show_cycle(cycle, states)
    )]
    /// A reachable cycle that meets every environment goal but misses a
    /// system goal.
    LosingCycle {
        /// The system goal missed.
        goal: Place,
        /// The cycle's nodes, in order.
        cycle: Vec<usize>,
        /// Their states.
        states: Vec<Valuation>,
    },
    #[error(
        "cooperative: reachable node {node} is an environment dead end (no admissible next input)\n  state {state}"
    )]
    /// Cooperative: a reachable node without admissible next inputs.
    DeadEnd {
        /// The node.
        node: usize,
        /// Its state.
        state: Valuation,
    },
    #[error(
        "cooperative: from reachable node {node} no path of the strategy reaches an edge satisfying environment \
         liveness {goal}\n  state {state}"
    )]
    /// Cooperative: a reachable node from which an environment goal cannot
    /// be reached.
    EnvGoalUnreachable {
        /// The node.
        node: usize,
        /// The environment goal.
        goal: Place,
        /// The node's state.
        state: Valuation,
    },
    #[error(transparent)]
    /// The spec could not be encoded or a BDD operation failed.
    Synth(#[from] SynthError),
}

impl From<mend_bdd::BddError> for VerifyError {
    fn from(e: mend_bdd::BddError) -> Self {
        VerifyError::Synth(SynthError::Bdd(e))
    }
}

/// Checks that `strategy` wins the game of `spec` (oxidd backend, BDD
/// settings from [`bdd_options`]).
pub fn verify(spec: &Spec, strategy: &Strategy, opts: &VerifyOptions) -> Result<VerifyReport, VerifyError> {
    verify_with::<OxiddManager>(spec, strategy, opts, &bdd_options())
}

/// BDD settings for the checker: its BDDs are small sets over one copy of
/// the variables, built once, so a small apply cache serves (initialising
/// the solver's 2^22 entries alone took longer than a whole check of a
/// 10 x 10 warehouse's strategy).
pub fn bdd_options() -> BddOptions {
    BddOptions::default().with_apply_cache(1 << 14)
}

/// [`verify`] with a chosen BDD backend and settings for the checker's BDDs.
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

/// [`verify`] for a caller that holds the encoding it synthesized the
/// strategy with: the checker uses none of it (it is independent of the
/// solver's encoding), so the encoding is dropped first, which frees its
/// node store before the checker makes its own.
pub fn verify_encoded<M: BddManager>(
    spec: &Spec,
    strategy: &Strategy,
    opts: &VerifyOptions,
    enc: crate::Encoding<M>,
) -> Result<VerifyReport, VerifyError> {
    drop(enc);
    verify_with::<M>(spec, strategy, opts, &bdd_options())
}

/// A section's formulas for direct evaluation: their conjunction, compiled
/// (the fast path), and each one alone, evaluated only to name the one a
/// failing state violates (compiling them too doubled the compile time,
/// which on a 30 x 30 warehouse is a tenth of a check). The transition
/// sections include their `_HARD` parts, as Slugs sees them.
struct Conditions {
    all: Compiled,
    parts: Vec<(Formula, Place)>,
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
                parts.push((f.formula.clone(), Place { section: s, index, line: f.line() }));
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
        // Compiled (not tree-walked): slugsin formulas share sub-formulas.
        Some(self.parts.iter().find(|(f, _)| !Compiled::new(f).eval(&spec.vars, a)).map(|(_, p)| *p))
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
