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

/// Where a spec's inputs and outputs are among a strategy's variables,
/// with every node and edge checked once. The strategy's JSON lists the
/// variables in declaration order, as Slugs writes them; the columns are
/// looked up by name so that a strategy from another tool with another
/// order still works. A run keeps these for as long as it follows one
/// strategy, so that following it costs nothing per step that grows with
/// the strategy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Columns {
    inputs: Vec<usize>,
    outputs: Vec<usize>,
}

impl Columns {
    /// Reads `strategy` against the spec's variables `vars`, checking that
    /// every node and edge is well formed.
    pub fn new(vars: &VarTable, strategy: &Strategy) -> Result<Columns, TrackError> {
        let by_name: std::collections::HashMap<&str, usize> =
            strategy.variables.iter().enumerate().map(|(i, v)| (v.as_str(), i)).collect();
        let col = |name: &str| {
            by_name.get(name).copied().ok_or_else(|| TrackError::Variables(format!("`{name}` is missing")))
        };
        let cols = |kind| vars.of_kind(kind).into_iter().map(|id| col(vars.name(id))).collect::<Result<Vec<_>, _>>();
        let inputs = cols(VarKind::Input)?;
        let outputs = cols(VarKind::Output)?;
        if inputs.len() + outputs.len() != strategy.variables.len() {
            return Err(TrackError::Variables(format!(
                "the strategy has {} variables, the spec {}",
                strategy.variables.len(),
                inputs.len() + outputs.len()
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
        Ok(Columns { inputs, outputs })
    }
}

/// A strategy read against a spec's variables ([`Columns`]).
#[derive(Clone, Debug)]
pub struct StrategyTracker<'s> {
    strategy: &'s Strategy,
    columns: std::borrow::Cow<'s, Columns>,
}

impl<'s> StrategyTracker<'s> {
    /// Reads `strategy` against the spec's variables `vars`, checking that
    /// every node and edge is well formed.
    pub fn new(vars: &VarTable, strategy: &'s Strategy) -> Result<Self, TrackError> {
        let columns = Columns::new(vars, strategy)?;
        Ok(StrategyTracker { strategy, columns: std::borrow::Cow::Owned(columns) })
    }

    /// Follows `strategy` with the columns already checked against it
    /// (`columns` must come from [`Columns::new`] on this strategy).
    pub fn with_columns(strategy: &'s Strategy, columns: &'s Columns) -> Self {
        StrategyTracker { strategy, columns: std::borrow::Cow::Borrowed(columns) }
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
        Ok(self.columns.inputs.iter().map(|&c| n.state[c]).collect())
    }

    /// The outputs Y a node sets.
    pub fn outputs(&self, node: usize) -> Result<Vec<bool>, TrackError> {
        let n = self.node(node)?;
        Ok(self.columns.outputs.iter().map(|&c| n.state[c]).collect())
    }

    /// The liveness goal the node pursues (its rank).
    pub fn rank(&self, node: usize) -> Result<usize, TrackError> {
        Ok(self.node(node)?.rank)
    }

    /// The node the strategy moves to when X' is observed at `node`, or
    /// `None` when the observation leaves the strategy (δ is undefined).
    pub fn successor(&self, node: usize, x_next: &[bool]) -> Result<Option<usize>, TrackError> {
        if x_next.len() != self.columns.inputs.len() {
            return Err(TrackError::Width { got: x_next.len(), expected: self.columns.inputs.len() });
        }
        let n = self.node(node)?;
        Ok(n.trans.iter().copied().find(|&t| {
            let s = &self.strategy.nodes[t].state;
            self.columns.inputs.iter().zip(x_next).all(|(&c, &b)| s[c] == b)
        }))
    }

    /// A node to start from in input state X: the first rank-0 node with
    /// these inputs (Slugs numbers the initial nodes first, so an initial
    /// node wins when there is one).
    pub fn initial(&self, x: &[bool]) -> Option<usize> {
        self.strategy
            .nodes
            .iter()
            .position(|n| n.rank == 0 && self.columns.inputs.iter().zip(x).all(|(&c, &b)| n.state[c] == b))
    }

    /// The triplet of the step from `node` to X'.
    pub fn triplet(&self, node: usize, x_next: &[bool]) -> Result<Triplet, TrackError> {
        if x_next.len() != self.columns.inputs.len() {
            return Err(TrackError::Width { got: x_next.len(), expected: self.columns.inputs.len() });
        }
        Ok(Triplet { x: self.inputs(node)?, y: self.outputs(node)?, x_next: x_next.to_vec() })
    }
}
