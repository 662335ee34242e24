//! Counterstrategies for unrealizable specs, as Slugs' `--counterStrategy`
//! computes and prints them, and a plain-words explanation of why a spec is
//! unrealizable.
//!
//! The environment's winning region is the dual GR(1) fixpoint
//!
//! ```text
//! mu Z. \/_j nu Y. /\_i mu X. forall y'. (rho_e & (rho_s -> (!G_j | Z') & Y' & (X' | A_i)))
//! ```
//!
//! computed with Slugs' loop order and its stored layers, so that the
//! explicit counterstrategy extracted from the layers matches Slugs' text
//! output byte for byte (including the inline "deadlock" pseudo-states).

use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;
use mend_logic::Spec;
use std::fmt::Write;

mod extract;

pub use crate::explain::{explain_unrealizability, Cause, Explanation, FormulaRef, Valuation};

/// The environment's side of a solved game.
pub struct EnvSolution<B> {
    /// The positions (over x, y) from which the environment wins.
    pub winning: B,
    /// Stored layers `(assumption i, guarantee j, transitions over x, y, x')`
    /// in the order Slugs pushes them: for every pass of the outer fixpoint,
    /// the last pass of each middle fixpoint.
    pub dump: Vec<(usize, usize, B)>,
    /// Passes of the outer fixpoint, the confirming one included.
    pub outer_iterations: usize,
}

/// One state of an explicit counterstrategy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CounterNode {
    /// `(i, j)`: the environment liveness assumption `i` the environment
    /// heads for next and the system liveness guarantee `j` it prevents.
    pub rank: (usize, usize),
    /// Values of the unprimed variables in [`CounterStrategy::variables`]
    /// order; for a deadlock pseudo-state only the inputs', in the order of
    /// [`CounterStrategy::input_names`].
    pub state: Vec<bool>,
    /// Successor node numbers (empty for a deadlock pseudo-state).
    pub successors: Vec<usize>,
    /// A deadlock pseudo-state: the next inputs after which the system has
    /// no legal move.
    pub deadlock: bool,
    /// The environment can force a deadlock from here: the only successor
    /// is a deadlock pseudo-state.
    pub forces_deadlock: bool,
}

/// An explicit environment strategy that defeats every system strategy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CounterStrategy {
    /// All unprimed variables in declaration order.
    pub variables: Vec<String>,
    /// Which of [`Self::variables`] are inputs.
    pub is_input: Vec<bool>,
    /// Nodes by number.
    pub nodes: Vec<CounterNode>,
}

impl CounterStrategy {
    /// The input names in declaration order.
    pub fn input_names(&self) -> Vec<&str> {
        self.variables.iter().zip(&self.is_input).filter(|(_, i)| **i).map(|(n, _)| n.as_str()).collect()
    }

    /// Slugs' `--counterStrategy` text layout, byte for byte: nodes in the
    /// order Slugs visits them, each deadlock pseudo-state printed right
    /// after the state that first leads to it.
    pub fn to_text(&self) -> String {
        let inputs = self.input_names();
        let mut out = String::with_capacity(self.nodes.len() * (40 + 6 * self.variables.len()));
        let mut printed = vec![false; self.nodes.len()];
        for (id, node) in self.nodes.iter().enumerate() {
            if node.deadlock {
                continue;
            }
            write_header(&mut out, id, node.rank, self.variables.iter().map(String::as_str), &node.state);
            out.push_str("\n\tWith successors : ");
            if node.forces_deadlock {
                let t = node.successors[0];
                let _ = write!(out, "{t}");
                let target = &self.nodes[t];
                if target.deadlock && !printed[t] {
                    printed[t] = true;
                    out.push('\n');
                    write_header(&mut out, t, target.rank, inputs.iter().copied(), &target.state);
                    out.push_str("\n\tWith no successors.");
                }
            } else {
                for (k, t) in node.successors.iter().enumerate() {
                    if k > 0 {
                        out.push_str(", ");
                    }
                    let _ = write!(out, "{t}");
                }
            }
            out.push('\n');
        }
        out
    }
}

fn write_header<'a>(
    out: &mut String,
    id: usize,
    rank: (usize, usize),
    names: impl Iterator<Item = &'a str>,
    values: &[bool],
) {
    let _ = write!(out, "State {id} with rank ({},{}) -> <", rank.0, rank.1);
    for (k, (name, b)) in names.zip(values).enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        let _ = write!(out, "{name}:{}", u8::from(*b));
    }
    out.push('>');
}

impl<M: BddManager> Encoding<M> {
    /// The environment's winning region against the system goals `goals`,
    /// with Slugs' stored layers when `record` is set.
    pub fn env_fixpoint(&self, goals: &[M::Bdd], record: bool) -> Result<EnvSolution<M::Bdd>, SynthError> {
        let safety_sys = self.safety_sys()?;
        let m = &self.mgr;
        let mut dump: Vec<(usize, usize, M::Bdd)> = Vec::new();
        let mut outer = 0;
        let winning = self.until_stable(m.ff(), |z| {
            outer += 1;
            let z_post = self.swap(z)?;
            let mut next_z = m.ff();
            for (j, goal) in goals.iter().enumerate() {
                // Each middle iteration starts again from the layers stored
                // before this goal.
                let kept = dump.len();
                let mut live = m.or(&m.not(goal)?, &z_post)?;
                let y = self.until_stable(m.tt(), |y| {
                    dump.truncate(kept);
                    live = m.and(&live, &self.swap(y)?)?;
                    let mut good = y.clone();
                    for (i, assumption) in self.env_goals.iter().enumerate() {
                        let x = self.until_stable(m.ff(), |x| {
                            let wanted = m.and(&live, &m.or(&self.swap(x)?, assumption)?)?;
                            let forced = m.imp_forall(&safety_sys, &wanted, &self.post_out)?;
                            if !record {
                                return self.env.exists_next(m, &forced);
                            }
                            let paths = self.env.and(m, &forced)?;
                            let next = m.exists(&paths, &self.post_in)?;
                            dump.push((i, j, paths));
                            Ok::<_, SynthError>(next)
                        })?;
                        good = m.and(&good, &x)?;
                    }
                    Ok::<_, SynthError>(good)
                })?;
                next_z = m.or(&next_z, &y)?;
            }
            self.collect_garbage();
            Ok::<_, SynthError>(next_z)
        })?;
        Ok(EnvSolution { winning, dump, outer_iterations: outer })
    }

    /// The environment's winning region against the spec's own goals, with
    /// the layers for counterstrategy extraction.
    pub fn solve_env(&self) -> Result<EnvSolution<M::Bdd>, SynthError> {
        self.env_fixpoint(&self.sys_goals, true)
    }

    /// The admissible initial states from which the environment wins. Under
    /// standard semantics the environment picks the initial inputs and the
    /// system the outputs: the result holds every start allowed by both
    /// initial conditions whose inputs leave the system no winning output
    /// (and is empty for inputs with no start allowed at all). Under the
    /// robotics semantics every losing start counts.
    pub fn losing_starts(&self, env_winning: &M::Bdd, semantics: Semantics) -> Result<M::Bdd, SynthError> {
        let m = &self.mgr;
        let init = m.and(&self.init_env, &self.init_sys)?;
        Ok(match semantics {
            Semantics::Standard => {
                let inputs = m.and(&self.init_env, &m.imp_forall(&self.init_sys, env_winning, &self.pre_out)?)?;
                m.and(&inputs, &self.init_sys)?
            }
            Semantics::Robotics => m.and(&init, env_winning)?,
        })
    }

    /// Slugs' unrealizability check on the environment's region:
    /// `exists x. theta_e & forall y. (theta_s -> W)` (robotics semantics:
    /// `exists x, y. theta_e & theta_s & W`).
    pub fn env_wins_initially(&self, env_winning: &M::Bdd, semantics: Semantics) -> Result<bool, SynthError> {
        let m = &self.mgr;
        let result = match semantics {
            Semantics::Standard => {
                let all = m.imp_forall(&self.init_sys, env_winning, &self.pre_out)?;
                m.and_exists(&self.init_env, &all, &self.pre_in)?
            }
            Semantics::Robotics => {
                let init = m.and(&self.init_env, &self.init_sys)?;
                m.and_exists(&init, env_winning, &self.pre)?
            }
        };
        self.initial_verdict(&result, "unrealizability")
    }

    /// Slugs' `--counterStrategy` (standard semantics): `None` when the spec
    /// is realizable.
    pub fn counterstrategy(&self) -> Result<Option<CounterStrategy>, SynthError> {
        self.counterstrategy_with(Semantics::Standard)
    }

    /// `--counterStrategy`, or with `--sysInitRoboticsSemantics`.
    pub fn counterstrategy_with(&self, semantics: Semantics) -> Result<Option<CounterStrategy>, SynthError> {
        let sol = self.solve_env()?;
        if !self.env_wins_initially(&sol.winning, semantics)? {
            return Ok(None);
        }
        self.extract_counterstrategy(&sol).map(Some)
    }

    /// The environment's safety attractor, layer by layer: layer 0 holds the
    /// states from which some legal next input leaves the system without a
    /// legal move; layer k+1 adds the states from which the environment can
    /// force the play into layer k. The last layer is the whole attractor.
    pub(crate) fn deadlock_layers(&self) -> Result<Vec<M::Bdd>, SynthError> {
        let safety_sys = self.safety_sys()?;
        let m = &self.mgr;
        let mut layers: Vec<M::Bdd> = Vec::new();
        self.until_stable(m.ff(), |x| {
            let forced = m.imp_forall(&safety_sys, &self.swap(x)?, &self.post_out)?;
            let next = self.env.exists_next(m, &forced)?;
            if next != *x {
                layers.push(next.clone());
            }
            Ok::<_, SynthError>(next)
        })?;
        Ok(layers)
    }

    /// Why the spec is unrealizable under `semantics`, in plain words;
    /// `None` when it is realizable. `spec` must be the spec this encoding
    /// was built from (its liveness goals and declarations give the names,
    /// lines and values shown).
    pub fn explain(&self, spec: &Spec, semantics: Semantics) -> Result<Option<Explanation>, SynthError> {
        explain_unrealizability(spec, self, semantics)
    }
}

impl<M: BddManager> crate::Solved<M> {
    /// Slugs' `--counterStrategy` for the solved spec, under its initial
    /// semantics; `None` when the environment does not win. The
    /// environment's region is always the standard game's (Slugs has no
    /// cooperative counterstrategy), so in cooperative mode this can be
    /// `None` for a spec [`crate::Solved::realizable`] calls unrealizable.
    pub fn counterstrategy(&mut self) -> Result<Option<CounterStrategy>, SynthError> {
        let start = std::time::Instant::now();
        let result = self.enc.counterstrategy_with(self.options.semantics);
        self.timings.phases.push(("counterstrategy", start.elapsed()));
        result
    }
}
