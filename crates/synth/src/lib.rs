//! mend-synth: GR(1) synthesis at Slugs parity.
//!
//! [`Encoding`] turns a [`mend_logic::Spec`] into BDDs; the fixpoints in
//! `fixpoint` compute the winning region exactly as Slugs does (standard and
//! `--cooperativeGR1Strategy`), and `strategy` extracts explicit strategies
//! in Slugs' JSON and text layouts.

#![warn(missing_docs)]

mod codec;
pub mod counter;
pub mod decide;
pub mod encode;
pub mod env_relation;
pub mod explain;
pub mod fixpoint;
pub mod interrupt;
mod one_hot;
pub mod order;
mod step_split;
pub mod strategy;
pub mod strategy_json;
pub mod verify;

pub use decide::Decision;
pub use encode::{Encoding, Holder, COPIES};
pub use env_relation::EnvRelation;
pub use fixpoint::Solution;
pub use order::{slugs_order, OrderChoice, OrderError};
pub use strategy::{ExtractOptions, Strategy, StrategyNode};

use mend_bdd::{BddError, BddManager, BddOptions, StoreSize};
use mend_logic::Spec;
use std::time::{Duration, Instant};

/// Why synthesis gave no answer.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A BDD operation failed (most often: the node store is full).
    #[error(transparent)]
    Bdd(#[from] BddError),
    /// The BDD node store filled up during a stage of synthesis
    /// ([`SynthError::during`] names the stage).
    #[error("out of memory while {stage} ({spec_vars} spec variables): the BDD store reached its limit of {store}")]
    OutOfMemory {
        /// what was being done, e.g. "encoding the spec"
        stage: &'static str,
        /// the spec's Boolean variables (integers count their bits)
        spec_vars: usize,
        /// the store that filled up, and the limit that sized it
        store: StoreSize,
    },
    /// The variable order asked for is not one of the spec's variables.
    #[error(transparent)]
    Order(#[from] OrderError),
    /// [`SynthOptions::deadline`] passed before the answer was known.
    #[error("gave up: the time limit was reached")]
    Timeout,
    /// The caller asked the computation to give up
    /// ([`interrupt::interruptible`]).
    #[error("interrupted")]
    Interrupted,
    /// A broken invariant of the solver (a bug, not the spec's fault).
    #[error("internal error: {0}")]
    Internal(String),
}

impl SynthError {
    /// A full node store becomes [`SynthError::OutOfMemory`] naming `stage`
    /// and the spec's number of Boolean variables; any other error is
    /// returned as it is.
    pub fn during(self, stage: &'static str, spec_vars: usize) -> SynthError {
        match self {
            SynthError::Bdd(BddError::OutOfMemory(store)) => SynthError::OutOfMemory { stage, spec_vars, store },
            e => e,
        }
    }

    /// The store that filled up, if that is what went wrong.
    pub fn exhausted_store(&self) -> Option<&StoreSize> {
        match self {
            SynthError::OutOfMemory { store, .. } | SynthError::Bdd(BddError::OutOfMemory(store)) => Some(store),
            _ => None,
        }
    }
}

/// How initial states are judged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Semantics {
    /// For every admissible initial input some initial output wins.
    #[default]
    Standard,
    /// `--sysInitRoboticsSemantics`: every initial state admitted by both
    /// initial conditions wins.
    Robotics,
}

/// Slugs' synthesis flags, and mend's own.
#[derive(Clone, Debug, Default)]
pub struct SynthOptions {
    /// Dynamic reordering: sift the variable order when the live BDDs
    /// have grown fourfold, between fixpoint iterations (oxidd only). Off
    /// by default: the static order is usually good enough and sifting a
    /// large store costs seconds.
    pub reorder: bool,
    /// BDD variable order (never changes an answer, only its speed).
    pub order: OrderChoice,
    /// How initial states are judged.
    pub semantics: Semantics,
    /// `--cooperativeGR1Strategy`.
    pub cooperative: bool,
    /// `--simpleRecovery` (strategy extraction only).
    pub simple_recovery: bool,
    /// Give up (with [`SynthError::Timeout`]) after this instant.
    pub deadline: Option<Instant>,
    /// Compute the fixpoints only over the states reachable from the
    /// initial ones (found first, forwards): the same verdict and the same
    /// strategy, and much smaller BDDs when most variables are pinned by
    /// the initial state, as after a recovery (obstacles that stand where
    /// they were seen). A reachable set bigger than [`REACHABLE_MAX_NODES`]
    /// nodes is given up on. Slugs has no such flag. Always on where
    /// [`Encoding::compact`] finds binary location groups.
    pub within_reachable: bool,
    /// Never split the standard fixpoint's steps by the next outputs the
    /// system's step determines (see [`Solution::step_cases`]): the same
    /// verdict and strategy, usually slower; for measuring the split.
    pub whole_step: bool,
}

/// Wall time of each phase.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    /// Each phase's name and wall time, in the order they ran.
    pub phases: Vec<(&'static str, Duration)>,
}

impl Timings {
    /// Runs `f` and records its wall time as phase `name`.
    pub fn record<T>(&mut self, name: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let r = f();
        self.phases.push((name, start.elapsed()));
        r
    }

    /// The phases' wall times summed.
    pub fn total(&self) -> Duration {
        self.phases.iter().map(|(_, d)| *d).sum()
    }
}

/// A solved spec: the encoding (and its BDD manager) plus the solution.
pub struct Solved<M: BddManager> {
    /// The spec's encoding, with the manager that holds every BDD below.
    pub enc: Encoding<M>,
    /// The winning region and the stored layers.
    pub solution: Solution<M::Bdd>,
    /// Whether the initial check passed under [`SynthOptions::semantics`].
    pub realizable: bool,
    /// The options it was solved with.
    pub options: SynthOptions,
    /// Wall time of each phase so far.
    pub timings: Timings,
}

/// BDD settings sized for a spec: the apply cache it plans for grows with
/// the number of variables, 2^22 entries from 30 variables on and 2^23
/// from 39 (an encoding with binary groups caps it further, see
/// `Encoding::with_binary_groups`). oxidd's store starts smaller and grows
/// the cache to this size only once it holds enough nodes to need it:
/// making a big cache costs more than a small spec's whole synthesis
/// (2^23 entries, 200 MB, take 0.1 s), and the variables do not tell a
/// big run from a small one (Cinderella n5c3_12, 43 variables, takes
/// 15 ms; moving_obstacle 128x128, 39, most of a minute). Past it the
/// cache keeps growing with the store (see `OxiddManager`).
pub fn bdd_options_for(spec: &Spec) -> BddOptions {
    let n = spec.vars.len() as u32;
    let log = if n >= 39 { 23 } else { (12 + n / 3).clamp(14, 22) };
    BddOptions::default().with_apply_cache(1 << log)
}

/// The exactly-one location groups (each object's places, found from the
/// spec's constraints) that [`Encoding::compact`] encodes as binary codes:
/// [`binary_groups_of`] with at least 8 places (below that one BDD variable
/// a place is no worse).
pub fn binary_groups(spec: &Spec) -> Vec<Vec<mend_logic::VarId>> {
    one_hot::binary_groups(spec, one_hot::MIN_PLACES)
}

/// The exactly-one groups of at least `min_places` input propositions that
/// the environment keeps in every next state and starts in: those that
/// binary codes can stand for (see [`Encoding::with_binary_groups`]).
pub fn binary_groups_of(spec: &Spec, min_places: usize) -> Vec<Vec<mend_logic::VarId>> {
    one_hot::binary_groups(spec, min_places.max(2))
}

/// Largest reachable set (in BDD nodes) [`SynthOptions::within_reachable`]
/// computes inside; beyond it the fixpoints run over all states.
pub const REACHABLE_MAX_NODES: usize = 1 << 11;

/// Sifts per run at most, which bounds their cost.
const MAX_SIFTS: u32 = 6;

/// Encodes and solves a spec.
pub fn solve<M: BddManager>(spec: &Spec, options: SynthOptions, bdd: &BddOptions) -> Result<Solved<M>, SynthError> {
    let mut timings = Timings::default();
    // `--simpleRecovery` starts from, and steps through, states that break
    // the exactly-one constraints the binary codes rely on.
    let encode = if options.simple_recovery { Encoding::new } else { Encoding::compact };
    let mut enc: Encoding<M> = timings
        .record("encode", || encode(spec, bdd, &options.order))
        .map_err(|e| e.during("encoding the spec", spec.vars.len()))?;
    enc.deadline = options.deadline;
    enc.whole_step = options.whole_step;
    // A workspace's static obstacles may stand anywhere in the state space,
    // and the winning region over every placement of them is what costs
    // (a 10 x 10 grid with three cones: 1.1 M nodes, against 140 k inside
    // the reachable states); where the spec has binary location groups the
    // fixpoints run inside the reachable states unless that set is large.
    if options.within_reachable || !enc.is_plain() {
        enc.care = timings
            .record("reachable", || enc.reachable(REACHABLE_MAX_NODES))
            .map_err(|e| e.during("computing the reachable states", spec.vars.len()))?;
    }
    if options.reorder && enc.mgr.supports_reordering() {
        enc.mgr.gc();
        enc.arm_reordering(MAX_SIFTS);
    }
    let start = Instant::now();
    let (solution, sift_time) = enc
        .solve_resuming(options.cooperative)
        .map_err(|e| e.during("computing the winning region", spec.vars.len()))?;
    timings.phases.push(("fixpoint", start.elapsed() - sift_time));
    if !sift_time.is_zero() {
        timings.phases.push(("sift", sift_time));
    }
    let realizable = timings
        .record("initial check", || enc.check_initial(&solution.winning, options.semantics))
        .map_err(|e| e.during("checking the initial states", spec.vars.len()))?;
    Ok(Solved { enc, solution, realizable, options, timings })
}

impl<M: BddManager> Solved<M> {
    /// Slugs' explicit strategy for the solved spec (its phase is timed).
    pub fn strategy(&mut self) -> Result<Strategy, SynthError> {
        let opts = ExtractOptions { simple_recovery: self.options.simple_recovery };
        let start = Instant::now();
        let s = self
            .enc
            .extract_strategy(&self.solution, opts)
            .map_err(|e| e.during("extracting the strategy", self.enc.num_vars()));
        self.timings.phases.push(("strategy", start.elapsed()));
        s
    }

    /// Number of winning positions (over the unprimed slots: with binary
    /// groups, codes of no member count too; see
    /// [`Encoding::count_states`]).
    pub fn winning_count(&self) -> f64 {
        self.enc.mgr.sat_count(&self.solution.winning, self.enc.mgr.num_vars())
            / 2f64.powi((self.enc.mgr.num_vars() - self.enc.num_slots() as u32) as i32)
    }
}
