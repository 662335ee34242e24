//! Assignments of propositions: a skill's partial states and the full
//! input states the monitor and the simulator read.

use super::{prop_name, Object};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// A partial assignment of controllable inputs (a skill's pre- or
/// postcondition).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct State(pub BTreeMap<String, bool>);

impl State {
    /// The empty assignment.
    pub fn new() -> Self {
        Self::default()
    }

    /// Assigns `value` to `prop`.
    pub fn set(&mut self, prop: impl Into<String>, value: bool) {
        self.0.insert(prop.into(), value);
    }

    /// The value assigned to `prop`, if any.
    pub fn get(&self, prop: &str) -> Option<bool> {
        self.0.get(prop).copied()
    }

    /// `object` in `location`, all its other locations false.
    pub fn place(&mut self, object: &Object, location: &str) {
        for l in &object.locations {
            self.set(object.prop(l), l == location);
        }
    }

    /// The one location the state puts `object` in (none when it puts it
    /// nowhere or in several).
    pub fn location_of<'o>(&self, object: &'o Object) -> Option<&'o str> {
        // By the state's true propositions (a few), not by the object's
        // places (hundreds on a grid): every step of every skill is asked.
        let prefix = prop_name(&object.name, "");
        let mut it = (self.0.iter().filter(|(_, v)| **v))
            .filter_map(|(p, _)| p.strip_prefix(prefix.as_str()))
            .filter_map(|rest| object.locations.iter().find(|l| *l == rest));
        match (it.next(), it.next()) {
            (Some(l), None) => Some(l.as_str()),
            _ => None,
        }
    }

    /// Whether a full input state agrees with every literal.
    pub fn holds_in(&self, inputs: &InputState) -> bool {
        self.0.iter().all(|(p, v)| inputs.is_true(p) == *v)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let trues: Vec<&str> = self.0.iter().filter(|(_, v)| **v).map(|(k, _)| k.as_str()).collect();
        write!(f, "{{{}}}", trues.join(", "))
    }
}

/// An input state: the set of inputs that are true (all others false).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct InputState {
    /// The inputs that are true.
    pub true_inputs: BTreeSet<String>,
}

impl InputState {
    /// All inputs false.
    pub fn new() -> Self {
        Self::default()
    }

    /// The inputs `names` true, all others false.
    pub fn from_true<I, S>(names: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        InputState { true_inputs: names.into_iter().map(Into::into).collect() }
    }

    /// Whether input `name` is true.
    pub fn is_true(&self, name: &str) -> bool {
        self.true_inputs.contains(name)
    }

    /// Sets input `name` to `value`.
    pub fn set(&mut self, name: impl Into<String>, value: bool) {
        let name = name.into();
        if value {
            self.true_inputs.insert(name);
        } else {
            self.true_inputs.remove(&name);
        }
    }
}

impl fmt::Display for InputState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v: Vec<&str> = self.true_inputs.iter().map(String::as_str).collect();
        write!(f, "{{{}}}", v.join(", "))
    }
}
