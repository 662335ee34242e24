//! Following an explicit strategy (Definition 1) through observed input
//! states: which node comes next, and when an observation leaves it.

use crate::triplet::Triplet;
use mend_logic::{VarKind, VarTable};
use mend_synth::{Strategy, StrategyNode};

/// Why a strategy cannot be followed against a spec, or a query about it
/// makes no sense.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TrackError {
    /// The strategy's variables are not the spec's.
    #[error("the strategy's variables do not match the spec: {0}")]
    Variables(String),
    /// A node index past the strategy's nodes.
    #[error("the strategy has no node {node} (it has {count})")]
    NoNode {
        /// The index asked for.
        node: usize,
        /// How many nodes there are.
        count: usize,
    },
    /// A node whose state is not one value per variable.
    #[error("node {node} has {got} values, the strategy declares {expected} variables")]
    NodeWidth {
        /// The node.
        node: usize,
        /// Its number of values.
        got: usize,
        /// The strategy's number of variables.
        expected: usize,
    },
    /// An edge to a node that does not exist.
    #[error("node {node} has a successor {target} that does not exist")]
    BadEdge {
        /// The node the edge leaves.
        node: usize,
        /// The missing successor.
        target: usize,
    },
    /// Next input values of the wrong length.
    #[error("{got} next input values given, the spec declares {expected} inputs")]
    Width {
        /// Values given.
        got: usize,
        /// Inputs declared.
        expected: usize,
    },
}

/// A strategy read against a spec's variables. The strategy's JSON lists
/// the variables in declaration order, as Slugs writes them; the columns
/// of the inputs and the outputs are looked up by name so that a strategy
/// from another tool with another order still works.
#[derive(Clone, Debug)]
pub struct StrategyTracker<'s> {
    strategy: &'s Strategy,
    input_cols: Vec<usize>,
    output_cols: Vec<usize>,
}

impl<'s> StrategyTracker<'s> {
    /// Reads `strategy` against the spec's variables `vars`, checking that
    /// every node and edge is well formed.
    pub fn new(vars: &VarTable, strategy: &'s Strategy) -> Result<Self, TrackError> {
        let col = |name: &str| {
            strategy
                .variables
                .iter()
                .position(|v| v == name)
                .ok_or_else(|| TrackError::Variables(format!("`{name}` is missing")))
        };
        let cols = |kind| vars.of_kind(kind).into_iter().map(|id| col(vars.name(id))).collect::<Result<Vec<_>, _>>();
        let input_cols = cols(VarKind::Input)?;
        let output_cols = cols(VarKind::Output)?;
        if input_cols.len() + output_cols.len() != strategy.variables.len() {
            return Err(TrackError::Variables(format!(
                "the strategy has {} variables, the spec {}",
                strategy.variables.len(),
                input_cols.len() + output_cols.len()
            )));
        }
        let width = strategy.variables.len();
        for (i, n) in strategy.nodes.iter().enumerate() {
            if n.state.len() != width {
                return Err(TrackError::NodeWidth { node: i, got: n.state.len(), expected: width });
            }
            if let Some(&t) = n.trans.iter().find(|&&t| t >= strategy.nodes.len()) {
                return Err(TrackError::BadEdge { node: i, target: t });
            }
        }
        Ok(StrategyTracker { strategy, input_cols, output_cols })
    }

    /// The strategy followed.
    pub fn strategy(&self) -> &Strategy {
        self.strategy
    }

    fn node(&self, node: usize) -> Result<&StrategyNode, TrackError> {
        self.strategy.nodes.get(node).ok_or(TrackError::NoNode { node, count: self.strategy.nodes.len() })
    }

    /// The input state X of a node.
    pub fn inputs(&self, node: usize) -> Result<Vec<bool>, TrackError> {
        let n = self.node(node)?;
        Ok(self.input_cols.iter().map(|&c| n.state[c]).collect())
    }

    /// The outputs Y a node sets.
    pub fn outputs(&self, node: usize) -> Result<Vec<bool>, TrackError> {
        let n = self.node(node)?;
        Ok(self.output_cols.iter().map(|&c| n.state[c]).collect())
    }

    /// The liveness goal the node pursues (its rank).
    pub fn rank(&self, node: usize) -> Result<usize, TrackError> {
        Ok(self.node(node)?.rank)
    }

    /// The node the strategy moves to when X' is observed at `node`, or
    /// `None` when the observation leaves the strategy (δ is undefined).
    pub fn successor(&self, node: usize, x_next: &[bool]) -> Result<Option<usize>, TrackError> {
        if x_next.len() != self.input_cols.len() {
            return Err(TrackError::Width { got: x_next.len(), expected: self.input_cols.len() });
        }
        let n = self.node(node)?;
        Ok(n.trans.iter().copied().find(|&t| {
            let s = &self.strategy.nodes[t].state;
            self.input_cols.iter().zip(x_next).all(|(&c, &b)| s[c] == b)
        }))
    }

    /// A node to start from in input state X: the first rank-0 node with
    /// these inputs (Slugs numbers the initial nodes first, so an initial
    /// node wins when there is one).
    pub fn initial(&self, x: &[bool]) -> Option<usize> {
        self.strategy
            .nodes
            .iter()
            .position(|n| n.rank == 0 && self.input_cols.iter().zip(x).all(|(&c, &b)| n.state[c] == b))
    }

    /// The triplet of the step from `node` to X'.
    pub fn triplet(&self, node: usize, x_next: &[bool]) -> Result<Triplet, TrackError> {
        if x_next.len() != self.input_cols.len() {
            return Err(TrackError::Width { got: x_next.len(), expected: self.input_cols.len() });
        }
        Ok(Triplet { x: self.inputs(node)?, y: self.outputs(node)?, x_next: x_next.to_vec() })
    }
}
