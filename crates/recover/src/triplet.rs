//! Observations (X, Y, X') of Definition 2, their JSON form, and which
//! inputs the robot controls.

use mend_logic::{Section, Spec, Symbol, VarId, VarKind, VarTable};
use serde_json::Value;
use std::collections::BTreeSet;

/// One observed step: the input state X, the outputs Y the strategy chose,
/// and the input state X' observed afterwards. Values follow the spec's
/// declaration order of Boolean inputs (`x`, `x_next`) and outputs (`y`),
/// as [`VarTable::of_kind`] lists them.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Triplet {
    /// The inputs before the step.
    pub x: Vec<bool>,
    /// The outputs the strategy chose.
    pub y: Vec<bool>,
    /// The inputs observed after the step.
    pub x_next: Vec<bool>,
}

/// Why a triplet (or a set of controllable inputs) could not be read or
/// does not fit the spec. `field` is always the JSON key being read (`x`,
/// `y`, `x_next`, `controllable`) and `name` the proposition named there.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TripletError {
    /// The text is not JSON.
    #[error("triplet JSON: {0}")]
    Json(String),
    /// The JSON is not of the expected shape.
    #[error("triplet JSON: expected an object with keys \"x\", \"y\" and \"x_next\"; {0}")]
    Shape(String),
    /// A name the spec does not declare.
    #[error("`{name}` in \"{field}\" is not declared in the spec")]
    Unknown {
        /// The JSON key.
        field: &'static str,
        /// The undeclared name.
        name: String,
    },
    /// An input where an output belongs, or the other way round.
    #[error("`{name}` in \"{field}\" is an {found}, expected an {expected}")]
    WrongKind {
        /// The JSON key.
        field: &'static str,
        /// The misplaced name.
        name: String,
        /// `input` or `output`: what it is.
        found: &'static str,
        /// What `field` holds.
        expected: &'static str,
    },
    /// A Boolean's value is neither true/false nor 0/1.
    #[error("\"{field}\": the value of `{name}` must be true/false or 0/1, not {value}")]
    BadValue {
        /// The JSON key.
        field: &'static str,
        /// The variable.
        name: String,
        /// The value given, as JSON.
        value: String,
    },
    /// An integer's value outside its declared range.
    #[error("\"{field}\": integer `{name}` = {value} is outside {min}...{max}")]
    IntRange {
        /// The JSON key.
        field: &'static str,
        /// The integer variable.
        name: String,
        /// The value given.
        value: u64,
        /// Its smallest declared value.
        min: u64,
        /// Its largest declared value.
        max: u64,
    },
    /// An integer named in a list of true names (it needs a value).
    #[error("\"{field}\": integer `{name}` needs the object form with a number (`{{\"{name}\": 3}}`)")]
    IntInList {
        /// The JSON key.
        field: &'static str,
        /// The integer variable.
        name: String,
    },
    /// A part of the triplet has the wrong number of values.
    #[error("the triplet has {got} {what}, the spec declares {expected}")]
    Length {
        /// Which part (`inputs in x`, ...).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length the spec needs.
        expected: usize,
    },
}

fn kind_word(k: VarKind) -> &'static str {
    match k {
        VarKind::Input => "input",
        VarKind::Output => "output",
    }
}

impl Triplet {
    /// All false: the shape a spec's variables need.
    pub fn empty(vars: &VarTable) -> Self {
        let ni = vars.of_kind(VarKind::Input).len();
        let no = vars.of_kind(VarKind::Output).len();
        Triplet { x: vec![false; ni], y: vec![false; no], x_next: vec![false; ni] }
    }

    /// Checks the lengths against a spec's variables.
    pub fn check_shape(&self, vars: &VarTable) -> Result<(), TripletError> {
        let ni = vars.of_kind(VarKind::Input).len();
        let no = vars.of_kind(VarKind::Output).len();
        for (what, got, expected) in [
            ("inputs in x", self.x.len(), ni),
            ("outputs in y", self.y.len(), no),
            ("inputs in x_next", self.x_next.len(), ni),
        ] {
            if got != expected {
                return Err(TripletError::Length { what, got, expected });
            }
        }
        Ok(())
    }

    /// From the names of the true propositions of X, Y and X'.
    pub fn from_true_names<S: AsRef<str>>(
        vars: &VarTable,
        x: &[S],
        y: &[S],
        x_next: &[S],
    ) -> Result<Self, TripletError> {
        let mut t = Triplet::empty(vars);
        let list = |names: &[S]| Value::Array(names.iter().map(|n| Value::String(n.as_ref().into())).collect());
        fill(vars, "x", VarKind::Input, &list(x), &mut t.x)?;
        fill(vars, "y", VarKind::Output, &list(y), &mut t.y)?;
        fill(vars, "x_next", VarKind::Input, &list(x_next), &mut t.x_next)?;
        Ok(t)
    }

    /// Reads `{"x": ..., "y": ..., "x_next": ...}` where each part is either
    /// an object from names to values (true/false, 0/1, or a number for an
    /// integer variable) or a list of the names that are true. Names left
    /// out are false: a robot's observation lists what holds.
    pub fn from_json(vars: &VarTable, text: &str) -> Result<Self, TripletError> {
        let v: Value = serde_json::from_str(text).map_err(|e| TripletError::Json(e.to_string()))?;
        Self::from_value(vars, &v)
    }

    /// [`Triplet::from_json`] of parsed JSON.
    pub fn from_value(vars: &VarTable, v: &Value) -> Result<Self, TripletError> {
        let obj = v.as_object().ok_or_else(|| TripletError::Shape("the top level is not an object".into()))?;
        for key in obj.keys() {
            if !["x", "y", "x_next"].contains(&key.as_str()) {
                return Err(TripletError::Shape(format!("unexpected key \"{key}\"")));
            }
        }
        let get = |k: &str| obj.get(k).ok_or_else(|| TripletError::Shape(format!("\"{k}\" is missing")));
        let mut t = Triplet::empty(vars);
        fill(vars, "x", VarKind::Input, get("x")?, &mut t.x)?;
        fill(vars, "y", VarKind::Output, get("y")?, &mut t.y)?;
        fill(vars, "x_next", VarKind::Input, get("x_next")?, &mut t.x_next)?;
        Ok(t)
    }

    /// The JSON form with lists of the true names (integer bits by their
    /// Boolean names).
    pub fn to_json(&self, vars: &VarTable) -> String {
        let names = |kind, values: &[bool]| -> Value {
            Value::Array(
                vars.of_kind(kind)
                    .iter()
                    .zip(values)
                    .filter(|(_, b)| **b)
                    .map(|(id, _)| Value::String(vars.name(*id).to_string()))
                    .collect(),
            )
        };
        let mut m = serde_json::Map::new();
        m.insert("x".into(), names(VarKind::Input, &self.x));
        m.insert("y".into(), names(VarKind::Output, &self.y));
        m.insert("x_next".into(), names(VarKind::Input, &self.x_next));
        Value::Object(m).to_string()
    }

    /// The true names of one part, for messages.
    pub fn true_names<'a>(vars: &'a VarTable, kind: VarKind, values: &[bool]) -> Vec<&'a str> {
        vars.of_kind(kind).iter().zip(values).filter(|(_, b)| **b).map(|(id, _)| vars.name(*id)).collect()
    }
}

/// Sets `out` (one part of a triplet, in the order of `kind`'s variables)
/// from its JSON form `v`: a list of true names or an object of values.
fn fill(vars: &VarTable, field: &'static str, kind: VarKind, v: &Value, out: &mut [bool]) -> Result<(), TripletError> {
    let pos = vars.kind_positions();
    let mut set = |id: VarId, b: bool| out[pos[id.0 as usize]] = b;
    match v {
        Value::Array(items) => {
            for item in items {
                let name = item
                    .as_str()
                    .ok_or_else(|| TripletError::Shape(format!("\"{field}\" lists {item}, expected names")))?;
                match resolve(vars, field, kind, name)? {
                    Symbol::Bool(id) => set(id, true),
                    Symbol::Int(_) => return Err(TripletError::IntInList { field, name: name.into() }),
                }
            }
        }
        Value::Object(m) => {
            for (name, value) in m {
                match resolve(vars, field, kind, name)? {
                    Symbol::Bool(id) => set(id, bool_value(field, name, value)?),
                    Symbol::Int(int) => {
                        let iv = vars.int_var(int);
                        let raw = int_value(field, name, value, iv.min, iv.max)? - iv.min;
                        for (i, bit) in iv.bits.iter().enumerate() {
                            set(*bit, raw >> i & 1 == 1);
                        }
                    }
                }
            }
        }
        other => {
            return Err(TripletError::Shape(format!(
                "\"{field}\" is {other}, expected an object of values or a list of true names"
            )))
        }
    }
    Ok(())
}

/// The declared symbol `name` of `field`, which must be of `kind`.
fn resolve(vars: &VarTable, field: &'static str, kind: VarKind, name: &str) -> Result<Symbol, TripletError> {
    let sym = vars.lookup(name).ok_or_else(|| TripletError::Unknown { field, name: name.into() })?;
    let found = match sym {
        Symbol::Bool(id) => vars.kind(id),
        Symbol::Int(int) => vars.int_var(int).kind,
    };
    if found != kind {
        return Err(TripletError::WrongKind {
            field,
            name: name.into(),
            found: kind_word(found),
            expected: kind_word(kind),
        });
    }
    Ok(sym)
}

/// A Boolean's value: true/false or 0/1.
fn bool_value(field: &'static str, name: &str, value: &Value) -> Result<bool, TripletError> {
    match value {
        Value::Bool(b) => Ok(*b),
        Value::Number(n) if n.as_u64() == Some(0) => Ok(false),
        Value::Number(n) if n.as_u64() == Some(1) => Ok(true),
        other => Err(TripletError::BadValue { field, name: name.into(), value: other.to_string() }),
    }
}

/// An integer's value, within `min..=max`.
fn int_value(field: &'static str, name: &str, value: &Value, min: u64, max: u64) -> Result<u64, TripletError> {
    let n =
        value.as_u64().ok_or_else(|| TripletError::BadValue { field, name: name.into(), value: value.to_string() })?;
    if n < min || n > max {
        return Err(TripletError::IntRange { field, name: name.into(), value: n, min, max });
    }
    Ok(n)
}

/// Where a [`Controllable`] set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllableSource {
    /// Named by the caller (the scenario knows which objects the robot moves).
    Given,
    /// Inferred: the inputs the skill assumptions (`[ENV_TRANS]` of a
    /// structuredslugsplus spec) mention.
    SkillAssumptions,
    /// No skill assumptions to learn from: every input.
    AllInputs,
}

/// The controllable inputs (the paper's X_c): the part of the world the
/// robot's skills change. The spec alone does not say which they are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Controllable {
    by_var: Vec<bool>,
    /// Where the set came from.
    pub source: ControllableSource,
}

impl Controllable {
    /// Infers the set when the caller does not know it. The skill
    /// assumptions are the skills' postconditions, which the paper defines
    /// over controllable inputs only, so the inputs they mention are the
    /// controllable ones (for env_repair's generated specs this is exactly
    /// the scenario's controllable objects). A controllable input that no
    /// skill mentions is then treated as uncontrollable: the skill-assumption
    /// relaxation leaves it out, which admits more, never less. A spec
    /// without skill assumptions gets every input.
    pub fn infer(spec: &Spec) -> Self {
        let mut by_var = vec![false; spec.vars.len()];
        let mut any = false;
        if has_skill_assumptions(spec) {
            for f in spec.formulas(Section::EnvTrans) {
                for l in f.formula.lits(&spec.vars) {
                    if spec.vars.kind(l.var) == VarKind::Input {
                        by_var[l.var.0 as usize] = true;
                        any = true;
                    }
                }
            }
        }
        if any {
            Controllable { by_var, source: ControllableSource::SkillAssumptions }
        } else {
            Self::all(&spec.vars)
        }
    }

    /// Every input of `vars` (no skill assumptions to learn from).
    pub fn all(vars: &VarTable) -> Self {
        let by_var = vars.bools().map(|(_, v)| v.kind == VarKind::Input).collect();
        Controllable { by_var, source: ControllableSource::AllInputs }
    }

    /// From input names (an integer name stands for all its bits).
    pub fn from_names<S: AsRef<str>>(vars: &VarTable, names: &[S]) -> Result<Self, TripletError> {
        let field = "controllable";
        let mut by_var = vec![false; vars.len()];
        for n in names {
            let name = n.as_ref();
            let sym = vars.lookup(name).ok_or_else(|| TripletError::Unknown { field, name: name.into() })?;
            let bits: Vec<VarId> = match sym {
                Symbol::Bool(id) => vec![id],
                Symbol::Int(int) => vars.int_var(int).bits.clone(),
            };
            for id in bits {
                if vars.kind(id) != VarKind::Input {
                    return Err(TripletError::WrongKind {
                        field,
                        name: name.into(),
                        found: "output",
                        expected: "input",
                    });
                }
                by_var[id.0 as usize] = true;
            }
        }
        Ok(Controllable { by_var, source: ControllableSource::Given })
    }

    /// Reads a JSON list of names, or env_repair's
    /// `{"controllable_inputs": [...]}`.
    pub fn from_json(vars: &VarTable, text: &str) -> Result<Self, TripletError> {
        let v: Value = serde_json::from_str(text).map_err(|e| TripletError::Json(e.to_string()))?;
        let list = match &v {
            Value::Array(a) => a,
            Value::Object(m) => match m.get("controllable_inputs") {
                Some(Value::Array(a)) => a,
                _ => {
                    return Err(TripletError::Shape(
                        "expected a list of names or {\"controllable_inputs\": [...]}".into(),
                    ))
                }
            },
            _ => {
                return Err(TripletError::Shape("expected a list of names or {\"controllable_inputs\": [...]}".into()))
            }
        };
        let names: Vec<&str> = list
            .iter()
            .map(|x| x.as_str().ok_or_else(|| TripletError::Shape(format!("{x} is not a name"))))
            .collect::<Result<_, _>>()?;
        Self::from_names(vars, &names)
    }

    /// Whether input `id` is controllable (false for ids past the table).
    pub fn contains(&self, id: VarId) -> bool {
        self.by_var.get(id.0 as usize).copied().unwrap_or(false)
    }

    /// The controllable inputs in declaration order.
    pub fn vars(&self) -> Vec<VarId> {
        (0..self.by_var.len() as u32).map(VarId).filter(|v| self.contains(*v)).collect()
    }

    /// The names of the controllable inputs of `vars`, sorted.
    pub fn names<'a>(&self, vars: &'a VarTable) -> BTreeSet<&'a str> {
        self.vars().into_iter().filter(|v| (v.0 as usize) < vars.len()).map(|v| vars.name(v)).collect()
    }
}

/// Whether `[ENV_TRANS]` holds skill assumptions: only in structuredslugsplus
/// (or any spec that uses `[ENV_TRANS_HARD]`). In Slugs' own formats there
/// is no such split, and every environment safety formula counts as hard.
pub fn has_skill_assumptions(spec: &Spec) -> bool {
    spec.format == mend_logic::Format::StructuredSlugsPlus || spec.count(Section::EnvTransHard) > 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_logic::Format;

    fn spec() -> Spec {
        let text = "[INPUT]\na\nb\nc\n[OUTPUT]\ns\n[ENV_TRANS]\ns & a -> b'\n[ENV_TRANS_HARD]\nc -> c'\n";
        mend_logic::parse_str("t", text, Format::StructuredSlugsPlus).unwrap()
    }

    #[test]
    fn both_json_forms_read_the_same() {
        let s = spec();
        let a = Triplet::from_json(&s.vars, r#"{"x": {"a": true, "b": 0}, "y": ["s"], "x_next": {"c": 1}}"#).unwrap();
        let b = Triplet::from_json(&s.vars, r#"{"x": ["a"], "y": {"s": true}, "x_next": ["c"]}"#).unwrap();
        assert_eq!(a, b);
        assert_eq!(a, Triplet { x: vec![true, false, false], y: vec![true], x_next: vec![false, false, true] });
        assert_eq!(Triplet::from_json(&s.vars, &a.to_json(&s.vars)).unwrap(), a);
    }

    #[test]
    fn bad_json_is_explained() {
        let s = spec();
        let e = |t: &str| Triplet::from_json(&s.vars, t).unwrap_err().to_string();
        assert!(e(r#"{"x": ["zz"], "y": [], "x_next": []}"#).contains("`zz`"));
        assert!(e(r#"{"x": ["s"], "y": [], "x_next": []}"#).contains("is an output"));
        assert!(e(r#"{"x": [], "y": []}"#).contains("\"x_next\" is missing"));
        assert!(e(r#"{"x": [], "y": [], "x_next": [], "X'": []}"#).contains("unexpected key"));
        assert!(e(r#"{"x": {"a": 2}, "y": [], "x_next": []}"#).contains("true/false"));
        assert!(e("[1,").contains("triplet JSON"));
    }

    #[test]
    fn controllable_inputs_are_those_of_the_skill_assumptions() {
        let s = spec();
        let c = Controllable::infer(&s);
        assert_eq!(c.source, ControllableSource::SkillAssumptions);
        assert_eq!(c.names(&s.vars).into_iter().collect::<Vec<_>>(), ["a", "b"]);
        let slugs = mend_logic::parse_str("t", "[INPUT]\na\n[ENV_TRANS]\na -> a'\n", Format::StructuredSlugs).unwrap();
        assert_eq!(Controllable::infer(&slugs).source, ControllableSource::AllInputs);
        let given = Controllable::from_json(&s.vars, r#"{"controllable_inputs": ["c"]}"#).unwrap();
        assert_eq!(given.vars(), vec![VarId(2)]);
        assert!(Controllable::from_names(&s.vars, &["s"]).is_err());
    }
}
