//! Reading strategies in Slugs' JSON layout (`--explicitStrategy --jsonOutput`).

use crate::strategy::{Strategy, StrategyNode};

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
