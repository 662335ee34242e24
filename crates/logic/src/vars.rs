//! The variable table: Boolean variables (inputs and outputs) and the integer
//! variables of structuredslugs, encoded into Boolean bits exactly as Slugs'
//! compiler does (LSB first, first bit named `x@0.MIN.MAX`, then `x@1`, ...).

use std::collections::HashMap;

/// Index of a Boolean variable in its [`VarTable`], in declaration order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub u32);

/// Index of an integer variable in its [`VarTable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct IntId(pub u32);

/// Who controls a variable: the environment (inputs, `x`) or the system
/// (outputs, `y`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum VarKind {
    /// Controlled by the environment.
    Input,
    /// Controlled by the system.
    Output,
}

impl VarKind {
    /// The header of the declaring section: `[INPUT]` or `[OUTPUT]`.
    pub fn section_name(self) -> &'static str {
        match self {
            VarKind::Input => "[INPUT]",
            VarKind::Output => "[OUTPUT]",
        }
    }
}

/// A Boolean variable. Bits of integer variables are Boolean variables too,
/// so the BDD encoding and the strategy JSON see exactly what Slugs sees.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoolVar {
    /// The name, as declared (or as Slugs names an integer's bit).
    pub name: String,
    /// Who controls it.
    pub kind: VarKind,
    /// `Some((int, bit))` when this is bit `bit` (0 = least significant) of `int`.
    pub int_bit: Option<(IntId, u32)>,
    /// 1-based line of the declaration, 0 when generated.
    pub line: u32,
}

/// An integer variable `name:min...max`, stored as `value - min` in `bits`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IntVar {
    /// The name, as declared.
    pub name: String,
    /// Who controls it.
    pub kind: VarKind,
    /// The smallest value.
    pub min: u64,
    /// The largest value.
    pub max: u64,
    /// The Boolean bits, least significant first. Empty when `min == max`.
    pub bits: Vec<VarId>,
    /// 1-based line of the declaration, 0 when generated.
    pub line: u32,
}

impl IntVar {
    /// Number of bits Slugs uses: the smallest k with 2^k > max - min.
    pub fn bit_count(min: u64, max: u64) -> u32 {
        let span = max - min;
        if span == 0 {
            0
        } else {
            64 - span.leading_zeros()
        }
    }

    /// Whether the bits can encode values outside the range, so a range
    /// constraint is needed.
    pub fn needs_range_constraint(&self) -> bool {
        let span = self.max - self.min + 1;
        !span.is_power_of_two()
    }

    /// Name of bit `i` as Slugs writes it.
    pub fn bit_name(name: &str, min: u64, max: u64, i: u32) -> String {
        if i == 0 {
            format!("{name}@0.{min}.{max}")
        } else {
            format!("{name}@{i}")
        }
    }
}

/// What a name resolves to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    /// A Boolean variable.
    Bool(VarId),
    /// An integer variable.
    Int(IntId),
}

#[derive(Clone, Debug, Default, PartialEq, Eq)]
/// Every declared variable, in declaration order, with name lookup.
pub struct VarTable {
    vars: Vec<BoolVar>,
    ints: Vec<IntVar>,
    by_name: HashMap<String, Symbol>,
    /// What was declared, in order: a Boolean, or an integer (whose bits
    /// follow it in `vars`). Integers without bits appear only here.
    declarations: Vec<Symbol>,
}

/// Declaring a name twice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DuplicateName(pub String);

impl VarTable {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares a Boolean variable; fails if the name is taken.
    pub fn add_bool(&mut self, name: &str, kind: VarKind, line: u32) -> Result<VarId, DuplicateName> {
        if self.by_name.contains_key(name) {
            return Err(DuplicateName(name.to_string()));
        }
        let id = VarId(self.vars.len() as u32);
        self.vars.push(BoolVar { name: name.to_string(), kind, int_bit: None, line });
        self.by_name.insert(name.to_string(), Symbol::Bool(id));
        self.declarations.push(Symbol::Bool(id));
        Ok(id)
    }

    /// Declares `name:min...max` and its bits. Fails if the name or any bit
    /// name is taken.
    pub fn add_int(
        &mut self,
        name: &str,
        kind: VarKind,
        min: u64,
        max: u64,
        line: u32,
    ) -> Result<IntId, DuplicateName> {
        let nbits = IntVar::bit_count(min, max);
        let bit_names: Vec<String> = (0..nbits).map(|i| IntVar::bit_name(name, min, max, i)).collect();
        for n in std::iter::once(name).chain(bit_names.iter().map(String::as_str)) {
            if self.by_name.contains_key(n) {
                return Err(DuplicateName(n.to_string()));
            }
        }
        let int = IntId(self.ints.len() as u32);
        let mut bits = Vec::with_capacity(nbits as usize);
        for (i, bit_name) in bit_names.into_iter().enumerate() {
            let id = VarId(self.vars.len() as u32);
            self.vars.push(BoolVar { name: bit_name.clone(), kind, int_bit: Some((int, i as u32)), line });
            self.by_name.insert(bit_name, Symbol::Bool(id));
            bits.push(id);
        }
        self.ints.push(IntVar { name: name.to_string(), kind, min, max, bits, line });
        self.by_name.insert(name.to_string(), Symbol::Int(int));
        self.declarations.push(Symbol::Int(int));
        Ok(int)
    }

    /// Declarations in file order (integers once, not bit by bit).
    pub fn declarations(&self) -> &[Symbol] {
        &self.declarations
    }

    /// Turns already-declared Boolean variables into the bits of an integer,
    /// used when reading slugsin files that Slugs' compiler wrote.
    pub fn group_as_int(&mut self, name: &str, min: u64, max: u64, bits: Vec<VarId>) -> Result<IntId, DuplicateName> {
        if self.by_name.contains_key(name) {
            return Err(DuplicateName(name.to_string()));
        }
        let int = IntId(self.ints.len() as u32);
        let kind = self.vars[bits[0].0 as usize].kind;
        let line = self.vars[bits[0].0 as usize].line;
        for (i, b) in bits.iter().enumerate() {
            self.vars[b.0 as usize].int_bit = Some((int, i as u32));
        }
        let first = bits[0];
        let members: std::collections::HashSet<VarId> = bits.iter().copied().collect();
        let mut decls = Vec::with_capacity(self.declarations.len());
        for d in self.declarations.drain(..) {
            match d {
                Symbol::Bool(b) if b == first => decls.push(Symbol::Int(int)),
                Symbol::Bool(b) if members.contains(&b) => {}
                other => decls.push(other),
            }
        }
        self.declarations = decls;
        self.ints.push(IntVar { name: name.to_string(), kind, min, max, bits, line });
        self.by_name.insert(name.to_string(), Symbol::Int(int));
        Ok(int)
    }

    /// What a name stands for, if declared.
    pub fn lookup(&self, name: &str) -> Option<Symbol> {
        self.by_name.get(name).copied()
    }

    /// A Boolean variable.
    pub fn bool_var(&self, id: VarId) -> &BoolVar {
        &self.vars[id.0 as usize]
    }

    /// An integer variable.
    pub fn int_var(&self, id: IntId) -> &IntVar {
        &self.ints[id.0 as usize]
    }

    /// A Boolean variable's name.
    pub fn name(&self, id: VarId) -> &str {
        &self.vars[id.0 as usize].name
    }

    /// Who controls a Boolean variable.
    pub fn kind(&self, id: VarId) -> VarKind {
        self.vars[id.0 as usize].kind
    }

    /// All Boolean variables in declaration order (inputs and outputs mixed,
    /// as declared).
    pub fn bools(&self) -> impl Iterator<Item = (VarId, &BoolVar)> {
        self.vars.iter().enumerate().map(|(i, v)| (VarId(i as u32), v))
    }

    /// All integer variables in declaration order.
    pub fn ints(&self) -> impl Iterator<Item = (IntId, &IntVar)> {
        self.ints.iter().enumerate().map(|(i, v)| (IntId(i as u32), v))
    }

    /// Number of Boolean variables (integer bits included).
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// Whether no Boolean variable is declared.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// Number of integer variables.
    pub fn num_ints(&self) -> usize {
        self.ints.len()
    }

    /// Boolean variables of one kind, in declaration order.
    pub fn of_kind(&self, kind: VarKind) -> Vec<VarId> {
        self.bools().filter(|(_, v)| v.kind == kind).map(|(id, _)| id).collect()
    }

    /// Position of each Boolean variable within its kind (index = `VarId`):
    /// where it stands among the inputs or among the outputs, the index of
    /// its value in a state vector of that kind.
    pub fn kind_positions(&self) -> Vec<usize> {
        let mut pos = vec![0; self.len()];
        for kind in [VarKind::Input, VarKind::Output] {
            for (i, id) in self.of_kind(kind).into_iter().enumerate() {
                pos[id.0 as usize] = i;
            }
        }
        pos
    }

    /// Declared names of one kind, integers counted once (what a person
    /// declared, not the bits).
    pub fn declared_count(&self, kind: VarKind) -> usize {
        let plain = self.vars.iter().filter(|v| v.kind == kind && v.int_bit.is_none()).count();
        plain + self.ints.iter().filter(|v| v.kind == kind).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn int_bits_follow_slugs_naming() {
        let mut t = VarTable::new();
        let x = t.add_int("x", VarKind::Input, 0, 7, 1).unwrap();
        let names: Vec<_> = t.int_var(x).bits.iter().map(|b| t.name(*b).to_string()).collect();
        assert_eq!(names, ["x@0.0.7", "x@1", "x@2"]);
        assert!(!t.int_var(x).needs_range_constraint());
        let y = t.add_int("y", VarKind::Output, 2, 4, 2).unwrap();
        assert_eq!(t.int_var(y).bits.len(), 2);
        assert!(t.int_var(y).needs_range_constraint());
        let z = t.add_int("z", VarKind::Output, 3, 3, 3).unwrap();
        assert!(t.int_var(z).bits.is_empty());
        assert_eq!(IntVar::bit_count(0, 1), 1);
        assert_eq!(IntVar::bit_count(0, 4), 3);
    }

    #[test]
    fn duplicates_are_refused() {
        let mut t = VarTable::new();
        t.add_bool("a", VarKind::Input, 1).unwrap();
        assert_eq!(t.add_bool("a", VarKind::Output, 2), Err(DuplicateName("a".into())));
        assert!(t.add_int("a", VarKind::Output, 0, 3, 3).is_err());
    }

    #[test]
    fn kind_positions_count_inputs_and_outputs_apart() {
        let mut t = VarTable::new();
        let a = t.add_bool("a", VarKind::Input, 1).unwrap();
        let s = t.add_bool("s", VarKind::Output, 2).unwrap();
        let b = t.add_bool("b", VarKind::Input, 3).unwrap();
        let pos = t.kind_positions();
        assert_eq!((pos[a.0 as usize], pos[b.0 as usize], pos[s.0 as usize]), (0, 1, 0));
    }
}
